/* The CANopen master's HAL adapter (hal/socketcan/rig_can_hal.c) on bxCAN: linked with
 * stm32f4_can_socketcan.c in place of the Linux socket layer, as the image links it, over the
 * bxCAN register model, with three simulated CiA 402 drives (rig_can_drive) on the model's
 * bus. The bench plays the interrupts: after every frame time it calls stm32f4_bxcan_service.
 * And the image's fatal path on the same bench (stm32f4_can_socketcan_stop_now): the drives'
 * quick stops, then off the bus, bounded when the bus or the controller never answers. */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "bxcan_model.h"
#include "rig_can_drive.h"
#include "rig_can_hal.h"
#include "rig_canopen.h"
#include "stm32f4_can_socketcan.h"

#define AXES 3
#define PERIOD_US 1000u
#define FRAME_TIMES_PER_TICK 10 /* a 6-byte frame is 95 bits or more: ten fit 1 ms at 1 Mbit/s */
#define COUNTS_PER_RAD 10000.0

typedef struct bench {
    bxcan_model model;
    stm32f4_bxcan dev;
    rig_can_drive drive[AXES];
    rig_can_frame answers[64]; /* what the drives said, not yet on the bus */
    unsigned answer_count;
    rig_can_hal hal;
    int32_t actual_at_sync[AXES]; /* each drive's position when it answered the last SYNC */
    unsigned rpdos_since_sync;
    unsigned syncs, syncs_after_all_rpdos;
    rig_can_frame seen[16]; /* the frames on the bus since seen_count was last cleared */
    unsigned seen_count;
} bench;

static bench b;
static uint64_t now_us;

uint64_t rig_socketcan_now_us(void)
{
    return now_us;
}

static void queue_answers(const rig_can_outbox *out)
{
    for (uint32_t i = 0; i < out->count && b.answer_count < 64; i++) {
        b.answers[b.answer_count++] = out->frame[i];
    }
}

/* Every drive sees every frame the controller put on the bus. */
static void to_drives(void *user, const rig_can_frame *frame)
{
    (void)user;
    if (b.seen_count < sizeof b.seen / sizeof b.seen[0]) {
        b.seen[b.seen_count] = *frame;
    }
    b.seen_count++;
    if (frame->id == RIG_CO_COB_SYNC) {
        b.syncs++;
        b.syncs_after_all_rpdos += b.rpdos_since_sync == AXES;
        b.rpdos_since_sync = 0;
        for (int a = 0; a < AXES; a++) {
            b.actual_at_sync[a] = rig_can_drive_actual_counts(&b.drive[a]);
        }
    } else if (frame->id > RIG_CO_COB_RPDO1 && frame->id <= RIG_CO_COB_RPDO1 + AXES) {
        b.rpdos_since_sync++;
    }
    for (int a = 0; a < AXES; a++) {
        rig_can_outbox out = {0};
        rig_can_drive_receive(&b.drive[a], frame, now_us, &out);
        queue_answers(&out);
    }
}

/* The rest of a tick on the bus: frame times, each a model step, the drives' answers
 * delivered, and the controller's interrupts served. */
static void bus_time(void)
{
    for (int t = 0; t < FRAME_TIMES_PER_TICK; t++) {
        bxcan_model_step(&b.model);
        stm32f4_bxcan_service(&b.dev); /* CAN1_TX */
        for (unsigned i = 0; i < b.answer_count; i++) {
            bxcan_model_deliver(&b.model, &b.answers[i]);
            stm32f4_bxcan_service(&b.dev); /* CAN1_RX0 */
        }
        b.answer_count = 0;
    }
    for (int a = 0; a < AXES; a++) {
        rig_can_outbox out = {0};
        rig_can_drive_poll(&b.drive[a], now_us, &out);
        queue_answers(&out);
    }
}

static int open_bench(bool absent)
{
    memset(&b, 0, sizeof b);
    now_us = 1000000;
    bxcan_model_reset(&b.model);
    b.model.absent = absent;
    b.model.on_transmit = to_drives;
    stm32f4_bxcan_config c = {
        .can = &b.model.regs, .filters = &b.model.regs, .first_bank = 0, .bank_count = 14,
        .timing = STM32F4_BXCAN_1MBIT_APB1_42MHZ, .by_interrupt = true, .wait_polls = 100,
        .on_wait = bxcan_model_on_wait, .on_write = bxcan_model_on_write, .user = &b.model,
    };
    assert_int_equal(stm32f4_can_socketcan_bind("can1", &b.dev, &c), 0);
    rig_can_hal_config hc;
    memset(&hc, 0, sizeof hc);
    rig_can_master_config_defaults(&hc.master);
    hc.master.axis_count = AXES;
    hc.master.period_us = PERIOD_US;
    for (int a = 0; a < AXES; a++) {
        hc.master.axis[a].node_id = (uint8_t)(a + 1);
        hc.master.axis[a].counts_per_rad = COUNTS_PER_RAD;
        hc.master.axis[a].quick_stop_decel = rig_can_quick_stop_decel(11.8, COUNTS_PER_RAD);
        rig_can_drive_config dc = {.node_id = (uint8_t)(a + 1), .counts_per_rad = COUNTS_PER_RAD,
                                   .kp = 23.0, .kv = 150.0, .initial_position = 0.1 * a};
        assert_int_equal(rig_can_drive_init(&b.drive[a], &dc, NULL), 0);
    }
    strcpy(hc.ifname, "can1");
    return rig_can_hal_open(&b.hal, &hc);
}

static void power_on_drives(void)
{
    for (int a = 0; a < AXES; a++) {
        rig_can_outbox out = {0};
        rig_can_drive_power_on(&b.drive[a], now_us, &out);
        queue_answers(&out);
    }
    bus_time();
}

/* One tick as the runtime does it: feedback, command, then the bus until the next. */
static int tick(const rig_hal *h, const double *position, rig_hal_feedback *fb)
{
    now_us += PERIOD_US;
    int rc = h->ops->read_feedback(h->context, fb);
    rig_hal_command cmd = {.mode = RIG_OUTPUT_POSITION};
    if (position) {
        for (int a = 0; a < AXES; a++) cmd.position[a] = rig_pos_from_rad(position[a]);
    }
    int wc = h->ops->write_command(h->context, position ? &cmd : NULL);
    assert_int_equal(wc, RIG_HAL_OK);
    bus_time();
    return rc;
}

static unsigned bring_up(const rig_hal *h)
{
    power_on_drives();
    rig_hal_feedback fb;
    for (unsigned t = 1; t <= 200; t++) {
        assert_int_equal(tick(h, NULL, &fb), RIG_HAL_OK);
        if (rig_can_master_ready(&b.hal.master)) {
            return t;
        }
    }
    fail_msg("the drives did not come up in 200 ticks (master fault %d)", b.hal.master.fault);
    return 0;
}

static void the_master_brings_up_three_drives_and_streams_through_bxcan(void **state)
{
    (void)state;
    assert_int_equal(open_bench(false), RIG_HAL_OK);
    /* The TPDO1 range in a mask bank, 9 identifiers in 3 list banks. */
    assert_int_equal(b.model.regs.FA1R, 0xFu);
    rig_hal h = rig_can_hal_as_hal(&b.hal);
    unsigned ticks = bring_up(&h);
    printf("bring-up: %u ticks\n", ticks);
    double start[AXES], target[AXES];
    rig_hal_feedback fb;
    assert_int_equal(tick(&h, NULL, &fb), RIG_HAL_OK);
    for (int a = 0; a < AXES; a++) {
        start[a] = rig_pos_to_rad(fb.position[a]);
    }
    unsigned sent_before = b.model.sent_count, syncs_before = b.syncs;
    b.syncs_after_all_rpdos = 0;
    /* 300 ticks: a 0.03 rad ramp on every axis, then hold */
    double worst = 0.0;
    for (int k = 1; k <= 300; k++) {
        for (int a = 0; a < AXES; a++) {
            double s = k < 200 ? k / 200.0 : 1.0;
            target[a] = start[a] + 0.03 * s;
        }
        assert_int_equal(tick(&h, target, &fb), RIG_HAL_OK);
        assert_int_equal(fb.fresh_mask, (1u << AXES) - 1u);
        for (int a = 0; a < AXES; a++) {
            /* what the master reports is what the drive measured at the last SYNC */
            double d = rig_pos_to_rad(fb.position[a]) - b.actual_at_sync[a] / COUNTS_PER_RAD;
            d = d < 0 ? -d : d;
            worst = d > worst ? d : worst;
        }
    }
    for (int a = 0; a < AXES; a++) {
        double d = rig_pos_to_rad(fb.position[a]) - (start[a] + 0.03);
        assert_true(d < 1e-3 && d > -1e-3); /* the drives followed the ramp and hold */
    }
    unsigned syncs = b.syncs - syncs_before;
    printf("300 ticks: %u frames on the bus, %u SYNCs, %u of them after all %d RPDOs; "
           "tx_dropped %u, tx_busy_ticks %u, rx lost %u; |feedback - drive at SYNC| <= %.1e rad\n",
           b.model.sent_count - sent_before, syncs, b.syncs_after_all_rpdos, AXES,
           b.hal.stats.tx_dropped, b.hal.stats.tx_busy_ticks,
           b.dev.stats.rx_overruns + b.dev.stats.ring_overflows, worst);
    assert_int_equal(syncs, 300);
    assert_int_equal(b.syncs_after_all_rpdos, 300);
    /* An RPDO per axis and a SYNC per tick, and the master's own heartbeat (0x1016 on the
     * drives watches it) every master_heartbeat_ms of 1 ms ticks. */
    assert_int_equal(b.model.sent_count - sent_before,
                     300 * (AXES + 1) + 300 / b.hal.master.config.master_heartbeat_ms);
    assert_int_equal(b.hal.stats.tx_dropped, 0);
    assert_int_equal(b.hal.stats.tx_busy_ticks, 0);
    assert_int_equal(b.hal.stats.io_errors, 0);
    assert_int_equal(b.dev.stats.rx_overruns + b.dev.stats.ring_overflows, 0);
    assert_int_equal(b.hal.master.fault, RIG_CAN_FAULT_NONE);
    /* counts to radians through the bus and back, then the runtime's fixed point: within half
     * a step (2^-33 rad, 1.2e-10) */
    assert_true(worst < 1.2e-9);
    rig_can_hal_close(&b.hal);
    assert_true(b.model.init); /* off the bus */
}

static void bus_off_stops_the_master_with_an_io_error(void **state)
{
    (void)state;
    assert_int_equal(open_bench(false), RIG_HAL_OK);
    rig_hal h = rig_can_hal_as_hal(&b.hal);
    bring_up(&h);
    rig_hal_feedback fb;
    assert_int_equal(tick(&h, NULL, &fb), RIG_HAL_OK);
    for (int i = 0; i < 32; i++) {
        bxcan_model_transmit_error(&b.model, STM32F4_CAN_LEC_BIT_DOMINANT);
    }
    assert_int_equal(tick(&h, NULL, &fb), RIG_HAL_ERR_IO);
    assert_true(b.hal.master.bus_off);
    assert_int_equal(b.hal.master.fault, RIG_CAN_FAULT_BUS_OFF);
    /* ABOM: the controller comes back by itself; the fault stays latched */
    for (int k = 0; k < 20; k++) {
        tick(&h, NULL, &fb);
    }
    assert_false(b.hal.master.bus_off);
    assert_int_equal(b.hal.master.fault, RIG_CAN_FAULT_BUS_OFF);
    rig_can_hal_close(&b.hal);
}

static void an_absent_controller_fails_open_with_no_device(void **state)
{
    (void)state;
    assert_int_equal(open_bench(true), RIG_HAL_ERR_IO);
    assert_int_equal(b.hal.last_io_error, -ENODEV);
    assert_int_equal(b.model.steps, 100u); /* the bounded wait, and nothing after */
}

/* ---- the fatal path (stm32f4_can_socketcan_stop_now, the image's rig_backend_safe) ---- */

#define STOP_POLLS 1000u
#define RAMP_RAD_PER_TICK 0.0005 /* 0.5 rad/s at 1 ms */

/* The bench open, the drives brought up and moving: a 0.5 rad/s ramp on every axis for 100
 * ticks; target[] is where they were sent last. */
static rig_hal bring_up_and_move(double *target)
{
    assert_int_equal(open_bench(false), RIG_HAL_OK);
    rig_hal hal = rig_can_hal_as_hal(&b.hal);
    const rig_hal *h = &hal;
    bring_up(h);
    rig_hal_feedback fb;
    assert_int_equal(tick(h, NULL, &fb), RIG_HAL_OK);
    for (int a = 0; a < AXES; a++) {
        target[a] = rig_pos_to_rad(fb.position[a]);
    }
    for (int k = 0; k < 100; k++) {
        for (int a = 0; a < AXES; a++) {
            target[a] += RAMP_RAD_PER_TICK;
        }
        assert_int_equal(tick(h, target, &fb), RIG_HAL_OK);
    }
    for (int a = 0; a < AXES; a++) {
        assert_int_equal(b.drive[a].state, RIG_CIA402_OPERATION_ENABLED);
    }
    return hal;
}

/* The frames on the bus since seen_count was cleared: a quick stop for every axis, in axis
 * order, with the targets given, then the SYNC, and nothing else. */
static void expect_quick_stops_then_sync(const int32_t *targets)
{
    assert_int_equal(b.seen_count, AXES + 1);
    for (int a = 0; a < AXES; a++) {
        uint8_t node = 0;
        uint16_t cw = 0;
        int32_t target = 0;
        assert_int_equal(rig_co_decode_rpdo(&b.seen[a], &node, &cw, &target), RIG_CO_OK);
        assert_int_equal(node, a + 1);
        assert_int_equal(cw, RIG_CIA402_CW_QUICK_STOP);
        assert_int_equal(target, targets[a]);
    }
    assert_int_equal(b.seen[AXES].id, RIG_CO_COB_SYNC);
    assert_int_equal(b.seen[AXES].len, 0);
}

/* The fatal path's function with STOP_POLLS, its return `rc`; the model's steps it took (a
 * poll that finds a wait unfinished is one). */
static unsigned stop_now_polls(int rc)
{
    unsigned steps = b.model.steps;
    b.seen_count = 0;
    assert_int_equal(stm32f4_can_socketcan_stop_now(&b.dev, &b.hal.master, STOP_POLLS), rc);
    return b.model.steps - steps;
}

static void a_fatal_error_quick_stops_every_drive_then_leaves_the_bus(void **state)
{
    (void)state;
    double target[AXES];
    (void)bring_up_and_move(target);
    /* Between ticks: what the master sent last is what each drive latched at the last SYNC. */
    int32_t held[AXES];
    for (int a = 0; a < AXES; a++) {
        held[a] = b.drive[a].target;
        assert_int_equal(b.hal.master.axis[a].target, held[a]);
    }
    unsigned used = stop_now_polls(0);
    printf("fatal path: %u frames in %u frame times\n", b.seen_count, used);
    expect_quick_stops_then_sync(held);
    for (int a = 0; a < AXES; a++) {
        /* Taken at that SYNC: each drive ramps down from its speed along 0x6085. */
        assert_int_equal(b.drive[a].state, RIG_CIA402_QUICK_STOP_ACTIVE);
        assert_true(b.drive[a].ramping);
        assert_true(b.drive[a].setpoint_velocity > 0.4 && b.drive[a].setpoint_velocity < 0.6);
    }
    /* Off the bus, and nothing more goes out. */
    assert_true(b.model.init);
    assert_false(b.dev.open);
    bxcan_model_step(&b.model);
    assert_int_equal(b.seen_count, AXES + 1);
    assert_int_equal(stm32f4_bxcan_send(&b.dev, &b.seen[0]), -ENETDOWN);
}

/* A fatal error before any drive was started (booting, being configured): no quick stop to
 * send, and no SYNC either, which would only make the drives act on what they hold. */
static void a_fatal_error_before_any_drive_started_sends_nothing(void **state)
{
    (void)state;
    assert_int_equal(open_bench(false), RIG_HAL_OK);
    for (int a = 0; a < AXES; a++) {
        assert_false(b.hal.master.axis[a].started);
    }
    (void)stop_now_polls(0);
    assert_int_equal(b.seen_count, 0);
    assert_true(b.model.init); /* off the bus all the same */
    assert_false(b.dev.open);
}

/* The fault strikes inside a tick, after write_command queued its frames, before the bus
 * carried them: three mailboxes pending (RPDOs with the new targets), the SYNC in the ring. */
static void a_fault_mid_cycle_aborts_the_cycle_and_stops_at_the_target_encoded_last(void **state)
{
    (void)state;
    double target[AXES];
    rig_hal h = bring_up_and_move(target);
    int32_t held[AXES], encoded[AXES];
    for (int a = 0; a < AXES; a++) {
        held[a] = b.drive[a].target;
        target[a] += RAMP_RAD_PER_TICK;
    }
    now_us += PERIOD_US;
    rig_hal_feedback fb;
    assert_int_equal(h.ops->read_feedback(h.context, &fb), RIG_HAL_OK);
    rig_hal_command cmd = {.mode = RIG_OUTPUT_POSITION};
    for (int a = 0; a < AXES; a++) {
        cmd.position[a] = rig_pos_from_rad(target[a]);
    }
    assert_int_equal(h.ops->write_command(h.context, &cmd), RIG_HAL_OK);
    assert_int_equal(b.model.regs.TSR & STM32F4_CAN_TSR_TME_ALL, 0); /* all three pending */
    assert_true(b.dev.tx_head != b.dev.tx_tail);                     /* the SYNC queued */
    for (int a = 0; a < AXES; a++) {
        encoded[a] = b.hal.master.axis[a].target;
        /* one period further along the ramp: 0.5 rad/s x 1 ms x 10000 counts/rad */
        assert_in_range(encoded[a] - held[a], 4, 6);
    }
    (void)stop_now_polls(0);
    printf("cut mid-cycle: quick stops %d, %d, %d counts beyond the latched targets\n",
           encoded[0] - held[0], encoded[1] - held[1], encoded[2] - held[2]);
    /* The pending RPDOs were aborted (none of their enable-operation words reached a drive),
     * the queued SYNC never left: only the quick stops, at the targets encoded last. */
    expect_quick_stops_then_sync(encoded);
    for (int a = 0; a < AXES; a++) {
        assert_int_equal(b.drive[a].state, RIG_CIA402_QUICK_STOP_ACTIVE);
    }
    assert_true(b.model.init);
}

/* A bus that never acknowledges (no other node): the mailboxes never empty. The budget ends
 * the wait, and the controller still leaves the bus. */
static void the_fatal_path_is_bounded_on_a_bus_that_never_acknowledges(void **state)
{
    (void)state;
    double target[AXES];
    (void)bring_up_and_move(target);
    b.model.no_ack = true;
    unsigned used = stop_now_polls(-ETIMEDOUT);
    printf("never acknowledged: %u polls (budget %u, close's wait %u)\n", used, STOP_POLLS,
           b.dev.config.wait_polls);
    /* The whole budget and close's entry into initialization (acknowledged at once), no more */
    assert_in_range(used, STOP_POLLS, STOP_POLLS + 2u);
    assert_int_equal(b.seen_count, 0);
    assert_true(b.model.init);
    for (int b2 = 0; b2 < 3; b2++) {
        assert_false(b.model.tx_pending[b2]); /* close aborted what was left */
    }
}

/* The controller stops answering (reads 0, as QEMU's stub does): no TMEx ever; open, the
 * fatal path gives up after its budget and close's bounded wait; never opened, it sends
 * nothing and waits for nothing of its own. */
static void the_fatal_path_is_bounded_without_a_controller(void **state)
{
    (void)state;
    double target[AXES];
    (void)bring_up_and_move(target);
    b.model.absent = true;
    assert_int_equal(stop_now_polls(-ETIMEDOUT), STOP_POLLS + b.dev.config.wait_polls);
    assert_false(b.dev.open);

    assert_int_equal(open_bench(true), RIG_HAL_ERR_IO);
    assert_int_equal(stop_now_polls(-ENETDOWN), b.dev.config.wait_polls); /* close's only */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(the_master_brings_up_three_drives_and_streams_through_bxcan),
        cmocka_unit_test(bus_off_stops_the_master_with_an_io_error),
        cmocka_unit_test(an_absent_controller_fails_open_with_no_device),
        cmocka_unit_test(a_fatal_error_quick_stops_every_drive_then_leaves_the_bus),
        cmocka_unit_test(a_fatal_error_before_any_drive_started_sends_nothing),
        cmocka_unit_test(a_fault_mid_cycle_aborts_the_cycle_and_stops_at_the_target_encoded_last),
        cmocka_unit_test(the_fatal_path_is_bounded_on_a_bus_that_never_acknowledges),
        cmocka_unit_test(the_fatal_path_is_bounded_without_a_controller),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
