#include "rig_comedi_encoder.h"

#include <math.h>

int rig_comedi_encoder_init(rig_comedi_encoder *encoder, uint32_t maxdata,
                            double counts_per_rad, double position_at_open)
{
    if (maxdata < 1u || counts_per_rad == 0.0 || !isfinite(counts_per_rad) ||
        !isfinite(position_at_open)) {
        return -1;
    }
    encoder->span = (uint64_t)maxdata + 1u;
    encoder->last_raw = 0;
    encoder->count = 0;
    encoder->counts_per_rad = counts_per_rad;
    encoder->position_at_open = position_at_open;
    return 0;
}

double rig_comedi_encoder_update(rig_comedi_encoder *encoder, uint32_t raw)
{
    uint64_t span = encoder->span;
    /* The forward distance from the last reading, modulo the span; more than half the span
     * forward is a step backward. */
    uint64_t forward = ((uint64_t)raw + span - (uint64_t)encoder->last_raw % span) % span;
    int64_t step = forward > span / 2u ? (int64_t)forward - (int64_t)span : (int64_t)forward;
    encoder->count += step;
    encoder->last_raw = raw;
    return encoder->position_at_open + (double)encoder->count / encoder->counts_per_rad;
}
