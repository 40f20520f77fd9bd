/* The Comedi HAL's cost per tick: one read_feedback (a comedi_do_insnlist of three AI
 * channels) and one write_command (three AO channels), on a real Comedi device, timed with
 * CLOCK_MONOTONIC. Prints numbers, asserts nothing:
 *   bench_comedi_hal DEV [TICKS]
 * Under qemu TCG (the tests' VM) the figures say how slow the emulation is, not the HAL. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rig_comedi_hal.h"

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double now_us(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e6 + (double)t.tv_nsec * 1e-3;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_comedi_hal DEV [TICKS]\n");
        return 2;
    }
    long ticks = argc > 2 ? strtol(argv[2], NULL, 10) : 2000;
    if (ticks < 1) return 2;
    rig_comedi_config config;
    memset(&config, 0, sizeof config);
    snprintf(config.device, sizeof config.device, "%s", argv[1]);
    config.ao_subdevice = RIG_COMEDI_FIND;
    config.ao_range = 0;
    config.feedback = RIG_COMEDI_FEEDBACK_ANALOG;
    config.ai_subdevice = RIG_COMEDI_FIND;
    config.ai_range = 0;
    config.ai_reference = AREF_GROUND;
    config.joint_count = 3;
    for (unsigned j = 0; j < 3; j++) {
        rig_comedi_joint_config *c = &config.joint[j];
        c->ao_channel = j;
        c->sign = 1;
        c->volts_limit = 5.0;
        c->ai_channel = j;
        c->ai_volts_per_rad = 3.0;
        c->position_min = -2.8;
        c->position_max = 2.8;
    }
    rig_comedi_hal hal;
    if (rig_comedi_hal_open(&hal, &config, &rig_comedilib) != RIG_HAL_OK) {
        fprintf(stderr, "bench_comedi_hal: %s\n", hal.error);
        return 1;
    }
    rig_hal h = rig_comedi_hal_as_hal(&hal);
    double *cost = malloc((size_t)ticks * sizeof *cost);
    if (cost == NULL) return 1;
    rig_hal_command command;
    memset(&command, 0, sizeof command);
    command.mode = RIG_OUTPUT_VELOCITY;
    rig_hal_feedback feedback;
    int failures = 0;
    for (long k = 0; k < ticks; k++) {
        for (int j = 0; j < 3; j++) command.volts[j] = (float)((double)(k % 100) * 0.01 - 0.5);
        double start = now_us();
        failures += h.ops->read_feedback(h.context, &feedback) != RIG_HAL_OK;
        failures += h.ops->write_command(h.context, &command) != RIG_HAL_OK;
        cost[k] = now_us() - start;
    }
    rig_comedi_hal_close(&hal);
    qsort(cost, (size_t)ticks, sizeof *cost, by_value);
    printf("bench_comedi_hal: %s, %ld ticks of read_feedback + write_command (3 joints): "
           "min %.1f us, median %.1f us, 99th percentile %.1f us, max %.1f us; %d failed\n",
           argv[1], ticks, cost[0], cost[ticks / 2], cost[ticks * 99 / 100], cost[ticks - 1],
           failures);
    free(cost);
    return failures ? 1 : 0;
}
