/* The CANopen master's HAL adapter (hal/socketcan/rig_can_hal.c) on bxCAN: linked with
 * stm32f4_can_socketcan.c in place of the Linux socket layer, as the image links it, over the
 * bxCAN register model, with three simulated CiA 402 drives (rig_can_drive) on the model's
 * bus. The bench plays the interrupts: after every frame time it calls stm32f4_bxcan_service. */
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(the_master_brings_up_three_drives_and_streams_through_bxcan),
        cmocka_unit_test(bus_off_stops_the_master_with_an_io_error),
        cmocka_unit_test(an_absent_controller_fails_open_with_no_device),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
