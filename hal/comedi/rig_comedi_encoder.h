#ifndef RIG_COMEDI_ENCODER_H
#define RIG_COMEDI_ENCODER_H

/* A quadrature encoder on a counter of maxdata + 1 values (an NI M-series counter counts
 * 32 bits, other boards 16 or 24): unwrapped into a 64-bit count and scaled to a joint
 * position. The counter is loaded with 0 when it is set up, so count 0 is the joint's
 * position at that moment (position_at_open: an incremental encoder knows no more).
 *
 * Unwrapping takes the change between two readings as the shortest one modulo the counter's
 * span: right as long as the joint moves less than half the span between two ticks (2^31
 * counts per tick on a 32-bit counter, 32768 on a 16-bit one). */

#include <stdint.h>

typedef struct rig_comedi_encoder {
    uint64_t span;        /* maxdata + 1 */
    uint32_t last_raw;    /* the counter's last reading */
    int64_t count;        /* unwrapped counts since set-up */
    double counts_per_rad; /* nonzero; negative when the encoder counts against the joint */
    double position_at_open; /* rad */
} rig_comedi_encoder;

/* Returns 0, or -1 for a span under 2 or a scale that is zero or not finite. */
int rig_comedi_encoder_init(rig_comedi_encoder *encoder, uint32_t maxdata,
                            double counts_per_rad, double position_at_open);

/* Takes a new reading (0..maxdata) and returns the joint position, rad. */
double rig_comedi_encoder_update(rig_comedi_encoder *encoder, uint32_t raw);

#endif
