#include "rig_link_messages.h"

#include <string.h>

#include "rig_td_layout.h"

void rig_link_put_status(rig_link_frame *frame, const rig_link_status *status)
{
    uint8_t *p = frame->payload;
    frame->type = RIG_LINK_REPLY_STATUS;
    frame->length = RIG_LINK_STATUS_SIZE;
    p[0] = status->state;
    p[1] = status->fault;
    p[2] = status->fault_joint;
    p[3] = status->plan_state;
    rig_td_put_u32(p + 4, status->fault_detail);
    rig_td_put_f64(p + 8, status->fault_value);
    rig_td_put_f64(p + 16, status->fault_limit);
    rig_td_put_u32(p + 24, status->samples_played);
    rig_td_put_u32(p + 28, status->plan_samples);
    rig_td_put_u32(p + 32, status->plan_size);
    rig_td_put_u32(p + 36, status->plan_crc);
    rig_td_put_u32(p + 40, status->next_sequence);
    rig_td_put_u32(p + 44, status->tick);
}

int rig_link_get_status(const rig_link_frame *frame, rig_link_status *status)
{
    const uint8_t *p = frame->payload;
    if (frame->type != RIG_LINK_REPLY_STATUS || frame->length != RIG_LINK_STATUS_SIZE) return -1;
    status->state = p[0];
    status->fault = p[1];
    status->fault_joint = p[2];
    status->plan_state = p[3];
    status->fault_detail = rig_td_get_u32(p + 4);
    status->fault_value = rig_td_get_f64(p + 8);
    status->fault_limit = rig_td_get_f64(p + 16);
    status->samples_played = rig_td_get_u32(p + 24);
    status->plan_samples = rig_td_get_u32(p + 28);
    status->plan_size = rig_td_get_u32(p + 32);
    status->plan_crc = rig_td_get_u32(p + 36);
    status->next_sequence = rig_td_get_u32(p + 40);
    status->tick = rig_td_get_u32(p + 44);
    return 0;
}

void rig_link_put_refusal(rig_link_frame *frame, const rig_link_refusal *refusal)
{
    uint8_t *p = frame->payload;
    frame->type = RIG_LINK_REPLY_REFUSED;
    frame->length = RIG_LINK_REFUSAL_SIZE;
    p[0] = refusal->command;
    p[1] = refusal->reason;
    p[2] = refusal->kind;
    p[3] = refusal->joint;
    rig_td_put_u32(p + 4, refusal->detail);
    rig_td_put_u32(p + 8, refusal->where);
}

int rig_link_get_refusal(const rig_link_frame *frame, rig_link_refusal *refusal)
{
    const uint8_t *p = frame->payload;
    if (frame->type != RIG_LINK_REPLY_REFUSED || frame->length != RIG_LINK_REFUSAL_SIZE) return -1;
    refusal->command = p[0];
    refusal->reason = p[1];
    refusal->kind = p[2];
    refusal->joint = p[3];
    refusal->detail = rig_td_get_u32(p + 4);
    refusal->where = rig_td_get_u32(p + 8);
    return 0;
}

static uint32_t float_bits(float value)
{
    uint32_t bits;
    memcpy(&bits, &value, sizeof bits);
    return bits;
}

static float bits_float(uint32_t bits)
{
    float value;
    memcpy(&value, &bits, sizeof value);
    return value;
}

void rig_link_put_telemetry(rig_link_frame *frame, const rig_telemetry_record *record,
                            uint16_t joint_count)
{
    uint8_t *p = frame->payload;
    if (joint_count > RIG_MAX_JOINTS) joint_count = RIG_MAX_JOINTS;
    frame->type = RIG_LINK_TELEMETRY;
    frame->length = (uint16_t)RIG_LINK_TELEMETRY_SIZE(joint_count);
    rig_td_put_u32(p, record->tick);
    p[4] = record->state;
    p[5] = record->fault;
    rig_td_put_u16(p + 6, record->saturated_mask);
    rig_td_put_u32(p + 8, record->sample_index);
    rig_td_put_u32(p + 12, float_bits(record->rate));
    rig_td_put_f64(p + 16, rig_telemetry_plan_position(record));
    p[24] = (uint8_t)joint_count;
    uint8_t *at = p + 25;
    /* The four per-joint arrays, in their order on the wire, in radians (V for a velocity
     * command): the runtime's fixed point converted here, in the main loop, exactly (a rig_pos
     * of less than 2^21 rad is a double). */
    const rig_pos *arrays[3] = {record->reference, record->compensated, record->feedback};
    for (int which = 0; which < 3; which++) {
        const rig_pos *values = arrays[which];
        for (uint16_t j = 0; j < joint_count; j++, at += 8) {
            rig_td_put_f64(at, rig_pos_to_rad(values[j]));
        }
    }
    for (uint16_t j = 0; j < joint_count; j++, at += 8) {
        rig_td_put_f64(at, rig_telemetry_command(record, j));
    }
}

int rig_link_get_telemetry(const rig_link_frame *frame, rig_telemetry_record *record,
                           uint16_t *joint_count)
{
    const uint8_t *p = frame->payload;
    if (frame->type != RIG_LINK_TELEMETRY || frame->length < RIG_LINK_TELEMETRY_SIZE(0)) return -1;
    uint16_t joints = p[24];
    if (joints > RIG_MAX_JOINTS || frame->length != RIG_LINK_TELEMETRY_SIZE(joints)) return -1;
    memset(record, 0, sizeof *record);
    record->tick = rig_td_get_u32(p);
    record->state = p[4];
    record->fault = p[5];
    record->saturated_mask = rig_td_get_u16(p + 6);
    record->sample_index = rig_td_get_u32(p + 8);
    record->rate = bits_float(rig_td_get_u32(p + 12));
    double plan_position = rig_td_get_f64(p + 16);
    record->phase = (float)(plan_position - (double)record->sample_index);
    const uint8_t *at = p + 25;
    rig_pos *arrays[3] = {record->reference, record->compensated, record->feedback};
    for (int which = 0; which < 3; which++) {
        rig_pos *values = arrays[which];
        for (uint16_t j = 0; j < joints; j++, at += 8) values[j] = rig_pos_from_rad(rig_td_get_f64(at));
    }
    /* The wire does not say which command it was: both fields hold it (RIG_TELEMETRY_WIRE). */
    record->mode = RIG_TELEMETRY_WIRE;
    for (uint16_t j = 0; j < joints; j++, at += 8) {
        double command = rig_td_get_f64(at);
        record->command_position[j] = rig_pos_from_rad(command);
        record->command_volts[j] = (float)command;
    }
    *joint_count = joints;
    return 0;
}
