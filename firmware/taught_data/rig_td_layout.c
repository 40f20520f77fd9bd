#include "rig_td_layout.h"

#include <math.h>
#include <string.h>

#include "rig_crc32.h"

const uint8_t rig_td_magic[RIG_TD_MAGIC_SIZE] = {'R', 'I', 'G', 'T', 'D', 0x1A, '\n', 0x00};

void rig_td_put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

void rig_td_put_u32(uint8_t *p, uint32_t v)
{
    for (int i = 0; i < 4; i++) {
        p[i] = (uint8_t)((v >> (8 * i)) & 0xFFu);
    }
}

static void put_u64(uint8_t *p, uint64_t v)
{
    for (int i = 0; i < 8; i++) {
        p[i] = (uint8_t)((v >> (8 * i)) & 0xFFu);
    }
}

static uint64_t get_u64(const uint8_t *p)
{
    uint64_t v = 0;
    for (int i = 7; i >= 0; i--) {
        v = (v << 8) | p[i];
    }
    return v;
}

/* memcpy through an integer keeps the byte order explicit on any host and avoids the
 * undefined behaviour of pointer casts. */
void rig_td_put_f64(uint8_t *p, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    put_u64(p, bits);
}

uint16_t rig_td_get_u16(const uint8_t *p)
{
    return (uint16_t)(p[0] | (p[1] << 8));
}

uint32_t rig_td_get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
           ((uint32_t)p[3] << 24);
}

double rig_td_get_f64(const uint8_t *p)
{
    uint64_t bits = get_u64(p);
    double v;
    memcpy(&v, &bits, sizeof v);
    return v;
}

static int name_is_printable(const char *name)
{
    size_t length = strlen(name);
    if (length > RIG_TD_NAME_SIZE) {
        return 0;
    }
    for (size_t i = 0; i < length; i++) {
        unsigned char c = (unsigned char)name[i];
        if (c < 0x20 || c > 0x7E) {
            return 0;
        }
    }
    return 1;
}

static rig_td_result fail(const char *name, uint32_t at, rig_td_result why, const char **field,
                          uint32_t *offset)
{
    *field = name;
    *offset = at;
    return why;
}

int rig_td_version_known(uint16_t version)
{
    return version >= 1 && version <= 3;
}

rig_td_result rig_td_validate_header(const rig_td_header *h, const char **field,
                                     uint32_t *offset)
{
    if (!rig_td_version_known(h->format_version)) {
        return fail("format_version", RIG_TD_OFF_VERSION, RIG_TD_ERR_UNKNOWN_VERSION, field,
                    offset);
    }
    /* The format holds RIG_TD_JOINT_SLOTS joints; this build's runtime and reader hold
     * RIG_MAX_JOINTS (no more): a plan with more is out of range for it. */
    if (h->joint_count < 1 || h->joint_count > RIG_MAX_JOINTS) {
        return fail("joint_count", RIG_TD_OFF_JOINT_COUNT, RIG_TD_ERR_BAD_JOINT_COUNT, field,
                    offset);
    }
    if (h->period_ns < RIG_TD_MIN_PERIOD_NS || h->period_ns > RIG_TD_MAX_PERIOD_NS) {
        return fail("period_ns", RIG_TD_OFF_PERIOD, RIG_TD_ERR_BAD_PERIOD, field, offset);
    }
    if (h->sample_count < RIG_TD_MIN_SAMPLES || h->sample_count > RIG_TD_MAX_SAMPLES) {
        return fail("sample_count", RIG_TD_OFF_SAMPLE_COUNT, RIG_TD_ERR_BAD_SAMPLE_COUNT, field,
                    offset);
    }
    if (h->format_version == 1) {
        /* Their bytes are reserved in version 1. */
        if (h->stop_samples != 0) {
            return fail("reserved", RIG_TD_OFF_STOP_SAMPLES, RIG_TD_ERR_RESERVED_NONZERO, field,
                        offset);
        }
        if (h->block_samples != 0) {
            return fail("reserved", RIG_TD_OFF_BLOCK_SAMPLES, RIG_TD_ERR_RESERVED_NONZERO, field,
                        offset);
        }
    } else {
        if (h->stop_samples > h->sample_count) {
            return fail("stop_samples", RIG_TD_OFF_STOP_SAMPLES, RIG_TD_ERR_BAD_STOP_SAMPLES,
                        field, offset);
        }
        if (h->block_samples < 1 || h->block_samples > RIG_TD_MAX_BLOCK_SAMPLES) {
            return fail("block_samples", RIG_TD_OFF_BLOCK_SAMPLES, RIG_TD_ERR_BAD_BLOCK_SAMPLES,
                        field, offset);
        }
    }
    if (h->format_version < 3 && h->event_count != 0) {
        /* Its bytes are reserved before version 3. */
        return fail("reserved", RIG_TD_OFF_EVENT_COUNT, RIG_TD_ERR_RESERVED_NONZERO, field,
                    offset);
    }
    if (h->event_count > RIG_TD_MAX_EVENTS) {
        return fail("event_count", RIG_TD_OFF_EVENT_COUNT, RIG_TD_ERR_BAD_EVENT_COUNT, field,
                    offset);
    }
    for (uint16_t j = 0; j < RIG_TD_JOINT_SLOTS; j++) {
        double a = h->accel_limit[j];
        uint32_t at = (uint32_t)(RIG_TD_OFF_ACCEL_LIMIT + 8 * j);
        int used = j < h->joint_count;
        if (used ? !(isfinite(a) && a > 0.0) : a != 0.0) {
            return fail("accel_limit", at, RIG_TD_ERR_BAD_LIMIT, field, offset);
        }
    }
    if (!name_is_printable(h->robot_model)) {
        return fail("robot_model", RIG_TD_OFF_ROBOT_MODEL, RIG_TD_ERR_BAD_NAME, field, offset);
    }
    if (!name_is_printable(h->planner)) {
        return fail("planner", RIG_TD_OFF_PLANNER, RIG_TD_ERR_BAD_NAME, field, offset);
    }
    return RIG_TD_HEADER;
}

void rig_td_encode_header(const rig_td_header *h, uint8_t out[RIG_TD_HEADER_SIZE])
{
    memset(out, 0, RIG_TD_HEADER_SIZE);
    memcpy(out + RIG_TD_OFF_MAGIC, rig_td_magic, RIG_TD_MAGIC_SIZE);
    rig_td_put_u16(out + RIG_TD_OFF_VERSION, h->format_version);
    rig_td_put_u16(out + RIG_TD_OFF_HEADER_SIZE, RIG_TD_HEADER_SIZE);
    rig_td_put_u16(out + RIG_TD_OFF_JOINT_COUNT, h->joint_count);
    rig_td_put_u16(out + RIG_TD_OFF_ENCODING, RIG_TD_SAMPLE_ENCODING_F64_RAD);
    rig_td_put_u32(out + RIG_TD_OFF_PERIOD, h->period_ns);
    rig_td_put_u32(out + RIG_TD_OFF_SAMPLE_COUNT, h->sample_count);
    if (h->format_version >= 2) {
        rig_td_put_u32(out + RIG_TD_OFF_STOP_SAMPLES, h->stop_samples);
        rig_td_put_u32(out + RIG_TD_OFF_BLOCK_SAMPLES, h->block_samples);
    }
    if (h->format_version >= 3) {
        rig_td_put_u32(out + RIG_TD_OFF_EVENT_COUNT, h->event_count);
    }
    for (int j = 0; j < RIG_TD_JOINT_SLOTS; j++) {
        rig_td_put_f64(out + RIG_TD_OFF_ACCEL_LIMIT + 8 * j, h->accel_limit[j]);
    }
    memcpy(out + RIG_TD_OFF_ROBOT_MODEL, h->robot_model, strlen(h->robot_model));
    memcpy(out + RIG_TD_OFF_PLANNER, h->planner, strlen(h->planner));
    rig_td_put_u32(out + RIG_TD_OFF_HEADER_CRC, rig_crc32(0, out, RIG_TD_OFF_HEADER_CRC));
}

uint32_t rig_td_block_crc_start(uint32_t block_index)
{
    uint8_t index[4];
    rig_td_put_u32(index, block_index);
    return rig_crc32(0, index, sizeof index);
}

uint32_t rig_td_trailer_crc_start(uint16_t format_version,
                                  const uint8_t header[RIG_TD_HEADER_SIZE])
{
    size_t covered = format_version >= 2 ? RIG_TD_OFF_HEADER_CRC : RIG_TD_HEADER_SIZE;
    return rig_crc32(0, header, covered);
}

size_t rig_td_sample_size(uint16_t joint_count)
{
    return (size_t)joint_count * 8u;
}

uint32_t rig_td_block_count(const rig_td_header *header)
{
    if (header->format_version < 2 || header->block_samples == 0) {
        return 0;
    }
    /* In 64 bits: sample_count + block_samples - 1 may not fit in 32. */
    return (uint32_t)(((uint64_t)header->sample_count + header->block_samples - 1u) /
                      header->block_samples);
}

void rig_td_encode_event(const rig_td_event *e, uint8_t out[RIG_TD_EVENT_DATA_SIZE])
{
    rig_td_put_u32(out, e->sample);
    rig_td_put_u16(out + 4, e->output);
    out[6] = e->on;
    out[7] = 0;
    rig_td_put_f64(out + 8, e->value);
}

void rig_td_decode_event(const uint8_t in[RIG_TD_EVENT_DATA_SIZE], rig_td_event *e)
{
    e->sample = rig_td_get_u32(in);
    e->output = rig_td_get_u16(in + 4);
    e->on = in[6];
    e->value = rig_td_get_f64(in + 8);
}

rig_td_result rig_td_validate_event(const uint8_t in[RIG_TD_EVENT_DATA_SIZE],
                                    const rig_td_header *header, uint32_t previous_sample,
                                    const char **field, uint32_t *at)
{
    rig_td_event e;
    rig_td_decode_event(in, &e);
    if (e.sample >= header->sample_count || e.sample < previous_sample) {
        return fail("event sample", 0, RIG_TD_ERR_BAD_EVENT, field, at);
    }
    if (e.output >= RIG_TD_MAX_OUTPUTS) {
        return fail("event output", 4, RIG_TD_ERR_BAD_EVENT, field, at);
    }
    if (e.on > 1) {
        return fail("event state", 6, RIG_TD_ERR_BAD_EVENT, field, at);
    }
    if (in[7] != 0) {
        return fail("reserved", 7, RIG_TD_ERR_BAD_EVENT, field, at);
    }
    if (!isfinite(e.value)) {
        return fail("event value", 8, RIG_TD_ERR_BAD_EVENT, field, at);
    }
    return RIG_TD_EVENT;
}

uint64_t rig_td_file_size(const rig_td_header *header)
{
    return RIG_TD_HEADER_SIZE + (uint64_t)header->event_count * RIG_TD_EVENT_SIZE +
           (uint64_t)header->sample_count * rig_td_sample_size(header->joint_count) +
           (uint64_t)rig_td_block_count(header) * RIG_TD_BLOCK_CRC_SIZE + RIG_TD_TRAILER_SIZE;
}
