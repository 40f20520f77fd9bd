/* The CANopen master, fed frames and ticks: the start-up sequence byte for byte, the CiA 402
 * walk including fault and fault reset, streaming, every fault path with its reason and the
 * cycles it took, the safe command after a fault, malformed and unexpected frames. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "can_bus_fixture.h"
#include "rig_can_describe.h"
#include "rig_canopen.h"

static can_bus bus; /* large: off the stack */

/* ---- the start-up sequence against a hand-played drive ---- */

static rig_can_master m;
static rig_can_outbox out;
static uint64_t now;

/* The defaults for `axes` axes at 1 ms; the axes themselves are the caller's. */
static void config_for(rig_can_master_config *c, uint16_t axes)
{
    memset(c, 0, sizeof *c);
    rig_can_master_config_defaults(c);
    c->axis_count = axes;
    c->period_us = 1000;
}

/* Request k of axis a's start-up, which must exist. */
static rig_can_sdo_step plan_at(const rig_can_master *master, int a, int k)
{
    rig_can_sdo_step st;
    assert_int_equal(rig_can_master_plan_step(master, a, (uint8_t)k, &st), 0);
    return st;
}

/* One axis, node 5; its own heartbeat (and the drive's supervision of it) only where the
 * test is about it, so that the others count frames without it. */
static void master_one_axis_supervised(bool supervised)
{
    rig_can_master_config c;
    config_for(&c, 1);
    if (!supervised) {
        c.master_heartbeat_ms = 0;
    }
    c.axis[0].node_id = 5;
    c.axis[0].counts_per_rad = 1000.0;
    c.axis[0].quick_stop_decel = rig_can_quick_stop_decel(12.3456, 1000.0); /* 12345 */
    assert_int_equal(rig_can_master_init(&m, &c), 0);
    now = 0;
}

static void master_one_axis(void)
{
    master_one_axis_supervised(false);
}

static void tick(void)
{
    now += 1000;
    rig_can_master_begin_cycle(&m, now);
    out.count = 0;
    rig_can_master_end_cycle(&m, &out);
}

static void feed(uint32_t id, uint8_t len, const uint8_t *data)
{
    rig_can_frame f = {.id = id, .len = len};
    memcpy(f.data, data, len);
    rig_can_master_receive(&m, &f, now);
}

static void expect_frame(uint32_t i, uint32_t id, uint8_t len, const uint8_t *data)
{
    assert_true(out.count > i);
    assert_int_equal(out.frame[i].id, id);
    assert_int_equal(out.frame[i].len, len);
    if (len) {
        assert_memory_equal(out.frame[i].data, data, len);
    }
}

static void expect_sync_last(void)
{
    assert_true(out.count >= 1);
    assert_int_equal(out.frame[out.count - 1].id, 0x080);
    assert_int_equal(out.frame[out.count - 1].len, 0);
}

static void startup_sequence_byte_for_byte(void **state)
{
    (void)state;
    master_one_axis_supervised(true);
    tick(); /* NMT reset communication, the master's heartbeat (node 127, operational), SYNC */
    expect_frame(0, 0x000, 2, (const uint8_t[]){0x82, 5});
    expect_frame(1, 0x77F, 1, (const uint8_t[]){0x05});
    expect_sync_last();
    assert_int_equal(out.count, 3);
    tick(); /* nothing yet: waiting for the boot-up */
    assert_int_equal(out.count, 1);
    assert_true(rig_can_master_waiting(&m));
    feed(0x705, 1, (const uint8_t[]){0x00});

    /* The device name, 0x1008, a segmented upload: initiate (answered with the size, 9),
     * then segments with alternating toggles: 7 bytes, then 2 and the last-segment bit. */
    tick();
    expect_frame(0, 0x605, 8, (const uint8_t[]){0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0});
    feed(0x585, 8, (const uint8_t[]){0x41, 0x08, 0x10, 0x00, 9, 0, 0, 0});
    tick();
    expect_frame(0, 0x605, 8, (const uint8_t[]){0x60, 0, 0, 0, 0, 0, 0, 0});
    feed(0x585, 8, (const uint8_t[]){0x00, 'A', 'c', 'm', 'e', ' ', 'S', 'e'});
    tick();
    expect_frame(0, 0x605, 8, (const uint8_t[]){0x70, 0, 0, 0, 0, 0, 0, 0});
    feed(0x585, 8, (const uint8_t[]){0x1B, 'r', 'v', 0, 0, 0, 0, 0}); /* 5 unused, last */
    assert_string_equal(m.axis[0].name, "Acme Serv");

    /* The PDO mapping the CiA 301 way (COB-ID bit 31 set, count 0, entries, count, type 1,
     * COB-ID valid) for RPDO1 then TPDO1, then the mode, its read-back, the period, the
     * heartbeat, the drive's supervision of the master (abort connection, quick stop option,
     * consumer heartbeat), and the quick stop's ramp. A write is answered 0x60, the read of
     * 0x6061 with 8, that of 0x6085 with the ramp written. */
    static const uint8_t sdo[][8] = {
        {0x23, 0x00, 0x14, 0x01, 0x05, 0x02, 0x00, 0x80}, /* 0x1400:01 = 0x80000205 */
        {0x2F, 0x00, 0x16, 0x00, 0x00, 0, 0, 0},          /* 0x1600:00 = 0 */
        {0x23, 0x00, 0x16, 0x01, 0x10, 0x00, 0x40, 0x60}, /* 0x1600:01 = 0x60400010 */
        {0x23, 0x00, 0x16, 0x02, 0x20, 0x00, 0x7A, 0x60}, /* 0x1600:02 = 0x607A0020 */
        {0x2F, 0x00, 0x16, 0x00, 0x02, 0, 0, 0},          /* 0x1600:00 = 2 */
        {0x2F, 0x00, 0x14, 0x02, 0x01, 0, 0, 0},          /* 0x1400:02 = 1 */
        {0x23, 0x00, 0x14, 0x01, 0x05, 0x02, 0x00, 0x00}, /* 0x1400:01 = 0x205 */
        {0x23, 0x00, 0x18, 0x01, 0x85, 0x01, 0x00, 0x80}, /* 0x1800:01 = 0x80000185 */
        {0x2F, 0x00, 0x1A, 0x00, 0x00, 0, 0, 0},
        {0x23, 0x00, 0x1A, 0x01, 0x10, 0x00, 0x41, 0x60}, /* 0x1A00:01 = 0x60410010 */
        {0x23, 0x00, 0x1A, 0x02, 0x20, 0x00, 0x64, 0x60}, /* 0x1A00:02 = 0x60640020 */
        {0x2F, 0x00, 0x1A, 0x00, 0x02, 0, 0, 0},
        {0x2F, 0x00, 0x18, 0x02, 0x01, 0, 0, 0},
        {0x23, 0x00, 0x18, 0x01, 0x85, 0x01, 0x00, 0x00},
        {0x2F, 0x60, 0x60, 0x00, 0x08, 0, 0, 0},
        {0x40, 0x61, 0x60, 0x00, 0, 0, 0, 0},
        {0x2F, 0xC2, 0x60, 0x01, 0x01, 0, 0, 0},
        {0x2F, 0xC2, 0x60, 0x02, 0xFD, 0, 0, 0},
        {0x2B, 0x17, 0x10, 0x00, 100, 0, 0, 0},
        {0x2B, 0x07, 0x60, 0x00, 0x03, 0, 0, 0},          /* 0x6007 = 3: quick stop */
        {0x2B, 0x5A, 0x60, 0x00, 0x02, 0, 0, 0},          /* 0x605A = 2 */
        {0x23, 0x16, 0x10, 0x01, 0x5E, 0x01, 0x7F, 0x00}, /* 0x1016:01: node 127, 350 ms */
        {0x23, 0x85, 0x60, 0x00, 0x39, 0x30, 0x00, 0x00}, /* 0x6085 = 12345 counts/s^2 */
        {0x40, 0x85, 0x60, 0x00, 0, 0, 0, 0},             /* and read back */
    };
    for (size_t i = 0; i < sizeof sdo / sizeof sdo[0]; i++) {
        tick();
        assert_int_equal(m.axis[0].phase, RIG_CAN_AXIS_CONFIGURE);
        expect_frame(0, 0x605, 8, sdo[i]);
        expect_sync_last();
        assert_int_equal(out.count, 2);
        assert_true(rig_can_master_waiting(&m));
        bool read = sdo[i][0] == 0x40;
        uint8_t answer[8] = {read ? 0x4F : 0x60, sdo[i][1], sdo[i][2], sdo[i][3], read ? 8 : 0};
        if (read && sdo[i][1] == 0x85) { /* 0x6085: the 12345 written, four bytes */
            const uint8_t ramp[8] = {0x43, 0x85, 0x60, 0x00, 0x39, 0x30, 0x00, 0x00};
            memcpy(answer, ramp, sizeof answer);
        }
        feed(0x585, 8, answer);
        assert_false(rig_can_master_waiting(&m));
    }
    tick(); /* NMT start */
    expect_frame(0, 0x000, 2, (const uint8_t[]){0x01, 5});
    expect_sync_last();
    assert_int_equal(m.axis[0].phase, RIG_CAN_AXIS_ENABLE);
    feed(0x705, 1, (const uint8_t[]){0x05});

    /* The walk: switch on disabled -> shutdown, ready -> switch on, switched on -> enable;
     * the target is the actual position (1234 counts) throughout. */
    struct {
        uint16_t sw;
        uint16_t cw;
    } walk[] = {{0x0250, 0x0006}, {0x0231, 0x0007}, {0x0233, 0x000F}};
    for (size_t i = 0; i < sizeof walk / sizeof walk[0]; i++) {
        uint8_t tpdo[6] = {(uint8_t)walk[i].sw, (uint8_t)(walk[i].sw >> 8), 0xD2, 0x04, 0, 0};
        feed(0x185, 6, tpdo);
        tick();
        uint8_t rpdo[6] = {(uint8_t)walk[i].cw, 0, 0xD2, 0x04, 0, 0};
        expect_frame(0, 0x205, 6, rpdo);
        expect_sync_last();
        assert_false(rig_can_master_ready(&m));
    }
    /* Operation enabled without "target followed" is not yet streaming. */
    feed(0x185, 6, (const uint8_t[]){0x37, 0x02, 0xD2, 0x04, 0, 0});
    tick();
    assert_int_equal(m.axis[0].phase, RIG_CAN_AXIS_ENABLE);
    feed(0x185, 6, (const uint8_t[]){0x37, 0x12, 0xD2, 0x04, 0, 0});
    now += 1000;
    rig_can_master_begin_cycle(&m, now);
    assert_true(rig_can_master_ready(&m));
    rig_pos cmd[1] = {rig_pos_from_rad(1.5)};
    rig_can_master_set_command(&m, cmd);
    out.count = 0;
    rig_can_master_end_cycle(&m, &out);
    expect_frame(0, 0x205, 6, (const uint8_t[]){0x0F, 0x00, 0xDC, 0x05, 0, 0}); /* 1500 */
    printf("start-up of one axis: %u cycles, %u SYNCs (one per cycle)\n", m.cycle,
           m.stats.syncs);
    assert_int_equal(m.stats.syncs, m.cycle);
    assert_int_equal(m.stats.malformed + m.stats.unexpected, 0);
}

/* Plays a drive that answers every start-up request as asked (a write acknowledged, a read
 * with the value the master wants) until the master asks for index:subindex. */
static void answer_requests_until(uint16_t index, uint8_t subindex)
{
    for (int k = 0; k < 64; k++) {
        tick();
        assert_int_equal(out.frame[0].id, 0x605);
        const uint8_t *q = out.frame[0].data;
        if (rig_co_get_u16(&q[1]) == index && q[3] == subindex) {
            return;
        }
        uint8_t answer[8] = {0x60, q[1], q[2], q[3]};
        if (q[0] == 0x40) {
            answer[0] = 0x43;
            rig_co_put_u32(&answer[4], m.axis[0].current.value);
        }
        feed(0x585, 8, answer);
    }
    fail_msg("the master never asked for 0x%04x:%02x", index, subindex);
}

/* The start-up plan is built again from the configuration for each request (not stored): each
 * request the master sends is rig_can_master_plan_step's, in order, and there is none past
 * the last. */
static void start_up_requests_are_the_rebuilt_plan(void **state)
{
    (void)state;
    master_one_axis_supervised(true);
    uint8_t length = m.axis[0].plan_length;
    assert_true(length > 20 && length <= RIG_CAN_SDO_STEPS_MAX);
    rig_can_sdo_step past;
    assert_int_equal(rig_can_master_plan_step(&m, 0, length, &past), -1);
    assert_int_equal(past.index, 0);
    tick(); /* NMT reset communication, the master's heartbeat, SYNC */
    feed(0x705, 1, (const uint8_t[]){0x00}); /* boot-up */
    for (int k = 0; k < length; k++) {
        rig_can_sdo_step st = plan_at(&m, 0, k);
        tick();
        assert_int_equal(m.axis[0].step, k);
        const uint8_t *q = out.frame[0].data;
        assert_int_equal(out.frame[0].id, 0x605);
        assert_int_equal(rig_co_get_u16(&q[1]), st.index);
        assert_int_equal(q[3], st.subindex);
        uint8_t answer[8] = {0x60, q[1], q[2], q[3]};
        if (st.text) {
            answer[0] = 0x80; /* no name: the object is optional */
            rig_co_put_u32(&answer[4], 0x06020000u);
        } else if (st.check) {
            answer[0] = 0x43;
            rig_co_put_u32(&answer[4], st.value);
        } else {
            uint32_t bytes = st.size == 4 ? 0xFFFFFFFFu : (1u << 8 * st.size) - 1u;
            assert_int_equal(rig_co_get_u32(&q[4]) & bytes, st.value);
        }
        feed(0x585, 8, answer);
    }
    assert_int_equal(m.axis[0].phase, RIG_CAN_AXIS_START);
    assert_int_equal(m.fault, RIG_CAN_FAULT_NONE);
}

static void sdo_abort_is_a_fault_with_its_code(void **state)
{
    (void)state;
    master_one_axis();
    tick();
    feed(0x705, 1, (const uint8_t[]){0x00});
    answer_requests_until(0x6060, 0);
    feed(0x585, 8, (const uint8_t[]){0x80, 0x60, 0x60, 0x00, 0x30, 0x00, 0x09, 0x06});
    tick();
    assert_int_equal(m.fault, RIG_CAN_FAULT_SDO_ABORT);
    assert_int_equal(m.fault_detail, 0x06090030u);
    assert_int_equal(m.fault_axis, 0);
    const rig_can_sdo_step *st = rig_can_master_failed_step(&m, 0);
    assert_non_null(st);
    assert_int_equal(st->index, 0x6060);
    assert_int_equal(st->value, 8);
    char why[160];
    rig_can_describe_fault(&m, why, sizeof why);
    assert_string_equal(why, "node 5 (joint 1): sdo abort 0x06090030 on writing 0x00000008 "
                             "to 0x6060:00");
}

/* The read just answered was refused: a configuration mismatch naming index:subindex
 * (detail), the value wanted and the value found; and nothing moves: no NMT start, no RPDO. */
static void expect_mismatch_and_nothing_moves(uint32_t detail, uint32_t wanted, uint32_t found)
{
    assert_int_equal(m.fault, RIG_CAN_FAULT_CONFIG_MISMATCH);
    assert_int_equal(m.fault_detail, detail);
    const rig_can_sdo_step *st = rig_can_master_failed_step(&m, 0);
    assert_non_null(st);
    assert_int_equal(st->value, wanted);
    assert_int_equal(m.axis[0].found, found);
    tick();
    assert_int_equal(out.count, 1);
    expect_sync_last();
}

static void wrong_mode_display_is_a_mismatch_naming_the_object(void **state)
{
    (void)state;
    master_one_axis();
    tick();
    feed(0x705, 1, (const uint8_t[]){0x00});
    answer_requests_until(0x6061, 0);
    feed(0x585, 8, (const uint8_t[]){0x4F, 0x61, 0x60, 0x00, 0x01, 0, 0, 0}); /* profile pos. */
    expect_mismatch_and_nothing_moves(0x606100u, 8, 1);
}

/* A drive that takes the quick stop's ramp but keeps another (clamped to its own range, say):
 * its quick stop would not be the joint's limit, so the read-back refuses it, naming 0x6085. */
static void a_quick_stop_ramp_read_back_other_is_a_mismatch(void **state)
{
    (void)state;
    master_one_axis();
    tick();
    feed(0x705, 1, (const uint8_t[]){0x00});
    answer_requests_until(0x6085, 0); /* the write */
    feed(0x585, 8, (const uint8_t[]){0x60, 0x85, 0x60, 0x00, 0, 0, 0, 0});
    tick();
    const uint8_t *q = out.frame[0].data;
    assert_int_equal(out.frame[0].id, 0x605);
    assert_int_equal(q[0], 0x40); /* then its upload */
    assert_int_equal(rig_co_get_u16(&q[1]), 0x6085);
    feed(0x585, 8, (const uint8_t[]){0x43, 0x85, 0x60, 0x00, 0x10, 0x27, 0x00, 0x00}); /* 10000 */
    expect_mismatch_and_nothing_moves(0x608500u, 12345, 10000);
}

static void sdo_timeout_and_boot_timeout(void **state)
{
    (void)state;
    master_one_axis();
    uint32_t c;
    for (c = 0; c < 5000 && m.fault == RIG_CAN_FAULT_NONE; c++) {
        tick();
    }
    printf("boot-up timeout after %u cycles (limit %u ms)\n", c, m.config.boot_timeout_ms);
    assert_int_equal(m.fault, RIG_CAN_FAULT_BOOT_TIMEOUT);
    assert_in_range(c, m.config.boot_timeout_ms, m.config.boot_timeout_ms + 2);

    master_one_axis();
    tick();
    feed(0x705, 1, (const uint8_t[]){0x00});
    for (c = 0; c < 5000 && m.fault == RIG_CAN_FAULT_NONE; c++) {
        tick();
    }
    printf("sdo timeout after %u cycles (limit %u ms)\n", c, m.config.sdo_timeout_ms);
    assert_int_equal(m.fault, RIG_CAN_FAULT_SDO_TIMEOUT);
    assert_int_equal(m.fault_detail, 0x100800u);
    assert_in_range(c, m.config.sdo_timeout_ms, m.config.sdo_timeout_ms + 2);
    char why[160];
    rig_can_describe_fault(&m, why, sizeof why);
    assert_string_equal(why, "node 5 (joint 1): sdo timeout: no answer to reading 0x1008:00 in "
                             "500 ms");
    /* CiA 301: the client aborts the transfer it gave up on (in the tick that saw the
     * timeout), once. */
    expect_frame(0, 0x605, 8, (const uint8_t[]){0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x04, 0x05});
    tick();
    assert_int_equal(out.count, 1);
}

/* A drive that resets while it is being configured (its objects back at their defaults) is
 * configured again from the first request: the answer to the request under way never comes,
 * and the requests before it must be made again. */
static void a_drive_that_reboots_while_configured_is_configured_again(void **state)
{
    (void)state;
    master_one_axis();
    tick();
    feed(0x705, 1, (const uint8_t[]){0x00});
    answer_requests_until(RIG_CO_OBJ_RPDO1_MAP, 2); /* mid-way through RPDO1's mapping */
    uint8_t mid = m.axis[0].step;
    assert_true(mid > 3);
    feed(0x705, 1, (const uint8_t[]){0x00}); /* a boot-up again, its answer never sent */
    assert_int_equal(m.axis[0].phase, RIG_CAN_AXIS_CONFIGURE);
    assert_int_equal(m.axis[0].step, 0);
    tick();
    expect_frame(0, 0x605, 8, (const uint8_t[]){0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}); /* 0x1008 */
    feed(0x585, 8, (const uint8_t[]){0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x02, 0x06});
    answer_requests_until(RIG_CO_OBJ_RPDO1_COMM, 1); /* the mapping's first request, again */
    assert_int_equal(m.fault, RIG_CAN_FAULT_NONE);
    assert_true(m.axis[0].step < mid);
}

/* 0x1008 is optional: a drive that aborts its upload has no name, and starts all the same;
 * one whose segment carries the wrong toggle gets no answer counted. */
static void a_drive_without_a_name_starts_all_the_same(void **state)
{
    (void)state;
    master_one_axis();
    tick();
    feed(0x705, 1, (const uint8_t[]){0x00});
    tick();
    expect_frame(0, 0x605, 8, (const uint8_t[]){0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0});
    feed(0x585, 8, (const uint8_t[]){0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x02, 0x06});
    assert_int_equal(m.fault, RIG_CAN_FAULT_NONE);
    assert_string_equal(m.axis[0].name, "");
    tick();
    assert_int_equal(rig_co_get_u16(&out.frame[0].data[1]), plan_at(&m, 0, 1).index);

    master_one_axis();
    tick();
    feed(0x705, 1, (const uint8_t[]){0x00});
    tick();
    feed(0x585, 8, (const uint8_t[]){0x41, 0x08, 0x10, 0x00, 9, 0, 0, 0});
    tick();
    uint32_t unexpected = m.stats.unexpected;
    feed(0x585, 8, (const uint8_t[]){0x10, 'A', 'c', 'm', 'e', ' ', 'S', 'e'}); /* toggle 1 */
    assert_int_equal(m.stats.unexpected, unexpected + 1);
    assert_true(rig_can_master_waiting(&m));
}

static void rejects_unusable_configurations(void **state)
{
    (void)state;
    rig_can_master_config c;
    config_for(&c, 2);
    c.axis[0] = (rig_can_axis_config){.node_id = 1, .quick_stop_decel = 1000u,
                                      .counts_per_rad = 100.0};
    c.axis[1] = (rig_can_axis_config){.node_id = 2, .quick_stop_decel = 1000u,
                                      .counts_per_rad = 100.0};
    assert_int_equal(rig_can_master_init(&m, &c), 0);
    /* No ramp for the drive's quick stop: refused. An acceleration limit that gives none (none,
     * negative, not a number, infinite) gives 0; a tiny one is a ramp still. */
    c.axis[1].quick_stop_decel = 0u;
    assert_int_equal(rig_can_master_config_check(&c), RIG_CAN_ERR_CONFIG);
    assert_int_equal(rig_can_master_init(&m, &c), RIG_CAN_ERR_CONFIG);
    const double no_ramp[] = {0.0, -1.0, NAN, INFINITY, -INFINITY};
    for (size_t k = 0; k < sizeof no_ramp / sizeof no_ramp[0]; k++) {
        assert_int_equal(rig_can_quick_stop_decel(no_ramp[k], 100.0), 0u);
    }
    assert_int_equal(rig_can_quick_stop_decel(1e-300, 100.0), 1u);
    assert_int_equal(rig_can_quick_stop_decel(1e300, 1e300), UINT32_MAX); /* the product: inf */
    c.axis[1].quick_stop_decel = 1000u;
    c.axis[1].node_id = 1;
    assert_int_equal(rig_can_master_init(&m, &c), RIG_CAN_ERR_CONFIG);
    c.axis[1].node_id = 128;
    assert_int_equal(rig_can_master_init(&m, &c), RIG_CAN_ERR_CONFIG);
    c.axis[1].node_id = 2;
    c.axis[1].counts_per_rad = 0.0;
    assert_int_equal(rig_can_master_init(&m, &c), RIG_CAN_ERR_CONFIG);
    c.axis[1].counts_per_rad = 100.0;
    c.period_us = 300; /* neither 1..255 us nor whole ms */
    assert_int_equal(rig_can_master_init(&m, &c), RIG_CAN_ERR_CONFIG);
    c.period_us = 250;
    assert_int_equal(rig_can_master_init(&m, &c), 0);
    c.master_node_id = 2; /* the master's heartbeat on a drive's identifier */
    assert_int_equal(rig_can_master_init(&m, &c), RIG_CAN_ERR_CONFIG);
    c.master_node_id = 127;
    c.drive_consumer_timeout_ms = c.master_heartbeat_ms; /* would fault on every jitter */
    assert_int_equal(rig_can_master_init(&m, &c), RIG_CAN_ERR_CONFIG);
    c.master_heartbeat_ms = 0; /* no supervision: nothing else matters */
    assert_int_equal(rig_can_master_init(&m, &c), 0);
    c.axis_count = 0;
    assert_int_equal(rig_can_master_init(&m, &c), RIG_CAN_ERR_CONFIG);
}

/* The exact count of position p (2^-32 rad steps) at cpr counts/rad, rounded half away from
 * zero: cpr is a double, m 2^e with a 53-bit m, so p cpr / 2^32 = p m 2^(e - 32) exactly, an
 * 89-bit product in __int128. */
static int64_t exact_counts(rig_pos p, double cpr)
{
    int e;
    double fraction = frexp(cpr, &e); /* cpr = fraction 2^e, 0.5 <= |fraction| < 1 */
    __int128 mantissa = (__int128)(int64_t)ldexp(fraction, 53), product = (__int128)p * mantissa;
    int shift = 53 - e + 32; /* value = product / 2^shift */
    bool negative = product < 0;
    unsigned __int128 magnitude = negative ? (unsigned __int128)(-product) : (unsigned __int128)product;
    unsigned __int128 whole = magnitude >> shift, rest = magnitude - (whole << shift);
    if (rest >= ((unsigned __int128)1 << (shift - 1))) whole++;
    return negative ? -(int64_t)whole : (int64_t)whole;
}

/* The master's fixed-point conversions (rig_can_pos_to_counts, rig_can_counts_to_pos), at
 * exact ties and the ends of the ranges, then over many positions: to counts against the
 * exact count (__int128, ties included), back to positions against x87 long double (64-bit
 * mantissa, so within the stated band of a tie the reference cannot tell, and the case is
 * skipped). */
static void converts_fixed_point_to_counts(void **state)
{
    (void)state;
    rig_can_scale to_counts, to_pos;
    /* 4096 counts/rad: a count is 2^20 steps of 2^-32 rad, so halves are exact ties. */
    assert_int_equal(rig_can_scale_init(&to_counts, 4096.0), 0);
    to_counts.shift += 32;
    rig_can_scale_invert(&to_pos, &to_counts);
    assert_int_equal(rig_can_pos_to_counts(&to_counts, 5 << 19), 3);   /* 2.5: away from 0 */
    assert_int_equal(rig_can_pos_to_counts(&to_counts, -(5 << 19)), -3);
    assert_int_equal(rig_can_pos_to_counts(&to_counts, (5 << 19) - 1), 2);
    assert_int_equal(rig_can_pos_to_counts(&to_counts, INT64_MAX), INT32_MAX);
    assert_int_equal(rig_can_pos_to_counts(&to_counts, INT64_MIN), INT32_MIN);
    assert_int_equal(rig_can_pos_to_counts(&to_counts, 0), 0);
    assert_true(rig_can_counts_to_pos(&to_pos, 1234) == (rig_pos)1234 << 20);
    assert_true(rig_can_counts_to_pos(&to_pos, INT32_MIN) == -((rig_pos)1 << 51));
    /* A scale too large for the position range saturates at RIG_POS_MAX. */
    assert_int_equal(rig_can_scale_init(&to_pos, 1e-6), 0);
    to_pos.shift += 32;
    rig_can_scale_invert(&to_pos, &to_pos);
    assert_true(rig_can_counts_to_pos(&to_pos, -1000000) == RIG_POS_MIN);
    /* Negative scales turn the sign. */
    assert_int_equal(rig_can_scale_init(&to_counts, -10000.0), 0);
    to_counts.shift += 32;
    assert_int_equal(rig_can_pos_to_counts(&to_counts, rig_pos_from_rad(0.5)), -5000);
    rig_can_scale_invert(&to_pos, &to_counts);
    assert_true(rig_can_counts_to_pos(&to_pos, -5000) == rig_pos_from_rad(0.5));
    assert_int_equal(rig_can_scale_init(&to_pos, 0.0), -1);
    assert_int_equal(rig_can_scale_init(&to_pos, NAN), -1);

    static const double scales[] = {10000.0, 16688338.0, 166886.0537, -2607.594587, 0.75};
    uint64_t lcg = 12345;
    unsigned checked = 0, near_tie = 0;
    for (unsigned k = 0; k < sizeof scales / sizeof scales[0]; k++) {
        double cpr = scales[k];
        assert_int_equal(rig_can_scale_init(&to_counts, cpr), 0);
        to_counts.shift += 32;
        rig_can_scale_invert(&to_pos, &to_counts);
        for (int i = 0; i < 20000; i++) {
            lcg = lcg * 6364136223846793005u + 1442695040888963407u;
            rig_pos p = (int64_t)(lcg >> 28) - ((int64_t)1 << 35); /* +/-8 rad */
            if (i % 1000 == 0) {
                /* a position just off a half count, and one on it where p can be */
                p = rig_pos_from_rad((floor(8.0 * (double)i / 20000.0 * fabs(cpr)) + 0.5) / cpr);
            }
            int64_t exact = exact_counts(p, cpr);
            int32_t expected = exact > INT32_MAX ? INT32_MAX
                             : exact < INT32_MIN ? INT32_MIN : (int32_t)exact;
            assert_int_equal(rig_can_pos_to_counts(&to_counts, p), expected);
            checked++;
            int32_t c = (int32_t)(lcg >> 40) - (1 << 23);
            long double back = (long double)c * 4294967296.0L / cpr;
            /* the inverse's rounding and the reference's: |back| 2^-64 steps each */
            long double band = fabsl(back) * 0x1p-61L + 1e-9L;
            if (fabsl(fabsl(back - truncl(back)) - 0.5L) > band) {
                assert_true(rig_can_counts_to_pos(&to_pos, c) == (rig_pos)llroundl(back));
                checked++;
            } else {
                near_tie++;
            }
        }
    }
    printf("fixed-point conversions: %u checked (to counts exactly, back against long double), "
           "%u near a tie skipped\n",
           checked, near_tie);
    assert_true(checked > 190000u);
}

static void converts_radians_to_counts(void **state)
{
    (void)state;
    assert_int_equal(rig_can_rad_to_counts(1.00005, 10000.0, 0), 10001);
    assert_int_equal(rig_can_rad_to_counts(-1.00005, 10000.0, 0), -10001);
    assert_int_equal(rig_can_rad_to_counts(1e12, 10000.0, 0), INT32_MAX);
    assert_int_equal(rig_can_rad_to_counts(-1e12, 10000.0, 0), INT32_MIN);
    assert_int_equal(rig_can_rad_to_counts(NAN, 10000.0, 77), 77);
    assert_true(fabs((rig_can_counts_to_rad(-5000, 10000.0)) - (-0.5)) <= 1e-15);
    uint8_t v;
    int8_t i;
    assert_int_equal(rig_can_interpolation_period(1000, &v, &i), 0);
    assert_int_equal(v, 1);
    assert_int_equal(i, -3);
    assert_int_equal(rig_can_interpolation_period(250, &v, &i), 0);
    assert_int_equal(v, 250);
    assert_int_equal(i, -6);
    assert_int_equal(rig_can_interpolation_period(256000, &v, &i), -1);
}

/* ---- with simulated drives ---- */

static const double zero3[3] = {0.0, 0.1, 0.2};

static void three_drives_come_up_and_stream(void **state)
{
    (void)state;
    bus_init(&bus, 3, NULL);
    uint32_t cycles = bus_bring_up(&bus, 100);
    /* Reset, boot-up, the name (3 requests: "rig-drive-sim" in 2 segments), 22 SDO requests
     * (14 of them the PDO mapping), NMT start, the walk. */
    printf("three drives operational after %u cycles\n", cycles);
    assert_in_range(cycles, 30, 33);
    for (int a = 0; a < 3; a++) {
        assert_string_equal(bus.master.axis[a].name, RIG_CAN_DRIVE_NAME);
    }
    rig_hal_feedback fb;
    for (int k = 0; k < 200; k++) {
        double cmd[3];
        for (int a = 0; a < 3; a++) {
            cmd[a] = zero3[a] + 0.001 * k;
        }
        assert_int_equal(bus_cycle(&bus, cmd, &fb), 0);
        assert_int_equal(fb.fresh_mask, 0x7);
        assert_false(rig_can_master_waiting(&bus.master));
    }
    for (int a = 0; a < 3; a++) {
        /* A type-1 loop lags a 1 rad/s ramp by v / Kp = 1/23 rad in steady state. */
        double lag = zero3[a] + 0.199 - rig_pos_to_rad(fb.position[a]);
        printf("axis %d: %.4f rad, %.4f rad behind the ramp (v/Kp = %.4f)\n", a,
               rig_pos_to_rad(fb.position[a]), lag, 1.0 / 23.0);
        assert_true(fabs(lag - 1.0 / 23.0) < 0.002);
        assert_int_equal(bus.master.axis[a].missed, 0);
    }
    assert_int_equal(bus.master.stats.malformed, 0);
    assert_int_equal(bus.master.stats.syncs, bus.master.cycle);
}

static void drive_booting_in_fault_is_reset_with_an_edge(void **state)
{
    (void)state;
    bus_init(&bus, 1, NULL);
    bus.drive[0].config.boot_in_fault = true;
    uint32_t cycles = bus_bring_up(&bus, 100);
    printf("fault reset at start-up: operational after %u cycles, %u reset edge(s)\n", cycles,
           bus.master.axis[0].fault_resets);
    assert_int_equal(bus.master.axis[0].fault_resets, 1);
    assert_int_equal(bus.drive[0].error_code, 0);
}

static void drive_that_stays_in_fault_fails_start_up(void **state)
{
    (void)state;
    bus_init(&bus, 1, NULL);
    /* A fault that comes back at once after every reset. */
    rig_can_drive_faults f = {.fault_after = 1};
    bus.drive[0].faults = f;
    bus.drive[0].faults.fault_code = 0x3210;
    bus.drive[0].config.boot_in_fault = true;
    rig_can_drive *d = &bus.drive[0];
    rig_can_outbox o = {0};
    rig_can_drive_power_on(d, 0, &o);
    for (int c = 0; c < 200 && bus.master.fault == RIG_CAN_FAULT_NONE; c++) {
        bus_cycle(&bus, NULL, NULL);
        if (d->state == RIG_CIA402_SWITCH_ON_DISABLED) {
            d->state = RIG_CIA402_FAULT; /* the fault persists */
        }
    }
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_DRIVE_FAULT);
    assert_int_equal(bus.master.axis[0].fault_resets, bus.master.config.fault_reset_attempts);
}

static void enable_timeout_when_drive_ignores_controlword(void **state)
{
    (void)state;
    bus_init(&bus, 1, NULL);
    rig_can_outbox o = {0};
    rig_can_drive_power_on(&bus.drive[0], 0, &o);
    uint32_t c;
    for (c = 0; c < 5000 && bus.master.fault == RIG_CAN_FAULT_NONE; c++) {
        bus_cycle(&bus, NULL, NULL);
        bus.drive[0].state = RIG_CIA402_SWITCH_ON_DISABLED; /* stuck */
    }
    printf("enable timeout after %u cycles\n", c);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_ENABLE_TIMEOUT);
    assert_int_equal(bus.master.fault_detail & 0x6F, 0x40);
}

/* Runs a streaming axis until a fault; returns the cycles from the start of streaming. */
static uint32_t stream_until_fault(uint32_t max)
{
    double cmd[3] = {0.0, 0.1, 0.2};
    uint32_t c;
    for (c = 1; c <= max; c++) {
        bus_cycle(&bus, cmd, NULL);
        if (bus.master.fault != RIG_CAN_FAULT_NONE) {
            return c;
        }
    }
    return c;
}

/* After a master fault every started axis is sent quick stop, its target where it was sent
 * before (never a step), whatever the command. */
static void assert_safe_command(void)
{
    rig_hal_feedback fb;
    bus_cycle(&bus, (const double[]){1.0, 1.0, 1.0}, &fb);
    for (int a = 0; a < bus.axes; a++) {
        uint16_t cw;
        int32_t target;
        assert_true(bus_last_rpdo(&bus, a, &cw, &target));
        assert_int_equal(cw, RIG_CIA402_CW_QUICK_STOP);
        assert_int_equal(target, bus.target_before_write[a]);
    }
}

static void check_fault(const char *what, rig_can_fault_reason reason, int axis, uint32_t cycles,
                        uint32_t lo, uint32_t hi)
{
    printf("%-28s -> %-20s axis %d after %u cycles (allowed %u..%u)\n", what,
           rig_can_fault_name(bus.master.fault), bus.master.fault_axis, cycles, lo, hi);
    assert_int_equal(bus.master.fault, reason);
    assert_int_equal(bus.master.fault_axis, axis);
    assert_in_range(cycles, lo, hi);
    assert_safe_command();
}

static void silent_axis_faults_after_silent_cycles(void **state)
{
    (void)state;
    bus_init(&bus, 3, NULL);
    bus_bring_up(&bus, 100);
    bus.cut[1] = true;
    rig_hal_feedback fb;
    bus_cycle(&bus, zero3, &fb); /* the answers to the last SYNC before the cut are in */
    bus_cycle(&bus, zero3, &fb);
    assert_int_equal(fb.fresh_mask, 0x5); /* stale at once, fault later */
    uint32_t c = 1 + stream_until_fault(100);
    uint32_t n = bus.master.config.silent_cycles;
    check_fault("axis 1 silent", RIG_CAN_FAULT_SILENT, 1, c, n, n + 1);
    assert_int_equal(rig_can_master_feedback(&bus.master, &fb), RIG_HAL_ERR_DRIVE);
    assert_int_equal(fb.drive_fault_mask, 0x2);
    assert_int_equal(fb.drive_fault_code[1] >> 16, RIG_CAN_FAULT_SILENT);
}

static void heartbeat_lost(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.mute_heartbeat_after = 30};
    bus_init_one_faulty(&bus, 3, 2, &f);
    bus_bring_up(&bus, 100);
    uint32_t c = stream_until_fault(2000);
    /* Muted at the drive's 30th SYNC; the timeout counts from the last heartbeat. */
    check_fault("heartbeat muted", RIG_CAN_FAULT_HEARTBEAT_LOST, 2, c, 1,
                30 + bus.master.config.heartbeat_timeout_ms + 1);
}

static void emcy_fault_with_code(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.fault_after = 50, .fault_code = 0x2310};
    bus_init_one_faulty(&bus, 3, 0, &f);
    uint32_t up = bus_bring_up(&bus, 100);
    uint32_t at = bus.drive[0].stats.syncs;
    uint32_t c = stream_until_fault(200);
    check_fault("EMCY 0x2310", RIG_CAN_FAULT_EMCY, 0, c + at, 50, 51);
    assert_int_equal(bus.master.fault_detail, 0x2310);
    rig_hal_feedback fb;
    rig_can_master_feedback(&bus.master, &fb);
    assert_int_equal(fb.drive_fault_code[0], (uint32_t)RIG_CAN_FAULT_EMCY << 16 | 0x2310);
    (void)up;
}

static void emcy_warning_is_counted_not_a_fault(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.warning_after = 40, .warning_code = 0x4210};
    bus_init_one_faulty(&bus, 3, 2, &f);
    bus_bring_up(&bus, 100);
    uint32_t c = stream_until_fault(200);
    printf("EMCY 0x4210 without the error bit: %u warning(s), last 0x%04x, fault %s after %u "
           "cycles\n", bus.master.axis[2].emcy_warnings, bus.master.axis[2].last_warning,
           rig_can_fault_name(bus.master.fault), c - 1);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_NONE);
    assert_int_equal(bus.master.axis[2].emcy_warnings, 1);
    assert_int_equal(bus.master.axis[2].last_warning, 0x4210);
    assert_true(rig_can_master_ready(&bus.master));
}

static void emcy_error_with_the_drive_enabled_asks_for_a_controlled_stop(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.error_after = 40, .error_code = 0x2310};
    bus_init_one_faulty(&bus, 3, 1, &f);
    bus_bring_up(&bus, 100);
    uint32_t at = bus.drive[1].stats.syncs;
    rig_hal_feedback fb;
    uint32_t c;
    for (c = 1; c <= 100; c++) {
        bus_cycle(&bus, zero3, &fb);
        if (fb.stop != RIG_HAL_STOP_NONE) {
            break;
        }
    }
    printf("EMCY 0x2310 with the error bit, drive enabled: stop %u (category 1) for joint %d, "
           "code 0x%06x, after %u cycles; master fault %s\n", fb.stop, fb.stop_joint,
           fb.stop_code, c + at, rig_can_fault_name(bus.master.fault));
    assert_in_range(c + at, 40, 41);
    assert_int_equal(fb.stop, RIG_HAL_STOP_CONTROLLED);
    assert_int_equal(fb.stop_joint, 1);
    assert_int_equal(fb.stop_code, (uint32_t)RIG_CAN_FAULT_EMCY << 16 | 0x2310);
    assert_int_equal(fb.drive_fault_mask, 0);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_NONE);
    /* The master goes on streaming the runtime's command: the runtime's stop, not its own. */
    bus_cycle(&bus, (const double[]){0.001, 0.1, 0.2}, &fb);
    uint16_t cw;
    int32_t target;
    assert_true(bus_last_rpdo(&bus, 1, &cw, &target));
    assert_int_equal(cw, RIG_CIA402_CW_ENABLE_OPERATION);
    assert_int_equal(target, 1000);
    assert_int_equal(fb.stop, RIG_HAL_STOP_CONTROLLED); /* as long as the error is present */
    /* The runtime's category 0 (halt): quick stop, the target kept. */
    rig_can_master_halt(&bus.master);
    assert_safe_command();
}

static void statusword_fault_without_emcy(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.fault_after = 40};
    bus_init_one_faulty(&bus, 3, 1, &f);
    bus_bring_up(&bus, 100);
    bus.drop_emcy[1] = true;
    uint32_t at = bus.drive[1].stats.syncs;
    uint32_t c = stream_until_fault(200);
    check_fault("statusword fault bit", RIG_CAN_FAULT_DRIVE_FAULT, 1, c + at, 40, 41);
    assert_true(bus.master.fault_detail & RIG_CIA402_SW_FAULT);
}

static void following_error_bit(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.following_error_after = 60};
    bus_init_one_faulty(&bus, 3, 2, &f);
    bus_bring_up(&bus, 100);
    uint32_t at = bus.drive[2].stats.syncs;
    uint32_t c = stream_until_fault(200);
    check_fault("following error bit", RIG_CAN_FAULT_FOLLOWING_ERROR, 2, c + at, 60, 61);
}

static void leaving_operation_enabled(void **state)
{
    (void)state;
    bus_init(&bus, 3, NULL);
    bus_bring_up(&bus, 100);
    bus_cycle(&bus, zero3, NULL);
    /* E.g. a local "disable voltage" on the drive: enable operation does not undo it. */
    bus.drive[0].state = RIG_CIA402_SWITCH_ON_DISABLED;
    uint32_t c = stream_until_fault(10);
    check_fault("switched off locally", RIG_CAN_FAULT_NOT_ENABLED, 0, c, 1, 2);
}

static void nmt_state_change_and_unexpected_boot_up(void **state)
{
    (void)state;
    bus_init(&bus, 3, NULL);
    bus_bring_up(&bus, 100);
    rig_can_frame hb;
    rig_co_encode_heartbeat(&hb, 2, RIG_CO_NMT_STATE_PRE_OPERATIONAL);
    bus_to_master(&bus, &hb);
    uint32_t c = stream_until_fault(10);
    check_fault("heartbeat says pre-op", RIG_CAN_FAULT_NMT_STATE, 1, c, 1, 1);

    bus_init(&bus, 3, NULL);
    bus_bring_up(&bus, 100);
    rig_co_encode_heartbeat(&hb, 3, RIG_CO_NMT_STATE_BOOTUP);
    bus_to_master(&bus, &hb);
    c = stream_until_fault(10);
    check_fault("boot-up while streaming", RIG_CAN_FAULT_NMT_STATE, 2, c, 1, 1);
}

static void bus_off_is_an_io_error_until_restart(void **state)
{
    (void)state;
    bus_init(&bus, 3, NULL);
    bus_bring_up(&bus, 100);
    rig_can_frame err = {.id = RIG_CAN_ERR_BUS_OFF, .flags = RIG_CAN_FLAG_ERR};
    bus_to_master(&bus, &err);
    rig_hal_feedback fb;
    assert_int_equal(bus_cycle(&bus, zero3, &fb), RIG_HAL_ERR_IO);
    check_fault("bus-off error frame", RIG_CAN_FAULT_BUS_OFF, -1, 1, 1, 1);
    assert_int_equal(rig_can_master_reset(&bus.master), RIG_CAN_ERR_BUS);
    err.id = RIG_CAN_ERR_RESTARTED;
    bus_to_master(&bus, &err);
    assert_int_equal(rig_can_master_reset(&bus.master), 0);
    for (int c = 0; c < 20 && !rig_can_master_ready(&bus.master); c++) {
        bus_cycle(&bus, NULL, NULL);
    }
    assert_true(rig_can_master_ready(&bus.master));
}

static void error_passive_and_no_ack_are_counted_not_faults(void **state)
{
    (void)state;
    bus_init(&bus, 3, NULL);
    bus_bring_up(&bus, 100);
    rig_can_frame err = {.id = RIG_CAN_ERR_PASSIVE | RIG_CAN_ERR_NO_ACK | RIG_CAN_ERR_WARNING,
                         .flags = RIG_CAN_FLAG_ERR};
    bus_to_master(&bus, &err);
    err.id = RIG_CAN_ERR_OTHER;
    bus_to_master(&bus, &err);
    stream_until_fault(20);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_NONE);
    assert_int_equal(bus.master.stats.error_passive, 1);
    assert_int_equal(bus.master.stats.no_ack, 1);
    assert_int_equal(bus.master.stats.error_warning, 1);
    assert_int_equal(bus.master.stats.bus_errors_other, 1);
}

static void reset_after_emcy_walks_back_to_operation(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.fault_after = 30};
    bus_init_one_faulty(&bus, 3, 1, &f);
    bus_bring_up(&bus, 100);
    stream_until_fault(100);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_EMCY);
    assert_int_equal(bus.drive[1].state, RIG_CIA402_FAULT);
    bus_cycle(&bus, zero3, NULL);
    /* Quick stop at rest: the ramp ends at once, and 0x605A = 2 disables the drive. */
    assert_int_equal(bus.drive[0].state, RIG_CIA402_SWITCH_ON_DISABLED);
    assert_int_equal(rig_can_master_reset(&bus.master), 0);
    uint32_t c;
    for (c = 1; c < 50 && !rig_can_master_ready(&bus.master); c++) {
        bus_cycle(&bus, zero3, NULL);
    }
    printf("reset: all axes operational again after %u cycles\n", c);
    assert_true(rig_can_master_ready(&bus.master));
    assert_int_equal(bus.drive[1].error_code, 0);
    stream_until_fault(50);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_NONE);
}

static void reset_after_silence_restarts_the_axis(void **state)
{
    (void)state;
    bus_init(&bus, 2, NULL);
    bus_bring_up(&bus, 100);
    bus.cut[0] = true;
    stream_until_fault(100);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_SILENT);
    bus.cut[0] = false;
    assert_int_equal(rig_can_master_reset(&bus.master), 0);
    assert_int_equal(bus.master.axis[0].phase, RIG_CAN_AXIS_RESET);
    uint32_t c;
    for (c = 1; c < 100 && !rig_can_master_ready(&bus.master); c++) {
        bus_cycle(&bus, NULL, NULL);
    }
    printf("silent axis restarted from NMT reset in %u cycles\n", c);
    assert_true(rig_can_master_ready(&bus.master));
}

static void malformed_and_unexpected_frames_are_counted_and_ignored(void **state)
{
    (void)state;
    bus_init(&bus, 3, NULL);
    bus_bring_up(&bus, 100);
    rig_hal_feedback before, after;
    bus_cycle(&bus, zero3, &before);
    rig_can_master_stats s0 = bus.master.stats;
    const rig_can_frame junk[] = {
        {.id = 0x181, .len = 5},                                   /* TPDO too short */
        {.id = 0x181, .len = 6, .flags = RIG_CAN_FLAG_RTR},        /* RTR */
        {.id = 0x181, .len = 6, .flags = RIG_CAN_FLAG_EFF},        /* extended */
        {.id = 0x081, .len = 3, .data = {0x10, 0x23}},             /* EMCY too short */
        {.id = 0x701, .len = 1, .data = {0x42}},                   /* heartbeat: no state */
        {.id = 0x701, .len = 2, .data = {0x05}},                   /* heartbeat too long */
        {.id = 0x581, .len = 8, .data = {0x60, 0x00, 0x20}},       /* SDO nobody asked for */
        {.id = 0x581, .len = 8, .data = {0x00}},                   /* SDO segmented */
        {.id = 0x581, .len = 3, .data = {0x60}},                   /* SDO too short */
        {.id = 0x601, .len = 8, .data = {0x40, 0x41, 0x60}},       /* another client */
        {.id = 0x08F, .len = 8, .data = {0x10, 0x23}},             /* EMCY of a stranger */
        {.id = 0x201, .len = 6, .data = {0x00}},                   /* another master's RPDO */
        {.id = 0x000, .len = 2, .data = {0x82, 0x00}},             /* another master's NMT */
        {.id = 0x080, .len = 0},                                   /* another SYNC */
        {.id = 0x7F0, .len = 1},                                   /* not a node id */
        {.id = 0x123, .len = 9},                                   /* impossible length */
    };
    uint32_t n = sizeof junk / sizeof junk[0];
    for (uint32_t i = 0; i < n; i++) {
        bus_to_master(&bus, &junk[i]);
    }
    bus_cycle(&bus, zero3, &after);
    uint32_t counted = (bus.master.stats.malformed - s0.malformed) +
                       (bus.master.stats.unexpected - s0.unexpected);
    printf("%u junk frames: %u malformed, %u unexpected\n", n,
           bus.master.stats.malformed - s0.malformed, bus.master.stats.unexpected - s0.unexpected);
    assert_int_equal(counted, n);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_NONE);
    assert_true(rig_can_master_ready(&bus.master));
    assert_int_equal(after.fresh_mask, 0x7);
    for (int a = 0; a < 3; a++) {
        assert_true(fabs((rig_pos_to_rad(after.position[a])) - (rig_pos_to_rad(before.position[a]))) <= 1e-3);
    }
}

/* ---- the PDO mapping and the identity at start-up ---- */

/* The common factory default: TPDO1 = the statusword only, sent on change (type 255). */
static void give_factory_default_mapping(can_bus *b, int a)
{
    b->drive[a].config.tpdo = (rig_can_drive_pdo){
        .cob_id = 0x181u + (uint32_t)a, .transmission = 255, .count = 1,
        .entry = {RIG_CO_MAP_ENTRY(RIG_CO_OBJ_STATUSWORD, 0, 16)}};
}

static void set_master(can_bus *b, rig_can_pdo_setup setup, uint32_t device_type,
                       uint8_t identity_check, uint32_t vendor)
{
    rig_can_master_config c = b->master.config;
    c.pdo_setup = setup;
    c.device_type = device_type;
    c.identity_check = identity_check;
    c.identity[0] = vendor;
    assert_int_equal(rig_can_master_init(&b->master, &c), 0);
}

/* Runs cycles until the master is ready or has a fault. */
static void run_start_up(can_bus *b)
{
    rig_can_outbox o = {0};
    for (int a = 0; a < b->axes; a++) {
        rig_can_drive_power_on(&b->drive[a], 0, &o);
    }
    for (int c = 0; c < 200 && !rig_can_master_ready(&b->master) &&
                    b->master.fault == RIG_CAN_FAULT_NONE;
         c++) {
        bus_cycle(b, NULL, NULL);
    }
}

static void factory_default_mapping_is_configured(void **state)
{
    (void)state;
    bus_init(&bus, 3, NULL);
    give_factory_default_mapping(&bus, 1);
    set_master(&bus, RIG_CAN_PDO_CONFIGURE, RIG_CO_DEVICE_TYPE_CIA402, 0, 0);
    run_start_up(&bus);
    const rig_can_drive_pdo *t = &bus.drive[1].tpdo;
    printf("factory default TPDO1 configured: COB-ID 0x%x, type %u, %u entries 0x%08x 0x%08x\n",
           t->cob_id, t->transmission, t->count, t->entry[0], t->entry[1]);
    assert_true(rig_can_master_ready(&bus.master));
    assert_int_equal(t->cob_id, 0x182);
    assert_int_equal(t->transmission, 1);
    assert_int_equal(t->count, 2);
    assert_int_equal(t->entry[1], 0x60640020u);
    rig_hal_feedback fb;
    assert_int_equal(bus_cycle(&bus, zero3, &fb), 0);
    assert_int_equal(fb.fresh_mask, 0x7);
    assert_true(fabs(rig_pos_to_rad(fb.position[1]) - 0.1) < 1e-3);
}

static void mismatched_mapping_is_refused_in_verify_mode(void **state)
{
    (void)state;
    /* Velocity where the position must be: 0x1A00:02 names it. */
    bus_init(&bus, 3, NULL);
    bus.drive[2].config.tpdo.entry[1] = RIG_CO_MAP_ENTRY(0x606C, 0, 32);
    set_master(&bus, RIG_CAN_PDO_VERIFY, 0, 0, 0);
    run_start_up(&bus);
    const rig_can_sdo_step *st = rig_can_master_failed_step(&bus.master, 2);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_CONFIG_MISMATCH);
    assert_int_equal(bus.master.fault_axis, 2);
    assert_non_null(st);
    printf("verify: node 3 0x%04x:%02x expected 0x%08x found 0x%08x\n", st->index,
           st->subindex, st->value, bus.master.axis[2].found);
    assert_int_equal(st->index, 0x1A00);
    assert_int_equal(st->subindex, 2);
    assert_int_equal(st->value, 0x60640020u);
    assert_int_equal(bus.master.axis[2].found, 0x606C0020u);
    char why[160];
    rig_can_describe_fault(&bus.master, why, sizeof why);
    printf("%s\n", why);
    assert_string_equal(why, "node 3 (joint 3): configuration mismatch: 0x1A00:02 expected "
                             "0x60640020, found 0x606C0020");
    /* Nothing moved: no drive was started or enabled. */
    for (int a = 0; a < 3; a++) {
        assert_int_not_equal(bus.drive[a].nmt, RIG_CO_NMT_STATE_OPERATIONAL);
        assert_int_not_equal(bus.drive[a].state, RIG_CIA402_OPERATION_ENABLED);
    }
    /* The factory default: the transmission type is the first difference. */
    bus_init(&bus, 1, NULL);
    give_factory_default_mapping(&bus, 0);
    set_master(&bus, RIG_CAN_PDO_VERIFY, 0, 0, 0);
    run_start_up(&bus);
    st = rig_can_master_failed_step(&bus.master, 0);
    assert_non_null(st);
    assert_int_equal(st->index, 0x1800);
    assert_int_equal(st->subindex, 2);
    assert_int_equal(bus.master.axis[0].found, 255);
    /* Verify mode accepts rig's own mapping without writing anything. */
    bus_init(&bus, 1, NULL);
    set_master(&bus, RIG_CAN_PDO_VERIFY, 0, 0, 0);
    run_start_up(&bus);
    assert_true(rig_can_master_ready(&bus.master));
}

static void device_type_and_identity_are_checked(void **state)
{
    (void)state;
    bus_init(&bus, 1, NULL);
    set_master(&bus, RIG_CAN_PDO_CONFIGURE, 0x00020192u, 0x1, 0x12345678u);
    run_start_up(&bus);
    const rig_can_sdo_step *st = rig_can_master_failed_step(&bus.master, 0);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_CONFIG_MISMATCH);
    assert_non_null(st);
    assert_int_equal(st->index, 0x1018);
    assert_int_equal(st->subindex, 1);
    assert_int_equal(st->value, 0x12345678u);
    assert_int_equal(bus.master.axis[0].found, 0); /* the simulator's vendor id */
    bus_init(&bus, 1, NULL);
    set_master(&bus, RIG_CAN_PDO_CONFIGURE, 0x00020191u, 0, 0);
    run_start_up(&bus);
    st = rig_can_master_failed_step(&bus.master, 0);
    assert_non_null(st);
    assert_int_equal(st->index, 0x1000);
    assert_int_equal(bus.master.axis[0].found, 0x00020192u);
}

/* ---- the orderly end ---- */

/* Runs shut-down cycles until done (asserts within max); records each axis' controlwords. */
static uint32_t shut_down(uint32_t max, uint16_t cws[][8], int *ncw)
{
    rig_can_master_shut_down(&bus.master);
    uint32_t c;
    for (c = 1; c <= max && !rig_can_master_shut_down_done(&bus.master); c++) {
        bus_cycle(&bus, NULL, NULL);
        for (int a = 0; a < bus.axes; a++) {
            uint16_t cw;
            int32_t target;
            if (bus_last_rpdo(&bus, a, &cw, &target) && ncw[a] < 8) {
                cws[a][ncw[a]++] = cw;
            }
        }
    }
    assert_true(rig_can_master_shut_down_done(&bus.master));
    return c - 1;
}

static void orderly_end_disables_every_drive_then_pre_operational(void **state)
{
    (void)state;
    bus_init(&bus, 3, NULL);
    bus_bring_up(&bus, 100);
    for (int k = 0; k < 50; k++) {
        bus_cycle(&bus, zero3, NULL);
    }
    uint16_t cws[3][8];
    int ncw[3] = {0};
    uint32_t cycles = shut_down(20, cws, ncw);
    printf("orderly end: %u cycles; node 1 controlwords", cycles);
    for (int k = 0; k < ncw[0]; k++) {
        printf(" %04x", cws[0][k]);
    }
    printf(", then NMT pre-operational\n");
    assert_in_range(cycles, 3, 4);
    for (int a = 0; a < 3; a++) {
        assert_int_equal(ncw[a], 2);
        assert_int_equal(cws[a][0], RIG_CIA402_CW_SWITCH_ON);  /* disable operation */
        assert_int_equal(cws[a][1], RIG_CIA402_CW_SHUTDOWN);
        assert_int_equal(bus.drive[a].state, RIG_CIA402_READY_TO_SWITCH_ON);
        assert_int_equal(bus.drive[a].nmt, RIG_CO_NMT_STATE_PRE_OPERATIONAL);
    }
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_NONE); /* leaving operation is no fault */
    assert_int_equal(bus.master.stats.shut_down_timeouts, 0);
    /* After it: no RPDO (SYNC and maybe the master's heartbeat), and no drive answers. */
    uint32_t rx = bus.drive_frames_to_master;
    bus_cycle(&bus, NULL, NULL);
    for (uint32_t i = 0; i < bus.master_out.count; i++) {
        assert_true(bus.master_out.frame[i].id == 0x080 || bus.master_out.frame[i].id == 0x77F);
    }
    assert_int_equal(bus.drive_frames_to_master, rx);
}

/* What a shut-down did to one axis, cycle by cycle, until it was done. */
typedef struct end_record {
    uint32_t cycles;
    uint32_t quick_stops;      /* RPDOs with 0x0002 */
    uint32_t other_rpdos;      /* RPDOs with any other controlword */
    uint32_t disable_cycle;    /* the first RPDO with 0x0000 (0: none) */
    double disable_speed;      /* the joint's speed when it went out, rad/s */
    uint32_t disabled_cycle;   /* the drive switch on disabled (0: never) */
    double disabled_speed;     /* the joint's speed then */
    uint32_t nmt_cycle;        /* the drive NMT pre-operational */
    double nmt_speed;
    bool target_kept;          /* every RPDO's target the one sent before the shut-down */
} end_record;

/* Runs the orderly end until done (asserts within max cycles), recording axis a's part. */
static end_record shut_down_recorded(int a, uint32_t max)
{
    end_record r = {.target_kept = true};
    int32_t target0 = bus.master.axis[a].target;
    rig_can_master_shut_down(&bus.master);
    while (r.cycles < max && !rig_can_master_shut_down_done(&bus.master)) {
        double v = bus.drive[a].plant.velocity; /* as the RPDO goes out */
        bus_cycle(&bus, NULL, NULL);
        r.cycles++;
        uint16_t cw;
        int32_t target;
        if (bus_last_rpdo(&bus, a, &cw, &target)) {
            r.quick_stops += cw == RIG_CIA402_CW_QUICK_STOP ? 1u : 0u;
            r.other_rpdos += cw != RIG_CIA402_CW_QUICK_STOP ? 1u : 0u;
            r.target_kept = r.target_kept && target == target0;
            if (cw == RIG_CIA402_CW_DISABLE_VOLTAGE && r.disable_cycle == 0) {
                r.disable_cycle = r.cycles;
                r.disable_speed = v;
            }
        }
        if (bus.drive[a].state == RIG_CIA402_SWITCH_ON_DISABLED && r.disabled_cycle == 0) {
            r.disabled_cycle = r.cycles;
            r.disabled_speed = bus.drive[a].plant.velocity;
        }
        if (bus.drive[a].nmt == RIG_CO_NMT_STATE_PRE_OPERATIONAL && r.nmt_cycle == 0) {
            r.nmt_cycle = r.cycles;
            r.nmt_speed = bus.drive[a].plant.velocity;
        }
    }
    assert_true(rig_can_master_shut_down_done(&bus.master));
    return r;
}

/* The orderly end while a drive is still in its quick stop ramp (the runtime's halt 50 ms
 * before, from 2 rad/s: rig-play's --settle shorter than the ramp): disable voltage would cut
 * the ramp (CiA 402 transition 12, the power stage off at speed), so the master keeps the
 * quick stop until the drive, 0x605A = 2, is switch on disabled at a standstill, and only then
 * NMT pre-operational. */
static void orderly_end_lets_a_quick_stop_ramp_finish(void **state)
{
    (void)state;
    bus_init(&bus, 1, NULL);
    bus_bring_up(&bus, 100);
    const double v0 = 2.0, period = 1e-3; /* rad/s, s */
    const int before = 50;                 /* cycles of the quick stop before the end */
    double cmd[1], start = bus.drive[0].plant.position;
    for (int k = 0; k < 300; k++) {
        cmd[0] = start + v0 * period * k;
        bus_cycle(&bus, cmd, NULL);
    }
    rig_can_master_halt(&bus.master);
    for (int k = 0; k < before; k++) {
        bus_cycle(&bus, cmd, NULL);
    }
    double v_end = bus.drive[0].plant.velocity;
    assert_int_equal(bus.drive[0].state, RIG_CIA402_QUICK_STOP_ACTIVE);
    end_record r = shut_down_recorded(0, 3000);
    double decel = (double)bus.drive[0].quick_stop_decel / BUS_COUNTS_PER_RAD;
    double ramp_left = (v0 / decel - before * period) / period; /* cycles */
    printf("orderly end %d ms into a quick stop from %.1f rad/s (at %.3f rad/s): %u cycles of "
           "0x0002 (the ramp's %.0f left, then the servo's settling), %u other RPDOs; switch on "
           "disabled by itself in cycle %u at %.2e rad/s, NMT pre-operational in cycle %u at "
           "%.2e rad/s\n", before, v0, v_end, r.quick_stops, ramp_left, r.other_rpdos,
           r.disabled_cycle, r.disabled_speed, r.nmt_cycle, r.nmt_speed);
    assert_true(v_end > 0.5 * v0); /* the end starts at speed */
    assert_int_equal(r.disable_cycle, 0); /* no 0x0000: the ramp was never cut */
    assert_int_equal(r.other_rpdos, 0);
    assert_true(r.target_kept);
    assert_in_range(r.disabled_cycle, (uint32_t)ramp_left, (uint32_t)ramp_left + 250u);
    assert_true(fabs(r.disabled_speed) < 0.01); /* at rest (the drive's 1e-3 rad/s) */
    assert_int_equal(r.nmt_cycle, r.disabled_cycle + 1); /* the TPDO says it, then NMT */
    assert_true(fabs(r.nmt_speed) < 0.01);
    assert_int_equal(r.quick_stops, r.disabled_cycle);
    assert_int_equal(bus.master.stats.quick_stop_timeouts, 0);
    assert_int_equal(bus.master.stats.shut_down_timeouts, 0);
}

/* A reset (the runtime's, through rig_can_hal_reset) while a drive is still in its quick
 * stop ramp: the walk back to operation enabled keeps the quick stop until the drive has left
 * it by itself at a standstill (0x605A = 2), never disable voltage (transition 12) or enable
 * operation (16) in the middle of the ramp; then shutdown, switch on, enable, at rest. */
static void reset_during_a_quick_stop_lets_the_ramp_finish(void **state)
{
    (void)state;
    bus_init(&bus, 1, NULL);
    bus_bring_up(&bus, 100);
    const double v0 = 2.0, period = 1e-3;
    double cmd[1], start = bus.drive[0].plant.position;
    for (int k = 0; k < 300; k++) {
        cmd[0] = start + v0 * period * k;
        bus_cycle(&bus, cmd, NULL);
    }
    rig_can_master_halt(&bus.master);
    for (int k = 0; k < 50; k++) {
        bus_cycle(&bus, cmd, NULL);
    }
    assert_int_equal(bus.drive[0].state, RIG_CIA402_QUICK_STOP_ACTIVE);
    double v_reset = bus.drive[0].plant.velocity;
    assert_int_equal(rig_can_master_reset(&bus.master), 0);
    uint32_t c, quick_stops = 0, cut = 0, disabled_at = 0;
    double disabled_speed = 0;
    for (c = 1; c < 3000 && !rig_can_master_ready(&bus.master); c++) {
        bool ramping = bus.drive[0].state == RIG_CIA402_QUICK_STOP_ACTIVE;
        bus_cycle(&bus, NULL, NULL);
        uint16_t cw;
        int32_t target;
        if (bus_last_rpdo(&bus, 0, &cw, &target) && ramping) {
            quick_stops += cw == RIG_CIA402_CW_QUICK_STOP ? 1u : 0u;
            cut += cw != RIG_CIA402_CW_QUICK_STOP ? 1u : 0u;
        }
        if (disabled_at == 0 && bus.drive[0].state == RIG_CIA402_SWITCH_ON_DISABLED) {
            disabled_at = c;
            disabled_speed = bus.drive[0].plant.velocity;
        }
    }
    printf("reset 50 ms into a quick stop from %.1f rad/s (at %.3f rad/s): %u cycles of 0x0002, "
           "%u other controlwords in quick stop active; switch on disabled in cycle %u at "
           "%.2e rad/s; operation enabled again after %u cycles\n",
           v0, v_reset, quick_stops, cut, disabled_at, disabled_speed, c);
    assert_true(v_reset > 0.5 * v0);
    assert_int_equal(cut, 0);
    assert_true(quick_stops > 100);
    assert_true(disabled_at > 0 && fabs(disabled_speed) < 0.01);
    assert_true(rig_can_master_ready(&bus.master));
    assert_false(bus.master.halted);
}

/* After a drive fault the others were quick-stopped; their 0x605A = 6 keeps them in quick
 * stop active at rest. The master waits enable_timeout_ms for them to leave it, then sends
 * disable voltage (counted) and NMT pre-operational; the faulted drive gets NMT at once. */
static void orderly_end_after_a_drive_fault(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.fault_after = 40, .fault_code = 0x2310};
    bus_init_one_faulty(&bus, 3, 1, &f);
    bus_bring_up(&bus, 100);
    for (int a = 0; a < 3; a++) {
        bus.drive[a].quick_stop_option = 6; /* stay in quick stop active after the ramp */
    }
    stream_until_fault(100);
    for (int k = 0; k < 5; k++) {
        bus_cycle(&bus, NULL, NULL); /* the master's quick stop */
    }
    assert_int_equal(bus.drive[0].state, RIG_CIA402_QUICK_STOP_ACTIVE);
    uint32_t limit = bus.master.config.enable_timeout_ms;
    end_record r = shut_down_recorded(0, 2 * limit + 10);
    printf("orderly end after a fault, quick stop option 6: %u cycles of 0x0002, 0x0000 in "
           "cycle %u at %.2e rad/s (limit %u ms), NMT in cycle %u; %u quick stop timeout(s)\n",
           r.quick_stops, r.disable_cycle, r.disable_speed, limit, r.nmt_cycle,
           bus.master.stats.quick_stop_timeouts);
    assert_int_equal(bus.drive[1].state, RIG_CIA402_FAULT); /* nothing to do but NMT */
    assert_int_equal(bus.drive[1].nmt, RIG_CO_NMT_STATE_PRE_OPERATIONAL);
    assert_in_range(r.disable_cycle, limit, limit + 2);
    assert_int_equal(r.quick_stops, r.disable_cycle - 1);
    assert_int_equal(r.other_rpdos, 1); /* the 0x0000 */
    assert_true(r.target_kept);
    assert_true(fabs(r.disable_speed) < 0.01);
    assert_int_equal(r.nmt_cycle, r.disable_cycle + 1);
    assert_int_equal(bus.master.stats.quick_stop_timeouts, 2);
    assert_int_equal(bus.master.stats.shut_down_timeouts, 0);
    for (int a = 0; a < 3; a += 2) {
        assert_int_equal(bus.drive[a].state, RIG_CIA402_SWITCH_ON_DISABLED);
        assert_int_equal(bus.drive[a].nmt, RIG_CO_NMT_STATE_PRE_OPERATIONAL);
    }
}

/* The bound holds for a ramp longer than enable_timeout_ms too (here 50 ms): the drive is
 * disabled mid-ramp, as before this wait, and it is counted. */
static void orderly_end_cuts_a_quick_stop_longer_than_the_timeout(void **state)
{
    (void)state;
    bus_init(&bus, 1, NULL);
    bus_bring_up(&bus, 100);
    bus.master.config.enable_timeout_ms = 50;
    double cmd[1], start = bus.drive[0].plant.position;
    for (int k = 0; k < 300; k++) {
        cmd[0] = start + 2e-3 * k; /* 2 rad/s */
        bus_cycle(&bus, cmd, NULL);
    }
    rig_can_master_halt(&bus.master);
    bus_cycle(&bus, cmd, NULL);
    end_record r = shut_down_recorded(0, 200);
    printf("orderly end with enable_timeout_ms 50 in a 170 ms quick stop: 0x0000 in cycle %u "
           "at %.2f rad/s, NMT in cycle %u; %u quick stop timeout(s)\n", r.disable_cycle,
           r.disable_speed, r.nmt_cycle, bus.master.stats.quick_stop_timeouts);
    assert_in_range(r.disable_cycle, 50, 52);
    assert_true(r.disable_speed > 0.5); /* cut short: what the count reports */
    assert_int_equal(r.nmt_cycle, r.disable_cycle + 1);
    assert_int_equal(bus.master.stats.quick_stop_timeouts, 1);
    assert_int_equal(bus.master.stats.shut_down_timeouts, 0);
}

static void orderly_end_of_a_silent_drive_gives_up_in_time(void **state)
{
    (void)state;
    bus_init(&bus, 2, NULL);
    bus_bring_up(&bus, 100);
    bus.cut[1] = true;
    uint16_t cws[2][8];
    int ncw[2] = {0};
    uint32_t limit = bus.master.config.enable_timeout_ms;
    uint32_t cycles = shut_down(limit + 10, cws, ncw);
    printf("orderly end with node 2 silent: %u cycles (limit %u ms), %u timeout(s)\n", cycles,
           limit, bus.master.stats.shut_down_timeouts);
    assert_in_range(cycles, limit, limit + 2);
    assert_int_equal(bus.master.stats.shut_down_timeouts, 1);
    assert_int_equal(bus.drive[0].nmt, RIG_CO_NMT_STATE_PRE_OPERATIONAL);
    assert_int_equal(bus.drive[1].nmt, RIG_CO_NMT_STATE_PRE_OPERATIONAL); /* it still hears */
}

static void orderly_end_during_start_up_sends_pre_operational_at_once(void **state)
{
    (void)state;
    master_one_axis();
    tick();
    feed(0x705, 1, (const uint8_t[]){0x00});
    tick(); /* an SDO request is out */
    rig_can_master_shut_down(&m);
    tick();
    expect_frame(0, 0x000, 2, (const uint8_t[]){0x80, 5});
    expect_sync_last();
    assert_true(rig_can_master_shut_down_done(&m));
}

/* ---- supervision of the master by the drives (0x1016, 0x6007, 0x605A) ---- */

static void drives_stop_when_the_master_heartbeat_stops(void **state)
{
    (void)state;
    bus_init(&bus, 3, NULL);
    bus_bring_up(&bus, 100);
    uint32_t beats = 0;
    for (int k = 0; k < 250; k++) {
        bus_cycle(&bus, zero3, NULL);
        for (uint32_t i = 0; i < bus.master_out.count; i++) {
            beats += bus.master_out.frame[i].id == 0x77F ? 1u : 0u;
        }
    }
    uint64_t last_beat = bus.master.next_heartbeat_us - 100000u;
    printf("master heartbeat: %u in 250 cycles of 1 ms (every 100 ms)\n", beats);
    assert_in_range(beats, 2, 3);
    for (int a = 0; a < 3; a++) {
        assert_int_equal(bus.drive[a].consumer, 127u << 16 | 350u);
        assert_int_equal(bus.drive[a].abort_connection, 3);
        assert_int_equal(bus.drive[a].quick_stop_option, 2);
        assert_int_equal(bus.drive[a].state, RIG_CIA402_OPERATION_ENABLED);
    }
    /* The master dies: time goes on for the drives alone. */
    uint64_t stopped_at[3] = {0};
    bool emcy[3] = {false};
    for (uint64_t t = bus.now_us; t < bus.now_us + 1000000u; t += 1000u) {
        for (int a = 0; a < 3; a++) {
            rig_can_outbox o = {0};
            rig_can_drive_poll(&bus.drive[a], t, &o);
            for (uint32_t i = 0; i < o.count; i++) {
                if (o.frame[i].id == 0x081u + (uint32_t)a &&
                    rig_co_get_u16(o.frame[i].data) == 0x8130u) {
                    emcy[a] = true;
                }
            }
            if (stopped_at[a] == 0 && bus.drive[a].state != RIG_CIA402_OPERATION_ENABLED) {
                stopped_at[a] = t;
            }
        }
    }
    for (int a = 0; a < 3; a++) {
        double ms = (double)(stopped_at[a] - last_beat) / 1000.0;
        printf("node %d: %s %.0f ms after the master's last heartbeat (0x1016: 350 ms)\n",
               a + 1, rig_cia402_state_name(bus.drive[a].state), ms);
        assert_true(emcy[a]);
        assert_int_equal(bus.drive[a].state, RIG_CIA402_SWITCH_ON_DISABLED);
        assert_true(ms > 350.0 && ms <= 352.0);
    }
}

/* CiA 301: a consumer uses the bytes it mapped of a longer PDO. */
static void longer_tpdo_uses_its_mapped_bytes(void **state)
{
    (void)state;
    bus_init(&bus, 1, NULL);
    bus_bring_up(&bus, 100);
    rig_hal_feedback fb;
    bus_read(&bus, &fb);
    bus.cut[0] = true; /* the drive's own answer: not this cycle's, so the long one is */
    bus_write(&bus, zero3);
    rig_can_frame tpdo = {.id = 0x181, .len = 8, .data = {0x37, 0x12, 0x39, 0x30, 0, 0, 0xAA, 0xBB}};
    bus_to_master(&bus, &tpdo); /* status enabled and following, 12345 counts, 2 more bytes */
    assert_int_equal(bus_read(&bus, &fb), 0);
    printf("an 8-byte TPDO: position %.4f rad from its first 6 bytes, %u long TPDO(s)\n",
           rig_pos_to_rad(fb.position[0]), bus.master.axis[0].long_tpdos);
    assert_int_equal(fb.fresh_mask, 0x1);
    assert_true(fabs(rig_pos_to_rad(fb.position[0]) - 1.2345) < 0.5 / RIG_POS_ONE_RAD + 1e-12);
    assert_int_equal(bus.master.axis[0].long_tpdos, 1);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_NONE);
}

static void drive_garbage_never_acted_on(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.garbage_every = 1};
    bus_init(&bus, 3, &f);
    bus_bring_up(&bus, 100);
    rig_can_master_stats s0 = bus.master.stats;
    uint32_t g0 = bus.drive[0].stats.garbage + bus.drive[1].stats.garbage +
                  bus.drive[2].stats.garbage;
    stream_until_fault(400);
    uint32_t g = bus.drive[0].stats.garbage + bus.drive[1].stats.garbage +
                 bus.drive[2].stats.garbage - g0;
    uint32_t counted = (bus.master.stats.malformed - s0.malformed) +
                       (bus.master.stats.unexpected - s0.unexpected);
    printf("drive garbage: %u frames sent, %u counted by the master, fault %s\n", g, counted,
           rig_can_fault_name(bus.master.fault));
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_NONE);
    assert_int_equal(counted, g);
}

static void dropped_answers_are_counted_and_stale(void **state)
{
    (void)state;
    rig_can_drive_faults f = {.drop_every = 4};
    bus_init_one_faulty(&bus, 3, 0, &f);
    bus_bring_up(&bus, 100);
    uint32_t m0 = bus.master.axis[0].missed;
    uint32_t stale = 0;
    for (int k = 0; k < 400; k++) {
        rig_hal_feedback fb;
        bus_cycle(&bus, zero3, &fb);
        stale += (fb.fresh_mask & 1u) ? 0u : 1u;
    }
    printf("drop every 4th: %u missed of 400, %u stale ticks, fault %s\n",
           bus.master.axis[0].missed - m0, stale, rig_can_fault_name(bus.master.fault));
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_NONE);
    assert_int_equal(bus.master.axis[0].missed - m0, 100);
    assert_int_equal(stale, 100);
}

static void late_answers_are_missing_answers(void **state)
{
    (void)state;
    /* Held back by more cycles than the silence budget: the axis faults as silent. */
    rig_can_drive_faults f = {.late_after = 40, .late_cycles = 12};
    bus_init_one_faulty(&bus, 3, 1, &f);
    bus_bring_up(&bus, 100);
    uint32_t at = bus.drive[1].stats.syncs;
    uint32_t c = stream_until_fault(200);
    check_fault("answers 12 cycles late", RIG_CAN_FAULT_SILENT, 1, c + at, 40 + 9, 40 + 11);

    /* Late by one cycle: one missed cycle, then one answer a cycle, a cycle old. */
    rig_can_drive_faults g = {.late_after = 40, .late_cycles = 1};
    bus_init_one_faulty(&bus, 3, 1, &g);
    bus_bring_up(&bus, 100);
    stream_until_fault(200);
    printf("answers 1 cycle late: %u missed, fault %s\n", bus.master.axis[1].missed,
           rig_can_fault_name(bus.master.fault));
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_NONE);
    assert_int_equal(bus.master.axis[1].missed, 1);
}

/* A second producer on node 2's TPDO COB-ID: two TPDOs answer one SYNC. */
static void a_second_node_on_an_axis_cob_id_is_a_collision(void **state)
{
    (void)state;
    bus_init(&bus, 3, NULL);
    bus_bring_up(&bus, 100);
    rig_hal_feedback fb;
    uint32_t c;
    for (c = 1; c <= 10 && bus.master.fault == RIG_CAN_FAULT_NONE; c++) {
        bus_read(&bus, &fb);
        bus_write(&bus, zero3);
        rig_can_frame rogue = {.id = 0x182, .len = 6, .data = {0x37, 0x12, 0x10, 0x27, 0, 0}};
        bus_to_master(&bus, &rogue); /* status enabled, 10000 counts: node 1's position */
    }
    char why[200];
    rig_can_describe_fault(&bus.master, why, sizeof why);
    printf("rogue TPDO on 0x182: %s (after %u cycles)\n", why, c - 1);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_COB_COLLISION);
    assert_int_equal(bus.master.fault_axis, 1);
    assert_int_equal(bus.master.fault_detail, 0x182);
    assert_int_equal(c - 1, 1);
    assert_string_equal(why, "node 2 (joint 2): COB-ID collision: two TPDOs on 0x182 answered "
                             "one SYNC: another node sends on node 2's COB-ID");
    assert_safe_command();
}

/* A TPDO from a node the master did not map: a fault of the bus, named. */
static void a_tpdo_from_an_unmapped_node_is_a_collision(void **state)
{
    (void)state;
    bus_init(&bus, 3, NULL);
    bus_bring_up(&bus, 100);
    rig_hal_feedback fb;
    bus_cycle(&bus, zero3, &fb);
    rig_can_frame foreign = {.id = 0x185, .len = 6, .data = {0x37, 0x12, 0, 0, 0, 0}};
    bus_to_master(&bus, &foreign);
    char why[200];
    rig_can_describe_fault(&bus.master, why, sizeof why);
    printf("TPDO on 0x185: %s\n", why);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_COB_COLLISION);
    assert_int_equal(bus.master.fault_axis, -1);
    assert_string_equal(why, "the bus: COB-ID collision: a TPDO on 0x185 from node 5, which "
                             "the master did not map");
    assert_int_equal(bus_read(&bus, &fb), RIG_HAL_ERR_DRIVE);
    assert_int_equal(fb.drive_fault_mask, 0);
    bus_write(&bus, zero3);
    assert_safe_command();
}

/* With the SYNC counter (0x1019 = 240) and its echo mapped third in TPDO1 (0x2001), a drive
 * one cycle late is known: each of its replies echoes the SYNC before. */
static void a_drive_one_cycle_late_faults_by_the_echo(void **state)
{
    (void)state;
    rig_can_drive_faults g = {.late_after = 40, .late_cycles = 1};
    bus_init_timed(&bus, 3, 1, &g, 240, 0x20010008u, 3);
    bus_bring_up(&bus, 100);
    assert_int_equal(bus.drive[1].sync_overflow, 240);
    assert_int_equal(bus.drive[1].tpdo.count, 3);
    assert_int_equal(bus.drive[1].tpdo.entry[2], 0x20010008u);
    uint32_t at = bus.drive[1].stats.syncs;
    uint32_t c = stream_until_fault(300);
    char why[200];
    rig_can_describe_fault(&bus.master, why, sizeof why);
    printf("answers 1 cycle late, echo mapped: %s after %u cycles (drive SYNC %u); %u late, "
           "%u replies timed\n", why, c, c + at, bus.master.axis[1].late_replies,
           bus.master.axis[0].rtt_count);
    check_fault("answers 1 cycle late, echoed", RIG_CAN_FAULT_LATE, 1, c + at, 40 + 3, 40 + 4);
    assert_string_equal(why, "node 2 (joint 2): late replies: 3 in a row answered an earlier "
                             "SYNC (counter 1..240 echoed by 0x20010008)");
    assert_true(bus.master.axis[0].rtt_count >= c); /* every timely reply is timed */
    /* The orderly end walks the late drive down by its late statuswords, a cycle behind the
     * others, instead of repeating one step until the enable timeout (2 s) ends it. */
    uint16_t cws[3][8];
    int ncw[3] = {0};
    uint32_t cycles = shut_down(20, cws, ncw);
    printf("orderly end with the late drive: %u cycles, node 2 controlwords", cycles);
    for (int k = 0; k < ncw[1]; k++) {
        printf(" %04x", cws[1][k]);
    }
    printf("\n");
    assert_in_range(cycles, 1, 6);
    assert_int_equal(bus.master.stats.shut_down_timeouts, 0);
    assert_true(bus.drive[1].state == RIG_CIA402_READY_TO_SWITCH_ON ||
                bus.drive[1].state == RIG_CIA402_SWITCH_ON_DISABLED);
    assert_int_equal(bus.drive[1].nmt, RIG_CO_NMT_STATE_PRE_OPERATIONAL);
    /* The SYNC carries its counter (DLC 1) and wraps at 240. */
    bus_init_timed(&bus, 1, -1, NULL, 240, 0x20010008u, 3);
    bus_bring_up(&bus, 100);
    uint8_t last = 0;
    int wraps = 0;
    for (int k = 0; k < 300; k++) {
        bus_cycle(&bus, zero3, NULL);
        const rig_can_frame *sync = &bus.master_out.frame[bus.master_out.count - 1];
        assert_int_equal(sync->id, RIG_CO_COB_SYNC);
        assert_int_equal(sync->len, 1);
        assert_true(sync->data[0] >= 1 && sync->data[0] <= 240);
        wraps += sync->data[0] < last ? 1 : 0;
        assert_true(sync->data[0] == last + 1 || (last == 240 && sync->data[0] == 1) || k == 0);
        last = sync->data[0];
    }
    assert_int_equal(wraps, 1);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_NONE);
    assert_int_equal(bus.master.axis[0].late_replies, 0);
}

/* The fatal path's frames (rig_can_master_stop_rpdo, rig_can_master_next_sync, sent by a
 * fault handler instead of a cycle) are the ones the next cycle sends after a halt: the same
 * quick stop at the target sent last, the same SYNC with its counter. */
static void the_fatal_path_frames_are_the_next_halted_cycles(void **state)
{
    (void)state;
    rig_can_frame f;
    bus_init_timed(&bus, 3, -1, NULL, 7, 0, 3);
    for (int a = -1; a <= 3; a++) {
        assert_false(rig_can_master_stop_rpdo(&bus.master, a, &f)); /* none started yet */
    }
    bus_bring_up(&bus, 100);
    for (int k = 0; k < 10; k++) { /* moving; the counter (1..7) has wrapped many times */
        bus_cycle(&bus, (const double[]){0.001 * k, 0.1 + 0.001 * k, 0.2 - 0.001 * k}, NULL);
    }
    rig_can_frame rpdo[3], sync;
    for (int a = 0; a < 3; a++) {
        assert_true(rig_can_master_stop_rpdo(&bus.master, a, &rpdo[a]));
    }
    assert_false(rig_can_master_stop_rpdo(&bus.master, 3, &f));
    assert_false(rig_can_master_stop_rpdo(&bus.master, -1, &f));
    rig_can_master_next_sync(&bus.master, &sync);
    assert_int_equal(sync.len, 1);
    rig_can_master_halt(&bus.master);
    bus_cycle(&bus, (const double[]){1.0, 1.0, 1.0}, NULL);
    const rig_can_outbox *o = &bus.master_out;
    int matched = 0;
    for (uint32_t i = 0; i < o->count; i++) {
        for (int a = 0; a < 3; a++) {
            if (o->frame[i].id == rpdo[a].id) {
                assert_int_equal(o->frame[i].len, rpdo[a].len);
                assert_memory_equal(o->frame[i].data, rpdo[a].data, rpdo[a].len);
                matched++;
            }
        }
    }
    assert_int_equal(matched, 3);
    const rig_can_frame *last = &o->frame[o->count - 1];
    assert_int_equal(last->id, RIG_CO_COB_SYNC);
    assert_int_equal(last->len, sync.len);
    assert_int_equal(last->data[0], sync.data[0]);
    assert_int_equal(bus.master.sync_count, sync.data[0]);
    for (int a = 0; a < 3; a++) {
        assert_int_equal(bus.drive[a].state, RIG_CIA402_QUICK_STOP_ACTIVE);
    }
}

/* The place of axis a's start-up write of index:00 in its plan; -1 if there is none. */
static int plan_place(const rig_can_master *master, int a, uint16_t index)
{
    for (int k = 0; k < master->axis[a].plan_length; k++) {
        rig_can_sdo_step st = plan_at(master, a, k);
        if (st.index == index && st.subindex == 0 && !st.check && !st.text) {
            return k;
        }
    }
    return -1;
}

/* 0x6085 in each axis' start-up: its joint's acceleration limit in counts/s^2 of its own scale
 * (a negative one by its magnitude), rounded down, saturated at the u32 range, at least 1;
 * after the supervision (0x6007, 0x605A, 0x1016:01) or, without it, after 0x1017; then read
 * back, last. The longest plan there is (every check and option on) still holds all of it:
 * the read-back would be the one dropped. */
static void expect_quick_stop_ramp_read_back(const rig_can_master *master, int a, int k,
                                             uint32_t value)
{
    rig_can_sdo_step back = plan_at(master, a, k + 1);
    assert_int_equal(back.index, RIG_CO_OBJ_QUICK_STOP_DECEL);
    assert_int_equal(back.subindex, 0);
    assert_true(back.check);
    assert_int_equal(back.value, value);
    assert_int_equal(back.mask, 0xFFFFFFFFu);
    assert_int_equal(k + 2, master->axis[a].plan_length);
}


static void start_up_writes_the_quick_stop_ramp_from_the_acceleration_limit(void **state)
{
    (void)state;
    rig_can_master_config c;
    config_for(&c, 4);
    c.device_type = RIG_CO_DEVICE_TYPE_CIA402;
    c.identity_check = 0xF;
    c.sync_counter = 10;
    c.cycle_echo = 0x20010008u;
    /* counts/rad, rad/s^2: their product, and so 0x6085 */
    const double scale[4][2] = {{10000.0, 11.8},     /* 118000 */
                                {-2670177.7, 2.5},   /* 6675444.25 */
                                {1e6, 5000.0},       /* 5e9: over the u32 range */
                                {1.0, 0.25}};        /* 0.25: under one count */
    const uint32_t want[4] = {118000u, 6675444u, UINT32_MAX, 1u};
    for (int a = 0; a < 4; a++) {
        c.axis[a] = (rig_can_axis_config){
            .node_id = (uint8_t)(a + 1), .counts_per_rad = scale[a][0],
            .quick_stop_decel = rig_can_quick_stop_decel(scale[a][1], scale[a][0])};
    }
    assert_int_equal(rig_can_master_init(&m, &c), 0);
    for (int a = 0; a < 4; a++) {
        const rig_can_axis *ax = &m.axis[a];
        int k = plan_place(&m, a, RIG_CO_OBJ_QUICK_STOP_DECEL);
        printf("axis %d: %g counts/rad, %g rad/s^2: 0x6085 = %u counts/s^2, step %d of %u\n",
               a, scale[a][0], scale[a][1], k >= 0 ? plan_at(&m, a, k).value : 0,
               k + 1, ax->plan_length);
        assert_true(k > 2);
        assert_int_equal(plan_at(&m, a, k).value, want[a]);
        assert_int_equal(plan_at(&m, a, k).size, 4);
        expect_quick_stop_ramp_read_back(&m, a, k, want[a]);
        assert_int_equal(plan_at(&m, a, k - 3).index, RIG_CO_OBJ_ABORT_CONNECTION);
        assert_int_equal(plan_at(&m, a, k - 2).index, RIG_CO_OBJ_QUICK_STOP_OPTION);
        assert_int_equal(plan_at(&m, a, k - 1).index, RIG_CO_OBJ_HEARTBEAT_CONSUMER);
        assert_int_equal(plan_at(&m, a, k - 1).subindex, 1);
    }
    /* Without the master's heartbeat (no 0x6007, 0x605A, 0x1016): after 0x1017, last. */
    c.master_heartbeat_ms = 0;
    assert_int_equal(rig_can_master_init(&m, &c), 0);
    int k = plan_place(&m, 1, RIG_CO_OBJ_QUICK_STOP_DECEL);
    assert_true(k > 0);
    assert_int_equal(plan_at(&m, 1, k).value, want[1]);
    assert_int_equal(plan_at(&m, 1, k - 1).index, RIG_CO_OBJ_HEARTBEAT_PRODUCER);
    expect_quick_stop_ramp_read_back(&m, 1, k, want[1]);
    assert_int_equal(plan_place(&m, 1, RIG_CO_OBJ_QUICK_STOP_OPTION), -1);
}

/* A drive whose own 0x6085 is another (the simulator's 20 rad/s^2) takes the master's at
 * start-up, and its quick stop (the runtime's halt) then decelerates the joint at it: two axes
 * of different scales and limits, the deceleration measured from the drive's positions, one
 * per cycle, by second differences over 10 cycles, averaged from 0.4 to 0.9 of the ramp (the
 * servo, its slow pole at 28 /s, lags the ramp's start), and at no time steeper than it. */
static void the_quick_stop_decelerates_at_the_joint_limit(void **state)
{
    (void)state;
    const double counts_per_rad[2] = {10000.0, 2000.0}, accel_limit[2] = {11.8, 3.3};
    const uint32_t want[2] = {118000u, 6600u};
    rig_can_axis_config scale[2];
    for (int a = 0; a < 2; a++) {
        scale[a] = (rig_can_axis_config){
            .counts_per_rad = counts_per_rad[a],
            .quick_stop_decel = rig_can_quick_stop_decel(accel_limit[a], counts_per_rad[a])};
    }
    bus_init_scaled(&bus, 2, scale);
    uint32_t power_on[2] = {bus.drive[0].quick_stop_decel, bus.drive[1].quick_stop_decel};
    bus_bring_up(&bus, 200);
    const double v0 = 6.0, period = 1e-3; /* rad/s, s */
    double cmd[2], start[2];
    for (int a = 0; a < 2; a++) {
        assert_int_not_equal(power_on[a], want[a]);
        assert_int_equal(bus.drive[a].quick_stop_decel, want[a]);
        start[a] = bus.drive[a].plant.position;
    }
    for (int k = 0; k < 400; k++) {
        for (int a = 0; a < 2; a++) cmd[a] = start[a] + v0 * period * k;
        bus_cycle(&bus, cmd, NULL);
    }
    rig_can_master_halt(&bus.master);
    enum { SAMPLES = 2000, W = 10 };
    static double x[2][SAMPLES];
    for (int k = 0; k < SAMPLES; k++) {
        bus_cycle(&bus, cmd, NULL);
        for (int a = 0; a < 2; a++) x[a][k] = bus.drive[a].plant.position;
    }
    for (int a = 0; a < 2; a++) {
        double limit = accel_limit[a], ramp = v0 / limit / period; /* cycles */
        int from = (int)(0.4 * ramp), to = (int)(0.9 * ramp) - 2 * W;
        double sum = 0.0, peak = 0.0;
        for (int k = 0; k + 2 * W < SAMPLES; k++) {
            double decel = -(x[a][k + 2 * W] - 2.0 * x[a][k + W] + x[a][k]) /
                           (W * W * period * period);
            sum += k >= from && k <= to ? decel : 0.0;
            peak = fmax(peak, decel);
        }
        double mean = sum / (to - from + 1);
        printf("axis %d: 0x6085 %u counts/s^2 (power-on %u), a quick stop from %.1f rad/s: "
               "deceleration %.5f rad/s^2 over cycles %d..%d of a %.0f-cycle ramp, at most "
               "%.5f, the limit %.5f\n", a, bus.drive[a].quick_stop_decel, power_on[a], v0,
               mean, from, to + 2 * W, ramp, peak, limit);
        assert_true(fabs(mean - limit) < 0.005 * limit); /* measured: 0.05 %, 0 % */
        assert_true(peak <= limit * (1.0 + 1e-4));
    }
}

/* The simulator as a reference drive: quick stop decelerates the setpoint from its speed
 * along 0x6085 (as the master wrote it: BUS_ACCEL_LIMIT) and, at a standstill, 0x605A = 2
 * disables it. */
static void drive_quick_stop_ramps_along_0x6085(void **state)
{
    (void)state;
    bus_init(&bus, 1, NULL);
    bus_bring_up(&bus, 100);
    double cmd[1];
    for (int k = 0; k < 300; k++) {
        cmd[0] = 0.001 * k; /* 1 rad/s */
        bus_cycle(&bus, cmd, NULL);
    }
    double last_target = rig_can_counts_to_rad(bus.master.axis[0].target, 10000.0);
    rig_can_master_halt(&bus.master); /* the runtime's category 0: the drive's quick stop */
    double peak = -1e9;
    int in_quick_stop = 0;
    for (int k = 0; k < 400; k++) {
        bus_cycle(&bus, cmd, NULL);
        peak = fmax(peak, bus.drive[0].plant.position);
        in_quick_stop += bus.drive[0].state == RIG_CIA402_QUICK_STOP_ACTIVE ? 1 : 0;
    }
    double decel = (double)bus.drive[0].quick_stop_decel / BUS_COUNTS_PER_RAD;
    double want = last_target + 1.0 * 1.0 / (2.0 * decel);
    int ramp = (int)(1.0 / decel * 1000.0); /* cycles from 1 rad/s to rest */
    double rest = bus.drive[0].plant.position;
    printf("quick stop from 1 rad/s along %.1f rad/s^2: at rest %.5f rad beyond the last "
           "target (v^2/2a = %.5f), peak %.5f, %d cycles in quick stop active (the ramp %d), "
           "then %s\n", decel, rest - last_target, want - last_target, peak - last_target,
           in_quick_stop, ramp,
           rig_cia402_state_name(bus.drive[0].state));
    assert_true(fabs(rest - want) < 2e-4);
    assert_true(peak <= rest + 1e-5);
    assert_in_range(in_quick_stop, ramp, ramp + 250); /* and the servo's settling */
    assert_int_equal(bus.drive[0].state, RIG_CIA402_SWITCH_ON_DISABLED);
}

/* 0x6065/0x6066: over the window for longer than the time, bit 13 and FAULT (EMCY 0x8611),
 * which the master reports as the EMCY. */
static void drive_following_error_window_and_time_fault(void **state)
{
    (void)state;
    bus_init(&bus, 1, NULL);
    bus_bring_up(&bus, 100);
    bus.drive[0].following_window = 200; /* counts */
    bus.drive[0].following_time_ms = 10;
    uint32_t c = stream_until_fault(100);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_NONE); /* holding: no error */
    double step[1] = {0.5};
    for (c = 1; c <= 40 && bus.master.fault == RIG_CAN_FAULT_NONE; c++) {
        bus_cycle(&bus, step, NULL);
    }
    printf("following error 0.5 rad over a 200-count window for 10 ms: %s 0x%04x after %u "
           "cycles\n", rig_can_fault_name(bus.master.fault), bus.master.fault_detail, c - 1);
    assert_int_equal(bus.master.fault, RIG_CAN_FAULT_EMCY);
    assert_int_equal(bus.master.fault_detail, 0x8611);
    assert_in_range(c - 1, 11, 13);
    assert_int_equal(bus.drive[0].state, RIG_CIA402_FAULT);
}

/* NMT reset communication resets the communication objects only: the CiA 402 state, the
 * mode and the setpoint stay. */
static void drive_reset_communication_keeps_the_application(void **state)
{
    (void)state;
    bus_init(&bus, 1, NULL);
    bus_bring_up(&bus, 100);
    bus_cycle(&bus, zero3, NULL);
    assert_int_equal(bus.drive[0].state, RIG_CIA402_OPERATION_ENABLED);
    rig_can_frame nmt;
    rig_co_encode_nmt(&nmt, RIG_CO_NMT_RESET_COMMUNICATION, 1);
    rig_can_outbox o = {0};
    rig_can_drive_receive(&bus.drive[0], &nmt, bus.now_us, &o);
    assert_int_equal(o.count, 1); /* the boot-up */
    assert_int_equal(bus.drive[0].nmt, RIG_CO_NMT_STATE_PRE_OPERATIONAL);
    assert_int_equal(bus.drive[0].state, RIG_CIA402_OPERATION_ENABLED);
    assert_int_equal(bus.drive[0].mode, RIG_CO_MODE_CSP);
    assert_int_equal(bus.drive[0].heartbeat_ms, 0); /* 0x1017: communication, reset */
    rig_co_encode_nmt(&nmt, RIG_CO_NMT_RESET_NODE, 1);
    rig_can_drive_receive(&bus.drive[0], &nmt, bus.now_us, &o);
    assert_int_equal(bus.drive[0].state, RIG_CIA402_SWITCH_ON_DISABLED); /* reset node: all */
    assert_int_equal(bus.drive[0].mode, 0);
}

static void lockstep_waiting_tracks_answers(void **state)
{
    (void)state;
    bus_init(&bus, 3, NULL);
    bus_bring_up(&bus, 100);
    /* Deliver by hand to see the waiting flag between SYNC and answers. */
    rig_can_master_begin_cycle(&bus.master, bus.now_us += 1000);
    rig_can_outbox o = {0};
    rig_can_master_end_cycle(&bus.master, &o);
    assert_true(rig_can_master_waiting(&bus.master));
    for (int a = 0; a < 3; a++) {
        for (uint32_t i = 0; i < o.count; i++) {
            rig_can_outbox r = {0};
            rig_can_drive_receive(&bus.drive[a], &o.frame[i], bus.now_us, &r);
            for (uint32_t j = 0; j < r.count; j++) {
                bus_to_master(&bus, &r.frame[j]);
            }
        }
        assert_int_equal(rig_can_master_waiting(&bus.master), a < 2);
    }
}

/* The simulator's SDO server: expedited reads and writes, and each abort code. */
static uint32_t sdo_exchange(rig_can_drive *d, rig_co_sdo *req, rig_co_sdo *answer)
{
    rig_can_frame f;
    assert_int_equal(rig_co_encode_sdo(&f, d->config.node_id, req, true), 0);
    rig_can_outbox o = {0};
    rig_can_drive_receive(d, &f, 0, &o);
    assert_int_equal(o.count, 1);
    uint8_t node;
    bool to_server;
    assert_int_equal(rig_co_decode_sdo(&o.frame[0], &node, &to_server, answer), 0);
    assert_false(to_server);
    return answer->kind == RIG_CO_SDO_ABORT ? answer->value : 0;
}

static void drive_sdo_server_answers_and_aborts(void **state)
{
    (void)state;
    rig_can_drive d;
    rig_can_drive_config dc = {.node_id = 7, .counts_per_rad = 1000.0, .kp = 23.0, .kv = 150.0,
                               .initial_position = 0.5};
    assert_int_equal(rig_can_drive_init(&d, &dc, NULL), 0);
    rig_can_outbox o = {0};
    rig_can_drive_power_on(&d, 0, &o);
    assert_int_equal(o.count, 1); /* boot-up */
    assert_int_equal(o.frame[0].id, 0x707);
    rig_co_sdo a;
    rig_co_sdo rd = {.kind = RIG_CO_SDO_UPLOAD_REQUEST, .index = 0x1000};
    assert_int_equal(sdo_exchange(&d, &rd, &a), 0);
    assert_int_equal(a.value, 0x00020192);
    rd.index = 0x6064;
    assert_int_equal(sdo_exchange(&d, &rd, &a), 0);
    assert_int_equal(a.size, 4);
    assert_int_equal(a.value, 500); /* 0.5 rad at 1000 counts/rad */
    rd.index = 0x1A00;
    rd.subindex = 2;
    assert_int_equal(sdo_exchange(&d, &rd, &a), 0);
    assert_int_equal(a.value, 0x60640020);
    rig_co_sdo wr = {.kind = RIG_CO_SDO_DOWNLOAD_REQUEST, .index = 0x6060, .size = 1, .value = 8};
    assert_int_equal(sdo_exchange(&d, &wr, &a), 0);
    assert_int_equal(a.kind, RIG_CO_SDO_DOWNLOAD_RESPONSE);
    rd.index = 0x6061;
    rd.subindex = 0;
    assert_int_equal(sdo_exchange(&d, &rd, &a), 0);
    assert_int_equal(a.value, 8);
    wr.value = 1; /* profile position: not simulated */
    assert_int_equal(sdo_exchange(&d, &wr, &a), RIG_CO_SDO_ABORT_RANGE);
    wr = (rig_co_sdo){.kind = RIG_CO_SDO_DOWNLOAD_REQUEST, .index = 0x6041, .size = 2};
    assert_int_equal(sdo_exchange(&d, &wr, &a), RIG_CO_SDO_ABORT_READ_ONLY);
    wr = (rig_co_sdo){.kind = RIG_CO_SDO_DOWNLOAD_REQUEST, .index = 0x1017, .size = 4};
    assert_int_equal(sdo_exchange(&d, &wr, &a), RIG_CO_SDO_ABORT_LENGTH);
    rd = (rig_co_sdo){.kind = RIG_CO_SDO_UPLOAD_REQUEST, .index = 0x2000};
    assert_int_equal(sdo_exchange(&d, &rd, &a), RIG_CO_SDO_ABORT_NO_OBJECT);
    rd.index = 0x60C2;
    rd.subindex = 9;
    assert_int_equal(sdo_exchange(&d, &rd, &a), RIG_CO_SDO_ABORT_NO_SUBINDEX);
    /* A segmented download initiate: refused with "command specifier". */
    rig_can_frame seg = {.id = 0x607, .len = 8, .data = {0x21, 0x00, 0x10, 0x00, 4, 0, 0, 0}};
    o.count = 0;
    rig_can_drive_receive(&d, &seg, 0, &o);
    assert_int_equal(o.count, 1);
    assert_int_equal(rig_co_get_u32(&o.frame[0].data[4]), RIG_CO_SDO_ABORT_COMMAND);
    /* The period: 250 us re-discretises the plant. */
    wr = (rig_co_sdo){.kind = RIG_CO_SDO_DOWNLOAD_REQUEST, .index = 0x60C2, .subindex = 1,
                      .size = 1, .value = 250};
    assert_int_equal(sdo_exchange(&d, &wr, &a), 0);
    wr.subindex = 2;
    wr.value = 0xFA; /* -6 */
    assert_int_equal(sdo_exchange(&d, &wr, &a), 0);
    assert_true(fabs(rig_can_drive_period_s(&d) - 250e-6) < 1e-12);
    /* An unsized expedited download (0x22): 4 bytes, the object's own length of them used. */
    rig_can_frame unsized = {.id = 0x607, .len = 8, .data = {0x22, 0x60, 0x60, 0x00, 8, 0, 0, 0}};
    o.count = 0;
    rig_can_drive_receive(&d, &unsized, 0, &o);
    assert_int_equal(o.count, 1);
    assert_int_equal(o.frame[0].data[0], 0x60);
    assert_int_equal(d.mode, 8);
    /* The mapping changes only as CiA 301 says: not while the PDO is valid, nor an entry
     * while the count is not 0, nor an object the drive cannot map. */
    wr = (rig_co_sdo){.kind = RIG_CO_SDO_DOWNLOAD_REQUEST, .index = 0x1A00, .subindex = 0,
                      .size = 1, .value = 0};
    assert_int_equal(sdo_exchange(&d, &wr, &a), RIG_CO_SDO_ABORT_UNSUPPORTED);
    wr = (rig_co_sdo){.kind = RIG_CO_SDO_DOWNLOAD_REQUEST, .index = 0x1800, .subindex = 1,
                      .size = 4, .value = 0x80000187u};
    assert_int_equal(sdo_exchange(&d, &wr, &a), 0);
    wr = (rig_co_sdo){.kind = RIG_CO_SDO_DOWNLOAD_REQUEST, .index = 0x1A00, .subindex = 1,
                      .size = 4, .value = 0x606C0020u};
    assert_int_equal(sdo_exchange(&d, &wr, &a), RIG_CO_SDO_ABORT_UNSUPPORTED);
    wr = (rig_co_sdo){.kind = RIG_CO_SDO_DOWNLOAD_REQUEST, .index = 0x1A00, .subindex = 0,
                      .size = 1, .value = 0};
    assert_int_equal(sdo_exchange(&d, &wr, &a), 0);
    wr.subindex = 1;
    wr.size = 4;
    wr.value = 0x607A0020u; /* a receive object in a TPDO */
    assert_int_equal(sdo_exchange(&d, &wr, &a), RIG_CO_SDO_ABORT_NOT_MAPPABLE);
    wr.value = 0x606C0020u;
    assert_int_equal(sdo_exchange(&d, &wr, &a), 0);
    assert_int_equal(d.tpdo.entry[0], 0x606C0020u);
    printf("SDO server: reads, writes, and aborts 0x%08x 0x%08x 0x%08x 0x%08x 0x%08x 0x%08x\n",
           RIG_CO_SDO_ABORT_RANGE, RIG_CO_SDO_ABORT_READ_ONLY, RIG_CO_SDO_ABORT_LENGTH,
           RIG_CO_SDO_ABORT_NO_OBJECT, RIG_CO_SDO_ABORT_NO_SUBINDEX, RIG_CO_SDO_ABORT_COMMAND);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(startup_sequence_byte_for_byte),
        cmocka_unit_test(start_up_requests_are_the_rebuilt_plan),
        cmocka_unit_test(sdo_abort_is_a_fault_with_its_code),
        cmocka_unit_test(wrong_mode_display_is_a_mismatch_naming_the_object),
        cmocka_unit_test(a_quick_stop_ramp_read_back_other_is_a_mismatch),
        cmocka_unit_test(sdo_timeout_and_boot_timeout),
        cmocka_unit_test(a_drive_without_a_name_starts_all_the_same),
        cmocka_unit_test(a_drive_that_reboots_while_configured_is_configured_again),
        cmocka_unit_test(rejects_unusable_configurations),
        cmocka_unit_test(converts_radians_to_counts),
        cmocka_unit_test(converts_fixed_point_to_counts),
        cmocka_unit_test(three_drives_come_up_and_stream),
        cmocka_unit_test(drive_booting_in_fault_is_reset_with_an_edge),
        cmocka_unit_test(drive_that_stays_in_fault_fails_start_up),
        cmocka_unit_test(enable_timeout_when_drive_ignores_controlword),
        cmocka_unit_test(silent_axis_faults_after_silent_cycles),
        cmocka_unit_test(heartbeat_lost),
        cmocka_unit_test(emcy_fault_with_code),
        cmocka_unit_test(emcy_warning_is_counted_not_a_fault),
        cmocka_unit_test(emcy_error_with_the_drive_enabled_asks_for_a_controlled_stop),
        cmocka_unit_test(statusword_fault_without_emcy),
        cmocka_unit_test(following_error_bit),
        cmocka_unit_test(leaving_operation_enabled),
        cmocka_unit_test(nmt_state_change_and_unexpected_boot_up),
        cmocka_unit_test(bus_off_is_an_io_error_until_restart),
        cmocka_unit_test(error_passive_and_no_ack_are_counted_not_faults),
        cmocka_unit_test(reset_after_emcy_walks_back_to_operation),
        cmocka_unit_test(reset_after_silence_restarts_the_axis),
        cmocka_unit_test(malformed_and_unexpected_frames_are_counted_and_ignored),
        cmocka_unit_test(factory_default_mapping_is_configured),
        cmocka_unit_test(mismatched_mapping_is_refused_in_verify_mode),
        cmocka_unit_test(device_type_and_identity_are_checked),
        cmocka_unit_test(orderly_end_disables_every_drive_then_pre_operational),
        cmocka_unit_test(orderly_end_lets_a_quick_stop_ramp_finish),
        cmocka_unit_test(reset_during_a_quick_stop_lets_the_ramp_finish),
        cmocka_unit_test(orderly_end_after_a_drive_fault),
        cmocka_unit_test(orderly_end_cuts_a_quick_stop_longer_than_the_timeout),
        cmocka_unit_test(orderly_end_of_a_silent_drive_gives_up_in_time),
        cmocka_unit_test(orderly_end_during_start_up_sends_pre_operational_at_once),
        cmocka_unit_test(drives_stop_when_the_master_heartbeat_stops),
        cmocka_unit_test(longer_tpdo_uses_its_mapped_bytes),
        cmocka_unit_test(drive_garbage_never_acted_on),
        cmocka_unit_test(dropped_answers_are_counted_and_stale),
        cmocka_unit_test(late_answers_are_missing_answers),
        cmocka_unit_test(lockstep_waiting_tracks_answers),
        cmocka_unit_test(a_second_node_on_an_axis_cob_id_is_a_collision),
        cmocka_unit_test(a_tpdo_from_an_unmapped_node_is_a_collision),
        cmocka_unit_test(a_drive_one_cycle_late_faults_by_the_echo),
        cmocka_unit_test(the_fatal_path_frames_are_the_next_halted_cycles),
        cmocka_unit_test(start_up_writes_the_quick_stop_ramp_from_the_acceleration_limit),
        cmocka_unit_test(the_quick_stop_decelerates_at_the_joint_limit),
        cmocka_unit_test(drive_quick_stop_ramps_along_0x6085),
        cmocka_unit_test(drive_following_error_window_and_time_fault),
        cmocka_unit_test(drive_reset_communication_keeps_the_application),
        cmocka_unit_test(drive_sdo_server_answers_and_aborts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
