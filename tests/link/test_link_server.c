/* The link server against the runtime on the simulated servo, through in-memory bytes and a
 * RAM plan partition: every refusal it answers with, and that nothing but a checked plan and
 * an in-order command ever moves anything. A garbage stream, and valid frames with random
 * bits flipped, must never arm or start (fixed seeds, printed). */
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "rig_crc32.h"
#include "rig_link_server.h"
#include "rig_playback.h"
#include "rig_sim_hal.h"
#include "rig_taught_data.h"

#define JOINTS 3
#define SAMPLES 500u
#define T 0.001

typedef struct fixture {
    rig_sim sim;
    rig_runtime rt;
    rig_device_config device;
    rig_link_server server;
    uint8_t partition[32768];
    uint8_t plan[32768]; /* the plan file the host uploads */
    uint32_t plan_size;
    uint8_t to_device[4096];
    size_t to_device_filled, to_device_at;
    uint8_t from_device[65536];
    size_t from_device_filled;
    uint32_t sequence; /* the host's next */
} fixture;

static fixture f; /* large: off the stack */

static double plan_position(uint32_t k, int j)
{
    /* A smooth 0.4 s move of 0.2 rad per joint, then rest. */
    double s = fmin(1.0, (double)k / 400.0);
    return 0.1 * j + 0.2 * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

static size_t io_read(void *context, uint8_t *data, size_t size)
{
    (void)context;
    size_t n = f.to_device_filled - f.to_device_at;
    if (n > size) n = size;
    memcpy(data, f.to_device + f.to_device_at, n);
    f.to_device_at += n;
    return n;
}

/* Takes a few bytes at a time, as a USART TX ring does. */
static size_t io_write(void *context, const uint8_t *data, size_t size)
{
    (void)context;
    size_t n = size < 40 ? size : 40;
    if (n > sizeof f.from_device - f.from_device_filled) n = sizeof f.from_device - f.from_device_filled;
    memcpy(f.from_device + f.from_device_filled, data, n);
    f.from_device_filled += n;
    return n;
}

static int store_erase(void *context)
{
    (void)context;
    memset(f.partition, 0xFF, sizeof f.partition);
    return 0;
}

static int store_write(void *context, uint32_t offset, const uint8_t *data, uint32_t size)
{
    (void)context;
    memcpy(f.partition + offset, data, size);
    return 0;
}

static int store_read(void *context, uint32_t offset, uint8_t *data, uint32_t size)
{
    (void)context;
    memcpy(data, f.partition + offset, size);
    return 0;
}

/* The fixture's plan, for robot model, with its computed stop reserve or none. */
static void write_plan_as(const char *model, bool with_reserve)
{
    double samples[SAMPLES * JOINTS];
    for (uint32_t k = 0; k < SAMPLES; k++) {
        for (int j = 0; j < JOINTS; j++) samples[k * JOINTS + (uint32_t)j] = plan_position(k, j);
    }
    double limits[JOINTS] = {11.8, 11.8, 11.8};
    rig_td_header h = {.format_version = 2, .joint_count = JOINTS, .period_ns = 1000000u,
                       .sample_count = SAMPLES, .block_samples = 16};
    h.stop_samples = with_reserve ? rig_playback_stop_need(samples, SAMPLES, JOINTS, T, limits,
                                                           RIG_PLAYBACK_GENTLE_STOP)
                                        .samples_ahead
                                  : 0u;
    for (int j = 0; j < JOINTS; j++) h.accel_limit[j] = 11.8;
    strcpy(h.robot_model, model);
    strcpy(h.planner, "test");
    rig_td_writer w;
    assert_int_equal(rig_td_writer_begin(&w, &h, f.plan), RIG_TD_HEADER);
    f.plan_size = RIG_TD_HEADER_SIZE;
    for (uint32_t k = 0; k < SAMPLES; k++) {
        size_t written;
        rig_td_writer_sample(&w, samples + k * JOINTS, f.plan + f.plan_size, &written);
        f.plan_size += (uint32_t)written;
    }
    rig_td_writer_end(&w, f.plan + f.plan_size);
    f.plan_size += RIG_TD_TRAILER_SIZE;
}

static void write_plan(void)
{
    write_plan_as("test-arm", true);
}

static int setup(void **state)
{
    (void)state;
    memset(&f, 0, sizeof f);
    f.device.joint_count = JOINTS;
    f.device.period_ns = 1000000u;
    f.device.mode = RIG_OUTPUT_POSITION;
    strcpy(f.device.robot_model, "test-arm");
    f.device.feedback_stale_ticks = 3;
    f.device.encoder_frozen_ticks = 10;
    f.device.saturation_fault_ticks = 5;
    rig_sim_config sim = {.joint_count = JOINTS, .period_s = T, .mode = RIG_OUTPUT_POSITION};
    for (int j = 0; j < JOINTS; j++) {
        f.device.joint[j] = (rig_joint_config){
            .kp = 23.0, .kv = 150.0, .mu1 = -60.0, .mu2 = -60.0,
            .compensator = RIG_COMPENSATOR_POLE_ZERO, .accel_limit = 11.8,
            .position_min = -3.0, .position_max = 3.0, .following_error_limit = 0.05,
            .start_tolerance = 0.01, .encoder_frozen_motion = 1e-3, .volts_per_rad_s = 1.0,
            .volts_limit = 5.0};
        sim.joint[j] = (rig_sim_joint_config){.kp = 23.0, .kv = 150.0,
                                              .initial_position = plan_position(0, j),
                                              .velocity_per_volt = 1.0, .dac_range_volts = 10.0};
    }
    assert_int_equal(rig_sim_init(&f.sim, &sim, NULL), 0);
    assert_int_equal(rig_runtime_init(&f.rt, &f.device, rig_sim_hal(&f.sim)), RIG_OK);
    rig_link_io io = {io_read, io_write, NULL, NULL, NULL};
    rig_link_store store = {sizeof f.partition, store_erase, store_write, store_read, NULL};
    rig_link_server_init(&f.server, &f.rt, &io, &store);
    write_plan();
    f.sequence = 1;
    return 0;
}

/* One period of the port: the tick, then the main loop's polls. */
static void run_ticks(uint32_t ticks)
{
    for (uint32_t k = 0; k < ticks; k++) {
        rig_runtime_tick(&f.rt);
        for (int p = 0; p < 8; p++) rig_link_server_poll(&f.server);
    }
}

static void send_bytes(const uint8_t *bytes, size_t length)
{
    assert_true(length <= sizeof f.to_device);
    memcpy(f.to_device, bytes, length);
    f.to_device_filled = length;
    f.to_device_at = 0;
    f.from_device_filled = 0;
}

/* Sends one command and runs the device until its answer (a reply, not telemetry) is back. */
static rig_link_frame exchange(uint8_t type, uint32_t sequence, const uint8_t *payload,
                               uint16_t length)
{
    rig_link_frame cmd = {.version = RIG_LINK_VERSION, .type = type, .sequence = sequence,
                          .length = length};
    if (length) memcpy(cmd.payload, payload, length);
    uint8_t wire[RIG_LINK_MAX_ENCODED];
    size_t n = rig_link_encode(&cmd, wire, sizeof wire);
    send_bytes(wire, n);
    rig_link_decoder d;
    rig_link_decoder_init(&d);
    size_t at = 0;
    for (int k = 0; k < 5000; k++) {
        run_ticks(1);
        while (at < f.from_device_filled) {
            rig_link_frame reply;
            rig_link_reason reason;
            uint32_t detail;
            size_t consumed;
            rig_link_decode_result r = rig_link_decoder_feed(
                &d, f.from_device + at, f.from_device_filled - at, &consumed, &reply, &reason,
                &detail);
            at += consumed;
            assert_int_not_equal(r, RIG_LINK_DECODE_REFUSED);
            rig_link_refusal earlier;
            if (r == RIG_LINK_DECODE_FRAME && rig_link_get_refusal(&reply, &earlier) == 0 &&
                earlier.command == 0 && type != 0) {
                continue; /* the answer to bytes sent before ours (garbage) */
            }
            if (r == RIG_LINK_DECODE_FRAME && reply.type != RIG_LINK_TELEMETRY) {
                assert_int_equal(reply.sequence, sequence);
                return reply;
            }
        }
    }
    fail_msg("no answer to command 0x%02x", type);
    return cmd;
}

static rig_link_frame command(uint8_t type, const uint8_t *payload, uint16_t length)
{
    /* STATUS takes any sequence number and uses none up: the host's next, unchanged. */
    return exchange(type, type == RIG_LINK_CMD_STATUS ? f.sequence : f.sequence++, payload,
                    length);
}

static rig_link_status expect_status(rig_link_frame reply)
{
    rig_link_status status;
    if (rig_link_get_status(&reply, &status) != 0) {
        rig_link_refusal r;
        assert_int_equal(rig_link_get_refusal(&reply, &r), 0);
        fail_msg("refused: %s (kind %u, detail %u, where %u)",
                 rig_link_reason_text((rig_link_reason)r.reason), r.kind, r.detail, r.where);
    }
    return status;
}

static rig_link_refusal expect_refusal(rig_link_frame reply, rig_link_reason reason)
{
    rig_link_refusal refusal;
    assert_int_equal(rig_link_get_refusal(&reply, &refusal), 0);
    assert_int_equal(refusal.reason, reason);
    return refusal;
}

static void put_u32(uint8_t *p, uint32_t v)
{
    for (int i = 0; i < 4; i++) p[i] = (uint8_t)(v >> (8 * i));
}

/* Uploads bytes [0, size) of data as a plan of announced bytes, without committing. */
static void upload_without_commit(const uint8_t *data, uint32_t announced, uint32_t size)
{
    uint8_t payload[4 + RIG_LINK_CHUNK_MAX];
    put_u32(payload, announced);
    expect_status(command(RIG_LINK_CMD_UPLOAD_BEGIN, payload, 4));
    for (uint32_t at = 0; at < size; at += RIG_LINK_CHUNK_MAX) {
        uint32_t n = size - at < RIG_LINK_CHUNK_MAX ? size - at : RIG_LINK_CHUNK_MAX;
        put_u32(payload, at);
        memcpy(payload + 4, data + at, n);
        expect_status(command(RIG_LINK_CMD_UPLOAD_CHUNK, payload, (uint16_t)(4 + n)));
    }
}

static rig_link_frame commit(const uint8_t *data, uint32_t size)
{
    uint8_t payload[4];
    put_u32(payload, rig_crc32(0, data, size));
    return command(RIG_LINK_CMD_UPLOAD_COMMIT, payload, 4);
}

static void upload(void)
{
    upload_without_commit(f.plan, f.plan_size, f.plan_size);
    rig_link_status s = expect_status(commit(f.plan, f.plan_size));
    assert_int_equal(s.plan_state, RIG_LINK_PLAN_STATE_VALID);
    assert_int_equal(s.plan_samples, SAMPLES);
    assert_int_equal(s.plan_crc, rig_crc32(0, f.plan, f.plan_size));
}

static void plays_an_uploaded_plan_to_done(void **state)
{
    (void)state;
    run_ticks(2);
    upload();
    assert_int_equal(expect_status(command(RIG_LINK_CMD_ARM, NULL, 0)).state, RIG_STATE_ARMED);
    assert_int_equal(expect_status(command(RIG_LINK_CMD_START, NULL, 0)).state, RIG_STATE_RUNNING);
    run_ticks(SAMPLES + 50);
    rig_link_status s = expect_status(command(RIG_LINK_CMD_STATUS, NULL, 0));
    assert_int_equal(s.state, RIG_STATE_DONE);
    assert_int_equal(s.samples_played, SAMPLES);
    /* After a reset the joints are at the plan's end, not its start: the runtime's own check
     * refuses to arm, and the refusal says why. */
    assert_int_equal(expect_status(command(RIG_LINK_CMD_RESET, NULL, 0)).state, RIG_STATE_IDLE);
    rig_link_refusal r = expect_refusal(command(RIG_LINK_CMD_ARM, NULL, 0),
                                        RIG_LINK_PLAN_MISMATCH);
    assert_int_equal(r.kind, RIG_FAULT_PLAN_MISMATCH);
    assert_int_equal(r.detail, RIG_MISMATCH_START_POSITION);
    assert_int_equal(rig_runtime_state(&f.rt), RIG_STATE_FAULT);
}

static void arms_a_plan_found_in_the_partition(void **state)
{
    (void)state;
    run_ticks(2);
    memcpy(f.partition, f.plan, f.plan_size); /* flashed with the image */
    rig_link_server_check_stored(&f.server, f.plan_size);
    run_ticks(200); /* the check runs in the polls, and says nothing */
    assert_int_equal(f.from_device_filled, 0);
    rig_link_status s = expect_status(command(RIG_LINK_CMD_STATUS, NULL, 0));
    assert_int_equal(s.plan_state, RIG_LINK_PLAN_STATE_VALID);
    assert_int_equal(s.plan_crc, rig_crc32(0, f.plan, f.plan_size));
    assert_int_equal(expect_status(command(RIG_LINK_CMD_ARM, NULL, 0)).state, RIG_STATE_ARMED);
    /* A damaged one is found the same way, and never arms. */
    expect_status(command(RIG_LINK_CMD_DISARM, NULL, 0));
    f.partition[2000] ^= 0x10;
    rig_link_server_check_stored(&f.server, f.plan_size);
    run_ticks(200);
    assert_int_equal(expect_status(command(RIG_LINK_CMD_STATUS, NULL, 0)).plan_state,
                     RIG_LINK_PLAN_STATE_INVALID);
    expect_refusal(command(RIG_LINK_CMD_ARM, NULL, 0), RIG_LINK_NO_PLAN);
}

static void refuses_a_replayed_or_out_of_order_command(void **state)
{
    (void)state;
    run_ticks(2);
    upload();
    expect_status(exchange(RIG_LINK_CMD_ARM, f.sequence, NULL, 0));
    /* The same frame again (a replay): refused, nothing done. */
    rig_link_refusal r = expect_refusal(exchange(RIG_LINK_CMD_DISARM, f.sequence, NULL, 0),
                                        RIG_LINK_BAD_SEQUENCE);
    assert_int_equal(r.detail, f.sequence + 1);
    assert_int_equal(rig_runtime_state(&f.rt), RIG_STATE_ARMED);
    /* One from the future: refused too. */
    expect_refusal(exchange(RIG_LINK_CMD_START, f.sequence + 5, NULL, 0), RIG_LINK_BAD_SEQUENCE);
    assert_int_equal(rig_runtime_state(&f.rt), RIG_STATE_ARMED);
    f.sequence++;
    /* STATUS reports what the next command must carry. */
    assert_int_equal(expect_status(exchange(RIG_LINK_CMD_STATUS, 0, NULL, 0)).next_sequence,
                     f.sequence);
}

static void never_arms_without_a_committed_valid_plan(void **state)
{
    (void)state;
    run_ticks(2);
    expect_refusal(command(RIG_LINK_CMD_ARM, NULL, 0), RIG_LINK_NO_PLAN);
    /* A partial upload. */
    upload_without_commit(f.plan, f.plan_size, f.plan_size / 2);
    expect_refusal(command(RIG_LINK_CMD_ARM, NULL, 0), RIG_LINK_NO_PLAN);
    expect_refusal(commit(f.plan, f.plan_size), RIG_LINK_UPLOAD_OFFSET);
    /* A chunk out of place. */
    uint8_t payload[4 + 16];
    put_u32(payload, 0);
    memset(payload + 4, 1, 16);
    rig_link_refusal r = expect_refusal(command(RIG_LINK_CMD_UPLOAD_CHUNK, payload, 20),
                                        RIG_LINK_UPLOAD_OFFSET);
    assert_int_equal(r.detail, f.plan_size / 2); /* the offset expected */
    /* A valid plan, then the start of another upload: the first is forgotten at once. */
    upload();
    put_u32(payload, f.plan_size);
    expect_status(command(RIG_LINK_CMD_UPLOAD_BEGIN, payload, 4));
    expect_refusal(command(RIG_LINK_CMD_ARM, NULL, 0), RIG_LINK_NO_PLAN);
    assert_int_equal(rig_runtime_state(&f.rt), RIG_STATE_IDLE);
}

static void refuses_a_corrupt_plan_with_where(void **state)
{
    (void)state;
    run_ticks(2);
    uint8_t corrupt[sizeof f.plan];
    memcpy(corrupt, f.plan, f.plan_size);
    corrupt[1000] ^= 0x55;
    upload_without_commit(corrupt, f.plan_size, f.plan_size);
    rig_link_refusal r = expect_refusal(commit(corrupt, f.plan_size), RIG_LINK_PLAN_INVALID);
    assert_int_equal(r.kind, RIG_LINK_PLAN_PROBLEM_FORMAT);
    assert_int_equal(r.detail, (uint32_t)-RIG_TD_ERR_BLOCK_CRC);
    assert_true(r.where > 1000 && r.where < 1000 + 16 * JOINTS * 8 + 8);
    expect_refusal(command(RIG_LINK_CMD_ARM, NULL, 0), RIG_LINK_NO_PLAN);
    /* Intact bytes, but not the ones the host meant (its CRC differs). */
    upload_without_commit(f.plan, f.plan_size, f.plan_size);
    uint8_t payload[4];
    put_u32(payload, 0x12345678u);
    r = expect_refusal(command(RIG_LINK_CMD_UPLOAD_COMMIT, payload, 4), RIG_LINK_PLAN_INVALID);
    assert_int_equal(r.kind, RIG_LINK_PLAN_PROBLEM_CRC);
    expect_refusal(command(RIG_LINK_CMD_ARM, NULL, 0), RIG_LINK_NO_PLAN);
    /* A truncated file. */
    upload_without_commit(f.plan, f.plan_size - 10, f.plan_size - 10);
    r = expect_refusal(commit(f.plan, f.plan_size - 10), RIG_LINK_PLAN_INVALID);
    assert_int_equal(r.detail, (uint32_t)-RIG_TD_ERR_TRUNCATED);
    assert_int_equal(rig_runtime_state(&f.rt), RIG_STATE_IDLE);
}

/* The commit runs the whole-plan check a generator runs at boot (rig_plan_check.h): a plan
 * for another arm, or one without a stop reserve, is refused there, not only at ARM. */
static void refuses_a_plan_that_does_not_fit(void **state)
{
    (void)state;
    run_ticks(2);
    write_plan_as("other-arm", true);
    upload_without_commit(f.plan, f.plan_size, f.plan_size);
    rig_link_refusal r = expect_refusal(commit(f.plan, f.plan_size), RIG_LINK_PLAN_INVALID);
    assert_int_equal(r.kind, RIG_LINK_PLAN_PROBLEM_DEVICE);
    assert_int_equal(r.detail, (uint32_t)-RIG_TD_ERR_MODEL_MISMATCH);
    write_plan_as("test-arm", false);
    upload_without_commit(f.plan, f.plan_size, f.plan_size);
    r = expect_refusal(commit(f.plan, f.plan_size), RIG_LINK_PLAN_INVALID);
    assert_int_equal(r.kind, RIG_LINK_PLAN_PROBLEM_RESERVE);
    assert_int_equal(r.detail, 0u);
    assert_int_equal(r.where, RIG_SAMPLE_FIFO_CAPACITY - 1u);
    expect_refusal(command(RIG_LINK_CMD_ARM, NULL, 0), RIG_LINK_NO_PLAN);
    write_plan(); /* the fixture's plan again, for the tests after this one */
}

static void refuses_bad_commands(void **state)
{
    (void)state;
    run_ticks(2);
    expect_refusal(exchange(0x55, f.sequence, NULL, 0), RIG_LINK_UNKNOWN_COMMAND);
    uint8_t payload[2] = {0x11, 0x27}; /* 10001: above 1.0 */
    expect_refusal(command(RIG_LINK_CMD_FEED_OVERRIDE, payload, 2), RIG_LINK_BAD_PAYLOAD);
    expect_refusal(command(RIG_LINK_CMD_START, payload, 1), RIG_LINK_BAD_PAYLOAD);
    rig_link_refusal r = expect_refusal(command(RIG_LINK_CMD_START, NULL, 0),
                                        RIG_LINK_WRONG_STATE);
    assert_int_equal(r.detail, RIG_STATE_IDLE);
    expect_refusal(command(RIG_LINK_CMD_RESUME, NULL, 0), RIG_LINK_WRONG_STATE);
    /* A frame of another version, with a good CRC: refused by the decoder's check. */
    rig_link_frame other = {.version = 2, .type = RIG_LINK_CMD_STATUS, .sequence = 0};
    uint8_t wire[RIG_LINK_MAX_ENCODED];
    send_bytes(wire, rig_link_encode(&other, wire, sizeof wire));
    run_ticks(2);
    rig_link_decoder d;
    rig_link_decoder_init(&d);
    rig_link_frame reply;
    rig_link_reason reason;
    uint32_t detail;
    size_t consumed;
    assert_int_equal(rig_link_decoder_feed(&d, f.from_device, f.from_device_filled, &consumed,
                                           &reply, &reason, &detail),
                     RIG_LINK_DECODE_FRAME);
    r = expect_refusal(reply, RIG_LINK_BAD_VERSION);
    assert_int_equal(r.detail, 2);
}

static uint32_t rng_state;
static uint32_t next_random(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 17;
    rng_state ^= rng_state << 5;
    return rng_state;
}

/* With a valid plan ready to arm, feeds bytes and checks that nothing ever moved. */
static void feed_and_watch(const uint8_t *bytes, size_t length)
{
    for (size_t at = 0; at < length;) {
        size_t n = 1 + next_random() % 200;
        if (n > length - at) n = length - at;
        send_bytes(bytes + at, n);
        at += n;
        run_ticks(2);
        rig_state s = rig_runtime_state(&f.rt);
        assert_true(s == RIG_STATE_IDLE);
        assert_int_equal(rig_runtime_samples_played(&f.rt), 0);
    }
}

static void garbage_never_arms_or_starts(void **state)
{
    (void)state;
    run_ticks(2);
    upload();
    rng_state = 0x2545F491u;
    printf("seed 0x%08x\n", rng_state);
    static uint8_t garbage[200000];
    for (size_t i = 0; i < sizeof garbage; i++) {
        uint32_t v = next_random();
        garbage[i] = (v >> 8) % 16 == 0 ? 0 : (uint8_t)v; /* delimiters now and then */
    }
    feed_and_watch(garbage, sizeof garbage);
    /* The device still answers, in step (the garbage's last, unended frame is refused first
     * when the status request's leading delimiter ends it). */
    assert_int_equal(expect_status(command(RIG_LINK_CMD_STATUS, NULL, 0)).state, RIG_STATE_IDLE);
}

static void flipped_bits_never_arm_or_start(void **state)
{
    (void)state;
    run_ticks(2);
    upload();
    rng_state = 0x9E3779B9u;
    printf("seed 0x%08x\n", rng_state);
    uint32_t refused = 0, frames = 0;
    for (int trial = 0; trial < 3000; trial++) {
        /* An ARM or START with the right sequence number, one to three bits flipped. */
        uint8_t type = trial % 2 ? RIG_LINK_CMD_ARM : RIG_LINK_CMD_START;
        rig_link_frame cmd = {.version = RIG_LINK_VERSION, .type = type,
                              .sequence = f.sequence};
        uint8_t wire[RIG_LINK_MAX_ENCODED];
        size_t n = rig_link_encode(&cmd, wire, sizeof wire);
        /* One to three distinct bits (two flips of one bit would give the frame back). */
        int flips = 1 + (int)(next_random() % 3);
        size_t bits = (n - 2) * 8; /* not the delimiters */
        size_t chosen[3];
        for (int k = 0; k < flips; k++) {
            size_t bit;
            int again;
            do {
                bit = next_random() % bits;
                again = 0;
                for (int i = 0; i < k; i++) again |= chosen[i] == bit;
            } while (again);
            chosen[k] = bit;
            wire[1 + bit / 8] ^= (uint8_t)(1u << (bit % 8));
        }
        feed_and_watch(wire, n);
        frames++;
        if (f.from_device_filled > 0) refused++;
    }
    printf("%u damaged frames, %u answered, none acted on\n", frames, refused);
    /* The sequence number the device expects is unchanged: no damaged frame was taken. */
    assert_int_equal(expect_status(command(RIG_LINK_CMD_STATUS, NULL, 0)).next_sequence,
                     f.sequence);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(plays_an_uploaded_plan_to_done, setup),
        cmocka_unit_test_setup(arms_a_plan_found_in_the_partition, setup),
        cmocka_unit_test_setup(refuses_a_replayed_or_out_of_order_command, setup),
        cmocka_unit_test_setup(never_arms_without_a_committed_valid_plan, setup),
        cmocka_unit_test_setup(refuses_a_corrupt_plan_with_where, setup),
        cmocka_unit_test_setup(refuses_a_plan_that_does_not_fit, setup),
        cmocka_unit_test_setup(refuses_bad_commands, setup),
        cmocka_unit_test_setup(garbage_never_arms_or_starts, setup),
        cmocka_unit_test_setup(flipped_bits_never_arm_or_start, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
