/* The device record (firmware/device_record): what rig-image writes is what the generator
 * reads, bit for bit, and every kind of damage or unusable value is refused with its name. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "rig_crc32.h"
#include "rig_device_record.h"

static rig_device_record sample_record(void)
{
    rig_device_record r;
    memset(&r, 0, sizeof r);
    r.hal = RIG_RECORD_HAL_SIM;
    r.flags = RIG_RECORD_FLAG_AUTOSTART;
    rig_device_config *d = &r.device;
    d->joint_count = 3;
    d->period_ns = 1000000u;
    d->mode = RIG_OUTPUT_VELOCITY;
    strcpy(d->robot_model, "paper-3dof");
    d->feedback_stale_ticks = 5;
    d->encoder_frozen_ticks = 20;
    d->saturation_fault_ticks = 3;
    r.sim.joint_count = 3;
    r.sim.period_s = 1e-3;
    r.sim.mode = RIG_OUTPUT_VELOCITY;
    /* Every field distinct and non-zero, so that two fields read in each other's place (or
     * one not read at all) cannot pass the round trip. */
    const rig_compensator_mode modes[3] = {RIG_COMPENSATOR_OFF, RIG_COMPENSATOR_POLE_ZERO,
                                           RIG_COMPENSATOR_PREVIEW_INVERSE};
    for (int j = 0; j < 3; j++) {
        rig_joint_config *q = &d->joint[j];
        q->kp = 30.0 + j;
        q->kv = 200.0 + j;
        q->mu1 = -60.0 - 0.5 * j;
        q->mu2 = -400.0 - j;
        q->compensator = modes[j];
        q->accel_limit = 11.8 + j;
        q->position_min = -3.0 - 0.1 * j;
        q->position_max = 3.0 + 0.1 * j;
        q->following_error_limit = 0.05 + 0.001 * j;
        q->start_tolerance = 0.01 + 0.0001 * j;
        q->encoder_frozen_motion = 1e-3 + 1e-5 * j;
        q->volts_per_rad_s = 0.5 + 0.01 * j;
        q->volts_limit = 5.0 - 0.1 * j;
        rig_sim_joint_config *s = &r.sim.joint[j];
        s->kp = q->kp + 0.25;
        s->kv = q->kv + 0.75;
        s->initial_position = 0.1 * j - 0.123456789;
        s->velocity_per_volt = 2.0 + 0.1 * j;
        s->dac_range_volts = 5.0 + 0.2 * j;
        s->dac_bits = 12u + (uint32_t)j;
        s->encoder_counts_per_rev = (1u << 20) + (uint32_t)j;
        s->drive_velocity_limit = 3.5 + j;
        s->accel_saturation = 23.6 + j;
    }
    return r;
}

static uint8_t bytes[RIG_DEVICE_RECORD_MAX_SIZE];

/* The layout's per-joint device fields: 12 f64 and a u32, then the 6 float32 coefficients. */
#define JOINT_BYTES (12 * 8 + 4 + 6 * 4)
#define JOINTS_AT (20 + 54)

static void put_f64_at(size_t at, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    for (int i = 0; i < 8; i++) bytes[at + (size_t)i] = (uint8_t)(bits >> (8 * i));
}

static void put_f32_at(size_t at, float v)
{
    uint32_t bits;
    memcpy(&bits, &v, sizeof bits);
    for (int i = 0; i < 4; i++) bytes[at + (size_t)i] = (uint8_t)(bits >> (8 * i));
}

/* Where joint j's coefficient k (g0, g1, a1, a2, rate_gain, accel_gain) is. */
static size_t coefficient_at(int j, int k)
{
    return JOINTS_AT + (size_t)j * JOINT_BYTES + 12 * 8 + 4 + (size_t)k * 4;
}

static size_t written(const rig_device_record *r)
{
    int32_t n = rig_device_record_write(r, bytes, sizeof bytes);
    assert_true(n > 0);
    return (size_t)n;
}

/* Rewrites the CRC after a deliberate change, so that the field check itself is reached. */
static void reseal(size_t length)
{
    uint32_t crc = rig_crc32(0u, bytes, length - 4u);
    for (int i = 0; i < 4; i++) bytes[length - 4u + (size_t)i] = (uint8_t)(crc >> (8 * i));
}

static void round_trip_is_exact(void **state)
{
    (void)state;
    rig_device_record in = sample_record(), out;
    size_t n = written(&in);
    assert_int_equal(n, 20 + 54 + 3 * JOINT_BYTES + 3 * 64 + 4);
    rig_record_error error;
    assert_int_equal(rig_device_record_read(bytes, sizeof bytes, &out, &error), RIG_RECORD_OK);
    assert_int_equal(out.hal, in.hal);
    assert_int_equal(out.flags, in.flags);
    assert_memory_equal(&out.device, &in.device, sizeof in.device);
    assert_memory_equal(&out.sim, &in.sim, sizeof in.sim);
    /* The coefficients are the writer's design of the device, bit for bit. */
    rig_compensator_coefficients designed[RIG_MAX_JOINTS];
    int joint;
    const char *field, *allowed;
    assert_int_equal(rig_device_config_design(&in.device, designed, &joint, &field, &allowed), 0);
    assert_memory_equal(out.compensator, designed, 3 * sizeof designed[0]);
    assert_true(out.compensator[1].g0 != 0.0f && out.compensator[1].a2 > 0.0f); /* pole-zero */
    assert_true(out.compensator[2].rate_gain > 0.0f);                          /* preview */
}

static void damage_is_refused(void **state)
{
    (void)state;
    rig_device_record in = sample_record(), out;
    rig_record_error error;
    size_t n = written(&in);

    memset(bytes, 0, sizeof bytes); /* QEMU's unprogrammed flash */
    assert_int_equal(rig_device_record_read(bytes, sizeof bytes, &out, &error),
                     RIG_RECORD_ERR_MAGIC);
    memset(bytes, 0xFF, sizeof bytes); /* a real part's erased flash */
    assert_int_equal(rig_device_record_read(bytes, sizeof bytes, &out, &error),
                     RIG_RECORD_ERR_MAGIC);

    n = written(&in);
    bytes[8] = 1; /* version 1: the compensator designed at boot, no coefficients */
    assert_int_equal(rig_device_record_read(bytes, n, &out, &error), RIG_RECORD_ERR_VERSION);
    bytes[8] = 3;
    assert_int_equal(rig_device_record_read(bytes, n, &out, &error), RIG_RECORD_ERR_VERSION);

    n = written(&in);
    assert_int_equal(rig_device_record_read(bytes, n - 1u, &out, &error), RIG_RECORD_ERR_LENGTH);

    for (size_t at = 12; at < n; at += 37) { /* any flipped bit after the magic and version */
        n = written(&in);
        bytes[at] ^= 0x10;
        rig_record_result r = rig_device_record_read(bytes, n, &out, &error);
        assert_true(r == RIG_RECORD_ERR_CRC || r == RIG_RECORD_ERR_LENGTH ||
                    r == RIG_RECORD_ERR_FIELD);
        assert_int_not_equal(r, RIG_RECORD_OK);
    }
}

static void unusable_values_are_named(void **state)
{
    (void)state;
    rig_device_record in = sample_record(), out;
    rig_record_error error;

    /* The writer designs the compensator, so it writes no record for a device it refuses;
     * the reader's checks are reached by changing a written record's bytes. */
    in.device.joint[1].kp = -1.0;
    assert_int_equal(rig_device_record_write(&in, bytes, sizeof bytes), RIG_RECORD_ERR_FIELD);
    in = sample_record();
    size_t n = written(&in);
    put_f64_at(JOINTS_AT + 1 * JOINT_BYTES, -1.0); /* joint 1's kp */
    reseal(n);
    assert_int_equal(rig_device_record_read(bytes, n, &out, &error), RIG_RECORD_ERR_FIELD);
    assert_string_equal(error.field, "kp");
    assert_int_equal(error.joint, 1);

    /* Coefficients a generator cannot run: G(z) with a pole outside the unit circle, or not
     * a number. Refused by the decoder itself, without the design. */
    const struct { int joint, k; float value; } unusable[] = {
        {1, 3, 1.5f}, {1, 2, 2.5f}, {1, 0, NAN}, {1, 1, INFINITY}, {2, 4, -1.0f}, {2, 5, NAN}};
    for (size_t i = 0; i < sizeof unusable / sizeof unusable[0]; i++) {
        n = written(&in);
        put_f32_at(coefficient_at(unusable[i].joint, unusable[i].k), unusable[i].value);
        reseal(n);
        assert_int_equal(rig_device_record_decode(bytes, n, &out, &error), RIG_RECORD_ERR_FIELD);
        assert_string_equal(error.field, "compensator_coefficients");
        assert_int_equal(error.joint, unusable[i].joint);
    }
    /* Usable, but not the design of the record's gains: the decoder cannot tell (a generator
     * trusts the CRC), the host's read does. Joint 0's are unused (compensator off). */
    n = written(&in);
    float g0;
    memcpy(&g0, &bytes[coefficient_at(1, 0)], sizeof g0);
    put_f32_at(coefficient_at(1, 0), nextafterf(g0, 0.0f));
    reseal(n);
    assert_int_equal(rig_device_record_decode(bytes, n, &out, &error), RIG_RECORD_OK);
    assert_int_equal(rig_device_record_read(bytes, n, &out, &error), RIG_RECORD_ERR_FIELD);
    assert_string_equal(error.field, "compensator_coefficients");
    assert_int_equal(error.joint, 1);

    in = sample_record();
    in.sim.joint[2].kv = NAN;
    n = written(&in);
    assert_int_equal(rig_device_record_read(bytes, n, &out, &error), RIG_RECORD_ERR_FIELD);
    assert_string_equal(error.field, "sim");
    assert_int_equal(error.joint, 2);

    in = sample_record();
    n = written(&in);
    bytes[16] = 0x80; /* an unknown flag */
    reseal(n);
    assert_int_equal(rig_device_record_read(bytes, n, &out, &error), RIG_RECORD_ERR_FIELD);
    assert_string_equal(error.field, "flags");

    n = written(&in);
    bytes[10] = 9; /* hal */
    reseal(n);
    assert_int_equal(rig_device_record_read(bytes, n, &out, &error), RIG_RECORD_ERR_FIELD);
    assert_string_equal(error.field, "hal");

    in = sample_record();
    in.device.joint_count = 0;
    assert_int_equal(rig_device_record_write(&in, bytes, sizeof bytes), RIG_RECORD_ERR_FIELD);
    in = sample_record();
    assert_int_equal(rig_device_record_write(&in, bytes, 100), RIG_RECORD_ERR_SPACE);
}

/* A CANopen record: the sample's device in position mode with the master's section, every
 * setting distinct so that none can be read in another's place. */
static rig_device_record can_record(void)
{
    rig_device_record r = sample_record();
    r.hal = RIG_RECORD_HAL_CAN;
    r.device.mode = RIG_OUTPUT_POSITION;
    memset(&r.can, 0, sizeof r.can);
    rig_can_master_config *m = &r.can;
    rig_can_master_config_defaults(m);
    m->axis_count = 3;
    m->period_us = 1000u;
    m->heartbeat_producer_ms = 101;
    m->heartbeat_timeout_ms = 351;
    m->master_node_id = 126;
    m->master_heartbeat_ms = 99;
    m->drive_consumer_timeout_ms = 333;
    m->silent_cycles = 11;
    m->boot_timeout_ms = 2001;
    m->sdo_timeout_ms = 501;
    m->enable_timeout_ms = 2002;
    m->fault_reset_attempts = 3;
    m->pdo_setup = RIG_CAN_PDO_VERIFY;
    m->device_type = 0x00020192u;
    for (int k = 0; k < 4; k++) m->identity[k] = 0x1000u + (uint32_t)k;
    m->identity_check = 0x5u;
    m->sync_counter = 10;
    m->cycle_echo = 0x20010008u;
    m->late_limit = 4;
    for (int j = 0; j < 3; j++) {
        m->axis[j].node_id = (uint8_t)(5 + j);
        m->axis[j].counts_per_rad = 2670177.7 * (j == 1 ? -1.0 : 1.0) + j;
        /* What the writer derives from the joint's acceleration limit (11.8 + j rad/s^2). */
        m->axis[j].quick_stop_decel = (uint32_t)((11.8 + j) * fabs(m->axis[j].counts_per_rad));
    }
    return r;
}

static void can_section_round_trip_and_checks(void **state)
{
    (void)state;
    rig_device_record in = can_record(), out;
    rig_record_error error;
    size_t n = written(&in);
    assert_int_equal(n, 20 + 54 + 3 * JOINT_BYTES + 21 * 4 + 3 * 16 + 4);
    assert_int_equal(rig_device_record_read(bytes, n, &out, &error), RIG_RECORD_OK);
    assert_int_equal(out.hal, RIG_RECORD_HAL_CAN);
    assert_memory_equal(&out.device, &in.device, sizeof in.device);
    assert_memory_equal(&out.can, &in.can, sizeof in.can);

    /* The master's quick stop ramps (0x6085) are the joints' acceleration limits: the writer
     * derives them (another one in its input is not written), the host's reader checks them. */
    for (int j = 0; j < 3; j++) in.can.axis[j].quick_stop_decel = 99u + (uint32_t)j;
    assert_int_equal(written(&in), n);
    assert_int_equal(rig_device_record_read(bytes, n, &out, &error), RIG_RECORD_OK);
    rig_device_record derived = can_record();
    assert_memory_equal(&out.can, &derived.can, sizeof out.can);
    in.device.joint[1].accel_limit = 2.5; /* its 0x6085 follows: 2.5 x 2670176.7, rounded down */
    n = written(&in);
    assert_int_equal(rig_device_record_read(bytes, n, &out, &error), RIG_RECORD_OK);
    assert_int_equal(out.can.axis[1].quick_stop_decel, 6675441u);
    /* Joint 2's ramp one count/s^2 steeper than its limit (the record of another cell, or a
     * hand's): the generator would run it, the host refuses it; 0 (no ramp) nobody runs. */
    size_t ramp_at = JOINTS_AT + 3 * JOINT_BYTES + 21 * 4 + 16 + 12;
    bytes[ramp_at] = (uint8_t)(bytes[ramp_at] + 1u); /* 6675441 ends in 0xF1: no carry */
    reseal(n);
    assert_int_equal(rig_device_record_decode(bytes, n, &out, &error), RIG_RECORD_OK);
    assert_int_equal(out.can.axis[1].quick_stop_decel, 6675442u);
    assert_int_equal(rig_device_record_check_backend(&out, &error), RIG_RECORD_OK);
    assert_int_equal(rig_device_record_read(bytes, n, &out, &error), RIG_RECORD_ERR_FIELD);
    assert_string_equal(error.field, "quick_stop_decel");
    assert_int_equal(error.joint, 1);
    memset(&bytes[ramp_at], 0, 4);
    reseal(n);
    assert_int_equal(rig_device_record_decode(bytes, n, &out, &error), RIG_RECORD_OK);
    assert_int_equal(rig_device_record_check_backend(&out, &error), RIG_RECORD_ERR_FIELD);
    assert_string_equal(error.field, "can");
    in = can_record();

    /* Decoding alone does not run the back-end's checks; rig_device_record_read does. */
    in.can.axis[2].node_id = in.can.axis[0].node_id; /* a node twice */
    n = written(&in);
    assert_int_equal(rig_device_record_decode(bytes, n, &out, &error), RIG_RECORD_OK);
    assert_int_equal(rig_device_record_check_backend(&out, &error), RIG_RECORD_ERR_FIELD);
    assert_string_equal(error.field, "can");
    assert_int_equal(rig_device_record_read(bytes, n, &out, &error), RIG_RECORD_ERR_FIELD);
    assert_string_equal(error.field, "can");

    /* No master heartbeat: the master accepts it (rig-play on SocketCAN), the image's record
     * does not (its fatal path relies on the drives' consumer of it). */
    in = can_record();
    in.can.master_heartbeat_ms = 0;
    assert_int_equal(rig_can_master_config_check(&in.can), RIG_CAN_OK);
    n = written(&in);
    assert_int_equal(rig_device_record_read(bytes, n, &out, &error), RIG_RECORD_ERR_FIELD);
    assert_string_equal(error.field, "can.master_heartbeat_ms");

    in = can_record();
    in.device.period_ns = 1000500u; /* not whole microseconds: no 0x60C2 for it */
    n = written(&in);
    assert_int_equal(rig_device_record_decode(bytes, n, &out, &error), RIG_RECORD_ERR_FIELD);
    assert_string_equal(error.field, "period_ns");

    /* A value wider than its field: the master node id's word (the 3rd setting) at 0x17E
     * (its 126 and 0x100). */
    in = can_record();
    n = written(&in);
    size_t settings = JOINTS_AT + 3 * JOINT_BYTES;
    bytes[settings + 2 * 4 + 1] = 0x01;
    reseal(n);
    assert_int_equal(rig_device_record_decode(bytes, n, &out, &error), RIG_RECORD_ERR_FIELD);
    assert_string_equal(error.field, "can");
    n = written(&in);
    bytes[settings + 21 * 4 + 16 + 1] = 0x01; /* joint 2's node id: 0x106 */
    reseal(n);
    assert_int_equal(rig_device_record_decode(bytes, n, &out, &error), RIG_RECORD_ERR_FIELD);
    assert_string_equal(error.field, "node_id");
    assert_int_equal(error.joint, 1);

    /* A zero scale: the master has no counts for it. */
    in = can_record();
    in.can.axis[1].counts_per_rad = 0.0;
    n = written(&in);
    assert_int_equal(rig_device_record_read(bytes, n, &out, &error), RIG_RECORD_ERR_FIELD);
    assert_string_equal(error.field, "can");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(round_trip_is_exact),
        cmocka_unit_test(damage_is_refused),
        cmocka_unit_test(unusable_values_are_named),
        cmocka_unit_test(can_section_round_trip_and_checks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
