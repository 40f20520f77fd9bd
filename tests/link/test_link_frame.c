/* The link's frame codec and messages: round trips (every payload size the protocol uses, a
 * stream split anywhere), and one distinct refusal for each way a frame can be bad. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "rig_crc32.h"
#include "rig_link_frame.h"
#include "rig_link_messages.h"

static rig_link_frame make_frame(uint8_t type, uint32_t sequence, uint16_t length, uint8_t fill)
{
    rig_link_frame f;
    memset(&f, 0, sizeof f);
    f.version = RIG_LINK_VERSION;
    f.type = type;
    f.sequence = sequence;
    f.length = length;
    /* Zeros among the bytes, and runs past 254 non-zero bytes, exercise both COBS codes. */
    for (uint16_t i = 0; i < length; i++) {
        f.payload[i] = (uint8_t)(fill == 0 ? (i % 7 == 0 ? 0 : i) : fill);
    }
    return f;
}

typedef struct decoded {
    rig_link_decode_result result;
    rig_link_frame frame;
    rig_link_reason reason;
    uint32_t detail;
    size_t consumed;
} decoded;

/* Feeds bytes in chunks of `step` until the first frame ends. */
static decoded decode(const uint8_t *bytes, size_t length, size_t step)
{
    rig_link_decoder d;
    decoded out;
    memset(&out, 0, sizeof out);
    rig_link_decoder_init(&d);
    size_t at = 0;
    while (at < length) {
        size_t chunk = length - at < step ? length - at : step;
        size_t consumed = 0;
        out.result = rig_link_decoder_feed(&d, bytes + at, chunk, &consumed, &out.frame,
                                           &out.reason, &out.detail);
        at += consumed;
        if (out.result != RIG_LINK_DECODE_NEED_MORE) break;
    }
    out.consumed = at;
    return out;
}

/* Decodes the first frame of bytes, then the next from the rest, with one decoder. */
static void decode_two(const uint8_t *bytes, size_t length, decoded *first, decoded *second)
{
    rig_link_decoder d;
    rig_link_decoder_init(&d);
    decoded *outs[2] = {first, second};
    size_t at = 0;
    for (int i = 0; i < 2; i++) {
        decoded *o = outs[i];
        memset(o, 0, sizeof *o);
        o->result = rig_link_decoder_feed(&d, bytes + at, length - at, &o->consumed, &o->frame,
                                          &o->reason, &o->detail);
        at += o->consumed;
    }
}

static void round_trips_every_payload_size(void **state)
{
    (void)state;
    uint8_t wire[RIG_LINK_MAX_ENCODED];
    for (uint16_t length = 0; length <= RIG_LINK_MAX_PAYLOAD; length++) {
        for (uint8_t fill = 0; fill < 2; fill++) {
            rig_link_frame f = make_frame(RIG_LINK_CMD_UPLOAD_CHUNK, 0xA5A50000u + length,
                                          length, fill ? 0xFF : 0);
            size_t n = rig_link_encode(&f, wire, sizeof wire);
            assert_true(n > 0 && n <= RIG_LINK_MAX_ENCODED);
            assert_int_equal(wire[0], 0);
            assert_int_equal(wire[n - 1], 0);
            assert_null(memchr(wire + 1, 0, n - 2)); /* COBS: no zero inside */
            decoded d = decode(wire, n, length % 5 + 1);
            assert_int_equal(d.result, RIG_LINK_DECODE_FRAME);
            assert_int_equal(d.consumed, n);
            assert_int_equal(d.frame.type, f.type);
            assert_int_equal(d.frame.sequence, f.sequence);
            assert_int_equal(d.frame.length, length);
            assert_memory_equal(d.frame.payload, f.payload, length);
        }
    }
}

static void refuses_a_payload_too_long_to_encode(void **state)
{
    (void)state;
    uint8_t wire[RIG_LINK_MAX_ENCODED];
    rig_link_frame f = make_frame(RIG_LINK_CMD_STATUS, 1, 0, 0);
    f.length = RIG_LINK_MAX_PAYLOAD + 1;
    assert_int_equal(rig_link_encode(&f, wire, sizeof wire), 0);
    f.length = 10;
    assert_int_equal(rig_link_encode(&f, wire, 12), 0); /* out too small */
}

static void resynchronises_after_garbage(void **state)
{
    (void)state;
    uint8_t wire[64 + RIG_LINK_MAX_ENCODED];
    const uint8_t garbage[] = {0x13, 0x37, 0xFF, 0x42};
    memcpy(wire, garbage, sizeof garbage);
    rig_link_frame f = make_frame(RIG_LINK_CMD_ARM, 7, 0, 0);
    size_t n = rig_link_encode(&f, wire + sizeof garbage, sizeof wire - sizeof garbage);
    /* The garbage is ended by the frame's leading delimiter: one refusal, then the frame. */
    decoded first, second;
    decode_two(wire, sizeof garbage + n, &first, &second);
    assert_int_equal(first.result, RIG_LINK_DECODE_REFUSED);
    assert_int_equal(first.consumed, sizeof garbage + 1);
    assert_int_equal(second.result, RIG_LINK_DECODE_FRAME);
    assert_int_equal(second.frame.type, RIG_LINK_CMD_ARM);
    assert_int_equal(second.frame.sequence, 7);
}

/* Encodes the raw bytes given, and their CRC (off by one bit unless crc_ok), as one delimited
 * frame: the frames the encoder cannot make (a length field that lies, a frame too short).
 * Its COBS is written out here, independently of the codec's, as the test's oracle. */
static size_t wire_of_raw(const uint8_t *raw, size_t length, int crc_ok, uint8_t *wire)
{
    uint8_t buffer[RIG_LINK_MAX_RAW + 8];
    memcpy(buffer, raw, length);
    uint32_t crc = rig_crc32(0, raw, length) ^ (crc_ok ? 0u : 1u);
    for (int i = 0; i < 4; i++) buffer[length + (size_t)i] = (uint8_t)(crc >> (8 * i));
    size_t raw_size = length + 4;
    size_t out = 0;
    wire[out++] = 0;
    size_t code_at = out++;
    uint8_t code = 1;
    for (size_t i = 0; i < raw_size; i++) {
        if (buffer[i] == 0) {
            wire[code_at] = code;
            code_at = out++;
            code = 1;
        } else {
            wire[out++] = buffer[i];
            if (++code == 0xFF) {
                wire[code_at] = code;
                code_at = out++;
                code = 1;
            }
        }
    }
    wire[code_at] = code;
    wire[out++] = 0;
    return out;
}

static void refuses_each_bad_frame_with_its_reason(void **state)
{
    (void)state;
    uint8_t wire[2 * RIG_LINK_MAX_ENCODED];
    uint8_t raw[RIG_LINK_MAX_RAW];
    memset(raw, 0, sizeof raw);
    raw[0] = RIG_LINK_VERSION;
    raw[1] = RIG_LINK_CMD_START;
    raw[2] = 3; /* sequence 3 */
    raw[6] = 2; /* length 2 */
    raw[8] = 0x11;
    raw[9] = 0x22;

    /* The hand-made encoding of a good frame decodes: the test's COBS is the real one. */
    size_t n = wire_of_raw(raw, 10, 1, wire);
    decoded d = decode(wire, n, 3);
    assert_int_equal(d.result, RIG_LINK_DECODE_FRAME);
    assert_int_equal(d.frame.length, 2);

    n = wire_of_raw(raw, 10, 0, wire);
    d = decode(wire, n, 64);
    assert_int_equal(d.result, RIG_LINK_DECODE_REFUSED);
    assert_int_equal(d.reason, RIG_LINK_BAD_CRC);

    raw[0] = 2;
    n = wire_of_raw(raw, 10, 1, wire);
    d = decode(wire, n, 64);
    assert_int_equal(d.reason, RIG_LINK_BAD_VERSION);
    assert_int_equal(d.detail, 2);
    raw[0] = RIG_LINK_VERSION;

    raw[6] = 3; /* says 3 bytes, has 2 */
    n = wire_of_raw(raw, 10, 1, wire);
    d = decode(wire, n, 64);
    assert_int_equal(d.reason, RIG_LINK_BAD_LENGTH);
    assert_int_equal(d.detail, 3);
    raw[6] = 2;

    n = wire_of_raw(raw, 5, 1, wire); /* 5 + 4 bytes: less than a header and a CRC */
    d = decode(wire, n, 64);
    assert_int_equal(d.reason, RIG_LINK_TRUNCATED);

    const uint8_t bad_cobs[] = {0x00, 0x09, 0x01, 0x02, 0x00}; /* code 9, 2 bytes follow */
    d = decode(bad_cobs, sizeof bad_cobs, 64);
    assert_int_equal(d.reason, RIG_LINK_BAD_COBS);

    memset(wire, 0x55, RIG_LINK_MAX_ENCODED + 10);
    wire[RIG_LINK_MAX_ENCODED + 10] = 0;
    d = decode(wire, RIG_LINK_MAX_ENCODED + 11, 64);
    assert_int_equal(d.result, RIG_LINK_DECODE_REFUSED);
    assert_int_equal(d.reason, RIG_LINK_FRAME_TOO_LONG);
    assert_int_equal(d.consumed, RIG_LINK_MAX_ENCODED + 11);
}

static void a_truncated_frame_is_refused_and_the_next_one_read(void **state)
{
    (void)state;
    uint8_t wire[2 * RIG_LINK_MAX_ENCODED];
    rig_link_frame f = make_frame(RIG_LINK_CMD_UPLOAD_CHUNK, 9, 100, 0);
    size_t n = rig_link_encode(&f, wire, sizeof wire);
    size_t cut = n / 2; /* the sender stopped halfway: no closing delimiter */
    size_t m = rig_link_encode(&f, wire + cut, sizeof wire - cut);
    decoded first, second;
    decode_two(wire, cut + m, &first, &second);
    assert_int_equal(first.result, RIG_LINK_DECODE_REFUSED);
    assert_int_not_equal(first.reason, RIG_LINK_OK);
    assert_int_equal(second.result, RIG_LINK_DECODE_FRAME);
    assert_memory_equal(second.frame.payload, f.payload, 100);
}

static void messages_round_trip(void **state)
{
    (void)state;
    rig_link_frame f;
    rig_link_status s = {5, 1, 2, RIG_LINK_PLAN_STATE_VALID, 77, 0.125, -3.5e-7, 1701, 1701, 41000,
                         0xDEADBEEFu, 42, 123456};
    rig_link_status s2;
    rig_link_put_status(&f, &s);
    assert_int_equal(f.length, RIG_LINK_STATUS_SIZE);
    assert_int_equal(rig_link_get_status(&f, &s2), 0);
    assert_memory_equal(&s, &s2, sizeof s);
    assert_int_equal(rig_link_get_refusal(&f, &(rig_link_refusal){0}), -1);

    rig_link_refusal r = {RIG_LINK_CMD_ARM, RIG_LINK_PLAN_INVALID, 2, 1, 9, 1000}, r2;
    rig_link_put_refusal(&f, &r);
    assert_int_equal(rig_link_get_refusal(&f, &r2), 0);
    assert_int_equal(r2.command, r.command);
    assert_int_equal(r2.reason, r.reason);
    assert_int_equal(r2.kind, r.kind);
    assert_int_equal(r2.joint, r.joint);
    assert_int_equal(r2.detail, r.detail);
    assert_int_equal(r2.where, r.where);

    rig_telemetry_record t, t2;
    memset(&t, 0, sizeof t);
    t.tick = 99;
    t.state = 2;
    t.fault = 0;
    t.saturated_mask = 5;
    t.sample_index = 12;
    t.rate = 0.75f;
    t.phase = 0.3125f;
    t.mode = 1; /* RIG_OUTPUT_VELOCITY: the command in volts */
    for (int j = 0; j < RIG_MAX_JOINTS; j++) {
        t.reference[j] = rig_pos_from_rad(0.1 * j) + 1; /* fixed point, to its last bit */
        t.compensated[j] = rig_pos_from_rad(-0.2 * j);
        t.feedback[j] = rig_pos_from_rad(1.0 / (j + 3));
        t.command_volts[j] = 4.9f - (float)j;
    }
    for (uint16_t joints = 1; joints <= RIG_MAX_JOINTS; joints++) {
        uint16_t got = 0;
        rig_link_put_telemetry(&f, &t, joints);
        assert_true(f.length <= RIG_LINK_MAX_PAYLOAD);
        assert_int_equal(rig_link_get_telemetry(&f, &t2, &got), 0);
        assert_int_equal(got, joints);
        assert_int_equal(t2.tick, t.tick);
        assert_int_equal(t2.saturated_mask, t.saturated_mask);
        assert_true(t2.rate == t.rate);
        /* radians on the wire, exact both ways */
        assert_true(t2.phase == t.phase);
        assert_memory_equal(t2.reference, t.reference, joints * sizeof(rig_pos));
        assert_memory_equal(t2.compensated, t.compensated, joints * sizeof(rig_pos));
        assert_memory_equal(t2.feedback, t.feedback, joints * sizeof(rig_pos));
        for (uint16_t j = 0; j < joints; j++) {
            assert_true(rig_telemetry_command(&t2, j) == rig_telemetry_command(&t, j));
        }
        f.length--; /* a record one byte short is refused */
        assert_int_equal(rig_link_get_telemetry(&f, &t2, &got), -1);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(round_trips_every_payload_size),
        cmocka_unit_test(refuses_a_payload_too_long_to_encode),
        cmocka_unit_test(resynchronises_after_garbage),
        cmocka_unit_test(refuses_each_bad_frame_with_its_reason),
        cmocka_unit_test(a_truncated_frame_is_refused_and_the_next_one_read),
        cmocka_unit_test(messages_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
