#include "rig_device_record.h"

#include <string.h>

#include "rig_crc32.h"

static const uint8_t record_magic[8] = {'R', 'I', 'G', 'D', 'E', 'V', 0, 1};

/* Sizes of the fixed parts (see the layout in the header). */
#define HEAD_BYTES 20u   /* magic, version, hal, length, flags */
#define DEVICE_BYTES 54u /* joint_count, period_ns, mode, model, three tick counts */
#define DEVICE_JOINT_BYTES (12u * 8u + 4u + 6u * 4u) /* the config, then the coefficients */
#define SIM_JOINT_BYTES (7u * 8u + 2u * 4u)
#define CAN_BYTES (21u * 4u)  /* the master's settings, a u32 each */
#define CAN_JOINT_BYTES (4u + 8u + 4u) /* node id, counts_per_rad, quick_stop_decel */
#define CRC_BYTES 4u

static size_t record_length(rig_record_hal hal, uint16_t joints)
{
    size_t n = HEAD_BYTES + DEVICE_BYTES + joints * DEVICE_JOINT_BYTES + CRC_BYTES;
    if (hal == RIG_RECORD_HAL_SIM) n += joints * SIM_JOINT_BYTES;
    if (hal == RIG_RECORD_HAL_CAN) n += CAN_BYTES + joints * CAN_JOINT_BYTES;
    return n;
}

typedef struct cursor {
    uint8_t *out;       /* writing */
    const uint8_t *in;  /* reading */
    size_t at;
} cursor;

static void put_u16(cursor *c, uint16_t v)
{
    c->out[c->at++] = (uint8_t)v;
    c->out[c->at++] = (uint8_t)(v >> 8);
}

static void put_u32(cursor *c, uint32_t v)
{
    for (int i = 0; i < 4; i++) c->out[c->at++] = (uint8_t)(v >> (8 * i));
}

static void put_f64(cursor *c, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    for (int i = 0; i < 8; i++) c->out[c->at++] = (uint8_t)(bits >> (8 * i));
}

static void put_f32(cursor *c, float v)
{
    uint32_t bits;
    memcpy(&bits, &v, sizeof bits);
    put_u32(c, bits);
}

/* The tick's compensator coefficients (rig_compensator_coefficients), in their order. */
static void put_coefficients(cursor *c, const rig_compensator_coefficients *k)
{
    const float v[6] = {k->g0, k->g1, k->a1, k->a2, k->rate_gain, k->accel_gain};
    for (int i = 0; i < 6; i++) put_f32(c, v[i]);
}

static uint16_t get_u16(cursor *c)
{
    uint16_t v = (uint16_t)(c->in[c->at] | (c->in[c->at + 1] << 8));
    c->at += 2;
    return v;
}

static uint32_t get_u32(cursor *c)
{
    uint32_t v = 0;
    for (int i = 0; i < 4; i++) v |= (uint32_t)c->in[c->at++] << (8 * i);
    return v;
}

static float get_f32(cursor *c)
{
    uint32_t bits = get_u32(c);
    float v;
    memcpy(&v, &bits, sizeof v);
    return v;
}

static void get_coefficients(cursor *c, rig_compensator_coefficients *k)
{
    float v[6];
    for (int i = 0; i < 6; i++) v[i] = get_f32(c);
    *k = (rig_compensator_coefficients){v[0], v[1], v[2], v[3], v[4], v[5]};
}

static double get_f64(cursor *c)
{
    uint64_t bits = 0;
    for (int i = 0; i < 8; i++) bits |= (uint64_t)c->in[c->at++] << (8 * i);
    double v;
    memcpy(&v, &bits, sizeof v);
    return v;
}

int32_t rig_device_record_write(const rig_device_record *record, uint8_t *out, size_t size)
{
    const rig_device_config *d = &record->device;
    if (d->joint_count < 1 || d->joint_count > RIG_MAX_JOINTS) return RIG_RECORD_ERR_FIELD;
    if (record->hal < RIG_RECORD_HAL_SIM || record->hal > RIG_RECORD_HAL_CAN) {
        return RIG_RECORD_ERR_FIELD;
    }
    if (record->hal == RIG_RECORD_HAL_SIM && record->sim.joint_count != d->joint_count) {
        return RIG_RECORD_ERR_FIELD;
    }
    size_t length = record_length(record->hal, d->joint_count);
    if (length > size || length > RIG_DEVICE_RECORD_MAX_SIZE) return RIG_RECORD_ERR_SPACE;
    /* The compensator designed here, on the host, from the record's own gains: the generator
     * runs these coefficients as they are. */
    rig_compensator_coefficients designed[RIG_MAX_JOINTS];
    int bad_joint;
    const char *field, *allowed;
    if (rig_device_config_design(d, designed, &bad_joint, &field, &allowed) != 0) {
        return RIG_RECORD_ERR_FIELD;
    }

    cursor c = {.out = out, .in = NULL, .at = 0};
    memcpy(out, record_magic, sizeof record_magic);
    c.at = sizeof record_magic;
    put_u16(&c, RIG_DEVICE_RECORD_VERSION);
    put_u16(&c, (uint16_t)record->hal);
    put_u32(&c, (uint32_t)length);
    put_u32(&c, record->flags);

    put_u16(&c, d->joint_count);
    put_u32(&c, d->period_ns);
    put_u32(&c, (uint32_t)d->mode);
    for (size_t i = 0, ended = 0; i < RIG_MODEL_NAME_SIZE; i++) {
        ended = ended || d->robot_model[i] == '\0';
        out[c.at++] = ended ? 0u : (uint8_t)d->robot_model[i]; /* NUL-padded */
    }
    put_u32(&c, d->feedback_stale_ticks);
    put_u32(&c, d->encoder_frozen_ticks);
    put_u32(&c, d->saturation_fault_ticks);
    for (int j = 0; j < d->joint_count; j++) {
        const rig_joint_config *q = &d->joint[j];
        put_f64(&c, q->kp);
        put_f64(&c, q->kv);
        put_f64(&c, q->mu1);
        put_f64(&c, q->mu2);
        put_u32(&c, (uint32_t)q->compensator);
        put_f64(&c, q->accel_limit);
        put_f64(&c, q->position_min);
        put_f64(&c, q->position_max);
        put_f64(&c, q->following_error_limit);
        put_f64(&c, q->start_tolerance);
        put_f64(&c, q->encoder_frozen_motion);
        put_f64(&c, q->volts_per_rad_s);
        put_f64(&c, q->volts_limit);
        put_coefficients(&c, &designed[j]);
    }
    if (record->hal == RIG_RECORD_HAL_SIM) {
        for (int j = 0; j < d->joint_count; j++) {
            const rig_sim_joint_config *s = &record->sim.joint[j];
            put_f64(&c, s->kp);
            put_f64(&c, s->kv);
            put_f64(&c, s->initial_position);
            put_f64(&c, s->velocity_per_volt);
            put_f64(&c, s->dac_range_volts);
            put_u32(&c, s->dac_bits);
            put_u32(&c, s->encoder_counts_per_rev);
            put_f64(&c, s->drive_velocity_limit);
            put_f64(&c, s->accel_saturation);
        }
    }
    if (record->hal == RIG_RECORD_HAL_CAN) {
        const rig_can_master_config *m = &record->can;
        const uint32_t settings[21] = {
            m->heartbeat_producer_ms, m->heartbeat_timeout_ms, m->master_node_id,
            m->master_heartbeat_ms, m->drive_consumer_timeout_ms, m->silent_cycles,
            m->boot_timeout_ms, m->sdo_timeout_ms, m->enable_timeout_ms,
            m->fault_reset_attempts, (uint32_t)m->pdo_setup, m->device_type, m->identity[0],
            m->identity[1], m->identity[2], m->identity[3], m->identity_check,
            m->sync_counter, m->cycle_echo, m->late_limit, 0u /* reserved */};
        for (unsigned k = 0; k < 21u; k++) put_u32(&c, settings[k]);
        for (int j = 0; j < d->joint_count; j++) {
            put_u32(&c, m->axis[j].node_id);
            put_f64(&c, m->axis[j].counts_per_rad);
            /* The drive's quick stop ramp from the joint's own limit (one limit, not two), here
             * on the host: the generator reads it as it is. */
            put_u32(&c, rig_can_quick_stop_decel(d->joint[j].accel_limit,
                                                 m->axis[j].counts_per_rad));
        }
    }
    if (c.at + CRC_BYTES != length) return RIG_RECORD_ERR_SPACE; /* the layout's own sizes */
    put_u32(&c, rig_crc32(0u, out, c.at));
    return (int32_t)c.at;
}

static rig_record_result field_error(rig_record_error *error, const char *field, int joint)
{
    error->field = field;
    error->joint = joint;
    return RIG_RECORD_ERR_FIELD;
}

rig_record_result rig_device_record_decode(const uint8_t *bytes, size_t size,
                                           rig_device_record *record, rig_record_error *error)
{
    error->field = "";
    error->joint = -1;
    memset(record, 0, sizeof *record);
    if (size < HEAD_BYTES + DEVICE_BYTES) return RIG_RECORD_ERR_MAGIC;
    if (memcmp(bytes, record_magic, sizeof record_magic) != 0) return RIG_RECORD_ERR_MAGIC;
    cursor c = {.out = NULL, .in = bytes, .at = sizeof record_magic};
    if (get_u16(&c) != RIG_DEVICE_RECORD_VERSION) return RIG_RECORD_ERR_VERSION;
    uint16_t hal = get_u16(&c);
    if (hal < RIG_RECORD_HAL_SIM || hal > RIG_RECORD_HAL_CAN) return field_error(error, "hal", -1);
    record->hal = (rig_record_hal)hal;
    uint32_t length = get_u32(&c);
    record->flags = get_u32(&c);
    if (record->flags & ~RIG_RECORD_FLAG_AUTOSTART) return field_error(error, "flags", -1);

    rig_device_config *d = &record->device;
    d->joint_count = get_u16(&c);
    if (d->joint_count < 1 || d->joint_count > RIG_MAX_JOINTS) {
        return field_error(error, "joint_count", -1);
    }
    if (length != record_length(record->hal, d->joint_count) || length > size) {
        return RIG_RECORD_ERR_LENGTH;
    }
    cursor crc_at = {.out = NULL, .in = bytes, .at = length - CRC_BYTES};
    if (rig_crc32(0u, bytes, length - CRC_BYTES) != get_u32(&crc_at)) return RIG_RECORD_ERR_CRC;

    d->period_ns = get_u32(&c);
    uint32_t mode = get_u32(&c);
    if (mode > RIG_OUTPUT_VELOCITY) return field_error(error, "mode", -1);
    d->mode = (rig_output_mode)mode;
    memcpy(d->robot_model, bytes + c.at, RIG_MODEL_NAME_SIZE);
    d->robot_model[RIG_MODEL_NAME_SIZE] = '\0';
    c.at += RIG_MODEL_NAME_SIZE;
    d->feedback_stale_ticks = get_u32(&c);
    d->encoder_frozen_ticks = get_u32(&c);
    d->saturation_fault_ticks = get_u32(&c);
    for (int j = 0; j < d->joint_count; j++) {
        rig_joint_config *q = &d->joint[j];
        q->kp = get_f64(&c);
        q->kv = get_f64(&c);
        q->mu1 = get_f64(&c);
        q->mu2 = get_f64(&c);
        uint32_t compensator = get_u32(&c);
        if (compensator > RIG_COMPENSATOR_PREVIEW_INVERSE) {
            return field_error(error, "compensator", j);
        }
        q->compensator = (rig_compensator_mode)compensator;
        q->accel_limit = get_f64(&c);
        q->position_min = get_f64(&c);
        q->position_max = get_f64(&c);
        q->following_error_limit = get_f64(&c);
        q->start_tolerance = get_f64(&c);
        q->encoder_frozen_motion = get_f64(&c);
        q->volts_per_rad_s = get_f64(&c);
        q->volts_limit = get_f64(&c);
        get_coefficients(&c, &record->compensator[j]);
    }
    int joint = -1;
    const char *field = "", *allowed = "";
    if (rig_device_config_explain_designed(d, record->compensator, &joint, &field, &allowed) !=
        0) {
        return field_error(error, field, joint);
    }

    if (record->hal == RIG_RECORD_HAL_SIM) {
        rig_sim_config *s = &record->sim;
        s->joint_count = d->joint_count;
        s->period_s = (double)d->period_ns * 1e-9;
        s->mode = d->mode;
        for (int j = 0; j < d->joint_count; j++) {
            rig_sim_joint_config *q = &s->joint[j];
            q->kp = get_f64(&c);
            q->kv = get_f64(&c);
            q->initial_position = get_f64(&c);
            q->velocity_per_volt = get_f64(&c);
            q->dac_range_volts = get_f64(&c);
            q->dac_bits = get_u32(&c);
            q->encoder_counts_per_rev = get_u32(&c);
            q->drive_velocity_limit = get_f64(&c);
            q->accel_saturation = get_f64(&c);
        }
    }
    if (record->hal == RIG_RECORD_HAL_CAN) {
        if (d->period_ns % 1000u != 0u) return field_error(error, "period_ns", -1);
        rig_can_master_config *m = &record->can;
        uint32_t v[21];
        for (unsigned k = 0; k < 21u; k++) v[k] = get_u32(&c);
        /* Each value must fit its field as written: a wider one is not this record's. */
        static const uint32_t most[21] = {
            0xFFFFu, UINT32_MAX, 0xFFu, 0xFFFFu, 0xFFFFu, UINT32_MAX, UINT32_MAX, UINT32_MAX,
            UINT32_MAX, 0xFFu, RIG_CAN_PDO_VERIFY, UINT32_MAX, UINT32_MAX, UINT32_MAX,
            UINT32_MAX, UINT32_MAX, 0xFu, 0xFFu, UINT32_MAX, 0xFFFFu, 0u};
        for (unsigned k = 0; k < 21u; k++) {
            if (v[k] > most[k]) return field_error(error, "can", -1);
        }
        m->axis_count = d->joint_count;
        m->period_us = d->period_ns / 1000u;
        m->heartbeat_producer_ms = (uint16_t)v[0];
        m->heartbeat_timeout_ms = v[1];
        m->master_node_id = (uint8_t)v[2];
        m->master_heartbeat_ms = (uint16_t)v[3];
        m->drive_consumer_timeout_ms = (uint16_t)v[4];
        m->silent_cycles = v[5];
        m->boot_timeout_ms = v[6];
        m->sdo_timeout_ms = v[7];
        m->enable_timeout_ms = v[8];
        m->fault_reset_attempts = (uint8_t)v[9];
        m->pdo_setup = (rig_can_pdo_setup)v[10];
        m->device_type = v[11];
        for (int k = 0; k < 4; k++) m->identity[k] = v[12 + k];
        m->identity_check = (uint8_t)v[16];
        m->sync_counter = (uint8_t)v[17];
        m->cycle_echo = v[18];
        m->late_limit = (uint16_t)v[19];
        for (int j = 0; j < d->joint_count; j++) {
            uint32_t node = get_u32(&c);
            if (node > 0xFFu) return field_error(error, "node_id", j);
            m->axis[j].node_id = (uint8_t)node;
            m->axis[j].counts_per_rad = get_f64(&c);
            m->axis[j].quick_stop_decel = get_u32(&c);
        }
    }
    return RIG_RECORD_OK;
}

rig_record_result rig_device_record_check_backend(const rig_device_record *record,
                                                  rig_record_error *error)
{
    error->field = "";
    error->joint = -1;
    if (record->hal == RIG_RECORD_HAL_SIM) {
        int joint = -1;
        rig_sim probe;
        if (rig_sim_init(&probe, &record->sim, &joint) != 0) {
            return field_error(error, "sim", joint);
        }
    }
    if (record->hal == RIG_RECORD_HAL_CAN &&
        rig_can_master_config_check(&record->can) != RIG_CAN_OK) {
        return field_error(error, "can", -1);
    }
    /* The generator's fatal path takes CAN1 off the bus: its drives then stop only by their
     * consumer of the master's heartbeat (stm32f4_backend_can.c), so a record for it needs
     * one. rig-play on SocketCAN may run without (its process ends the drives' motion). */
    if (record->hal == RIG_RECORD_HAL_CAN && record->can.master_heartbeat_ms == 0u) {
        return field_error(error, "can.master_heartbeat_ms", -1);
    }
    return RIG_RECORD_OK;
}

rig_record_result rig_device_record_read(const uint8_t *bytes, size_t size,
                                         rig_device_record *record, rig_record_error *error)
{
    rig_record_result r = rig_device_record_decode(bytes, size, record, error);
    if (r == RIG_RECORD_OK) r = rig_device_record_check_backend(record, error);
    if (r != RIG_RECORD_OK) return r;
    /* What a generator cannot check without the design: the coefficients are its gains'. */
    rig_compensator_coefficients designed[RIG_MAX_JOINTS];
    int joint;
    const char *field, *allowed;
    if (rig_device_config_design(&record->device, designed, &joint, &field, &allowed) != 0) {
        return field_error(error, field, joint);
    }
    for (int j = 0; j < record->device.joint_count; j++) {
        if (memcmp(&designed[j], &record->compensator[j], sizeof designed[j]) != 0) {
            return field_error(error, "compensator_coefficients", j);
        }
    }
    /* And that each drive's quick stop ramps at its joint's acceleration limit. */
    for (int j = 0; record->hal == RIG_RECORD_HAL_CAN && j < record->device.joint_count; j++) {
        if (record->can.axis[j].quick_stop_decel !=
            rig_can_quick_stop_decel(record->device.joint[j].accel_limit,
                                     record->can.axis[j].counts_per_rad)) {
            return field_error(error, "quick_stop_decel", j);
        }
    }
    return RIG_RECORD_OK;
}

const char *rig_record_result_name(rig_record_result result)
{
    switch (result) {
    case RIG_RECORD_OK: return "ok";
    case RIG_RECORD_ERR_SPACE: return "no room for the record";
    case RIG_RECORD_ERR_MAGIC: return "no device record (erased, or not a record)";
    case RIG_RECORD_ERR_VERSION: return "unknown record version";
    case RIG_RECORD_ERR_LENGTH: return "record length does not match its joint count";
    case RIG_RECORD_ERR_CRC: return "record CRC mismatch";
    case RIG_RECORD_ERR_FIELD: return "unusable value";
    }
    return "unknown";
}
