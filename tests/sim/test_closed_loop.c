/* Closed loop: a smooth joint-space move played through the runtime on the simulated servo
 * (eq. 4), with and without the compensator of eq. (15), in both output modes. Prints the
 * tracking error |r - theta| it measures and holds it to bounds. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "rig_runtime.h"
#include "rig_sim_hal.h"

#define JOINTS 3
#define T 0.001
#define SAMPLES 1500

typedef struct tracking {
    double rms, peak;
    rig_state final_state;
} tracking;

static rig_sim sim;
static rig_runtime rt;

/* Minimum-jerk moves of different amplitudes per joint over 1.2 s, then rest. */
static double plan_position(uint32_t k, int j)
{
    const double amplitude[JOINTS] = {0.6, -0.4, 0.8};
    double s = fmin(1.0, (double)k / 1200.0);
    return 0.2 * j + amplitude[j] * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

static tracking play(rig_output_mode mode, rig_compensator_mode compensator, double mu)
{
    rig_device_config device = {.joint_count = JOINTS, .period_ns = 1000000, .mode = mode,
                                .feedback_stale_ticks = 3, .saturation_fault_ticks = 20,
                                .encoder_frozen_ticks = 20};
    rig_sim_config plant = {.joint_count = JOINTS, .period_s = T, .mode = mode};
    for (int j = 0; j < JOINTS; j++) {
        device.joint[j] = (rig_joint_config){
            .kp = 23.0, .kv = 150.0, .mu1 = mu, .mu2 = mu, .compensator = compensator,
            .accel_limit = 11.8, .position_min = -3.0, .position_max = 3.0,
            .following_error_limit = 0.5, .start_tolerance = 1e-3, .encoder_frozen_motion = 1e-3,
            .volts_per_rad_s = 2.0, .volts_limit = 5.0};
        plant.joint[j] = (rig_sim_joint_config){
            .kp = 23.0, .kv = 150.0, .initial_position = plan_position(0, j),
            .velocity_per_volt = 0.5, .dac_range_volts = 5.0, .dac_bits = 16,
            .encoder_counts_per_rev = 1u << 20};
    }
    assert_int_equal(rig_sim_init(&sim, &plant, NULL), 0);
    assert_int_equal(rig_runtime_init(&rt, &device, rig_sim_hal(&sim)), RIG_OK);
    rig_td_header plan = {.format_version = 1, .joint_count = JOINTS, .period_ns = 1000000,
                          .sample_count = SAMPLES, .accel_limit = {11.8, 11.8, 11.8},
                          .stop_samples = 200};
    uint32_t pushed = 0;
    double squares = 0.0, peak = 0.0;
    uint32_t count = 0;
    rig_runtime_tick(&rt);
    for (uint32_t tick = 0; tick < SAMPLES + 300; tick++) {
        while (pushed < SAMPLES && rig_runtime_fifo_space(&rt) > 0) {
            double q[JOINTS];
            for (int j = 0; j < JOINTS; j++) q[j] = plan_position(pushed, j);
            rig_runtime_push_sample(&rt, q);
            pushed++;
        }
        if (tick == 0) {
            assert_int_equal(rig_runtime_arm(&rt, &plan), RIG_OK);
            assert_int_equal(rig_runtime_start(&rt), RIG_OK);
        }
        rig_runtime_tick(&rt);
        rig_telemetry_record rec;
        while (rig_runtime_pop_telemetry(&rt, &rec)) {
        }
        /* theta after this tick's command has acted is compared with this tick's r. */
        for (int j = 0; j < JOINTS; j++) {
            double error = fabs(rig_pos_to_rad(rt.reference[j]) - rig_sim_position(&sim, j));
            squares += error * error;
            peak = fmax(peak, error);
            count++;
        }
    }
    tracking result = {sqrt(squares / count), peak, rig_runtime_state(&rt)};
    return result;
}

static void report(const char *label, tracking t)
{
    printf("# %-44s tracking error RMS %.3e rad, peak %.3e rad, final state %s (%s)\n", label,
           t.rms, t.peak, rig_state_name(t.final_state),
           rig_fault_name(rig_runtime_fault(&rt)->reason));
}

static void compensator_reduces_tracking_error(void **state)
{
    (void)state;
    const rig_output_mode modes[] = {RIG_OUTPUT_POSITION, RIG_OUTPUT_VELOCITY};
    const char *names[] = {"position", "velocity"};
    for (int m = 0; m < 2; m++) {
        char label[64];
        tracking off = play(modes[m], RIG_COMPENSATOR_OFF, -60.0);
        snprintf(label, sizeof label, "%s mode, no compensator:", names[m]);
        report(label, off);
        tracking paper = play(modes[m], RIG_COMPENSATOR_POLE_ZERO, -60.0);
        snprintf(label, sizeof label, "%s mode, compensator mu = -60 (paper):", names[m]);
        report(label, paper);
        tracking fast = play(modes[m], RIG_COMPENSATOR_POLE_ZERO, -250.0);
        snprintf(label, sizeof label, "%s mode, compensator mu = -250:", names[m]);
        report(label, fast);
        tracking preview = play(modes[m], RIG_COMPENSATOR_PREVIEW_INVERSE, -60.0);
        snprintf(label, sizeof label, "%s mode, preview inverse:", names[m]);
        report(label, preview);
        printf("# %s mode: RMS error against none: paper poles %.0f %%, mu = -250 %.0f %%, "
               "preview inverse %.2f %%\n", names[m], 100.0 * paper.rms / off.rms,
               100.0 * fast.rms / off.rms, 100.0 * preview.rms / off.rms);
        assert_int_equal(off.final_state, RIG_STATE_DONE);
        assert_int_equal(paper.final_state, RIG_STATE_DONE);
        assert_int_equal(fast.final_state, RIG_STATE_DONE);
        assert_int_equal(preview.final_state, RIG_STATE_DONE);
        assert_true(paper.rms < 0.85 * off.rms);
        assert_true(fast.rms < 0.3 * off.rms);
        /* Position mode: the inverse is exact but for round-off in the plant (measured 1.1e-5
         * of none); velocity mode: the sampled loop it does not invert (measured 1.15 %). */
        assert_true(preview.rms < (modes[m] == RIG_OUTPUT_POSITION ? 1e-4 : 0.02) * off.rms);
        assert_true(paper.peak < 0.05);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(compensator_reduces_tracking_error),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
