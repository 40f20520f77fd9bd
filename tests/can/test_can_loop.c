/* The runtime in the loop with the CANopen master and simulated CiA 402 drives exchanging
 * frames in memory, against the same runtime on the in-process simulated HAL: the realized
 * joint positions agree, and each CAN fault ends in the runtime fault it maps onto. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "can_bus_fixture.h"
#include "rig_canopen.h"
#include "rig_runtime.h"
#include "rig_sim_hal.h"

#define JOINTS 3
#define SAMPLES 1500
#define COUNTS_PER_RAD 10000.0

static can_bus bus;
static rig_sim sim;
static rig_runtime rt;
static double realized[2][SAMPLES + 200][JOINTS];

static double plan_position(uint32_t k, int j)
{
    const double amplitude[JOINTS] = {0.6, -0.4, 0.8};
    double s = fmin(1.0, (double)k / 1200.0);
    return 0.1 * j + amplitude[j] * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

static void runtime_on(rig_hal hal)
{
    rig_device_config device = {.joint_count = JOINTS, .period_ns = 1000000,
                                .mode = RIG_OUTPUT_POSITION, .feedback_stale_ticks = 3,
                                .saturation_fault_ticks = 20,
                                .encoder_frozen_ticks = 20};
    for (int j = 0; j < JOINTS; j++) {
        device.joint[j] = (rig_joint_config){
            .kp = 23.0, .kv = 150.0, .mu1 = -60.0, .mu2 = -60.0, .compensator = RIG_COMPENSATOR_POLE_ZERO,
            .accel_limit = 11.8, .position_min = -3.0, .position_max = 3.0,
            .following_error_limit = 0.5, .start_tolerance = 1e-3,
            .encoder_frozen_motion = 1e-3};
    }
    assert_int_equal(rig_runtime_init(&rt, &device, hal), RIG_OK);
}

/* Called after every tick of play (may be NULL). */
static void (*after_tick)(void);

/* Plays the plan for `ticks` ticks (or until FAULT), recording the feedback; returns the
 * ticks played. */
static uint32_t play(uint32_t ticks, double out[][JOINTS])
{
    rig_td_header plan = {.format_version = 1, .joint_count = JOINTS, .period_ns = 1000000,
                          .sample_count = SAMPLES, .accel_limit = {11.8, 11.8, 11.8},
                          .stop_samples = 200};
    uint32_t pushed = 0;
    rig_runtime_tick(&rt); /* first feedback */
    uint32_t t;
    for (t = 0; t < ticks; t++) {
        while (pushed < SAMPLES && rig_runtime_fifo_space(&rt) > 0) {
            double q[JOINTS];
            for (int j = 0; j < JOINTS; j++) {
                q[j] = plan_position(pushed, j);
            }
            rig_runtime_push_sample(&rt, q);
            pushed++;
        }
        if (t == 0) {
            assert_int_equal(rig_runtime_arm(&rt, &plan), RIG_OK);
            assert_int_equal(rig_runtime_start(&rt), RIG_OK);
        }
        rig_runtime_tick(&rt);
        rig_telemetry_record rec;
        while (rig_runtime_pop_telemetry(&rt, &rec)) {
        }
        if (after_tick) {
            after_tick();
        }
        if (out) {
            for (int j = 0; j < JOINTS; j++) {
                out[t][j] = rig_pos_to_rad(rig_runtime_measured(&rt)[j]);
            }
        }
        if (rig_runtime_state(&rt) == RIG_STATE_FAULT) {
            break;
        }
    }
    return t;
}

static void can_drives_match_the_in_process_simulation(void **state)
{
    (void)state;
    rig_sim_config sc = {.joint_count = JOINTS, .period_s = 0.001, .mode = RIG_OUTPUT_POSITION};
    for (int j = 0; j < JOINTS; j++) {
        sc.joint[j] = (rig_sim_joint_config){.kp = 23.0, .kv = 150.0,
                                             .initial_position = plan_position(0, j)};
    }
    assert_int_equal(rig_sim_init(&sim, &sc, NULL), 0);
    runtime_on(rig_sim_hal(&sim));
    uint32_t n = play(SAMPLES + 100, realized[0]);
    assert_int_equal(rig_runtime_state(&rt), RIG_STATE_DONE);

    bus_init(&bus, JOINTS, NULL);
    bus_bring_up(&bus, 100);
    runtime_on(bus_hal(&bus));
    assert_int_equal(play(SAMPLES + 100, realized[1]), n);
    assert_int_equal(rig_runtime_state(&rt), RIG_STATE_DONE);

    double worst = 0.0;
    uint32_t worst_tick = 0;
    for (uint32_t t = 0; t < n; t++) {
        for (int j = 0; j < JOINTS; j++) {
            double d = fabs(realized[0][t][j] - realized[1][t][j]);
            if (d > worst) {
                worst = d;
                worst_tick = t;
            }
        }
    }
    /* Both ends quantise to 1/10000 rad: the target (rounding, 0.5 count) and the reported
     * position (0.5 count); the plant's response to the rounding error stays below it. */
    double bound = 1.5 / COUNTS_PER_RAD;
    printf("CAN vs in-process: worst |theta_can - theta_sim| = %.3g rad at tick %u over %u "
           "ticks (bound %.3g rad = 1.5 counts)\n", worst, worst_tick, n, bound);
    assert_true(worst <= bound);
    for (int a = 0; a < JOINTS; a++) {
        assert_int_equal(bus.master.axis[a].missed, 0);
    }
}

static uint32_t run_to_fault(int faulty, const rig_can_drive_faults *f, uint32_t *at_sync)
{
    bus_init_one_faulty(&bus, JOINTS, faulty, f);
    bus_bring_up(&bus, 100);
    *at_sync = bus.drive[faulty < 0 ? 0 : faulty].stats.syncs;
    runtime_on(bus_hal(&bus));
    return play(SAMPLES, NULL);
}

/* The runtime's last command and the last RPDOs on the bus are safe, and never a step: after
 * a category 0 fault (the master's or the runtime's own) every axis gets the drive's quick
 * stop with its target where it was sent the cycle before; after a category 1 stop the
 * runtime's hold at rest, enabled. */
static void assert_last_command_safe(void)
{
    double hold[JOINTS]; /* what FAULT holds (read only), in radians as the CAN HAL sends it */
    for (int a = 0; a < JOINTS; a++) hold[a] = rig_pos_to_rad(rt.hold[a]);
    bool category_0 = rig_fault_category(rig_runtime_fault(&rt)->reason) == RIG_STOP_CATEGORY_0;
    rig_runtime_tick(&rt);
    for (int a = 0; a < JOINTS; a++) {
        uint16_t cw;
        int32_t target;
        assert_true(bus_last_rpdo(&bus, a, &cw, &target));
        if (category_0) {
            assert_int_equal(cw, RIG_CIA402_CW_QUICK_STOP);
            assert_int_equal(target, bus.target_before_write[a]);
        } else {
            assert_int_equal(cw, RIG_CIA402_CW_ENABLE_OPERATION);
            assert_int_equal(target, rig_can_rad_to_counts(hold[a], COUNTS_PER_RAD, 0));
        }
    }
}

/* injected: the runtime tick whose SYNC is the drive's injected one (drive SYNC K is sent
 * by runtime tick K - at - 1, where at is the drive's SYNC count at the end of bring-up). */
static void report(const char *what, uint32_t injected, uint32_t lo, uint32_t hi)
{
    printf("%-26s -> %-16s joint %d detail 0x%06x at tick %u, %u ticks after the injection "
           "(allowed %u..%u)\n", what, rig_fault_name(rig_runtime_fault(&rt)->reason), rig_runtime_fault(&rt)->joint,
           rig_runtime_fault(&rt)->detail, rig_runtime_fault(&rt)->tick, rig_runtime_fault(&rt)->tick - injected, lo, hi);
    assert_in_range(rig_runtime_fault(&rt)->tick - injected, lo, hi);
}

static void emcy_ends_in_drive_fault(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.fault_after = 300, .fault_code = 0x7121};
    uint32_t at;
    run_to_fault(1, &f, &at);
    assert_int_equal(rig_runtime_state(&rt), RIG_STATE_FAULT);
    assert_int_equal(rig_runtime_fault(&rt)->reason, RIG_FAULT_DRIVE);
    assert_int_equal(rig_runtime_fault(&rt)->joint, 1);
    assert_int_equal(rig_runtime_fault(&rt)->detail, (uint32_t)RIG_CAN_FAULT_EMCY << 16 | 0x7121);
    report("drive fault + EMCY", 300 - at - 1, 1, 2);
    assert_last_command_safe();
}

/* What the controlled stop did, tick by tick: every RPDO enable operation, the largest
 * target step before and during the stop, the peak second differences of r and of the
 * simulated joint during it. */
static struct {
    int32_t t1[JOINTS];
    double r1[JOINTS], r2[JOINTS], p1[JOINTS], p2[JOINTS];
    double worst_r_accel, worst_plant_accel;
    int32_t plan_step, stop_step;
    uint32_t stop_ticks, seen;
} stop_watch;

static void watch_the_stop(void)
{
    stop_watch.stop_ticks += rig_runtime_state(&rt) == RIG_STATE_STOPPING ? 1u : 0u;
    bool stopping = stop_watch.stop_ticks > 0;
    for (int a = 0; a < JOINTS; a++) {
        uint16_t cw;
        int32_t target;
        assert_true(bus_last_rpdo(&bus, a, &cw, &target));
        assert_int_equal(cw, RIG_CIA402_CW_ENABLE_OPERATION); /* no quick stop */
        int32_t step = abs(target - stop_watch.t1[a]);
        double r = rig_pos_to_rad(rig_runtime_reference(&rt)[a]);
        double p = bus.drive[a].plant.position; /* the simulated joint itself */
        if (stop_watch.seen >= 2 && stopping) {
            stop_watch.stop_step = step > stop_watch.stop_step ? step : stop_watch.stop_step;
            stop_watch.worst_r_accel = fmax(stop_watch.worst_r_accel,
                                            fabs(r - 2.0 * stop_watch.r1[a] + stop_watch.r2[a]) / 1e-6);
            stop_watch.worst_plant_accel =
                fmax(stop_watch.worst_plant_accel,
                     fabs(p - 2.0 * stop_watch.p1[a] + stop_watch.p2[a]) / 1e-6);
        } else if (stop_watch.seen >= 2) {
            stop_watch.plan_step = step > stop_watch.plan_step ? step : stop_watch.plan_step;
        }
        stop_watch.t1[a] = target;
        stop_watch.r2[a] = stop_watch.r1[a];
        stop_watch.r1[a] = r;
        stop_watch.p2[a] = stop_watch.p1[a];
        stop_watch.p1[a] = p;
    }
    stop_watch.seen++;
}

/* An EMCY error (error register bit 0) from a drive that stays enabled: a controlled stop
 * along the path (category 1), the targets decelerating within the limits, the drives
 * enabled all along; then FAULT holding the reference at rest. */
static void emcy_error_with_the_drive_enabled_is_a_controlled_stop(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.error_after = 400, .error_code = 0x2310};
    bus_init_one_faulty(&bus, JOINTS, 1, &f);
    bus_bring_up(&bus, 100);
    uint32_t at = bus.drive[1].stats.syncs;
    runtime_on(bus_hal(&bus));
    memset(&stop_watch, 0, sizeof stop_watch);
    after_tick = watch_the_stop;
    play(SAMPLES, NULL);
    after_tick = NULL;
    uint32_t stop_ticks = stop_watch.stop_ticks;
    double worst_r_accel = stop_watch.worst_r_accel;
    double worst_plant_accel = stop_watch.worst_plant_accel;
    int32_t plan_step = stop_watch.plan_step, stop_step = stop_watch.stop_step;
    const rig_fault *fault = rig_runtime_fault(&rt);
    assert_int_equal(rig_runtime_state(&rt), RIG_STATE_FAULT);
    assert_int_equal(fault->reason, RIG_FAULT_DRIVE_ERROR);
    assert_int_equal(fault->joint, 1);
    assert_int_equal(fault->detail, (uint32_t)RIG_CAN_FAULT_EMCY << 16 | 0x2310);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_NONE);
    assert_int_equal(bus.master.axis[1].emcy_errors, 1);
    /* The reference decelerates within the limit and the joint with it. The target sent is
     * u, compensated: where the stop changes r's acceleration by up to 2 a_max, u changes
     * by 2 a_max / (Kp Kv) more than the plan's own step (eq. 15's lead), and no further. */
    double lead = 2.0 * 11.8 / (23.0 * 150.0) * COUNTS_PER_RAD;
    printf("EMCY error, drive enabled -> %s (category 1) at tick %u, %u ticks from the "
           "injection; stopped along the path in %u ticks, peak deceleration of r %.3f, of "
           "the joint %.3f rad/s^2 (limit 11.8), target steps at most %d counts in the stop "
           "(the plan's %d + the compensator's lead %.1f)\n", rig_fault_name(fault->reason),
           fault->tick, fault->tick - (400 - at - 1), stop_ticks, worst_r_accel,
           worst_plant_accel, stop_step, plan_step, lead);
    assert_in_range(fault->tick - (400 - at - 1), 1, 2);
    assert_true(stop_ticks > 20);
    assert_true(worst_r_accel <= 11.8 * (1.0 + 1e-6));
    assert_true(worst_plant_accel <= 11.8 * 1.5);
    assert_true(stop_step <= plan_step + lead + 1.0);
    assert_last_command_safe();
}

static void silent_drive_ends_in_stale_feedback(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.silent_after = 300};
    uint32_t at;
    run_to_fault(2, &f, &at);
    assert_int_equal(rig_runtime_fault(&rt)->reason, RIG_FAULT_FEEDBACK_STALE);
    assert_int_equal(rig_runtime_fault(&rt)->joint, 2);
    report("drive silent", 300 - at - 1, 3, 4);
    assert_last_command_safe();
}

static void late_answers_end_in_stale_feedback(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.late_after = 300, .late_cycles = 20};
    uint32_t at;
    run_to_fault(0, &f, &at);
    assert_int_equal(rig_runtime_fault(&rt)->reason, RIG_FAULT_FEEDBACK_STALE);
    assert_int_equal(rig_runtime_fault(&rt)->joint, 0);
    report("answers 20 cycles late", 300 - at - 1, 3, 4);
    assert_last_command_safe();
}

static void dropped_and_garbage_frames_do_not_fault(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.drop_every = 7, .garbage_every = 3};
    uint32_t at;
    run_to_fault(-1, &f, &at);
    printf("drop every 7th + garbage every 3rd: state %s, %u missed on axis 0, %u malformed, "
           "%u unexpected\n", rig_state_name(rig_runtime_state(&rt)), bus.master.axis[0].missed,
           bus.master.stats.malformed, bus.master.stats.unexpected);
    assert_int_equal(rig_runtime_state(&rt), RIG_STATE_DONE);
    assert_true(bus.master.axis[0].missed > 100);
}

static void following_error_bit_ends_in_drive_fault(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.following_error_after = 500};
    uint32_t at;
    run_to_fault(0, &f, &at);
    assert_int_equal(rig_runtime_fault(&rt)->reason, RIG_FAULT_DRIVE);
    assert_int_equal(rig_runtime_fault(&rt)->detail >> 16, RIG_CAN_FAULT_FOLLOWING_ERROR);
    report("following error bit", 500 - at - 1, 1, 2);
    assert_last_command_safe();
}

static void heartbeat_loss_ends_in_drive_fault(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.mute_heartbeat_after = 300};
    uint32_t at;
    run_to_fault(2, &f, &at);
    assert_int_equal(rig_runtime_fault(&rt)->reason, RIG_FAULT_DRIVE);
    assert_int_equal(rig_runtime_fault(&rt)->detail >> 16, RIG_CAN_FAULT_HEARTBEAT_LOST);
    /* The last heartbeat came up to one producer period (100 ms) before the mute. */
    report("heartbeat muted", 300 - at - 1, 251, 352);
    assert_last_command_safe();
}

static void bus_off_ends_in_hal_fault(void **state)
{
    (void)state;
    bus_init(&bus, JOINTS, NULL);
    bus_bring_up(&bus, 100);
    runtime_on(bus_hal(&bus));
    rig_runtime_tick(&rt);
    rig_can_frame err = {.id = RIG_CAN_ERR_BUS_OFF, .flags = RIG_CAN_FLAG_ERR};
    bus_to_master(&bus, &err);
    rig_runtime_tick(&rt);
    assert_int_equal(rig_runtime_state(&rt), RIG_STATE_FAULT);
    assert_int_equal(rig_runtime_fault(&rt)->reason, RIG_FAULT_HAL);
    printf("bus-off -> %s detail %u at the next tick\n", rig_fault_name(rig_runtime_fault(&rt)->reason),
           rig_runtime_fault(&rt)->detail);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(can_drives_match_the_in_process_simulation),
        cmocka_unit_test(emcy_ends_in_drive_fault),
        cmocka_unit_test(emcy_error_with_the_drive_enabled_is_a_controlled_stop),
        cmocka_unit_test(silent_drive_ends_in_stale_feedback),
        cmocka_unit_test(late_answers_end_in_stale_feedback),
        cmocka_unit_test(dropped_and_garbage_frames_do_not_fault),
        cmocka_unit_test(following_error_bit_ends_in_drive_fault),
        cmocka_unit_test(heartbeat_loss_ends_in_drive_fault),
        cmocka_unit_test(bus_off_ends_in_hal_fault),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
