/* The runtime's state machine, every transition and refusal, and each supervisor event, on
 * the simulated HAL. (What each way of ending a motion does to the servo is measured on the
 * paper's plan in tests/sim/test_motion_endings.cpp.) */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "rig_playback.h"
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
    uint32_t feed_limit; /* the port stops feeding here */
    rig_result last_push;
} fixture;

static fixture f; /* large: keep it off the stack */

/* What the reference did since watch_reset: peak |second difference| / T^2 per joint, and the
 * largest distance of r from the plan's polyline at its recorded plan position tau. */
static struct {
    double r1[JOINTS], r2[JOINTS]; /* r of the last two ticks */
    int seen;                      /* ticks recorded since the runtime was set up */
    double peak_accel[JOINTS];
    double off_polyline;
    double tau;                    /* the last plan position: it may never go back */
} watch;


static bool plan_is_still; /* a plan that holds its first position throughout */

static double plan_position(uint32_t k, int j)
{
    /* A smooth 0.4 s move of 0.2 rad per joint, then rest; 500 samples. */
    double s = plan_is_still ? 0.0 : fmin(1.0, (double)k / 400.0);
    return 0.1 * j + 0.2 * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

/* The stop reserve of the test plan, as rig-plan computes it for its plans. */
static rig_stop_need stop_need(void)
{
    static double samples[500 * JOINTS];
    for (uint32_t k = 0; k < 500; k++) {
        for (int j = 0; j < JOINTS; j++) samples[(size_t)k * JOINTS + (size_t)j] = plan_position(k, j);
    }
    double limits[JOINTS] = {11.8, 11.8, 11.8};
    return rig_playback_stop_need(samples, 500, JOINTS, T, limits, RIG_PLAYBACK_GENTLE_STOP);
}

static void setup_device(rig_output_mode mode)
{
    memset(&f, 0, sizeof f);
    f.device.joint_count = JOINTS;
    f.device.period_ns = PERIOD_NS;
    f.device.mode = mode;
    strcpy(f.device.robot_model, "test-arm");
    f.device.feedback_stale_ticks = 3;
    f.device.encoder_frozen_ticks = 10;
    f.device.saturation_fault_ticks = 5;
    rig_sim_config sim = {.joint_count = JOINTS, .period_s = T, .mode = mode};
    for (int j = 0; j < JOINTS; j++) {
        f.device.joint[j] = (rig_joint_config){
            .kp = 23.0, .kv = 150.0, .mu1 = -60.0, .mu2 = -60.0, .compensator = RIG_COMPENSATOR_POLE_ZERO,
            .accel_limit = 11.8, .position_min = -3.0, .position_max = 3.0,
            .following_error_limit = 0.05, .start_tolerance = 0.01,
            .encoder_frozen_motion = 1e-3, .volts_per_rad_s = 1.0, .volts_limit = 5.0};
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
    rig_stop_need need = stop_need();
    f.plan.stop_samples = need.samples_ahead;
    f.feed_limit = UINT32_MAX;
    memset(&watch, 0, sizeof watch);
}

/* Re-initialises the runtime after a test changed f.device (the runtime keeps its own copy:
 * nothing writes into it). */
static void reinit(void)
{
    assert_int_equal(rig_runtime_init(&f.rt, &f.device, rig_sim_hal(&f.sim)), RIG_OK);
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

/* The port: keeps the FIFO full until the plan, or its feed limit, runs out, or a sample
 * is refused. */
static void top_up(void)
{
    while (f.pushed < f.plan.sample_count && f.pushed < f.feed_limit &&
           rig_runtime_fifo_space(&f.rt) > 0) {
        double q[JOINTS];
        for (int j = 0; j < JOINTS; j++) q[j] = plan_position(f.pushed, j);
        f.last_push = rig_runtime_push_sample(&f.rt, q);
        if (f.last_push != RIG_OK) return;
        f.pushed++;
    }
}

static rig_telemetry_record last_record;

static void watch_reset(void)
{
    memset(watch.peak_accel, 0, sizeof watch.peak_accel);
    watch.off_polyline = 0.0;
}

static void watch_record(void)
{
    double r[JOINTS];
    for (int j = 0; j < JOINTS; j++) r[j] = rig_pos_to_rad(rig_runtime_reference(&f.rt)[j]);
    double tau = rig_telemetry_plan_position(&last_record);
    uint32_t k = (uint32_t)tau, k1 = k + 1u < f.plan.sample_count ? k + 1u : k;
    bool on_plan = last_record.state == RIG_STATE_RUNNING ||
                   last_record.state == RIG_STATE_HOLDING ||
                   last_record.state == RIG_STATE_STOPPING;
    if (on_plan) {
        assert_true(tau >= watch.tau); /* never backwards along the plan */
        assert_true(last_record.rate >= 0.0f && last_record.rate <= 1.0f);
        watch.tau = tau;
    }
    for (int j = 0; j < JOINTS; j++) {
        if (watch.seen >= 2) {
            double accel = fabs(r[j] - 2.0 * watch.r1[j] + watch.r2[j]) / (T * T);
            watch.peak_accel[j] = fmax(watch.peak_accel[j], accel);
        }
        if (on_plan) {
            double q0 = plan_position(k, j), q1 = plan_position(k1, j);
            double on = q0 + (tau - (double)k) * (q1 - q0);
            watch.off_polyline = fmax(watch.off_polyline, fabs(r[j] - on));
        }
        watch.r2[j] = watch.r1[j];
        watch.r1[j] = r[j];
    }
    watch.seen++;
}

static void tick(void)
{
    top_up();
    rig_runtime_tick(&f.rt);
    while (rig_runtime_pop_telemetry(&f.rt, &last_record)) {
    }
    watch_record();
}

static rig_state rt_state(void)
{
    return rig_runtime_state(&f.rt);
}

/* Ticks while the runtime is in `in`, at most `limit` ticks; returns how many. */
static int tick_while(rig_state in, int limit)
{
    int ticks = 0;
    while (rt_state() == in && ticks < limit) {
        tick();
        ticks++;
    }
    return ticks;
}

static void arm_and_start(void)
{
    tick(); /* first feedback */
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_OK);
    assert_int_equal(rt_state(), RIG_STATE_ARMED);
    assert_int_equal(rig_runtime_start(&f.rt), RIG_OK);
    assert_int_equal(rt_state(), RIG_STATE_RUNNING);
}

static void assert_fault(rig_fault_reason reason, int joint)
{
    assert_int_equal(rt_state(), RIG_STATE_FAULT);
    assert_int_equal(rig_runtime_fault(&f.rt)->reason, reason);
    assert_int_equal(rig_runtime_fault(&f.rt)->joint, joint);
}

/* ---- transitions ---- */

static void plays_a_plan_to_done(void **state)
{
    (void)state;
    arm_and_start();
    int ticks = tick_while(RIG_STATE_RUNNING, 1000);
    assert_int_equal(rt_state(), RIG_STATE_DONE);
    /* Sample 0 is where ARMED held; each tick then plays the next. */
    assert_int_equal(ticks, f.plan.sample_count - 1);
    assert_int_equal(rig_runtime_samples_played(&f.rt), f.plan.sample_count);
    for (int k = 0; k < 300; k++) tick(); /* DONE holds the last sample */
    assert_int_equal(rt_state(), RIG_STATE_DONE);
    for (int j = 0; j < JOINTS; j++) {
        /* the last sample in fixed point (within 2^-33 = 1.16e-10 rad), the servo's 2.9e-12 */
        assert_true(fabs(rig_sim_position(&f.sim, j) - plan_position(499, j)) < 1.5e-10);
    }
    assert_int_equal(rig_runtime_reset(&f.rt), RIG_OK);
    assert_int_equal(rt_state(), RIG_STATE_IDLE);
}

static void refuses_transitions_from_wrong_states(void **state)
{
    (void)state;
    rig_runtime_tick(&f.rt); /* feedback, but nothing queued yet */
    assert_int_equal(rig_runtime_start(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_disarm(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_request_stop(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_reset(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rt_state(), RIG_STATE_IDLE);
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_ARGUMENT); /* nothing queued */
    top_up();
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_OK);
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_request_stop(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_reset(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rt_state(), RIG_STATE_ARMED);
    assert_int_equal(rig_runtime_start(&f.rt), RIG_OK);
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_start(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_disarm(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_reset(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rt_state(), RIG_STATE_RUNNING);
}

static void disarm_returns_to_idle_and_drops_the_plan(void **state)
{
    (void)state;
    tick();
    top_up();
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_OK);
    for (int k = 0; k < 20; k++) tick();
    assert_int_equal(rt_state(), RIG_STATE_ARMED); /* ARMED holds r[0]: no motion */
    assert_int_equal(rig_runtime_disarm(&f.rt), RIG_OK);
    assert_int_equal(rt_state(), RIG_STATE_IDLE);
    assert_int_equal(rig_runtime_fifo_space(&f.rt), RIG_SAMPLE_FIFO_CAPACITY);
}

static void stop_request_stops_on_the_path_within_limits(void **state)
{
    (void)state;
    arm_and_start();
    for (int k = 0; k < 150; k++) tick(); /* mid-move, near peak speed */
    assert_true(rig_runtime_rate(&f.rt) == 1.0);
    assert_int_equal(rig_runtime_request_stop(&f.rt), RIG_OK);
    assert_int_equal(rt_state(), RIG_STATE_RUNNING); /* posted: the next tick takes it */
    watch_reset();
    tick();
    assert_int_equal(rt_state(), RIG_STATE_STOPPING);
    int ticks = 1 + tick_while(RIG_STATE_STOPPING, 2000);
    printf("# stop: %d ticks, peak reference acceleration %.4f/%.4f/%.4f rad/s^2 (limit 11.8), "
           "%.2e rad off the polyline, stopped at tau %.3f\n", ticks, watch.peak_accel[0],
           watch.peak_accel[1], watch.peak_accel[2], watch.off_polyline,
           rig_runtime_plan_position(&f.rt));
    assert_int_equal(rt_state(), RIG_STATE_STOPPED);
    for (int j = 0; j < JOINTS; j++) assert_true(watch.peak_accel[j] <= 11.8 * (1.0 + 1e-9));
    /* The hardest stop the limits allow: some joint brakes at its limit. */
    assert_true(fmax(watch.peak_accel[0], fmax(watch.peak_accel[1], watch.peak_accel[2])) >
                0.99 * 11.8);
    /* measured 4.3e-10: the samples' fixed point (half a step, 1.2e-10 rad) and float32 along
     * the segment (rig_position.h) */
    assert_true(watch.off_polyline < 5e-9);
    assert_true(rig_runtime_rate(&f.rt) == 0.0);
    for (int k = 0; k < 300; k++) tick();
    /* measured 5.9e-8 */
    for (int j = 0; j < JOINTS; j++) assert_true(fabs(rig_sim_velocity(&f.sim, j)) < 5e-7);
    assert_int_equal(rig_runtime_reset(&f.rt), RIG_OK);
}

static void stop_respects_each_joints_own_limit(void **state)
{
    (void)state;
    /* Joint 2 may brake at 8 rad/s^2 only (the plan needs 7.2): it sets the stop for all. */
    f.device.joint[1].accel_limit = 8.0;
    f.plan.accel_limit[1] = 8.0;
    reinit();
    static double samples[500 * JOINTS];
    for (uint32_t k = 0; k < 500; k++) {
        for (int j = 0; j < JOINTS; j++) samples[(size_t)k * JOINTS + (size_t)j] = plan_position(k, j);
    }
    f.plan.stop_samples = rig_playback_stop_need(samples, 500, JOINTS, T, f.plan.accel_limit,
                                                 RIG_PLAYBACK_GENTLE_STOP).samples_ahead;
    arm_and_start();
    for (int k = 0; k < 150; k++) tick();
    assert_int_equal(rig_runtime_request_stop(&f.rt), RIG_OK);
    watch_reset();
    tick_while(RIG_STATE_RUNNING, 2);
    tick_while(RIG_STATE_STOPPING, 2000);
    printf("# stop with limits 11.8/8/11.8: peak %.3f/%.3f/%.3f rad/s^2\n", watch.peak_accel[0],
           watch.peak_accel[1], watch.peak_accel[2]);
    assert_int_equal(rt_state(), RIG_STATE_STOPPED);
    assert_true(watch.peak_accel[1] <= 8.0 * (1.0 + 1e-9));
    assert_true(watch.peak_accel[1] > 0.99 * 8.0); /* the binding joint brakes at its limit */
    assert_true(watch.peak_accel[0] <= 11.8 * (1.0 + 1e-9));
}

static void hold_and_resume_play_the_plan_to_done(void **state)
{
    (void)state;
    arm_and_start();
    for (int k = 0; k < 120; k++) tick();
    assert_int_equal(rig_runtime_resume(&f.rt), RIG_ERR_STATE); /* not held */
    assert_int_equal(rig_runtime_request_hold(&f.rt), RIG_OK);
    watch_reset();
    tick();
    assert_int_equal(rt_state(), RIG_STATE_HOLDING);
    for (int k = 0; k < 400; k++) tick();
    assert_int_equal(rt_state(), RIG_STATE_HOLDING);
    assert_true(rig_runtime_rate(&f.rt) == 0.0);
    double held_at = rig_runtime_plan_position(&f.rt);
    assert_int_equal(rig_runtime_request_hold(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_resume(&f.rt), RIG_OK);
    tick_while(RIG_STATE_HOLDING, 2);
    assert_int_equal(rt_state(), RIG_STATE_RUNNING);
    tick_while(RIG_STATE_RUNNING, 2000);
    printf("# hold at tau %.3f, resume: peak %.4f/%.4f/%.4f rad/s^2, %.2e rad off the "
           "polyline\n", held_at, watch.peak_accel[0], watch.peak_accel[1], watch.peak_accel[2],
           watch.off_polyline);
    assert_int_equal(rt_state(), RIG_STATE_DONE);
    for (int j = 0; j < JOINTS; j++) assert_true(watch.peak_accel[j] <= 11.8 * (1.0 + 1e-9));
    assert_true(watch.off_polyline < 5e-9); /* measured 5.5e-10, as above */
}

static void feed_override_scales_speed_within_limits(void **state)
{
    (void)state;
    assert_int_equal(rig_runtime_set_feed_override(&f.rt, 1.5), RIG_ERR_ARGUMENT);
    assert_int_equal(rig_runtime_set_feed_override(&f.rt, -0.1), RIG_ERR_ARGUMENT);
    assert_int_equal(rig_runtime_set_feed_override(&f.rt, NAN), RIG_ERR_ARGUMENT);
    arm_and_start();
    for (int k = 0; k < 100; k++) tick();
    watch_reset();
    assert_int_equal(rig_runtime_set_feed_override(&f.rt, 0.3), RIG_OK);
    for (int k = 0; k < 200; k++) tick();
    assert_true(fabs(rig_runtime_rate(&f.rt) - 0.3) < 1e-7); /* measured 1.2e-8 */
    assert_int_equal(rig_runtime_set_feed_override(&f.rt, 1.0), RIG_OK);
    int ticks = 300 + tick_while(RIG_STATE_RUNNING, 3000);
    printf("# override 100 -> 30 -> 100 %%: %d ticks, peak %.4f/%.4f/%.4f rad/s^2\n", ticks,
           watch.peak_accel[0], watch.peak_accel[1], watch.peak_accel[2]);
    assert_int_equal(rt_state(), RIG_STATE_DONE);
    for (int j = 0; j < JOINTS; j++) assert_true(watch.peak_accel[j] <= 11.8 * (1.0 + 1e-9));
    assert_true(watch.off_polyline < 5e-9); /* measured 5.5e-10, as above */
}

/* Moves the joints `offset` off r[0], arms, starts and plays the ramp to r[0]; checks that
 * it ends on r[0] exactly and keeps to half the acceleration limit; returns its ticks. */
static int ramp_from(double offset)
{
    for (int j = 0; j < JOINTS; j++) f.sim.plant[j].position += (j == 1 ? -1.0 : 1.0) * offset;
    tick();
    top_up();
    watch_reset();
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_OK);
    for (int k = 0; k < 20; k++) tick();
    assert_int_equal(rt_state(), RIG_STATE_ARMED); /* holds where the joints are */
    for (int j = 0; j < JOINTS; j++) {
        /* the measured position in fixed point: within half a step (1.2e-10 rad) */
        assert_true(fabs(rig_pos_to_rad(f.sim.command.position[j]) - rig_sim_position(&f.sim, j)) <
                    1.2e-10);
    }
    assert_int_equal(rig_runtime_start(&f.rt), RIG_OK);
    int ticks = 0;
    rig_pos ramp_end[JOINTS] = {0};
    while (rig_runtime_samples_played(&f.rt) == 0 && ticks < 5000) {
        tick();
        ticks++;
        if (rig_runtime_samples_played(&f.rt) == 0) {
            for (int j = 0; j < JOINTS; j++) ramp_end[j] = rig_runtime_reference(&f.rt)[j];
        }
    }
    for (int j = 0; j < JOINTS; j++) {
        /* the ramp ends on r[0] exactly, as push_sample queued it */
        assert_true(ramp_end[j] == rig_pos_from_rad(plan_position(0, j)));
    }
    printf("# start %g rad off r[0]: %d ticks of ramp, peak %.3f/%.3f/%.3f rad/s^2\n", offset,
           ticks, watch.peak_accel[0], watch.peak_accel[1], watch.peak_accel[2]);
    for (int j = 0; j < JOINTS; j++) {
        assert_true(watch.peak_accel[j] <= 0.5 * 11.8 * 1.01); /* half the limit, by design */
    }
    tick_while(RIG_STATE_RUNNING, 2000);
    assert_int_equal(rt_state(), RIG_STATE_DONE);
    return ticks;
}

/* rig_pos_from_f rounds to nearest: a float32 times 2^32 is exact in double, so it agrees
 * with rig_pos_from_rad step for step. */
static void float_increments_round_to_the_nearest_step(void **state)
{
    (void)state;
    const float values[] = {1e-9f, -1e-9f, 3.3e-10f, -3.3e-10f, 0.1f, -0.1f, 0.7f, -2.9999f,
                            1.0f / 3.0f, -1.0f / 3.0f, 123.456f, -123.456f, 0.0f};
    for (size_t i = 0; i < sizeof values / sizeof values[0]; i++) {
        assert_true(rig_pos_from_f(values[i]) == rig_pos_from_rad((double)values[i]));
    }
    assert_true(rig_pos_from_f(NAN) == 0 && rig_pos_from_f(INFINITY) == RIG_POS_MAX);
}

static void start_ramps_from_the_measured_position(void **state)
{
    (void)state;
    assert_true(ramp_from(0.009) > 10);
}

/* A large offset: the ramp's second differences (a t_s^2 = 1.2e-5 rad here) are small next
 * to its distance, so s(x) must be exact to the position's resolution, not to float32's
 * (relative 6e-8 of 2.5 rad would be 1.5e-7 rad of noise in a second difference). */
static void a_long_start_ramp_keeps_to_the_limit(void **state)
{
    (void)state;
    for (int j = 0; j < JOINTS; j++) {
        f.device.joint[j].start_tolerance = 3.0;
        f.device.joint[j].following_error_limit = 3.0;
    }
    reinit();
    assert_true(ramp_from(2.5) > 1000);
}

/* The same 2.5 rad at 50 us, the shortest period: 31,000 ticks of ramp whose second
 * differences (a t_s^2 = 3e-8 rad) are a few position units. The ramp's own arithmetic must
 * then be finer than the position's resolution: in Q30 its truncations to 2^-30 of the
 * distance gave 20.5 rad/s^2 here, 1.74 times the limit. A still plan at this period, the
 * reference's second differences measured tick by tick. */
static void a_long_start_ramp_at_the_shortest_period_keeps_to_the_limit(void **state)
{
    (void)state;
    const uint32_t period_ns = 50000u;
    const double t = period_ns * 1e-9;
    plan_is_still = true;
    f.device.period_ns = period_ns;
    rig_sim_config sim = {.joint_count = JOINTS, .period_s = t, .mode = RIG_OUTPUT_POSITION};
    for (int j = 0; j < JOINTS; j++) {
        f.device.joint[j].start_tolerance = 3.0;
        f.device.joint[j].following_error_limit = 3.0;
        sim.joint[j] = (rig_sim_joint_config){
            .kp = 23.0, .kv = 150.0,
            .initial_position = plan_position(0, j) + (j == 1 ? -2.5 : 2.5),
            .velocity_per_volt = 1.0, .dac_range_volts = 10.0};
    }
    assert_int_equal(rig_sim_init(&f.sim, &sim, NULL), 0);
    reinit();
    f.plan.period_ns = period_ns;
    f.plan.stop_samples = 2;
    f.pushed = 0;
    tick();
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_OK);
    assert_int_equal(rig_runtime_start(&f.rt), RIG_OK);
    /* the reference's second differences, and the simulated servo's (what the joint does) */
    double r1[JOINTS], r2[JOINTS], q1[JOINTS], q2[JOINTS], peak = 0.0, plant_peak = 0.0;
    int ticks = 0;
    while (rig_runtime_samples_played(&f.rt) == 0 && ticks < 40000) {
        top_up();
        rig_runtime_tick(&f.rt);
        while (rig_runtime_pop_telemetry(&f.rt, &last_record)) {
        }
        for (int j = 0; j < JOINTS; j++) {
            double r = rig_pos_to_rad(rig_runtime_reference(&f.rt)[j]);
            double q = rig_sim_position(&f.sim, j);
            if (ticks >= 2) {
                peak = fmax(peak, fabs(r - 2.0 * r1[j] + r2[j]) / (t * t));
                plant_peak = fmax(plant_peak, fabs(q - 2.0 * q1[j] + q2[j]) / (t * t));
            }
            r2[j] = r1[j];
            r1[j] = r;
            q2[j] = q1[j];
            q1[j] = q;
        }
        ticks++;
    }
    plan_is_still = false;
    printf("# start 2.5 rad off r[0] at 50 us: %d ticks of ramp, peak %.3f rad/s^2 in the "
           "reference, %.3f in the simulated servo\n", ticks, peak, plant_peak);
    assert_true(ticks > 30000 && ticks < 40000);
    /* half the limit, by design, and the position's quantum over t^2 (0.09 rad/s^2) */
    assert_true(peak <= 0.5 * 11.8 + 0.3); /* measured 6.05 */
    /* the servo, which filters the quantum, within the ramp's share */
    assert_true(plant_peak <= 0.5 * 11.8 * 1.01);
}

static void use_preview_inverse(void)
{
    for (int j = 0; j < JOINTS; j++) {
        f.device.joint[j].compensator = RIG_COMPENSATOR_PREVIEW_INVERSE;
    }
    reinit();
}

static void preview_inverse_plays_to_done_and_holds(void **state)
{
    (void)state;
    use_preview_inverse();
    arm_and_start();
    double worst = 0.0;
    while (rt_state() == RIG_STATE_RUNNING) {
        tick();
        for (int j = 0; j < JOINTS; j++) {
            worst = fmax(worst, fabs(rig_pos_to_rad(rig_runtime_reference(&f.rt)[j]) -
                                     rig_sim_position(&f.sim, j)));
        }
    }
    printf("# preview inverse, position mode: peak |r - theta| %.3e rad\n", worst);
    assert_int_equal(rt_state(), RIG_STATE_DONE);
    assert_true(worst < 1e-5);
    tick();
    for (int j = 0; j < JOINTS; j++) {
        /* at rest: u = r */
        assert_true(f.sim.command.position[j] == rig_pos_from_rad(plan_position(499, j)));
    }
}

static void refuses_to_arm_without_the_stop_reserve_queued(void **state)
{
    (void)state;
    rig_runtime_tick(&f.rt);
    double q[JOINTS];
    for (int j = 0; j < JOINTS; j++) q[j] = plan_position(0, j);
    assert_int_equal(rig_runtime_push_sample(&f.rt, q), RIG_OK);
    assert_int_equal(rig_runtime_push_sample(&f.rt, q), RIG_OK);
    /* Two samples queued, a stop may need more: the port must queue the reserve first. */
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_ARGUMENT);
    assert_int_equal(rt_state(), RIG_STATE_IDLE);
}

static void refuses_a_plan_without_a_stop_reserve(void **state)
{
    (void)state;
    f.plan.stop_samples = 0;
    tick();
    top_up();
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_MISMATCH);
    assert_int_equal(rig_runtime_fault(&f.rt)->detail, RIG_MISMATCH_STOP_RESERVE);
    assert_int_equal(rig_runtime_reset(&f.rt), RIG_OK);
    f.pushed = 0;
    f.plan.stop_samples = RIG_SAMPLE_FIFO_CAPACITY; /* more than the FIFO can hold */
    tick();
    top_up();
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_MISMATCH);
    assert_int_equal(rig_runtime_fault(&f.rt)->detail, RIG_MISMATCH_STOP_RESERVE);
}

static void refuses_non_finite_samples_and_feedback(void **state)
{
    (void)state;
    double q[JOINTS] = {0.0, NAN, 0.0};
    assert_int_equal(rig_runtime_push_sample(&f.rt, q), RIG_ERR_SAMPLE);
    assert_int_equal(rig_runtime_fifo_space(&f.rt), RIG_SAMPLE_FIFO_CAPACITY);
    assert_int_equal(rig_runtime_bad_sample(&f.rt)->verdict, RIG_SAMPLE_NON_FINITE);
    assert_int_equal(rig_runtime_bad_sample(&f.rt)->joint, 1);
    tick();
    top_up(); /* the feed stays closed after a bad sample */
    assert_int_equal(f.last_push, RIG_ERR_SAMPLE);
    assert_int_equal(f.pushed, 0);
}

static void bad_feedback_counts_as_stale(void **state)
{
    (void)state;
    arm_and_start();
    f.sim.plant[2].position = NAN; /* a broken encoder */
    for (int k = 0; k < 3; k++) tick();
    assert_fault(RIG_FAULT_FEEDBACK_STALE, 2);
    for (int j = 0; j < JOINTS; j++) {
        assert_true(f.sim.command.position[j] > RIG_POS_MIN && f.sim.command.position[j] < RIG_POS_MAX);
    }
}

/* A back-end that converts a non-number (or a reading beyond 2^28 rad) gives an end of
 * rig_pos's range with the fresh bit set: no position either; held where it last was. */
static void feedback_at_the_range_end_counts_as_stale(void **state)
{
    (void)state;
    arm_and_start();
    f.sim.plant[2].position = -1e9; /* rig_pos_from_rad gives RIG_POS_MIN, as for NaN */
    for (int k = 0; k < 3; k++) tick();
    assert_fault(RIG_FAULT_FEEDBACK_STALE, 2);
    for (int k = 0; k < 3; k++) tick();
    for (int j = 0; j < JOINTS; j++) {
        assert_true(fabs(rig_pos_to_rad(f.sim.command.position[j])) < 3.0);
    }
}

/* The port pushes a sample with a step in it: refused at push, and the plan stops along the
 * path before it, within the limits (category 1), then holds. */
static void bad_sample_ahead_stops_before_it(void **state)
{
    (void)state;
    f.feed_limit = 350; /* the port has pushed this far when the bad sample comes */
    arm_and_start();
    for (int k = 0; k < 100; k++) tick();
    uint32_t bad = f.pushed; /* the next one the port pushes */
    double q[JOINTS];
    for (int j = 0; j < JOINTS; j++) q[j] = plan_position(bad, j) + (j == 0 ? 0.05 : 0.0);
    assert_int_equal(rig_runtime_push_sample(&f.rt, q), RIG_ERR_SAMPLE);
    assert_int_equal(rig_runtime_bad_sample(&f.rt)->verdict, RIG_SAMPLE_ACCEL);
    assert_int_equal(rig_runtime_bad_sample(&f.rt)->sample, bad);
    watch_reset();
    tick();
    assert_int_equal(rt_state(), RIG_STATE_STOPPING);
    assert_int_equal(rig_runtime_fault(&f.rt)->reason, RIG_FAULT_BAD_SAMPLE);
    tick_while(RIG_STATE_STOPPING, 2000);
    printf("# bad sample %u ahead: stopped at tau %.3f, peak %.4f/%.4f/%.4f rad/s^2\n", bad,
           rig_runtime_plan_position(&f.rt), watch.peak_accel[0], watch.peak_accel[1],
           watch.peak_accel[2]);
    assert_fault(RIG_FAULT_BAD_SAMPLE, 0);
    assert_true(rig_runtime_plan_position(&f.rt) < (double)bad - 1.0);
    for (int j = 0; j < JOINTS; j++) assert_true(watch.peak_accel[j] <= 11.8 * (1.0 + 1e-9));
    assert_true(watch.off_polyline < 5e-9); /* measured 5.5e-10, as above */
}

static void refuses_a_plan_with_a_bad_sample_before_arming(void **state)
{
    (void)state;
    f.device.joint[0].position_max = 0.1; /* the plan's joint 1 goes to 0.2 */
    reinit();
    tick();
    top_up();
    assert_int_equal(f.last_push, RIG_ERR_SAMPLE);
    assert_int_equal(rig_runtime_bad_sample(&f.rt)->verdict, RIG_SAMPLE_OUT_OF_RANGE);
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_MISMATCH);
    assert_fault(RIG_FAULT_BAD_SAMPLE, 0);
    assert_true(rig_runtime_fault(&f.rt)->value > 0.1f);
}

/* ---- plan/device mismatch ---- */

static void expect_mismatch(rig_mismatch why, int joint)
{
    tick();
    top_up();
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_MISMATCH);
    assert_fault(RIG_FAULT_PLAN_MISMATCH, joint);
    assert_int_equal(rig_runtime_fault(&f.rt)->detail, why);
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
    assert_true(rig_runtime_fault(&f.rt)->value == 12.0f && rig_runtime_fault(&f.rt)->limit == 11.8f);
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
    /* fault values are float32: within its rounding of 0.02 (1e-9) and the fixed point's */
    assert_true(fabs((double)rig_runtime_fault(&f.rt)->value - 0.02) < 3e-9);
}

/* A start ramp longer than the runtime's longest (2^31 - 1 ticks) could not keep to its share
 * of the limit: an offset within start_tolerance at a limit so low (1e-14 rad/s^2, a still
 * plan meets it) is refused at arm, naming the joint, with the offset such a ramp could take. */
static void refuses_a_start_ramp_beyond_the_longest(void **state)
{
    (void)state;
    plan_is_still = true;
    for (int j = 0; j < JOINTS; j++) {
        f.device.joint[j].accel_limit = 1e-14;
        f.plan.accel_limit[j] = 1e-14;
    }
    reinit();
    f.sim.plant[2].position += 0.009;
    expect_mismatch(RIG_MISMATCH_START_POSITION, 2);
    plan_is_still = false;
    /* (2^31 - 1)^2 x 0.5 x 1e-14 x (1 ms)^2 / (10 / sqrt(3)) rad */
    double most = 4.611686e18 * 0.5 * 1e-14 * 1e-6 / 5.773502691896258;
    assert_true(fabs((double)rig_runtime_fault(&f.rt)->limit - most) < 1e-6 * most);
    assert_true(fabs((double)rig_runtime_fault(&f.rt)->value - 0.009) < 3e-9);
}

static void refuses_to_arm_without_feedback(void **state)
{
    (void)state;
    f.sim.silent_mask = 1;
    tick(); /* joint 0 silent: no complete feedback yet */
    top_up();
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_MISMATCH);
    assert_int_equal(rig_runtime_fault(&f.rt)->detail, RIG_MISMATCH_NO_FEEDBACK);
}

/* ---- supervisor events ---- */

static void following_error_stops_then_faults(void **state)
{
    (void)state;
    rig_plant_init(&f.sim.plant[2], 0.5, 150.0, T, plan_position(0, 2)); /* a sluggish joint */
    arm_and_start();
    tick_while(RIG_STATE_RUNNING, 1000);
    assert_int_equal(rt_state(), RIG_STATE_STOPPING); /* category 1 */
    const rig_fault *fault = rig_runtime_fault(&f.rt);
    assert_int_equal(fault->reason, RIG_FAULT_FOLLOWING_ERROR);
    printf("# following error at tick %u: %.4f rad > %.4f rad\n", fault->tick,
           (double)fault->value, (double)fault->limit);
    assert_true(fault->value > 0.05f && fault->value < 0.06f);
    tick_while(RIG_STATE_STOPPING, 3000);
    assert_int_equal(rt_state(), RIG_STATE_FAULT);
    assert_int_equal(rig_runtime_fault(&f.rt)->reason, RIG_FAULT_FOLLOWING_ERROR);
}

static void stale_feedback_faults_after_configured_ticks(void **state)
{
    (void)state;
    arm_and_start();
    for (int k = 0; k < 50; k++) tick();
    f.sim.silent_mask = 2;
    tick();
    tick();
    assert_int_equal(rt_state(), RIG_STATE_RUNNING); /* 2 stale ticks: still within 3 */
    rig_pos last_measured = rig_runtime_measured(&f.rt)[1];
    tick();
    assert_fault(RIG_FAULT_FEEDBACK_STALE, 1); /* category 0 */
    /* The stale joint is held where it last reported, not where its reference had gone. */
    assert_true(f.sim.command.position[1] == last_measured);
}

static void frozen_encoder_faults(void **state)
{
    (void)state;
    arm_and_start();
    for (int k = 0; k < 100; k++) tick();
    f.sim.frozen_mask = 4;
    int ticks = tick_while(RIG_STATE_RUNNING, 1000);
    assert_fault(RIG_FAULT_ENCODER_FROZEN, 2);
    printf("# frozen encoder found after %d ticks: the servo was told to move %.4f rad\n", ticks,
           (double)rig_runtime_fault(&f.rt)->value);
    assert_int_equal(ticks, 10);
    assert_true(rig_runtime_fault(&f.rt)->value > 1e-3f);
}

static void a_joint_at_rest_is_not_frozen(void **state)
{
    (void)state;
    arm_and_start();
    tick_while(RIG_STATE_RUNNING, 1000);
    for (int k = 0; k < 300; k++) tick(); /* settled: the encoder reads one count for ever */
    f.sim.frozen_mask = 1;
    for (int k = 0; k < 50; k++) tick(); /* five times encoder_frozen_ticks */
    assert_int_equal(rt_state(), RIG_STATE_DONE);
}

/* A long feed hold on a 20-bit encoder: the joints stand still while driven, held by a
 * command that never quite vanishes (a continuous u against a quantised theta). */
static void a_long_hold_is_not_frozen(void **state)
{
    (void)state;
    for (int j = 0; j < JOINTS; j++) f.sim.config.joint[j].encoder_counts_per_rev = 1u << 20;
    arm_and_start();
    for (int k = 0; k < 150; k++) tick();
    assert_int_equal(rig_runtime_request_hold(&f.rt), RIG_OK);
    for (int k = 0; k < 30000; k++) tick(); /* 30 s */
    printf("# 30 s feed hold, 20-bit encoder: %s (%s)\n", rig_state_name(rt_state()),
           rig_fault_name(rig_runtime_fault(&f.rt)->reason));
    assert_int_equal(rt_state(), RIG_STATE_HOLDING);
}

static int mostly_busy_write(void *context, const rig_hal_command *command)
{
    static unsigned calls;
    (void)context;
    (void)command;
    return (calls++ % 3u) != 0 ? RIG_HAL_ERR_BUSY : RIG_HAL_OK;
}

static int sim_read(void *context, rig_hal_feedback *feedback)
{
    return rig_sim_hal((rig_sim *)context).ops->read_feedback(context, feedback);
}

/* Two writes in three BUSY: most setpoints never reach the drive. */
static void mostly_busy_writes_are_a_hal_fault(void **state)
{
    (void)state;
    static const rig_hal_ops ops = {.read_feedback = sim_read, .write_command = mostly_busy_write};
    rig_hal hal = {.ops = &ops, .context = &f.sim};
    assert_int_equal(rig_runtime_init(&f.rt, &f.device, hal), RIG_OK);
    arm_and_start();
    int ticks = tick_while(RIG_STATE_RUNNING, 100);
    printf("# two writes in three BUSY: %s after %d ticks, %u BUSY\n",
           rig_fault_name(rig_runtime_fault(&f.rt)->reason), ticks, f.rt.supervisor.busy_writes);
    assert_fault(RIG_FAULT_HAL, -1);
    assert_true(ticks <= 3 * (int)f.device.feedback_stale_ticks);
}

static void a_slow_start_is_not_frozen(void **state)
{
    (void)state;
    /* A coarse encoder (1 mrad a count), with encoder_frozen_motion at three counts as
     * docs/device-file.md asks: for the first ticks of a move from rest the servo's motion
     * (t^4) stays under a count while the reference (t^2) moves on. */
    f.sim.config.joint[0].encoder_counts_per_rev = 6283;
    f.device.joint[0].encoder_frozen_motion = 3e-3;
    reinit();
    arm_and_start();
    tick_while(RIG_STATE_RUNNING, 1000);
    printf("# 1 mrad encoder: %s (%s)\n", rig_state_name(rt_state()),
           rig_fault_name(rig_runtime_fault(&f.rt)->reason));
    assert_int_equal(rt_state(), RIG_STATE_DONE);
}

/* A plan whose header under-states its stop reserve: a stop that runs out of queued samples
 * cannot end on the path, and says so (category 0). */
static void a_stop_that_runs_out_of_samples_is_category_0(void **state)
{
    (void)state;
    f.plan.stop_samples = 3;
    f.feed_limit = 150;
    arm_and_start();
    tick_while(RIG_STATE_RUNNING, 1000);
    tick_while(RIG_STATE_STOPPING, 1000);
    assert_fault(RIG_FAULT_STOP_OVERRUN, -1);
    assert_true(rig_runtime_plan_position(&f.rt) <= 149.0);
}

/* A command the compensator puts just outside a joint's range is never sent: it is clamped,
 * and the reference (inside, as every checked sample is) stops along the path. */
static void a_command_outside_the_range_is_clamped_and_stops(void **state)
{
    (void)state;
    f.device.joint[0].position_max = plan_position(499, 0) + 1e-6; /* the move ends there */
    reinit();
    arm_and_start();
    double worst = -1.0;
    while (rt_state() == RIG_STATE_RUNNING || rt_state() == RIG_STATE_STOPPING) {
        tick();
        worst = fmax(worst, rig_pos_to_rad(f.sim.command.position[0]));
    }
    printf("# range ends 1e-6 rad past the plan: %s (%s), highest command %.9f against %.9f\n",
           rig_state_name(rt_state()), rig_fault_name(rig_runtime_fault(&f.rt)->reason), worst,
           f.device.joint[0].position_max);
    assert_fault(RIG_FAULT_POSITION_LIMIT, 0);
    assert_true(worst <= f.device.joint[0].position_max);
}

/* A compensator whose output is not a number (NaN, or infinite) is caught as the old double
 * tick caught it: a position-limit event, and the reference sent instead, never 0 or a step
 * to an end of the range. */
static void a_non_finite_correction_sends_the_reference(float gain)
{
    arm_and_start();
    for (int k = 0; k < 50; k++) tick();
    f.rt.compensator[1].c.g0 = gain; /* the next increment's correction: gain times it */
    tick();
    assert_true(rig_runtime_fault(&f.rt)->reason == RIG_FAULT_POSITION_LIMIT);
    assert_int_equal(rig_runtime_fault(&f.rt)->joint, 1);
    assert_true(f.sim.command.position[1] == rig_runtime_reference(&f.rt)[1]);
    tick_while(RIG_STATE_STOPPING, 2000);
    for (int j = 0; j < JOINTS; j++) {
        assert_true(fabs(rig_pos_to_rad(f.sim.command.position[j])) < 3.0);
    }
}

static void a_nan_correction_sends_the_reference(void **state)
{
    (void)state;
    a_non_finite_correction_sends_the_reference(NAN);
}

static void an_infinite_correction_sends_the_reference(void **state)
{
    (void)state;
    a_non_finite_correction_sends_the_reference(INFINITY);
}

static void sustained_saturation_stops(void **state)
{
    (void)state;
    for (int j = 0; j < JOINTS; j++) f.device.joint[j].volts_limit = 0.05;
    reinit();
    arm_and_start();
    int ticks = 0, first_saturated = -1;
    while (rt_state() == RIG_STATE_RUNNING && ticks < 1000) {
        tick();
        if (first_saturated < 0 && (last_record.saturated_mask & 1u)) first_saturated = ticks;
        ticks++;
    }
    assert_int_equal(rt_state(), RIG_STATE_STOPPING);
    assert_int_equal(rig_runtime_fault(&f.rt)->reason, RIG_FAULT_SATURATION);
    assert_int_equal(ticks - first_saturated, 5);
}

static void brief_saturation_is_tolerated(void **state)
{
    (void)state;
    f.device.saturation_fault_ticks = 1000;
    for (int j = 0; j < JOINTS; j++) {
        f.device.joint[j].volts_limit = 0.5;
        f.device.joint[j].following_error_limit = 0.2;
    }
    reinit();
    arm_and_start();
    uint32_t clamped = 0;
    while (rt_state() == RIG_STATE_RUNNING) {
        tick();
        clamped += (last_record.saturated_mask & 1u) != 0;
    }
    printf("# brief saturation: %u clamped ticks, state %s (%s)\n", clamped,
           rig_state_name(rt_state()), rig_fault_name(rig_runtime_fault(&f.rt)->reason));
    assert_int_equal(rt_state(), RIG_STATE_DONE);
    assert_true(clamped > 0);
}

/* The port stops feeding: the runtime stops along the samples it has, before they run out. */
static void underrun_is_predicted_and_stops_on_the_queued_samples(void **state)
{
    (void)state;
    f.feed_limit = 250;
    arm_and_start();
    watch_reset();
    tick_while(RIG_STATE_RUNNING, 1000);
    assert_int_equal(rt_state(), RIG_STATE_STOPPING);
    const rig_fault *fault = rig_runtime_fault(&f.rt);
    assert_int_equal(fault->reason, RIG_FAULT_PLAN_UNDERRUN);
    assert_true(fault->value < fault->limit);
    tick_while(RIG_STATE_STOPPING, 2000);
    printf("# underrun: fed 250 samples, stopped at tau %.3f, peak %.4f/%.4f/%.4f rad/s^2\n",
           rig_runtime_plan_position(&f.rt), watch.peak_accel[0], watch.peak_accel[1],
           watch.peak_accel[2]);
    assert_fault(RIG_FAULT_PLAN_UNDERRUN, -1);
    assert_true(rig_runtime_plan_position(&f.rt) < 249.0);
    for (int j = 0; j < JOINTS; j++) assert_true(watch.peak_accel[j] <= 11.8 * (1.0 + 1e-9));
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
    assert_int_equal(rig_runtime_fault(&f.rt)->detail, 0x2310);
}

/* The simulated HAL with a controlled stop asked for (rig_hal_feedback.stop) from a tick on,
 * as the CAN back-end asks for one when a drive reports an EMCY error but stays enabled. */
typedef struct stop_asker {
    bool asking;
    int joint;
    uint32_t code;
    bool halted; /* a command with halt set was written */
} stop_asker;
static stop_asker stop_ask;

static int read_asking_stop(void *context, rig_hal_feedback *feedback)
{
    int rc = rig_sim_hal(context).ops->read_feedback(context, feedback);
    if (stop_ask.asking) {
        feedback->stop = RIG_HAL_STOP_CONTROLLED;
        feedback->stop_joint = (int8_t)stop_ask.joint;
        feedback->stop_code = stop_ask.code;
    }
    return rc;
}

static int write_noting_halt(void *context, const rig_hal_command *command)
{
    stop_ask.halted = stop_ask.halted || command->halt;
    return rig_sim_hal(context).ops->write_command(context, command);
}

/* The plan playing at speed on the asking HAL until, in the middle of the move, it asks for
 * a controlled stop for joint 1 (and one tick reads it). */
static void play_until_the_hal_asks_for_a_stop(void)
{
    static const rig_hal_ops asking = {.read_feedback = read_asking_stop,
                                       .write_command = write_noting_halt};
    memset(&stop_ask, 0, sizeof stop_ask);
    rig_hal hal = {.ops = &asking, .context = &f.sim};
    assert_int_equal(rig_runtime_init(&f.rt, &f.device, hal), RIG_OK);
    arm_and_start();
    for (int k = 0; k < 200; k++) tick();
    watch_reset();
    stop_ask = (stop_asker){.asking = true, .joint = 1, .code = 0x32310};
    tick();
}

static void hal_stop_request_is_a_controlled_stop_along_the_path(void **state)
{
    (void)state;
    play_until_the_hal_asks_for_a_stop();
    /* Category 1: the stop along the path, not the safe command at once. */
    assert_int_equal(rt_state(), RIG_STATE_STOPPING);
    assert_int_equal(rig_runtime_fault(&f.rt)->reason, RIG_FAULT_DRIVE_ERROR);
    assert_int_equal(rig_runtime_fault(&f.rt)->joint, 1);
    assert_int_equal(rig_runtime_fault(&f.rt)->detail, 0x32310);
    int ticks = tick_while(RIG_STATE_STOPPING, 2000);
    printf("# HAL stop request: at rest in %d ticks, peak %.3f/%.3f/%.3f rad/s^2, %.1e rad off "
           "the path\n", ticks, watch.peak_accel[0], watch.peak_accel[1], watch.peak_accel[2],
           watch.off_polyline);
    assert_fault(RIG_FAULT_DRIVE_ERROR, 1);
    assert_true(ticks > 10); /* it decelerated: not a step to rest */
    for (int j = 0; j < JOINTS; j++) assert_true(watch.peak_accel[j] <= 11.8 * (1.0 + 1e-9));
    assert_true(watch.off_polyline < 5e-9); /* measured 4.8e-10, as above */
    assert_false(stop_ask.halted); /* category 1 ends without the drive's own stop */
    assert_int_equal(rig_fault_category(RIG_FAULT_DRIVE_ERROR), RIG_STOP_CATEGORY_1);
}

static void drive_fault_wins_over_a_stop_request_and_halts(void **state)
{
    (void)state;
    play_until_the_hal_asks_for_a_stop();
    assert_int_equal(rt_state(), RIG_STATE_STOPPING);
    f.sim.drive_fault_mask = 2; /* the drive then goes to FAULT: category 0 at once */
    f.sim.drive_fault_code = 0x32310;
    tick();
    assert_fault(RIG_FAULT_DRIVE, 1);
    assert_true(stop_ask.halted);
}

static int failing_read(void *context, rig_hal_feedback *feedback)
{
    (void)context;
    (void)feedback;
    return RIG_HAL_ERR_IO;
}

static int busy_read(void *context, rig_hal_feedback *feedback)
{
    (void)context;
    (void)feedback;
    return RIG_HAL_ERR_BUSY;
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

static void hal_busy_is_counted_not_a_fault(void **state)
{
    (void)state;
    static const rig_hal_ops busy = {.read_feedback = busy_read, .write_command = accept_write};
    rig_hal hal = {.ops = &busy, .context = NULL};
    assert_int_equal(rig_runtime_init(&f.rt, &f.device, hal), RIG_OK);
    rig_runtime_tick(&f.rt);
    rig_runtime_tick(&f.rt);
    assert_int_equal(rt_state(), RIG_STATE_IDLE); /* no feedback, but not stale yet */
    assert_int_equal(f.rt.supervisor.busy_reads, 2);
    rig_runtime_tick(&f.rt);
    assert_fault(RIG_FAULT_FEEDBACK_STALE, 0); /* busy three times in a row: no feedback */
}

static void fault_holds_safe_position_until_reset(void **state)
{
    (void)state;
    arm_and_start();
    for (int k = 0; k < 150; k++) tick();
    f.sim.drive_fault_mask = 1;
    tick();
    f.sim.drive_fault_mask = 0;
    rig_pos held[JOINTS];
    for (int j = 0; j < JOINTS; j++) {
        held[j] = f.sim.command.position[j];
        assert_true(held[j] == rig_runtime_measured(&f.rt)[j]); /* category 0: where it was */
    }
    for (int k = 0; k < 300; k++) tick();
    assert_int_equal(rt_state(), RIG_STATE_FAULT);
    for (int j = 0; j < JOINTS; j++) {
        assert_true(f.sim.command.position[j] == held[j]);
        assert_true(fabs(rig_sim_velocity(&f.sim, j)) < 3e-4); /* measured 3.9e-5 */
    }
    assert_int_equal(rig_runtime_arm(&f.rt, &f.plan), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_start(&f.rt), RIG_ERR_STATE);
    assert_int_equal(rig_runtime_reset(&f.rt), RIG_OK);
    assert_int_equal(rt_state(), RIG_STATE_IDLE);
    assert_int_equal(rig_runtime_fault(&f.rt)->reason, RIG_FAULT_NONE);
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

static void velocity_mode_category_1_ends_in_zero_volts_once_settled(void **state)
{
    (void)state;
    f.feed_limit = 200;
    arm_and_start();
    tick_while(RIG_STATE_RUNNING, 1000);
    assert_int_equal(rt_state(), RIG_STATE_STOPPING);
    int at_rest = -1, ticks = 0;
    while (rt_state() == RIG_STATE_STOPPING && ticks < 3000) {
        tick();
        ticks++;
        if (at_rest < 0 && rig_runtime_rate(&f.rt) == 0.0) at_rest = ticks;
    }
    printf("# velocity mode, category 1: at rest after %d ticks, 0 V after %d\n", at_rest, ticks);
    assert_fault(RIG_FAULT_PLAN_UNDERRUN, -1);
    assert_true(ticks > at_rest); /* it waited for the servo to settle */
    tick();
    for (int j = 0; j < JOINTS; j++) assert_true(f.sim.command.volts[j] == 0.0f);
}

/* Position mode, category 1 (an underrun): where the stop ends in FAULT the position the
 * servo is sent does not step. The compensator goes on until the servo has settled and u is
 * on r, and FAULT holds that command (it held r at once: a step of 0.6 to 1.9 mrad, up to
 * 1,900 rad/s^2 as a second difference, on the paper's device). */
static void position_mode_category_1_ends_without_a_step(void **state)
{
    (void)state;
    f.feed_limit = 200;
    arm_and_start();
    tick_while(RIG_STATE_RUNNING, 1000);
    assert_int_equal(rt_state(), RIG_STATE_STOPPING);
    rig_pos last[2][JOINTS];
    double worst = 0.0, at_fault = 0.0;
    int ticks = 0, fault_at = -1;
    while (ticks < 3000 && (fault_at < 0 || ticks < fault_at + 5)) {
        tick();
        if (fault_at < 0 && rt_state() == RIG_STATE_FAULT) fault_at = ticks; /* its command too */
        for (int j = 0; j < JOINTS; j++) {
            rig_pos now = f.sim.command.position[j];
            if (ticks >= 2) {
                double second = fabs(rig_pos_to_rad(now - 2 * last[1][j] + last[0][j])) / (T * T);
                worst = fmax(worst, second);
                if (fault_at >= 0) at_fault = fmax(at_fault, second);
            }
            last[0][j] = last[1][j];
            last[1][j] = now;
        }
        ticks++;
    }
    printf("# position mode, category 1: FAULT after %d ticks; the command's largest second "
           "difference %.3g rad/s^2 in the stop, %.3g from FAULT on\n", fault_at, worst, at_fault);
    assert_fault(RIG_FAULT_PLAN_UNDERRUN, -1);
    assert_true(fault_at > 2);
    assert_true(worst < 2.0 * 11.8); /* the compensator's own lead on the stop: 16.3 */
    /* FAULT holds the last u, once it is within half a tick's second difference of r: below
     * the limit by construction, 0.308 measured */
    assert_true(at_fault <= 1.0);
}

/* DONE and STOPPED keep the loop closed on the plan's end while the servo settles; IDLE then
 * commands 0 V or the measured position, so a reset is refused until the servo has settled
 * (cutting the loop at 0.35 rad/s decelerated the joint at 48 rad/s^2). Once accepted, the
 * simulated servo's acceleration stays within the limit. */
static void reset_waits_until_the_servo_has_settled(void **state)
{
    (void)state;
    arm_and_start();
    for (int k = 0; k < 200; k++) tick();
    assert_int_equal(rig_runtime_request_stop(&f.rt), RIG_OK);
    tick_while(RIG_STATE_RUNNING, 10);
    tick_while(RIG_STATE_STOPPING, 2000);
    assert_int_equal(rt_state(), RIG_STATE_STOPPED);
    int refused = 0;
    while (rig_runtime_reset(&f.rt) != RIG_OK && refused < 2000) {
        assert_int_equal(rt_state(), RIG_STATE_STOPPED);
        tick();
        refused++;
    }
    assert_int_equal(rt_state(), RIG_STATE_IDLE);
    double v[JOINTS], worst = 0.0;
    for (int j = 0; j < JOINTS; j++) v[j] = rig_sim_velocity(&f.sim, j);
    for (int k = 0; k < 50; k++) {
        tick();
        for (int j = 0; j < JOINTS; j++) {
            double now = rig_sim_velocity(&f.sim, j);
            worst = fmax(worst, fabs(now - v[j]) / T);
            v[j] = now;
        }
    }
    printf("# %s mode: reset refused for %d ticks after STOPPED; then the servo's largest "
           "acceleration %.3g rad/s^2\n",
           f.device.mode == RIG_OUTPUT_POSITION ? "position" : "velocity", refused, worst);
    assert_true(refused > 0 && refused < 2000);
    assert_true(worst <= 0.5 * 11.8); /* the settled criterion's bound, half the limit: 4.99 */
}

/* Position mode, a category 1 event while nothing moves, from the position-limit check, which
 * runs before u is clamped: a compensator gone NaN in DONE (u at RIG_POS_MIN). FAULT holds the
 * reference for that joint, inside its range, not the u that raised it (-2^28 rad). */
static void a_limit_event_in_done_holds_a_position_in_range(void **state)
{
    (void)state;
    arm_and_start();
    tick_while(RIG_STATE_RUNNING, 3000);
    assert_int_equal(rt_state(), RIG_STATE_DONE);
    for (int k = 0; k < 5; k++) tick();
    f.rt.compensator[1].c.g0 = NAN;
    for (int k = 0; k < 5 && rt_state() == RIG_STATE_DONE; k++) tick();
    assert_int_equal(rt_state(), RIG_STATE_FAULT);
    tick();
    double held = rig_pos_to_rad(f.sim.command.position[1]);
    printf("# a NaN compensator in DONE: FAULT holds joint 2 at %.9f rad (the plan's end %.9f)\n",
           held, plan_position(499, 1));
    assert_true(held >= f.device.joint[1].position_min && held <= f.device.joint[1].position_max);
    assert_true(fabs(held - plan_position(499, 1)) < 1e-9);
}

/* Feedback that never reads as settled (a joint's ADC flickering by one step, 1e-4 rad, which
 * at 1 kHz is 0.1 rad/s): the reset from DONE is taken after the settle timeout (1 s). */
static void reset_is_taken_after_the_settle_timeout_whatever_the_feedback(void **state)
{
    (void)state;
    arm_and_start();
    tick_while(RIG_STATE_RUNNING, 3000);
    assert_int_equal(rt_state(), RIG_STATE_DONE);
    int tries = 0;
    do {
        f.sim.plant[0].position += (tries & 1) ? -1e-4 : 1e-4;
        tick();
        tries++;
    } while (rig_runtime_reset(&f.rt) != RIG_OK && tries < 3000);
    printf("# feedback flickering by 1e-4 rad in DONE: reset taken after %d ticks\n", tries);
    assert_int_equal(rt_state(), RIG_STATE_IDLE);
    assert_in_range(tries, 990, 1010); /* 1 s at 1 ms, from the tick DONE began */
}

static void velocity_mode_plays_to_done(void **state)
{
    (void)state;
    arm_and_start();
    tick_while(RIG_STATE_RUNNING, 1000);
    assert_int_equal(rt_state(), RIG_STATE_DONE);
    for (int k = 0; k < 500; k++) tick();
    for (int j = 0; j < JOINTS; j++) {
        /* the last sample in fixed point (within 1.2e-10 rad), and the servo's 2.8e-15 */
        assert_true(fabs(rig_sim_position(&f.sim, j) - plan_position(499, j)) < 1.2e-9);
    }
}

static void telemetry_records_each_tick_and_counts_drops(void **state)
{
    (void)state;
    for (uint32_t k = 0; k < RIG_TELEMETRY_CAPACITY + 10; k++) rig_runtime_tick(&f.rt);
    assert_int_equal(f.rt.telemetry.dropped, 10);
    rig_telemetry_record rec;
    uint32_t expected = 0;
    while (rig_runtime_pop_telemetry(&f.rt, &rec)) {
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
    c.encoder_frozen_ticks = 0;
    assert_int_equal(rig_device_config_check(&c, &joint, &field), -1);
    assert_string_equal(field, "encoder_frozen_ticks");
    c = f.device;
    c.joint[2].encoder_frozen_motion = 0.0;
    assert_int_equal(rig_device_config_check(&c, &joint, &field), -1);
    assert_string_equal(field, "encoder_frozen_motion");
    c = f.device;
    c.joint[0].mu2 = 5.0;
    assert_int_equal(rig_device_config_check(&c, &joint, &field), -1);
    assert_string_equal(field, "mu2");
    c.joint[0].compensator = RIG_COMPENSATOR_OFF; /* poles do not matter then */
    assert_int_equal(rig_device_config_check(&c, &joint, &field), 0);
}

/* Every value the tick keeps in float32 must be one: a limit or gain beyond float32's range
 * would be infinite in the tick; refused, naming the field. */
static void refuses_what_float32_cannot_hold(void **state)
{
    (void)state;
    int joint;
    const char *field, *allowed;
    rig_device_config c = f.device; /* velocity mode */
    c.joint[1].volts_per_rad_s = 1e38; /* finite, but kp times it is not a float32 */
    assert_int_equal(rig_device_config_explain(&c, &joint, &field, &allowed), -1);
    assert_int_equal(joint, 1);
    assert_string_equal(field, "volts_per_rad_s");
    assert_non_null(strstr(allowed, "float32"));
    assert_int_equal(rig_runtime_init(&f.rt, &c, rig_sim_hal(&f.sim)), RIG_ERR_CONFIG);
    static const struct {
        size_t offset;
        const char *field;
    } limits[] = {
        {offsetof(rig_joint_config, accel_limit), "accel_limit"},
        {offsetof(rig_joint_config, following_error_limit), "following_error_limit"},
        {offsetof(rig_joint_config, encoder_frozen_motion), "encoder_frozen_motion"},
        {offsetof(rig_joint_config, volts_limit), "volts_limit"},
    };
    for (size_t i = 0; i < sizeof limits / sizeof limits[0]; i++) {
        c = f.device;
        *(double *)((char *)&c.joint[0] + limits[i].offset) = 1e300;
        assert_int_equal(rig_device_config_explain(&c, &joint, &field, &allowed), -1);
        assert_int_equal(joint, 0);
        assert_string_equal(field, limits[i].field);
        assert_non_null(strstr(allowed, "float32"));
    }
}

/* What eq. (15) cannot realise at the period is refused by the firmware's own check, with
 * what is allowed (docs/device-file.md): the values that used to fail only mid-plan. */
static void refuses_what_the_compensator_cannot_realise(void **state)
{
    (void)state;
    int joint;
    const char *field, *allowed;
    rig_device_config c = f.device; /* velocity mode, Kp 23, Kv 150, mu -60, 1 ms */
    assert_int_equal(rig_device_config_explain(&c, &joint, &field, &allowed), 0);
    c.joint[2].kv = 1e-300; /* was a NaN filter */
    assert_int_equal(rig_device_config_explain(&c, &joint, &field, &allowed), -1);
    assert_int_equal(joint, 2);
    assert_string_equal(field, "kv");
    assert_string_equal(allowed, "a gain from 0.1 to 1e5 1/s");
    c = f.device;
    c.joint[0].mu1 = -1e-9;
    assert_int_equal(rig_device_config_explain(&c, &joint, &field, &allowed), -1);
    assert_string_equal(field, "mu1");
    c = f.device;
    c.joint[0].kp = 1e300;
    assert_int_equal(rig_device_config_explain(&c, &joint, &field, &allowed), -1);
    assert_string_equal(field, "kp");
    assert_string_equal(allowed, "a gain from 0.1 to 1e5 1/s");
    /* In range, but the loop the runtime closes at 1 ms is unstable: with Kv = 150 the
     * sampled loop's last stable Kp is 2051.3 (Jury's conditions; checked both sides). */
    c = f.device;
    c.joint[1].kp = 2000.0;
    assert_int_equal(rig_device_config_explain(&c, &joint, &field, &allowed), 0);
    c.joint[1].kp = 2100.0;
    assert_int_equal(rig_device_config_explain(&c, &joint, &field, &allowed), -1);
    assert_int_equal(joint, 1);
    assert_string_equal(field, "kp");
    assert_non_null(strstr(allowed, "stable"));
    assert_int_equal(rig_runtime_init(&f.rt, &c, rig_sim_hal(&f.sim)), RIG_ERR_CONFIG);
    /* Position mode: the drive closes its loops, so the same Kp is not the runtime's loop. */
    c.mode = RIG_OUTPUT_POSITION;
    assert_int_equal(rig_device_config_explain(&c, &joint, &field, &allowed), 0);
    /* Stale feedback is bounded in time: 100 ticks of 1 ms pass, 101 do not; one tick of a
     * 0.2 s period is always allowed (position mode: at 0.2 s the velocity-mode loop would
     * be unstable). */
    c = f.device;
    c.feedback_stale_ticks = 100;
    assert_int_equal(rig_device_config_explain(&c, &joint, &field, &allowed), 0);
    c.feedback_stale_ticks = 101;
    assert_int_equal(rig_device_config_explain(&c, &joint, &field, &allowed), -1);
    assert_int_equal(joint, -1);
    assert_string_equal(field, "feedback_stale_ticks");
    c.period_ns = 200000000u;
    c.mode = RIG_OUTPUT_POSITION; /* at 0.2 s the runtime's own Kp loop would be unstable */
    c.feedback_stale_ticks = 1;
    assert_int_equal(rig_device_config_explain(&c, &joint, &field, &allowed), 0);
}

static void categories_are_as_documented(void **state)
{
    (void)state;
    const rig_fault_reason zero[] = {RIG_FAULT_FEEDBACK_STALE, RIG_FAULT_ENCODER_FROZEN,
                                     RIG_FAULT_DRIVE, RIG_FAULT_HAL, RIG_FAULT_STOP_OVERRUN};
    const rig_fault_reason one[] = {RIG_FAULT_FOLLOWING_ERROR, RIG_FAULT_SATURATION,
                                    RIG_FAULT_PLAN_UNDERRUN, RIG_FAULT_POSITION_LIMIT,
                                    RIG_FAULT_BAD_SAMPLE, RIG_FAULT_DRIVE_ERROR};
    for (size_t i = 0; i < sizeof zero / sizeof zero[0]; i++) {
        assert_int_equal(rig_fault_category(zero[i]), RIG_STOP_CATEGORY_0);
    }
    for (size_t i = 0; i < sizeof one / sizeof one[0]; i++) {
        assert_int_equal(rig_fault_category(one[i]), RIG_STOP_CATEGORY_1);
    }
}

#define TEST(name, setup) cmocka_unit_test_setup(name, setup)

int main(void)
{
    const struct CMUnitTest tests[] = {
        TEST(plays_a_plan_to_done, setup_position),
        TEST(refuses_transitions_from_wrong_states, setup_position),
        TEST(disarm_returns_to_idle_and_drops_the_plan, setup_position),
        TEST(stop_request_stops_on_the_path_within_limits, setup_position),
        TEST(stop_respects_each_joints_own_limit, setup_position),
        TEST(hold_and_resume_play_the_plan_to_done, setup_position),
        TEST(feed_override_scales_speed_within_limits, setup_position),
        TEST(float_increments_round_to_the_nearest_step, setup_position),
        TEST(start_ramps_from_the_measured_position, setup_position),
        TEST(a_long_start_ramp_keeps_to_the_limit, setup_position),
        TEST(a_long_start_ramp_at_the_shortest_period_keeps_to_the_limit, setup_position),
        TEST(preview_inverse_plays_to_done_and_holds, setup_position),
        TEST(refuses_to_arm_without_the_stop_reserve_queued, setup_position),
        TEST(refuses_a_plan_without_a_stop_reserve, setup_position),
        TEST(refuses_non_finite_samples_and_feedback, setup_position),
        TEST(feedback_at_the_range_end_counts_as_stale, setup_position),
        TEST(bad_feedback_counts_as_stale, setup_position),
        TEST(bad_sample_ahead_stops_before_it, setup_position),
        TEST(refuses_a_plan_with_a_bad_sample_before_arming, setup_position),
        TEST(refuses_plan_of_other_period, setup_position),
        TEST(refuses_plan_of_other_joint_count, setup_position),
        TEST(refuses_plan_with_looser_limits, setup_position),
        TEST(refuses_plan_for_other_robot, setup_position),
        TEST(refuses_plan_that_starts_elsewhere, setup_position),
        TEST(refuses_a_start_ramp_beyond_the_longest, setup_position),
        TEST(refuses_to_arm_without_feedback, setup_position),
        TEST(following_error_stops_then_faults, setup_position),
        TEST(stale_feedback_faults_after_configured_ticks, setup_position),
        TEST(frozen_encoder_faults, setup_position),
        TEST(a_joint_at_rest_is_not_frozen, setup_position),
        TEST(a_slow_start_is_not_frozen, setup_position),
        TEST(a_long_hold_is_not_frozen, setup_position),
        TEST(mostly_busy_writes_are_a_hal_fault, setup_position),
        TEST(a_stop_that_runs_out_of_samples_is_category_0, setup_position),
        TEST(a_command_outside_the_range_is_clamped_and_stops, setup_position),
        TEST(a_nan_correction_sends_the_reference, setup_position),
        TEST(an_infinite_correction_sends_the_reference, setup_position),
        TEST(sustained_saturation_stops, setup_velocity),
        TEST(brief_saturation_is_tolerated, setup_velocity),
        TEST(underrun_is_predicted_and_stops_on_the_queued_samples, setup_position),
        TEST(drive_fault_is_reported, setup_position),
        TEST(hal_stop_request_is_a_controlled_stop_along_the_path, setup_position),
        TEST(drive_fault_wins_over_a_stop_request_and_halts, setup_position),
        TEST(hal_error_faults, setup_position),
        TEST(hal_busy_is_counted_not_a_fault, setup_position),
        TEST(fault_holds_safe_position_until_reset, setup_position),
        TEST(velocity_mode_fault_commands_zero_volts, setup_velocity),
        TEST(velocity_mode_category_1_ends_in_zero_volts_once_settled, setup_velocity),
        TEST(position_mode_category_1_ends_without_a_step, setup_position),
        TEST(reset_waits_until_the_servo_has_settled, setup_velocity),
        TEST(reset_waits_until_the_servo_has_settled, setup_position),
        TEST(a_limit_event_in_done_holds_a_position_in_range, setup_position),
        TEST(reset_is_taken_after_the_settle_timeout_whatever_the_feedback, setup_velocity),
        TEST(velocity_mode_plays_to_done, setup_velocity),
        TEST(telemetry_records_each_tick_and_counts_drops, setup_position),
        TEST(refuses_unusable_configuration, setup_position),
        TEST(refuses_what_float32_cannot_hold, setup_velocity),
        TEST(refuses_what_the_compensator_cannot_realise, setup_velocity),
        TEST(categories_are_as_documented, setup_position),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
