/* Reads a plan through the installed taught-data reader (rig::rig_taught_data) and filters
 * its last joint through the installed compensator (rig::rig_core), as a consumer of the
 * package would: rig_consumer PLAN prints "joints J samples N complete first_u U". */
#include <stdio.h>

#include "rig_compensator.h"
#include "rig_taught_data.h"

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: rig_consumer PLAN\n");
        return 2;
    }
    FILE *file = fopen(argv[1], "rb");
    if (file == NULL) {
        perror(argv[1]);
        return 1;
    }
    static rig_td_reader reader;
    rig_td_reader_init(&reader);
    rig_compensator comp;
    int have_comp = 0;
    double first_u = 0.0;
    uint32_t samples = 0;
    uint8_t chunk[4096];
    size_t got;
    rig_td_result result = RIG_TD_NEED_MORE;
    while ((got = fread(chunk, 1, sizeof chunk, file)) > 0) {
        size_t at = 0;
        while (at < got || rig_td_reader_pending(&reader) > 0) {
            size_t consumed = 0;
            result = rig_td_reader_feed(&reader, chunk + at, got - at, &consumed);
            at += consumed;
            if (result < 0) {
                fprintf(stderr, "%s: %s\n", argv[1], rig_td_result_text(result));
                fclose(file);
                return 1;
            }
            if (result == RIG_TD_HEADER) {
                double period = reader.header.period_ns * 1e-9;
                have_comp = rig_compensator_init(&comp, RIG_COMPENSATOR_POLE_ZERO, 23.0, 150.0,
                                                 -60.0, -60.0, period) == 0;
            } else if (result == RIG_TD_SAMPLE) {
                if (samples == 0 && have_comp) {
                    rig_compensator_reset(&comp, reader.sample[reader.header.joint_count - 1]);
                    first_u = rig_compensator_step(&comp, reader.sample[reader.header.joint_count - 1]);
                }
                samples++;
            } else if (result == RIG_TD_NEED_MORE) {
                break;
            }
        }
    }
    fclose(file);
    result = rig_td_reader_finish(&reader);
    if (result != RIG_TD_COMPLETE || !have_comp) {
        fprintf(stderr, "%s: %s\n", argv[1],
                have_comp ? rig_td_result_text(result) : "compensator not usable");
        return 1;
    }
    printf("joints %u samples %u complete first_u %.6f\n", (unsigned)reader.header.joint_count,
           (unsigned)samples, first_u);
    return 0;
}
