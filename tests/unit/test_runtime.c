/* The runtime's state machine, every transition and refusal, and each supervisor fault, on
 * the simulated HAL. */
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
#define PERIOD_NS 1000000u
#define T 0.001

typedef struct fixture {
    rig_sim sim;
    rig_runtime rt;
    rig_device_config device;
    rig_td_header plan;
    uint32_t pushed;
} fixture;

static fixture f; /* large: keep it off the stack */

static double plan_position(uint32_t k, int j)
{
    /* A smooth 0.4 s move of 0.2 rad per joint, then rest; 500 samples. */
    double s = fmin(1.0, (double)k / 400.0);
    return 0.1 * j + 0.2 * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

static void setup_device(rig_output_mode mode)
{
    memset(&f, 0, sizeof f);
    f.device.joint_count = JOINTS;
    f.device.period_ns = PERIOD_NS;
    f.device.mode = mode;
    strcpy(f.device.robot_model, "test-arm");
    f.device.feedback_stale_ticks = 3;
    f.device.saturation_fault_ticks = 5;
    rig_sim_config sim = {.joint_count = JOINTS, .period_s = T, .mode = mode};
    for (int j = 0; j < JOINTS; j++) {
        f.device.joint[j] = (rig_joint_config){
            .kp = 23.0, .kv = 150.0, .mu1 = -60.0, .mu2 = -60.0, .compensator = RIG_COMPENSATOR_POLE_ZERO,
            .accel_limit = 11.8, .position_min = -3.0, .position_max = 3.0,
            .following_error_limit = 0.05, .start_tolerance = 0.01,
            .volts_per_rad_s = 1.0, .volts_limit = 5.0};
        sim.joint[j] = (rig_sim_joint_config){
            .kp = 23.0, .kv = 150.0, .initial_position = plan_position(0, j),
            .velocity_per_volt = 1.0, .dac_range_volts = 10.0};
    }
    assert_int_equal(rig_sim_init(&f.sim, &sim, NULL), 0);
    assert_int_equal(rig_runtime_init(&f.rt, &f.device, rig_sim_hal(&f.sim)), RIG_OK);
    f.plan = (rig_td_header){.format_version = 1, .joint_count = JOINTS,
                             .period_ns = PERIOD_NS, .sample_count = 500};
    strcpy(f.plan.robot_model, "test-arm");
    for (int j = 0; j < JOINTS; j++) f.plan.accel_limit[j] = 11.8;
}

static int setup_position(void **state)
{
    (void)state;
    setup_device(RIG_OUTPUT_POSITION);
    return 0;
}

static int setup_velocity(void **state)
{
    (void)state;
    setup_device(RIG_OUTPUT_VELOCITY);
    return 0;
}

static void top_up(void)
{
    while (f.pushed < f.plan.sample_count && rig_runtime_fifo_space(&f.rt) > 0) {
        double q[JOINTS];
        for (int j = 0; j < JOINTS; j++) q[j] = plan_position(f.pushed, j);
        assert_int_equal(rig_runtime_push_sample(&f.rt, q), RIG_OK);
        f.pushed++;
    }
}

static void tick(void)
{
    top_up();
    rig_runtime_tick(&f.rt);
    rig_telemetry_record rec;
    while (rig_telemetry_pop(&f.rt.telemetry, &rec)) {
    }
}

static void arm_and_start(void)
{
    tick(); /* first feedback */
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_OK);
    assert_int_equal(f.rt.state, RIG_STATE_ARMED);
    assert_int_equal(rig_runtime_start(&f.rt), RIG_OK);
    assert_int_equal(f.rt.state, RIG_STATE_RUNNING);
}

static void assert_fault(rig_fault_reason reason, int joint)
{
    assert_int_equal(f.rt.state, RIG_STATE_FAULT);
    assert_int_equal(f.rt.fault.reason, reason);
    assert_int_equal(f.rt.fault.joint, joint);
}

/* ---- transitions ---- */

static void plays_a_plan_to_done(void **state)
{
    (void)state;
    arm_and_start();
    uint32_t ticks = 0;
    while (f.rt.state == RIG_STATE_RUNNING && ticks < 1000) {
        tick();
        ticks++;
    }
    assert_int_equal(f.rt.state, RIG_STATE_DONE);
    assert_int_equal(ticks, f.plan.sample_count);
    assert_int_equal(f.rt.samples_played, f.plan.sample_count);
    for (int k = 0; k < 300; k++) tick(); /* DONE holds the last sample */
    assert_int_equal(f.rt.state, RIG_STATE_DONE);
    for (int j = 0; j < JOINTS; j++) {
        assert_true(fabs(rig_sim_position(&f.sim, j) - plan_position(499, j)) < 1e-6);
    }
    assert_int_equal(rig_runtime_reset(&f.rt), RIG_OK);
    assert_int_equal(f.rt.state, RIG_STATE_IDLE);
}

static void refuses_transitions_from_wrong_states(void **state)
{
    (void)state;
    rig_runtime_tick(&f.rt); /* feedback, but nothing queued yet */
    assert_int_equal(rig_runtime_start(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_disarm(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_request_stop(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_reset(&f.rt), RIG_ERR_STATE);
    assert_int_equal(f.rt.state, RIG_STATE_IDLE);
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_ARGUMENT); /* nothing queued */
    top_up();
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_OK);
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_request_stop(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_reset(&f.rt), RIG_ERR_STATE);
    assert_int_equal(f.rt.state, RIG_STATE_ARMED);
    assert_int_equal(rig_runtime_start(&f.rt), RIG_OK);
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_start(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_disarm(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_reset(&f.rt), RIG_ERR_STATE);
    assert_int_equal(f.rt.state, RIG_STATE_RUNNING);
}

static void disarm_returns_to_idle_and_drops_the_plan(void **state)
{
    (void)state;
    tick();
    top_up();
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_OK);
    for (int k = 0; k < 20; k++) tick();
    assert_int_equal(f.rt.state, RIG_STATE_ARMED); /* ARMED holds r[0]: no motion */
    assert_int_equal(rig_runtime_disarm(&f.rt), RIG_OK);
    assert_int_equal(f.rt.state, RIG_STATE_IDLE);
    assert_int_equal(rig_runtime_fifo_space(&f.rt), RIG_SAMPLE_FIFO_CAPACITY);
}

static void stop_request_brings_axes_to_rest_within_limits(void **state)
{
    (void)state;
    arm_and_start();
    for (int k = 0; k < 150; k++) tick(); /* mid-move, near peak speed */
    double before[JOINTS], prev[JOINTS], rate[JOINTS];
    for (int j = 0; j < JOINTS; j++) {
        before[j] = f.rt.reference[j];
        rate[j] = f.rt.reference_rate[j];
        prev[j] = before[j] - rate[j] * T;
    }
    assert_true(fabs(rate[0]) > 0.1);
    assert_int_equal(rig_runtime_request_stop(&f.rt), RIG_OK);
    assert_int_equal(f.rt.state, RIG_STATE_STOPPING);
    double worst_accel = 0.0;
    int ticks = 0;
    while (f.rt.state == RIG_STATE_STOPPING && ticks < 2000) {
        tick();
        for (int j = 0; j < JOINTS; j++) {
            double accel = fabs(f.rt.reference[j] - 2.0 * before[j] + prev[j]) / (T * T);
            worst_accel = fmax(worst_accel, accel);
            prev[j] = before[j];
            before[j] = f.rt.reference[j];
        }
        ticks++;
    }
    printf("# stop ramp: %d ticks, peak reference acceleration %.3f rad/s^2 (limit 11.8)\n",
           ticks, worst_accel);
    assert_int_equal(f.rt.state, RIG_STATE_STOPPED);
    assert_true(worst_accel <= 11.8 * (1.0 + 1e-9));
    for (int j = 0; j < JOINTS; j++) assert_true(f.rt.reference_rate[j] == 0.0);
    for (int k = 0; k < 300; k++) tick();
    for (int j = 0; j < JOINTS; j++) assert_true(fabs(rig_sim_velocity(&f.sim, j)) < 1e-4);
    assert_int_equal(rig_runtime_reset(&f.rt), RIG_OK);
}

static void stop_ramp_brings_joints_to_rest_together(void **state)
{
    (void)state;
    /* Joint 2 has a quarter of the others' limit: it sets the stop time for all. */
    f.rt.config.joint[1].accel_limit = 3.0;
    f.plan.accel_limit[1] = 3.0;
    arm_and_start();
    for (int k = 0; k < 150; k++) tick();
    assert_int_equal(rig_runtime_request_stop(&f.rt), RIG_OK);
    double before[JOINTS], prev[JOINTS], worst[JOINTS] = {0};
    int rest_tick[JOINTS] = {-1, -1, -1};
    for (int j = 0; j < JOINTS; j++) {
        before[j] = f.rt.reference[j];
        prev[j] = before[j] - f.rt.reference_rate[j] * T;
    }
    for (int k = 0; f.rt.state == RIG_STATE_STOPPING && k < 2000; k++) {
        tick();
        for (int j = 0; j < JOINTS; j++) {
            double accel = fabs(f.rt.reference[j] - 2.0 * before[j] + prev[j]) / (T * T);
            worst[j] = fmax(worst[j], accel);
            prev[j] = before[j];
            before[j] = f.rt.reference[j];
            if (rest_tick[j] < 0 && f.rt.reference_rate[j] == 0.0) rest_tick[j] = k;
        }
    }
    printf("# stop with limits 11.8/3/11.8: peak %.3f/%.3f/%.3f rad/s^2, at rest on ticks "
           "%d/%d/%d\n", worst[0], worst[1], worst[2], rest_tick[0], rest_tick[1], rest_tick[2]);
    assert_int_equal(f.rt.state, RIG_STATE_STOPPED);
    for (int j = 0; j < JOINTS; j++) {
        assert_true(worst[j] <= f.rt.config.joint[j].accel_limit * (1.0 + 1e-9));
        assert_int_equal(rest_tick[j], rest_tick[1]);
    }
    assert_true(worst[1] > 0.99 * 3.0); /* the slowest joint brakes at its limit */
    assert_true(worst[0] < 0.5 * 11.8); /* the others brake only as hard as it lets them */
}

static void use_preview_inverse(void)
{
    for (int j = 0; j < JOINTS; j++) {
        f.device.joint[j].compensator = RIG_COMPENSATOR_PREVIEW_INVERSE;
    }
    assert_int_equal(rig_runtime_init(&f.rt, &f.device, rig_sim_hal(&f.sim)), RIG_OK);
}

static void preview_inverse_plays_to_done_and_holds(void **state)
{
    (void)state;
    use_preview_inverse();
    arm_and_start();
    double worst = 0.0;
    while (f.rt.state == RIG_STATE_RUNNING) {
        tick();
        for (int j = 0; j < JOINTS; j++) {
            worst = fmax(worst, fabs(f.rt.reference[j] - rig_sim_position(&f.sim, j)));
        }
    }
    printf("# preview inverse, position mode: peak |r - theta| %.3e rad\n", worst);
    assert_int_equal(f.rt.state, RIG_STATE_DONE);
    assert_true(worst < 1e-5);
    tick();
    for (int j = 0; j < JOINTS; j++) {
        assert_true(f.sim.command.position[j] == plan_position(499, j)); /* at rest: u = r */
    }
}

static void preview_inverse_faults_without_look_ahead(void **state)
{
    (void)state;
    use_preview_inverse();
    rig_runtime_tick(&f.rt);
    double q[JOINTS];
    for (int j = 0; j < JOINTS; j++) q[j] = plan_position(0, j);
    assert_int_equal(rig_runtime_push_sample(&f.rt, q), RIG_OK);
    assert_int_equal(rig_runtime_push_sample(&f.rt, q), RIG_OK);
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_OK);
    assert_int_equal(rig_runtime_start(&f.rt), RIG_OK);
    rig_runtime_tick(&f.rt); /* plays sample 0; sample 1 queued, sample 2 due but missing */
    assert_fault(RIG_FAULT_PLAN_UNDERRUN, 0);
}

static void refuses_non_finite_samples_and_feedback(void **state)
{
    (void)state;
    double q[JOINTS] = {0.0, NAN, 0.0};
    assert_int_equal(rig_runtime_push_sample(&f.rt, q), RIG_ERR_ARGUMENT);
    assert_int_equal(rig_runtime_fifo_space(&f.rt), RIG_SAMPLE_FIFO_CAPACITY);
    arm_and_start();
    f.sim.plant[2].position = NAN; /* a broken encoder */
    for (int k = 0; k < 3; k++) tick();
    assert_fault(RIG_FAULT_FEEDBACK_STALE, 2);
    for (int j = 0; j < JOINTS; j++) assert_true(isfinite(f.sim.command.position[j]));
}

/* ---- plan/device mismatch ---- */

static void expect_mismatch(rig_mismatch why, int joint)
{
    tick();
    top_up();
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_MISMATCH);
    assert_fault(RIG_FAULT_PLAN_MISMATCH, joint);
    assert_int_equal(f.rt.fault.detail, why);
    assert_int_equal(rig_runtime_fifo_space(&f.rt), RIG_SAMPLE_FIFO_CAPACITY);
}

static void refuses_plan_of_other_period(void **state)
{
    (void)state;
    f.plan.period_ns = 2000000;
    expect_mismatch(RIG_MISMATCH_PERIOD, -1);
}

static void refuses_plan_of_other_joint_count(void **state)
{
    (void)state;
    f.plan.joint_count = 2;
    expect_mismatch(RIG_MISMATCH_JOINT_COUNT, -1);
}

static void refuses_plan_with_looser_limits(void **state)
{
    (void)state;
    f.plan.accel_limit[2] = 12.0;
    expect_mismatch(RIG_MISMATCH_ACCEL_LIMIT, 2);
    assert_true(f.rt.fault.value == 12.0 && f.rt.fault.limit == 11.8);
}

static void refuses_plan_for_other_robot(void **state)
{
    (void)state;
    strcpy(f.plan.robot_model, "another-arm");
    expect_mismatch(RIG_MISMATCH_ROBOT_MODEL, -1);
}

static void refuses_plan_that_starts_elsewhere(void **state)
{
    (void)state;
    f.sim.plant[1].position += 0.02;
    expect_mismatch(RIG_MISMATCH_START_POSITION, 1);
    assert_true(fabs(f.rt.fault.value - 0.02) < 1e-9);
}

static void refuses_to_arm_without_feedback(void **state)
{
    (void)state;
    f.sim.silent_mask = 1;
    tick(); /* joint 0 silent: no complete feedback yet */
    top_up();
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_MISMATCH);
    assert_int_equal(f.rt.fault.detail, RIG_MISMATCH_NO_FEEDBACK);
}

/* ---- supervisor faults ---- */

static void following_error_faults(void **state)
{
    (void)state;
    f.sim.plant[2].kp = 1.0; /* a sluggish joint: its model no longer holds */
    rig_plant_init(&f.sim.plant[2], 0.5, 150.0, T, plan_position(0, 2));
    arm_and_start();
    int ticks = 0;
    while (f.rt.state == RIG_STATE_RUNNING && ticks++ < 1000) tick();
    assert_fault(RIG_FAULT_FOLLOWING_ERROR, 2);
    printf("# following error fault at tick %u: %.4f rad > %.4f rad\n", f.rt.fault.tick,
           f.rt.fault.value, f.rt.fault.limit);
    assert_true(f.rt.fault.value > 0.05);
}

static void stale_feedback_faults_after_configured_ticks(void **state)
{
    (void)state;
    arm_and_start();
    for (int k = 0; k < 50; k++) tick();
    f.sim.silent_mask = 2;
    tick();
    tick();
    assert_int_equal(f.rt.state, RIG_STATE_RUNNING); /* 2 stale ticks: still within 3 */
    tick();
    assert_fault(RIG_FAULT_FEEDBACK_STALE, 1);
}

static void sustained_saturation_faults(void **state)
{
    (void)state;
    for (int j = 0; j < JOINTS; j++) f.rt.config.joint[j].volts_limit = 0.05;
    arm_and_start();
    int ticks = 0, first_saturated = -1;
    while (f.rt.state == RIG_STATE_RUNNING && ticks < 1000) {
        tick();
        if (first_saturated < 0 && f.rt.saturated_ticks[0] > 0) first_saturated = ticks;
        ticks++;
    }
    assert_fault(RIG_FAULT_SATURATION, 0);
    assert_int_equal(ticks - first_saturated, 5);
}

static void brief_saturation_is_tolerated(void **state)
{
    (void)state;
    f.rt.config.saturation_fault_ticks = 1000;
    for (int j = 0; j < JOINTS; j++) {
        f.rt.config.joint[j].volts_limit = 0.5;
        f.rt.config.joint[j].following_error_limit = 0.2;
    }
    arm_and_start();
    uint32_t clamped = 0;
    while (f.rt.state == RIG_STATE_RUNNING) {
        tick();
        clamped += f.rt.saturated_ticks[0] > 0;
    }
    printf("# brief saturation: %u clamped ticks, state %s (%s)\n", clamped,
           rig_state_name(f.rt.state), rig_fault_name(f.rt.fault.reason));
    assert_int_equal(f.rt.state, RIG_STATE_DONE);
    assert_true(clamped > 0);
}

static void underrun_faults(void **state)
{
    (void)state;
    arm_and_start();
    f.rt.plan_samples = 600; /* the port announced more than it supplies */
    int ticks = 0;
    while (f.rt.state == RIG_STATE_RUNNING && ticks++ < 1000) tick();
    assert_fault(RIG_FAULT_PLAN_UNDERRUN, -1);
    assert_true(f.rt.fault.value == 500.0);
}

static void position_limit_faults_before_sending(void **state)
{
    (void)state;
    f.rt.config.joint[0].position_max = 0.1;
    arm_and_start();
    int ticks = 0;
    while (f.rt.state == RIG_STATE_RUNNING && ticks++ < 1000) tick();
    assert_fault(RIG_FAULT_POSITION_LIMIT, 0);
    assert_true(f.sim.command.position[0] <= 0.1);
}

static void drive_fault_is_reported(void **state)
{
    (void)state;
    arm_and_start();
    tick();
    f.sim.drive_fault_mask = 4;
    f.sim.drive_fault_code = 0x2310;
    tick();
    assert_fault(RIG_FAULT_DRIVE, 2);
    assert_int_equal(f.rt.fault.detail, 0x2310);
}

static int failing_read(void *context, rig_hal_feedback *feedback)
{
    (void)context;
    (void)feedback;
    return RIG_HAL_ERR_IO;
}

static int accept_write(void *context, const rig_hal_command *command)
{
    (void)context;
    (void)command;
    return RIG_HAL_OK;
}

static void hal_error_faults(void **state)
{
    (void)state;
    static const rig_hal_ops broken = {.read_feedback = failing_read,
                                       .write_command = accept_write};
    rig_hal hal = {.ops = &broken, .context = NULL};
    assert_int_equal(rig_runtime_init(&f.rt, &f.device, hal), RIG_OK);
    rig_runtime_tick(&f.rt);
    assert_fault(RIG_FAULT_HAL, -1);
}

static void fault_holds_safe_position_until_reset(void **state)
{
    (void)state;
    arm_and_start();
    for (int k = 0; k < 150; k++) tick();
    f.sim.drive_fault_mask = 1;
    tick();
    f.sim.drive_fault_mask = 0;
    double held[JOINTS];
    for (int j = 0; j < JOINTS; j++) held[j] = f.rt.hold[j];
    for (int k = 0; k < 300; k++) tick();
    assert_int_equal(f.rt.state, RIG_STATE_FAULT);
    for (int j = 0; j < JOINTS; j++) {
        assert_true(f.sim.command.position[j] == held[j]);
        assert_true(fabs(rig_sim_velocity(&f.sim, j)) < 1e-3);
    }
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_start(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_reset(&f.rt), RIG_OK);
    assert_int_equal(f.rt.state, RIG_STATE_IDLE);
    assert_int_equal(f.rt.fault.reason, RIG_FAULT_NONE);
}

static void velocity_mode_fault_commands_zero_volts(void **state)
{
    (void)state;
    arm_and_start();
    for (int k = 0; k < 100; k++) tick();
    assert_true(fabsf(f.sim.command.volts[0]) > 0.01f);
    f.sim.silent_mask = 1;
    for (int k = 0; k < 3; k++) tick();
    assert_fault(RIG_FAULT_FEEDBACK_STALE, 0);
    for (int j = 0; j < JOINTS; j++) assert_true(f.sim.command.volts[j] == 0.0f);
}

static void velocity_mode_plays_to_done(void **state)
{
    (void)state;
    arm_and_start();
    while (f.rt.state == RIG_STATE_RUNNING) tick();
    assert_int_equal(f.rt.state, RIG_STATE_DONE);
    for (int k = 0; k < 500; k++) tick();
    for (int j = 0; j < JOINTS; j++) {
        assert_true(fabs(rig_sim_position(&f.sim, j) - plan_position(499, j)) < 1e-4);
    }
}

static void telemetry_records_each_tick_and_counts_drops(void **state)
{
    (void)state;
    for (uint32_t k = 0; k < RIG_TELEMETRY_CAPACITY + 10; k++) rig_runtime_tick(&f.rt);
    assert_int_equal(f.rt.telemetry.dropped, 10);
    rig_telemetry_record rec;
    uint32_t expected = 0;
    while (rig_telemetry_pop(&f.rt.telemetry, &rec)) {
        assert_int_equal(rec.tick, expected++);
        assert_int_equal(rec.state, RIG_STATE_IDLE);
    }
    assert_int_equal(expected, RIG_TELEMETRY_CAPACITY);
}

static void refuses_unusable_configuration(void **state)
{
    (void)state;
    int joint;
    const char *field;
    rig_device_config c = f.device;
    c.joint[1].kv = -1.0;
    assert_int_equal(rig_device_config_check(&c, &joint, &field), -1);
    assert_int_equal(joint, 1);
    assert_string_equal(field, "kv");
    assert_int_equal(rig_runtime_init(&f.rt, &c, rig_sim_hal(&f.sim)), RIG_ERR_CONFIG);
    c = f.device;
    c.period_ns = 10;
    assert_int_equal(rig_device_config_check(&c, &joint, &field), -1);
    assert_int_equal(joint, -1);
    assert_string_equal(field, "period");
    c = f.device;
    c.joint[0].mu2 = 5.0;
    assert_int_equal(rig_device_config_check(&c, &joint, &field), -1);
    assert_string_equal(field, "mu2");
    c.joint[0].compensator = RIG_COMPENSATOR_OFF; /* poles do not matter then */
    assert_int_equal(rig_device_config_check(&c, &joint, &field), 0);
}

#define TEST(name, setup) cmocka_unit_test_setup(name, setup)

int main(void)
{
    const struct CMUnitTest tests[] = {
        TEST(plays_a_plan_to_done, setup_position),
        TEST(refuses_transitions_from_wrong_states, setup_position),
        TEST(disarm_returns_to_idle_and_drops_the_plan, setup_position),
        TEST(stop_request_brings_axes_to_rest_within_limits, setup_position),
        TEST(stop_ramp_brings_joints_to_rest_together, setup_position),
        TEST(preview_inverse_plays_to_done_and_holds, setup_position),
        TEST(preview_inverse_faults_without_look_ahead, setup_position),
        TEST(refuses_non_finite_samples_and_feedback, setup_position),
        TEST(refuses_plan_of_other_period, setup_position),
        TEST(refuses_plan_of_other_joint_count, setup_position),
        TEST(refuses_plan_with_looser_limits, setup_position),
        TEST(refuses_plan_for_other_robot, setup_position),
        TEST(refuses_plan_that_starts_elsewhere, setup_position),
        TEST(refuses_to_arm_without_feedback, setup_position),
        TEST(following_error_faults, setup_position),
        TEST(stale_feedback_faults_after_configured_ticks, setup_position),
        TEST(sustained_saturation_faults, setup_velocity),
        TEST(brief_saturation_is_tolerated, setup_velocity),
        TEST(underrun_faults, setup_position),
        TEST(position_limit_faults_before_sending, setup_position),
        TEST(drive_fault_is_reported, setup_position),
        TEST(hal_error_faults, setup_position),
        TEST(fault_holds_safe_position_until_reset, setup_position),
        TEST(velocity_mode_fault_commands_zero_volts, setup_velocity),
        TEST(velocity_mode_plays_to_done, setup_velocity),
        TEST(telemetry_records_each_tick_and_counts_drops, setup_position),
        TEST(refuses_unusable_configuration, setup_position),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
