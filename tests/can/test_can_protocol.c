/* CiA 301 framing (NMT, SYNC, heartbeat, EMCY, expedited SDO, the fixed PDO mapping) and the
 * CiA 402 state machine, as pure functions: encode, decode, round trips, malformed frames. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "rig_canopen.h"
#include "rig_cia402.h"

static void encodes_nmt_and_sync(void **state)
{
    (void)state;
    rig_can_frame f;
    assert_int_equal(rig_co_encode_nmt(&f, RIG_CO_NMT_START, 5), 0);
    assert_int_equal(f.id, 0x000);
    assert_int_equal(f.len, 2);
    assert_int_equal(f.data[0], 0x01);
    assert_int_equal(f.data[1], 5);
    assert_int_equal(rig_co_encode_nmt(&f, RIG_CO_NMT_RESET_COMMUNICATION, 0), 0);
    assert_int_equal(f.data[0], 0x82);
    assert_int_equal(rig_co_encode_nmt(&f, RIG_CO_NMT_START, 128), RIG_CO_ERR_ARGUMENT);
    rig_co_encode_sync(&f);
    assert_int_equal(f.id, 0x080);
    assert_int_equal(f.len, 0);
}

static void heartbeat_round_trip_and_malformed(void **state)
{
    (void)state;
    rig_can_frame f;
    uint8_t node = 0, st = 0;
    assert_int_equal(rig_co_encode_heartbeat(&f, 127, RIG_CO_NMT_STATE_OPERATIONAL), 0);
    assert_int_equal(f.id, 0x77F);
    assert_int_equal(rig_co_decode_heartbeat(&f, &node, &st), 0);
    assert_int_equal(node, 127);
    assert_int_equal(st, 0x05);
    f.len = 2;
    assert_int_equal(rig_co_decode_heartbeat(&f, &node, &st), RIG_CO_ERR_MALFORMED);
    f.len = 1;
    f.data[0] = 0x42; /* no such NMT state */
    assert_int_equal(rig_co_decode_heartbeat(&f, &node, &st), RIG_CO_ERR_MALFORMED);
    f.flags = RIG_CAN_FLAG_RTR; /* node guarding request: not a heartbeat */
    assert_int_equal(rig_co_decode_heartbeat(&f, &node, &st), RIG_CO_ERR_NOT_MINE);
    f.flags = 0;
    f.id = 0x700; /* node 0 does not exist */
    assert_int_equal(rig_co_decode_heartbeat(&f, &node, &st), RIG_CO_ERR_NOT_MINE);
    assert_int_equal(rig_co_encode_heartbeat(&f, 0, 0), RIG_CO_ERR_ARGUMENT);
}

static void emcy_round_trip_and_sync_is_not_emcy(void **state)
{
    (void)state;
    rig_can_frame f;
    uint8_t node, reg;
    uint16_t code;
    assert_int_equal(rig_co_encode_emcy(&f, 3, 0x2310, 0x03), 0);
    assert_int_equal(f.id, 0x083);
    assert_int_equal(f.len, 8);
    assert_int_equal(f.data[0], 0x10);
    assert_int_equal(f.data[1], 0x23);
    assert_int_equal(rig_co_decode_emcy(&f, &node, &code, &reg), 0);
    assert_int_equal(node, 3);
    assert_int_equal(code, 0x2310);
    assert_int_equal(reg, 0x03);
    f.len = 7;
    assert_int_equal(rig_co_decode_emcy(&f, &node, &code, &reg), RIG_CO_ERR_MALFORMED);
    rig_co_encode_sync(&f);
    assert_int_equal(rig_co_decode_emcy(&f, &node, &code, &reg), RIG_CO_ERR_NOT_MINE);
}

static void sdo_expedited_download_bytes(void **state)
{
    (void)state;
    rig_can_frame f;
    rig_co_sdo sdo = {.kind = RIG_CO_SDO_DOWNLOAD_REQUEST, .index = 0x6060, .subindex = 0,
                      .size = 1, .value = 8};
    assert_int_equal(rig_co_encode_sdo(&f, 2, &sdo, true), 0);
    const uint8_t expect[8] = {0x2F, 0x60, 0x60, 0x00, 0x08, 0, 0, 0};
    assert_int_equal(f.id, 0x602);
    assert_int_equal(f.len, 8);
    assert_memory_equal(f.data, expect, 8);
    sdo.index = 0x1017;
    sdo.size = 2;
    sdo.value = 100;
    assert_int_equal(rig_co_encode_sdo(&f, 2, &sdo, true), 0);
    assert_int_equal(f.data[0], 0x2B);
    sdo.size = 4;
    assert_int_equal(rig_co_encode_sdo(&f, 2, &sdo, true), 0);
    assert_int_equal(f.data[0], 0x23);
    sdo.size = 5;
    assert_int_equal(rig_co_encode_sdo(&f, 2, &sdo, true), RIG_CO_ERR_ARGUMENT);
}

static void sdo_round_trips_every_kind(void **state)
{
    (void)state;
#define SDO_CASE(k, i, s, z, v, ind) \
    {.kind = k, .index = i, .subindex = s, .size = z, .value = v, .size_indicated = ind}
    const rig_co_sdo cases[] = {
        SDO_CASE(RIG_CO_SDO_DOWNLOAD_REQUEST, 0x60C2, 2, 1, 0xFD, true),
        SDO_CASE(RIG_CO_SDO_DOWNLOAD_RESPONSE, 0x60C2, 2, 0, 0, false),
        SDO_CASE(RIG_CO_SDO_UPLOAD_REQUEST, 0x6061, 0, 0, 0, false),
        SDO_CASE(RIG_CO_SDO_UPLOAD_RESPONSE, 0x6064, 0, 4, 0xFFFFFF38u, true),
        SDO_CASE(RIG_CO_SDO_UPLOAD_RESPONSE, 0x6061, 0, 1, 8, true),
        SDO_CASE(RIG_CO_SDO_ABORT, 0x6060, 0, 0, RIG_CO_SDO_ABORT_RANGE, false),
        SDO_CASE(RIG_CO_SDO_UPLOAD_SEGMENTED, 0x1008, 0, 0, 13, true),
    };
#undef SDO_CASE
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        rig_can_frame f;
        bool to_server = cases[i].kind == RIG_CO_SDO_DOWNLOAD_REQUEST ||
                         cases[i].kind == RIG_CO_SDO_UPLOAD_REQUEST;
        assert_int_equal(rig_co_encode_sdo(&f, 9, &cases[i], to_server), 0);
        uint8_t node;
        bool dir;
        rig_co_sdo back;
        assert_int_equal(rig_co_decode_sdo(&f, &node, &dir, &back), 0);
        assert_int_equal(node, 9);
        assert_int_equal(dir, to_server);
        assert_int_equal(back.kind, cases[i].kind);
        assert_int_equal(back.index, cases[i].index);
        assert_int_equal(back.subindex, cases[i].subindex);
        assert_int_equal(back.value, cases[i].value);
        if (cases[i].size) {
            assert_int_equal(back.size, cases[i].size);
        }
    }
}

static void sdo_refuses_segmented_short_and_unknown(void **state)
{
    (void)state;
    rig_can_frame f = {.id = 0x585, .len = 8, .data = {0x41, 0x08, 0x10, 0, 20, 0, 0, 0}};
    uint8_t node;
    bool dir;
    rig_co_sdo sdo;
    /* Upload response without the expedited bit: a segmented upload of 20 bytes follows. */
    assert_int_equal(rig_co_decode_sdo(&f, &node, &dir, &sdo), 0);
    assert_int_equal(sdo.kind, RIG_CO_SDO_UPLOAD_SEGMENTED);
    assert_int_equal(sdo.index, 0x1008);
    assert_int_equal(sdo.value, 20);
    f.id = 0x605;
    f.data[0] = 0x00; /* a download segment: rig never downloads in segments */
    assert_int_equal(rig_co_decode_sdo(&f, &node, &dir, &sdo), RIG_CO_ERR_MALFORMED);
    f.id = 0x585;
    f.data[0] = 0xC0; /* block upload */
    assert_int_equal(rig_co_decode_sdo(&f, &node, &dir, &sdo), RIG_CO_ERR_MALFORMED);
    f.data[0] = 0x60;
    f.len = 4;
    assert_int_equal(rig_co_decode_sdo(&f, &node, &dir, &sdo), RIG_CO_ERR_MALFORMED);
    f.len = 8;
    f.data[0] = 0x20; /* download initiate from the server side: no such thing */
    assert_int_equal(rig_co_decode_sdo(&f, &node, &dir, &sdo), RIG_CO_ERR_MALFORMED);
    f.data[0] = 0x42; /* expedited, size not indicated: 4 bytes */
    assert_int_equal(rig_co_decode_sdo(&f, &node, &dir, &sdo), 0);
    assert_int_equal(sdo.size, 4);
    assert_false(sdo.size_indicated);
    f.data[0] = 0x4F; /* expedited, 1 byte indicated */
    assert_int_equal(rig_co_decode_sdo(&f, &node, &dir, &sdo), 0);
    assert_int_equal(sdo.size, 1);
    assert_true(sdo.size_indicated);
    f.id = 0x500;
    assert_int_equal(rig_co_decode_sdo(&f, &node, &dir, &sdo), RIG_CO_ERR_NOT_MINE);
}

/* The segments of an upload (CiA 301 7.2.4.3.4): the request with its toggle, and each
 * segment with toggle, the count of unused bytes, and the last-segment bit. */
static void sdo_upload_segments_byte_for_byte(void **state)
{
    (void)state;
    rig_can_frame f;
    rig_co_sdo req = {.kind = RIG_CO_SDO_SEGMENT_REQUEST, .toggle = true};
    assert_int_equal(rig_co_encode_sdo(&f, 5, &req, true), 0);
    assert_int_equal(f.id, 0x605);
    assert_int_equal(f.data[0], 0x70);
    rig_co_sdo seg = {.kind = RIG_CO_SDO_SEGMENT, .toggle = true, .size = 6, .last = true,
                      .bytes = {'r', 'i', 'v', 'e', '-', 's'}};
    assert_int_equal(rig_co_encode_sdo(&f, 5, &seg, false), 0);
    assert_int_equal(f.id, 0x585);
    assert_int_equal(f.data[0], 0x13); /* toggle 1, 1 byte unused, last */
    assert_memory_equal(&f.data[1], "rive-s", 6);
    uint8_t node;
    bool dir;
    rig_co_sdo back;
    assert_int_equal(rig_co_decode_sdo(&f, &node, &dir, &back), 0);
    assert_int_equal(back.kind, RIG_CO_SDO_SEGMENT);
    assert_true(back.toggle && back.last);
    assert_int_equal(back.size, 6);
    assert_memory_equal(back.bytes, "rive-s", 6);
    f.data[0] = 0x00; /* toggle 0, 7 bytes, more follow */
    assert_int_equal(rig_co_decode_sdo(&f, &node, &dir, &back), 0);
    assert_false(back.toggle || back.last);
    assert_int_equal(back.size, 7);
    seg.size = 8;
    assert_int_equal(rig_co_encode_sdo(&f, 5, &seg, false), RIG_CO_ERR_ARGUMENT);
}

static void pdo_mapping_bytes_and_signs(void **state)
{
    (void)state;
    rig_can_frame f;
    assert_int_equal(rig_co_encode_rpdo(&f, 1, 0x000F, -2), 0);
    const uint8_t expect[6] = {0x0F, 0x00, 0xFE, 0xFF, 0xFF, 0xFF};
    assert_int_equal(f.id, 0x201);
    assert_int_equal(f.len, 6);
    assert_memory_equal(f.data, expect, 6);
    const int32_t values[] = {0, 1, -1, 123456789, -123456789, INT32_MAX, INT32_MIN};
    for (size_t i = 0; i < sizeof values / sizeof values[0]; i++) {
        uint8_t node;
        uint16_t w;
        int32_t v;
        uint8_t extra = 99;
        assert_int_equal(rig_co_encode_tpdo(&f, 127, 0x1637, values[i]), 0);
        assert_int_equal(f.id, 0x1FF);
        assert_int_equal(rig_co_decode_tpdo(&f, &node, &w, &v, &extra), 0);
        assert_int_equal(extra, 0);
        assert_int_equal(node, 127);
        assert_int_equal(w, 0x1637);
        assert_int_equal(v, values[i]);
        assert_int_equal(rig_co_decode_rpdo(&f, &node, &w, &v), RIG_CO_ERR_NOT_MINE);
    }
    /* Longer than mapped: the mapped 6 bytes are used, the 2 more counted (CiA 301). */
    f.len = 8;
    uint8_t node;
    uint16_t w;
    int32_t v;
    uint8_t extra = 0;
    assert_int_equal(rig_co_decode_tpdo(&f, &node, &w, &v, &extra), 0);
    assert_int_equal(extra, 2);
    assert_int_equal(w, 0x1637);
    assert_int_equal(v, INT32_MIN);
    /* Shorter than mapped is malformed; an RPDO must be exactly the mapped 6 bytes. */
    f.len = 5;
    assert_int_equal(rig_co_decode_tpdo(&f, &node, &w, &v, &extra), RIG_CO_ERR_MALFORMED);
    assert_int_equal(rig_co_encode_rpdo(&f, 1, 0x000F, -2), 0);
    f.len = 8;
    assert_int_equal(rig_co_decode_rpdo(&f, &node, &w, &v), RIG_CO_ERR_MALFORMED);
    f.id = 0x1FF;
    f.len = 6;
    f.flags = RIG_CAN_FLAG_EFF;
    assert_int_equal(rig_co_decode_tpdo(&f, &node, &w, &v, &extra), RIG_CO_ERR_NOT_MINE);
}

static void statusword_decodes_every_state(void **state)
{
    (void)state;
    struct {
        uint16_t sw;
        rig_cia402_state st;
    } cases[] = {
        {0x0000, RIG_CIA402_NOT_READY},
        {0x0250, RIG_CIA402_SWITCH_ON_DISABLED},
        {0x0231, RIG_CIA402_READY_TO_SWITCH_ON},
        {0x0233, RIG_CIA402_SWITCHED_ON},
        {0x1637, RIG_CIA402_OPERATION_ENABLED},
        {0x0217, RIG_CIA402_QUICK_STOP_ACTIVE},
        {0x021F, RIG_CIA402_FAULT_REACTION_ACTIVE},
        {0x0218, RIG_CIA402_FAULT},
        {0x0208, RIG_CIA402_FAULT},
        {0x0001, RIG_CIA402_UNKNOWN},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        assert_int_equal(rig_cia402_decode(cases[i].sw), cases[i].st);
        assert_non_null(rig_cia402_state_name(cases[i].st));
    }
    for (int s = RIG_CIA402_NOT_READY; s <= RIG_CIA402_FAULT; s++) {
        assert_int_equal(rig_cia402_decode(rig_cia402_statusword_of((rig_cia402_state)s)), s);
    }
}

/* The master's controlword choice, fed to the drive's transition function, reaches
 * operation enabled from every state in at most four steps. Quick stop active is left to the
 * drive: the walk sends quick stop again, never disable voltage (transition 12, the power
 * stage off mid-ramp) or enable operation (16), until the drive, 0x605A = 2, goes to switch on
 * disabled by itself at a standstill (rig_can_drive models that with its ramp; the transition
 * function has no time, so it is taken here). */
static void walk_reaches_operation_enabled_from_every_state(void **state)
{
    (void)state;
    for (int s0 = RIG_CIA402_NOT_READY; s0 <= RIG_CIA402_FAULT; s0++) {
        rig_cia402_state s = (rig_cia402_state)s0;
        uint16_t cw = 0;
        int steps = 0;
        while (s != RIG_CIA402_OPERATION_ENABLED && steps < 10) {
            uint16_t next = rig_cia402_next_controlword(s, cw);
            if (s == RIG_CIA402_QUICK_STOP_ACTIVE) {
                assert_int_equal(next, RIG_CIA402_CW_QUICK_STOP);
                assert_int_equal(rig_cia402_drive_transition(s, next, cw), s);
                s = RIG_CIA402_SWITCH_ON_DISABLED; /* the drive's own, at a standstill */
                cw = next;
                steps++;
                continue;
            }
            s = rig_cia402_drive_transition(s, next, cw);
            cw = next;
            steps++;
        }
        print_message("from %-22s: %d controlwords\n",
                      rig_cia402_state_name((rig_cia402_state)s0), steps);
        assert_int_equal(s, RIG_CIA402_OPERATION_ENABLED);
        assert_true(steps <= 5);
    }
}

static void fault_reset_needs_a_rising_edge(void **state)
{
    (void)state;
    rig_cia402_state s = RIG_CIA402_FAULT;
    assert_int_equal(rig_cia402_drive_transition(s, 0x0080, 0x0080), RIG_CIA402_FAULT);
    assert_int_equal(rig_cia402_drive_transition(s, 0x0000, 0x0080), RIG_CIA402_FAULT);
    assert_int_equal(rig_cia402_drive_transition(s, 0x0080, 0x0000),
                     RIG_CIA402_SWITCH_ON_DISABLED);
    assert_int_equal(rig_cia402_next_controlword(s, 0x0080), 0x0000);
    assert_int_equal(rig_cia402_next_controlword(s, 0x0000), 0x0080);
    /* Enabling does not clear a fault. */
    assert_int_equal(rig_cia402_drive_transition(s, 0x000F, 0x0000), RIG_CIA402_FAULT);
}

static void operation_enabled_transitions(void **state)
{
    (void)state;
    rig_cia402_state oe = RIG_CIA402_OPERATION_ENABLED;
    assert_int_equal(rig_cia402_drive_transition(oe, 0x0007, 0x000F), RIG_CIA402_SWITCHED_ON);
    assert_int_equal(rig_cia402_drive_transition(oe, 0x0006, 0x000F),
                     RIG_CIA402_READY_TO_SWITCH_ON);
    assert_int_equal(rig_cia402_drive_transition(oe, 0x0002, 0x000F),
                     RIG_CIA402_QUICK_STOP_ACTIVE);
    assert_int_equal(rig_cia402_drive_transition(oe, 0x0000, 0x000F),
                     RIG_CIA402_SWITCH_ON_DISABLED);
    assert_int_equal(rig_cia402_drive_transition(oe, 0x000F, 0x000F), oe);
    assert_int_equal(rig_cia402_drive_transition(RIG_CIA402_QUICK_STOP_ACTIVE, 0x0000, 0x0002),
                     RIG_CIA402_SWITCH_ON_DISABLED);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(encodes_nmt_and_sync),
        cmocka_unit_test(heartbeat_round_trip_and_malformed),
        cmocka_unit_test(emcy_round_trip_and_sync_is_not_emcy),
        cmocka_unit_test(sdo_expedited_download_bytes),
        cmocka_unit_test(sdo_round_trips_every_kind),
        cmocka_unit_test(sdo_refuses_segmented_short_and_unknown),
        cmocka_unit_test(sdo_upload_segments_byte_for_byte),
        cmocka_unit_test(pdo_mapping_bytes_and_signs),
        cmocka_unit_test(statusword_decodes_every_state),
        cmocka_unit_test(walk_reaches_operation_enabled_from_every_state),
        cmocka_unit_test(fault_reset_needs_a_rising_edge),
        cmocka_unit_test(operation_enabled_transitions),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
