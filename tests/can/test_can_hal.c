/* The rig_hal adapter of the CAN back-end over a fake socket: ENOBUFS is a retry next tick
 * (cyclic frames dropped and counted, requests kept and sent first), other send errors and
 * bus-off are HAL errors, lockstep waits for the answers and times out, the filters; the fatal
 * path (rig_can_hal_stop_now) writes the master's stop frames, in order, and nothing else. */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "fake_socketcan.h"
#include "rig_can_hal.h"
#include "rig_canopen.h"

static rig_can_hal hal;

/* Nodes 1..axes, 1000 counts/rad; sync_counter as 0x1019 (0: SYNC without a counter). */
static void open_hal_with(bool lockstep, uint16_t axes, uint8_t sync_counter)
{
    memset(&fake, 0, sizeof fake);
    rig_can_hal_config c;
    memset(&c, 0, sizeof c);
    rig_can_master_config_defaults(&c.master);
    c.master.axis_count = axes;
    c.master.period_us = 1000;
    c.master.sync_counter = sync_counter;
    for (uint16_t a = 0; a < axes; a++) {
        c.master.axis[a] = (rig_can_axis_config){.node_id = (uint8_t)(a + 1),
                                                 .quick_stop_decel = 10000u,
                                                 .counts_per_rad = 1000.0};
    }
    strcpy(c.ifname, "vcan0");
    c.lockstep = lockstep;
    c.lockstep_timeout_ms = 50;
    assert_int_equal(rig_can_hal_open(&hal, &c), RIG_HAL_OK);
}

static void open_hal(bool lockstep)
{
    open_hal_with(lockstep, 2, 0);
}

static int tick(rig_hal_feedback *fb)
{
    rig_hal h = rig_can_hal_as_hal(&hal);
    rig_hal_feedback local;
    fake.now_us += 1000;
    int rc = h.ops->read_feedback(h.context, fb ? fb : &local);
    if (rc != RIG_HAL_OK) {
        return rc;
    }
    rig_hal_command cmd = {.mode = RIG_OUTPUT_POSITION};
    return h.ops->write_command(h.context, &cmd);
}

static void opens_with_filters_and_error_frames(void **state)
{
    (void)state;
    open_hal(false);
    /* Every TPDO1 identifier (a node the master did not map is a collision), then the SDO
     * answer, heartbeat and EMCY per node. */
    assert_int_equal(fake.filters, 7);
    assert_true(fake.error_frames);
    rig_socketcan_filter f[16];
    unsigned n = rig_can_hal_master_filters(&hal.config.master, f, 16);
    assert_int_equal(n, 7);
    assert_int_equal(f[0].id, 0x180);
    assert_int_equal(f[0].mask, 0x780);
    assert_int_equal(f[1].id, 0x581);
    assert_int_equal(f[4].id, 0x582);
    assert_int_equal(f[6].id, 0x082);
    assert_int_equal(f[6].mask, 0x7FF);
    fake.open_error = -ENODEV;
    rig_can_hal_config c = hal.config;
    assert_int_equal(rig_can_hal_open(&hal, &c), RIG_HAL_ERR_IO);
    assert_int_equal(hal.last_io_error, -ENODEV);
}

static void enobufs_drops_cyclic_frames_and_retries_requests(void **state)
{
    (void)state;
    open_hal(false);
    /* Tick 1 sends NMT reset to both nodes, the master's heartbeat and the SYNC. Make the
     * second NMT fail. */
    fake.fail_from = 2;
    fake.fail_count = 1; /* the NMT of node 2; nothing after it is even tried */
    fake.fail_errno = ENOBUFS;
    assert_int_equal(tick(NULL), RIG_HAL_OK);
    assert_int_equal(fake.sent_count, 1);
    assert_int_equal(hal.stats.tx_busy_ticks, 1);
    assert_int_equal(hal.stats.tx_dropped, 1);   /* the SYNC */
    assert_int_equal(hal.retry_count, 2);        /* the NMT to node 2, the heartbeat */
    /* Next tick: the kept frames go out first, in order, then this tick's SYNC. */
    assert_int_equal(tick(NULL), RIG_HAL_OK);
    assert_int_equal(fake.sent_count, 4);
    assert_int_equal(fake.sent[1].id, 0x000);
    assert_int_equal(fake.sent[1].data[0], 0x82);
    assert_int_equal(fake.sent[1].data[1], 2);
    assert_int_equal(fake.sent[2].id, 0x77F);
    assert_int_equal(fake.sent[3].id, 0x080);
    assert_int_equal(hal.retry_count, 0);
    printf("ENOBUFS: %u busy tick, %u cyclic frame dropped, request retried next tick\n",
           hal.stats.tx_busy_ticks, hal.stats.tx_dropped);
}

static void other_send_errors_are_io_errors(void **state)
{
    (void)state;
    open_hal(false);
    fake.fail_from = 1;
    fake.fail_count = 1;
    fake.fail_errno = ENETDOWN;
    assert_int_equal(tick(NULL), RIG_HAL_ERR_IO);
    assert_int_equal(hal.last_io_error, -ENETDOWN);
    fake.rx_error = -EBADF;
    assert_int_equal(tick(NULL), RIG_HAL_ERR_IO);
}

static void bus_off_error_frame_is_an_io_error(void **state)
{
    (void)state;
    open_hal(false);
    fake.rx[fake.rx_count++] = (rig_can_frame){.id = RIG_CAN_ERR_BUS_OFF,
                                               .flags = RIG_CAN_FLAG_ERR};
    rig_hal_feedback fb;
    assert_int_equal(tick(&fb), RIG_HAL_ERR_IO);
    assert_int_equal(hal.master.fault, RIG_CAN_FAULT_BUS_OFF);
}

static void position_only(void **state)
{
    (void)state;
    open_hal(false);
    rig_hal h = rig_can_hal_as_hal(&hal);
    rig_hal_command cmd = {.mode = RIG_OUTPUT_VELOCITY};
    assert_int_equal(h.ops->write_command(h.context, &cmd), RIG_HAL_ERR_ARGUMENT);
}

static void lockstep_waits_then_times_out(void **state)
{
    (void)state;
    open_hal(true);
    rig_hal_feedback fb;
    tick(&fb); /* NMT resets out; now both boot-ups are due */
    uint64_t before = fake.waited_us;
    tick(&fb);
    printf("lockstep: waited %llu us for boot-ups that did not come (timeout 50 ms)\n",
           (unsigned long long)(fake.waited_us - before));
    assert_int_equal(fake.waited_us - before, 50000);
    assert_int_equal(hal.stats.lockstep_timeouts, 1);
    /* With the answers queued, no wait at all. */
    rig_can_frame boot1, boot2;
    rig_co_encode_heartbeat(&boot1, 1, 0);
    rig_co_encode_heartbeat(&boot2, 2, 0);
    fake.rx[fake.rx_count++] = boot1;
    fake.rx[fake.rx_count++] = boot2;
    before = fake.waited_us;
    tick(&fb);
    assert_int_equal(fake.waited_us - before, 0);
    assert_int_equal(hal.master.axis[0].phase, RIG_CAN_AXIS_CONFIGURE);
    assert_int_equal(hal.master.axis[1].phase, RIG_CAN_AXIS_CONFIGURE);
}

/* A master as a cycle may leave it: axis 0 and 2 started with targets sent, axis 1 not
 * started, the SYNC counter in use. */
static void started_axes(void)
{
    open_hal_with(false, 3, 240);
    const int32_t target[3] = {1234, 99, -5678};
    for (int a = 0; a < 3; a++) {
        rig_can_axis *ax = &hal.master.axis[a];
        ax->started = a != 1;
        ax->have_actual = true;
        ax->target = target[a];
        ax->controlword = RIG_CIA402_CW_ENABLE_OPERATION;
    }
    hal.master.sync_count = 17;
}

static void stop_now_sends_the_masters_stop_frames_in_order(void **state)
{
    (void)state;
    started_axes();
    /* What the master says the fatal path sends: the started axes' quick stops, the SYNC. */
    rig_can_frame want[RIG_MAX_JOINTS + 1];
    unsigned n = 0;
    for (int a = 0; a < (int)RIG_MAX_JOINTS; a++) {
        n += rig_can_master_stop_rpdo(&hal.master, a, &want[n]) ? 1u : 0u;
    }
    rig_can_master_next_sync(&hal.master, &want[n++]);
    assert_int_equal(n, 3); /* axis 1 never started: no RPDO of it */
    assert_int_equal(want[0].id, 0x201);
    assert_int_equal(want[1].id, 0x203);
    assert_int_equal(want[2].id, 0x080);
    assert_int_equal(want[2].data[0], 18); /* the next SYNC's counter */
    uint16_t cw;
    int32_t target;
    uint8_t node;
    assert_int_equal(rig_co_decode_rpdo(&want[1], &node, &cw, &target), RIG_CO_OK);
    assert_int_equal(cw, RIG_CIA402_CW_QUICK_STOP);
    assert_int_equal(target, -5678); /* where it was sent last: no step */

    errno = EDOM;
    assert_int_equal(rig_can_hal_stop_now(&hal), 0);
    assert_int_equal(errno, EDOM); /* a signal handler's caller finds errno as it was */
    assert_int_equal(fake.sent_count, n);
    assert_int_equal(fake.write_calls, n); /* the write without counters, nothing else */
    assert_int_equal(fake.send_calls, n);
    for (unsigned i = 0; i < n; i++) {
        assert_int_equal(fake.sent[i].id, want[i].id);
        assert_int_equal(fake.sent[i].len, want[i].len);
        assert_memory_equal(fake.sent[i].data, want[i].data, want[i].len);
    }
    /* Only read: the master still holds what it held. */
    assert_int_equal(hal.master.sync_count, 17);
    assert_int_equal(hal.master.axis[2].controlword, RIG_CIA402_CW_ENABLE_OPERATION);
    assert_int_equal(hal.can.tx_frames, 0);
}

/* Open, no axis started yet (booting, being configured): no quick stop, and no SYNC either,
 * which would only make the drives act on what they hold. */
static void stop_now_sends_no_sync_without_a_started_axis(void **state)
{
    (void)state;
    started_axes();
    for (int a = 0; a < 3; a++) {
        hal.master.axis[a].started = false;
    }
    assert_int_equal(rig_can_hal_stop_now(&hal), 0);
    assert_int_equal(fake.write_calls, 0);
    assert_int_equal(fake.sent_count, 0);
    /* One started axis again: its quick stop, then the SYNC. */
    hal.master.axis[2].started = true;
    assert_int_equal(rig_can_hal_stop_now(&hal), 0);
    assert_int_equal(fake.sent_count, 2);
    assert_int_equal(fake.sent[0].id, 0x203);
    assert_int_equal(fake.sent[1].id, 0x080);
}

static void stop_now_waits_out_a_full_queue_then_gives_up(void **state)
{
    (void)state;
    started_axes();
    /* The SYNC (the third write) meets a full queue three times: waited for, then sent. */
    fake.fail_from = 3;
    fake.fail_count = 3;
    fake.fail_errno = ENOBUFS;
    assert_int_equal(rig_can_hal_stop_now(&hal), 0);
    assert_int_equal(fake.write_calls, 6);
    assert_int_equal(fake.sent_count, 3);
    assert_int_equal(fake.sent[2].id, 0x080);
    /* A queue that stays full: RIG_CAN_HAL_STOP_WAIT_MS waits in all, then the error, and
     * nothing after the frame that could not go. */
    started_axes();
    fake.fail_from = 2;
    fake.fail_count = 1000;
    fake.fail_errno = EAGAIN;
    assert_int_equal(rig_can_hal_stop_now(&hal), -EAGAIN);
    assert_int_equal(fake.write_calls, 1 + 1 + RIG_CAN_HAL_STOP_WAIT_MS);
    assert_int_equal(fake.sent_count, 1);
    /* Another error: no wait, no more frames. */
    started_axes();
    fake.fail_from = 1;
    fake.fail_count = 1;
    fake.fail_errno = ENETDOWN;
    assert_int_equal(rig_can_hal_stop_now(&hal), -ENETDOWN);
    assert_int_equal(fake.write_calls, 1);
    assert_int_equal(fake.sent_count, 0);
}

static void stop_now_sends_nothing_without_an_open_hal(void **state)
{
    (void)state;
    started_axes();
    rig_can_hal_close(&hal);
    assert_int_equal(rig_can_hal_stop_now(&hal), -ENETDOWN);
    /* A failed open leaves no socket either. */
    fake.open_error = -ENODEV;
    rig_can_hal_config c = hal.config;
    assert_int_equal(rig_can_hal_open(&hal, &c), RIG_HAL_ERR_IO);
    assert_int_equal(rig_can_hal_stop_now(&hal), -ENETDOWN);
    assert_int_equal(fake.write_calls, 0);
    assert_int_equal(fake.sent_count, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(opens_with_filters_and_error_frames),
        cmocka_unit_test(enobufs_drops_cyclic_frames_and_retries_requests),
        cmocka_unit_test(other_send_errors_are_io_errors),
        cmocka_unit_test(bus_off_error_frame_is_an_io_error),
        cmocka_unit_test(position_only),
        cmocka_unit_test(lockstep_waits_then_times_out),
        cmocka_unit_test(stop_now_sends_the_masters_stop_frames_in_order),
        cmocka_unit_test(stop_now_sends_no_sync_without_a_started_axis),
        cmocka_unit_test(stop_now_waits_out_a_full_queue_then_gives_up),
        cmocka_unit_test(stop_now_sends_nothing_without_an_open_hal),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
