/* Runtime tick benchmark: the cost of rig_runtime_tick per compensator mode, on the host,
 * with the simulated HAL (whose plant step is included). Prints figures; not a test.
 * Usage: bench_tick [ticks] */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rig_runtime.h"
#include "rig_sim_hal.h"

#define JOINTS 3

static rig_sim sim;
static rig_runtime rt;

static double now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

static double sample(uint32_t k, int j)
{
    return 0.3 * (j + 1) * (1.0 - cos(1e-3 * (double)k)); /* starts at rest */
}

static void run(rig_compensator_mode mode, const char *name, uint32_t ticks)
{
    rig_device_config device = {.joint_count = JOINTS, .period_ns = 1000000,
                                .mode = RIG_OUTPUT_VELOCITY, .feedback_stale_ticks = 3,
                                .saturation_fault_ticks = 1000000,
                                .encoder_frozen_ticks = 20};
    rig_sim_config plant = {.joint_count = JOINTS, .period_s = 1e-3, .mode = RIG_OUTPUT_VELOCITY};
    for (int j = 0; j < JOINTS; j++) {
        device.joint[j] = (rig_joint_config){
            .kp = 23.0, .kv = 150.0, .mu1 = -60.0, .mu2 = -60.0, .compensator = mode,
            .accel_limit = 100.0, .position_min = -10.0, .position_max = 10.0,
            .following_error_limit = 1.0, .start_tolerance = 1e-3, .encoder_frozen_motion = 1e-3,
            .volts_per_rad_s = 2.5, .volts_limit = 5.0};
        plant.joint[j] = (rig_sim_joint_config){.kp = 23.0, .kv = 150.0,
                                                .velocity_per_volt = 0.4, .dac_range_volts = 5.0};
    }
    rig_sim_init(&sim, &plant, NULL);
    rig_runtime_init(&rt, &device, rig_sim_hal(&sim));
    rig_td_header plan = {.format_version = 1, .joint_count = JOINTS, .period_ns = 1000000,
                          /* longer than the run: it measures RUNNING, not the end */
                          .sample_count = ticks + 4096u, .accel_limit = {100.0, 100.0, 100.0},
                          .stop_samples = 200};
    uint32_t pushed = 0;
    double q[JOINTS];
    rig_runtime_tick(&rt);
    double worst = 0.0, total = 0.0;
    for (uint32_t k = 0; k < ticks; k++) {
        while (pushed < plan.sample_count && rig_runtime_fifo_space(&rt) > 0) {
            for (int j = 0; j < JOINTS; j++) q[j] = sample(pushed, j);
            rig_runtime_push_sample(&rt, q);
            pushed++;
        }
        if (k == 0) {
            rig_runtime_arm(&rt, &plan);
            rig_runtime_start(&rt);
        }
        double start = now_ns();
        rig_runtime_tick(&rt);
        double spent = now_ns() - start;
        total += spent;
        worst = spent > worst ? spent : worst;
        rig_telemetry_record rec;
        while (rig_runtime_pop_telemetry(&rt, &rec)) {
        }
    }
    printf("%-16s %9u ticks  mean %7.1f ns/tick  worst %9.1f ns  final state %s (%s)\n", name,
           ticks, total / ticks, worst, rig_state_name(rig_runtime_state(&rt)),
           rig_fault_name(rig_runtime_fault(&rt)->reason));
}

int main(int argc, char **argv)
{
    uint32_t ticks = argc > 1 ? (uint32_t)strtoul(argv[1], NULL, 10) : 200000u;
    printf("rig_runtime_tick, 3 joints, velocity mode, simulated HAL included (host, %s)\n",
#ifdef NDEBUG
           "optimised"
#else
           "not optimised"
#endif
    );
    run(RIG_COMPENSATOR_OFF, "off", ticks);
    run(RIG_COMPENSATOR_POLE_ZERO, "pole-zero", ticks);
    run(RIG_COMPENSATOR_PREVIEW_INVERSE, "preview-inverse", ticks);
    return 0;
}
