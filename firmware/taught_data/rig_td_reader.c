#include <math.h>
#include <string.h>

#include "rig_crc32.h"
#include "rig_taught_data.h"
#include "rig_td_layout.h"

void rig_td_reader_init(rig_td_reader *reader)
{
    memset(reader, 0, sizeof *reader);
    reader->stage = RIG_TD_STAGE_HEADER;
    reader->error = RIG_TD_NEED_MORE;
}

static rig_td_result fail(rig_td_reader *r, rig_td_result why, uint64_t offset,
                          const char *field)
{
    r->stage = RIG_TD_STAGE_FAILED;
    r->error = why;
    r->error_offset = offset;
    r->error_field = field;
    return why;
}

static int all_zero(const uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        if (p[i] != 0) {
            return 0;
        }
    }
    return 1;
}

static void decode_name(const uint8_t *p, char *out)
{
    memcpy(out, p, RIG_TD_NAME_SIZE);
    out[RIG_TD_NAME_SIZE] = '\0';
}

/* A name field must be printable ASCII, NUL-padded: after the first NUL, only NULs. */
static int name_field_is_padded(const uint8_t *p)
{
    const uint8_t *nul = memchr(p, 0, RIG_TD_NAME_SIZE);
    size_t length = nul ? (size_t)(nul - p) : RIG_TD_NAME_SIZE;
    return all_zero(p + length, RIG_TD_NAME_SIZE - length);
}

static void decode_header(const uint8_t *b, rig_td_header *h)
{
    memset(h, 0, sizeof *h);
    h->format_version = rig_td_get_u16(b + RIG_TD_OFF_VERSION);
    h->joint_count = rig_td_get_u16(b + RIG_TD_OFF_JOINT_COUNT);
    h->period_ns = rig_td_get_u32(b + RIG_TD_OFF_PERIOD);
    h->sample_count = rig_td_get_u32(b + RIG_TD_OFF_SAMPLE_COUNT);
    if (h->format_version >= 2) {
        h->stop_samples = rig_td_get_u32(b + RIG_TD_OFF_STOP_SAMPLES);
        h->block_samples = rig_td_get_u32(b + RIG_TD_OFF_BLOCK_SAMPLES);
    }
    if (h->format_version >= 3) {
        h->event_count = rig_td_get_u32(b + RIG_TD_OFF_EVENT_COUNT);
    }
    for (int j = 0; j < RIG_TD_JOINT_SLOTS; j++) {
        h->accel_limit[j] = rig_td_get_f64(b + RIG_TD_OFF_ACCEL_LIMIT + 8 * j);
    }
    decode_name(b + RIG_TD_OFF_ROBOT_MODEL, h->robot_model);
    decode_name(b + RIG_TD_OFF_PLANNER, h->planner);
}

/* The checks that need only a prefix of the header, so that a stream that is not taught data
 * is refused at its first bytes rather than after a whole header. */
static rig_td_result check_header_prefix(rig_td_reader *r, size_t before, size_t now)
{
    const uint8_t *b = r->buffer;
    if (before < RIG_TD_OFF_VERSION && now >= RIG_TD_OFF_VERSION &&
        memcmp(b, rig_td_magic, RIG_TD_MAGIC_SIZE) != 0) {
        return fail(r, RIG_TD_ERR_BAD_MAGIC, RIG_TD_OFF_MAGIC, "magic");
    }
    if (before < RIG_TD_OFF_HEADER_SIZE && now >= RIG_TD_OFF_HEADER_SIZE &&
        !rig_td_version_known(rig_td_get_u16(b + RIG_TD_OFF_VERSION))) {
        return fail(r, RIG_TD_ERR_UNKNOWN_VERSION, RIG_TD_OFF_VERSION, "format_version");
    }
    if (before < RIG_TD_OFF_JOINT_COUNT && now >= RIG_TD_OFF_JOINT_COUNT &&
        rig_td_get_u16(b + RIG_TD_OFF_HEADER_SIZE) != RIG_TD_HEADER_SIZE) {
        return fail(r, RIG_TD_ERR_BAD_HEADER_SIZE, RIG_TD_OFF_HEADER_SIZE, "header_size");
    }
    if (before < RIG_TD_OFF_PERIOD && now >= RIG_TD_OFF_PERIOD &&
        rig_td_get_u16(b + RIG_TD_OFF_ENCODING) != RIG_TD_SAMPLE_ENCODING_F64_RAD) {
        return fail(r, RIG_TD_ERR_BAD_ENCODING, RIG_TD_OFF_ENCODING, "sample_encoding");
    }
    return RIG_TD_NEED_MORE;
}

static rig_td_result finish_header(rig_td_reader *r)
{
    const uint8_t *b = r->buffer;
    if (rig_td_get_u16(b + RIG_TD_OFF_VERSION) == 1 && !all_zero(b + RIG_TD_OFF_RESERVED_A, 8)) {
        return fail(r, RIG_TD_ERR_RESERVED_NONZERO, RIG_TD_OFF_RESERVED_A, "reserved");
    }
    /* Version 3 keeps event_count in the first 4 bytes of what is reserved before it. */
    size_t reserved = rig_td_get_u16(b + RIG_TD_OFF_VERSION) >= 3 ? RIG_TD_OFF_RESERVED_C
                                                                  : RIG_TD_OFF_RESERVED_B;
    if (!all_zero(b + reserved, RIG_TD_OFF_HEADER_CRC - reserved)) {
        return fail(r, RIG_TD_ERR_RESERVED_NONZERO, reserved, "reserved");
    }
    if (!name_field_is_padded(b + RIG_TD_OFF_ROBOT_MODEL)) {
        return fail(r, RIG_TD_ERR_BAD_NAME, RIG_TD_OFF_ROBOT_MODEL, "robot_model");
    }
    if (!name_field_is_padded(b + RIG_TD_OFF_PLANNER)) {
        return fail(r, RIG_TD_ERR_BAD_NAME, RIG_TD_OFF_PLANNER, "planner");
    }
    decode_header(b, &r->header);
    const char *field = NULL;
    uint32_t offset = 0;
    rig_td_result valid = rig_td_validate_header(&r->header, &field, &offset);
    if (valid != RIG_TD_HEADER) {
        return fail(r, valid, offset, field);
    }
    if (rig_td_get_u32(b + RIG_TD_OFF_HEADER_CRC) != rig_crc32(0, b, RIG_TD_OFF_HEADER_CRC)) {
        return fail(r, RIG_TD_ERR_HEADER_CRC, RIG_TD_OFF_HEADER_CRC, "header_crc");
    }
    r->crc = rig_td_trailer_crc_start(r->header.format_version, b);
    r->block_crc = rig_td_block_crc_start(0);
    r->stage = r->header.event_count > 0 ? RIG_TD_STAGE_EVENTS : RIG_TD_STAGE_SAMPLES;
    r->buffered = 0;
    return RIG_TD_HEADER;
}

/* Version 3: an event record is in. Its CRC (of its index and its 16 bytes) is judged first,
 * so damage is reported as damage; then its fields; only then is it returned. Its bytes, not
 * its CRC, go into the trailer's CRC. */
static rig_td_result finish_event(rig_td_reader *r)
{
    uint64_t start = r->offset - RIG_TD_EVENT_SIZE;
    uint32_t index = r->events_read;
    uint32_t crc = rig_crc32(rig_td_event_crc_start(index), r->buffer, RIG_TD_EVENT_DATA_SIZE);
    r->error_sample = index;
    if (rig_td_get_u32(r->buffer + RIG_TD_EVENT_DATA_SIZE) != crc) {
        return fail(r, RIG_TD_ERR_EVENT_CRC, start + RIG_TD_EVENT_DATA_SIZE, "event_crc");
    }
    const char *field = NULL;
    uint32_t at = 0;
    uint32_t previous = index > 0 ? r->event.sample : 0u;
    rig_td_result valid = rig_td_validate_event(r->buffer, &r->header, previous, &field, &at);
    if (valid != RIG_TD_EVENT) {
        return fail(r, valid, start + at, field);
    }
    r->error_sample = 0;
    rig_td_decode_event(r->buffer, &r->event);
    r->crc = rig_crc32(r->crc, r->buffer, RIG_TD_EVENT_DATA_SIZE);
    r->events_read++;
    r->buffered = 0;
    if (r->events_read == r->header.event_count) {
        r->stage = RIG_TD_STAGE_SAMPLES;
    }
    return RIG_TD_EVENT;
}

static int is_blocked(const rig_td_reader *r)
{
    return r->header.format_version >= 2;
}

/* Version 2: the samples of the current block, the last one possibly short. */
static uint32_t block_length(const rig_td_reader *r)
{
    uint32_t left = r->header.sample_count - r->block_first;
    return left < r->header.block_samples ? left : r->header.block_samples;
}

/* Version 2: hands out the next sample of a checked block. */
static rig_td_result release_sample(rig_td_reader *r)
{
    memcpy(r->sample, r->block[r->block_next], sizeof r->sample);
    r->block_next++;
    r->block_pending--;
    r->samples_read++;
    return RIG_TD_SAMPLE;
}

/* Version 2: a sample's bytes are in; keep them, unjudged, until the block's CRC. */
static rig_td_result take_block_sample(rig_td_reader *r)
{
    uint16_t joints = r->header.joint_count;
    size_t size = rig_td_sample_size(joints);
    double *slot = r->block[r->block_filled];
    for (uint16_t j = 0; j < joints; j++) {
        slot[j] = rig_td_get_f64(r->buffer + 8 * j);
    }
    for (uint16_t j = joints; j < RIG_MAX_JOINTS; j++) {
        slot[j] = 0.0;
    }
    r->crc = rig_crc32(r->crc, r->buffer, size);
    r->block_crc = rig_crc32(r->block_crc, r->buffer, size);
    r->block_filled++;
    r->samples_received++;
    r->buffered = 0;
    if (r->block_filled == block_length(r)) {
        r->stage = RIG_TD_STAGE_BLOCK_CRC;
    }
    return RIG_TD_NEED_MORE;
}

/* Version 2: the block's CRC is in. It covers the block's index and sample bytes, so a block
 * that is damaged or out of place fails here. Only a block whose CRC matches is judged sample
 * by sample (finite) and then released; a damaged byte is reported as damage, never played.
 * The block CRC itself is not part of the trailer's CRC. */
static rig_td_result finish_block(rig_td_reader *r)
{
    uint64_t crc_offset = r->offset - RIG_TD_BLOCK_CRC_SIZE;
    if (rig_td_get_u32(r->buffer) != r->block_crc) {
        r->error_sample = r->block_first;
        return fail(r, RIG_TD_ERR_BLOCK_CRC, crc_offset, "block_crc");
    }
    uint16_t joints = r->header.joint_count;
    size_t size = rig_td_sample_size(joints);
    uint64_t block_start = crc_offset - (uint64_t)r->block_filled * size;
    for (uint32_t i = 0; i < r->block_filled; i++) {
        for (uint16_t j = 0; j < joints; j++) {
            if (!isfinite(r->block[i][j])) {
                r->error_sample = r->block_first + i;
                r->error_joint = j;
                return fail(r, RIG_TD_ERR_NON_FINITE_SAMPLE, block_start + i * size + 8u * j,
                            "sample");
            }
        }
    }
    r->buffered = 0;
    r->block_pending = r->block_filled;
    r->block_next = 0;
    r->block_first += r->block_filled;
    r->block_filled = 0;
    r->block_index++;
    r->block_crc = rig_td_block_crc_start(r->block_index);
    r->stage = r->samples_received == r->header.sample_count ? RIG_TD_STAGE_TRAILER
                                                              : RIG_TD_STAGE_SAMPLES;
    return release_sample(r);
}

static rig_td_result finish_sample(rig_td_reader *r)
{
    if (is_blocked(r)) {
        return take_block_sample(r);
    }
    uint16_t joints = r->header.joint_count;
    uint64_t start = r->offset - rig_td_sample_size(joints);
    for (uint16_t j = 0; j < joints; j++) {
        double q = rig_td_get_f64(r->buffer + 8 * j);
        if (!isfinite(q)) {
            r->error_sample = r->samples_read;
            r->error_joint = j;
            return fail(r, RIG_TD_ERR_NON_FINITE_SAMPLE, start + 8u * j, "sample");
        }
        r->sample[j] = q;
    }
    r->crc = rig_crc32(r->crc, r->buffer, rig_td_sample_size(joints));
    r->samples_read++;
    r->samples_received++;
    r->buffered = 0;
    if (r->samples_read == r->header.sample_count) {
        r->stage = RIG_TD_STAGE_TRAILER;
    }
    return RIG_TD_SAMPLE;
}

static rig_td_result finish_trailer(rig_td_reader *r)
{
    if (rig_td_get_u32(r->buffer) != r->crc) {
        return fail(r, RIG_TD_ERR_PAYLOAD_CRC, r->offset - RIG_TD_TRAILER_SIZE, "crc32");
    }
    r->stage = RIG_TD_STAGE_DONE;
    return RIG_TD_COMPLETE;
}

static size_t unit_size(const rig_td_reader *r)
{
    switch (r->stage) {
    case RIG_TD_STAGE_HEADER:
        return RIG_TD_HEADER_SIZE;
    case RIG_TD_STAGE_EVENTS:
        return RIG_TD_EVENT_SIZE;
    case RIG_TD_STAGE_SAMPLES:
        return rig_td_sample_size(r->header.joint_count);
    case RIG_TD_STAGE_BLOCK_CRC:
        return RIG_TD_BLOCK_CRC_SIZE;
    default:
        return RIG_TD_TRAILER_SIZE;
    }
}

/* Adds bytes to the unit being assembled (the header, a sample, a block CRC or the trailer)
 * and, once it is whole, judges it. RIG_TD_NEED_MORE either when the chunk is used up or when
 * a unit was taken that is no event for the caller (a sample of a block not yet checked). */
static rig_td_result take_unit(rig_td_reader *r, const uint8_t *data, size_t start,
                               size_t length, size_t *consumed)
{
    size_t want = unit_size(r) - r->buffered;
    size_t take = length - start < want ? length - start : want;
    size_t before = r->buffered;
    if (take > 0) {
        memcpy(r->buffer + r->buffered, data + start, take);
    }
    r->buffered += take;
    r->offset += take;
    *consumed = take;
    if (r->stage == RIG_TD_STAGE_HEADER) {
        rig_td_result early = check_header_prefix(r, before, r->buffered);
        if (early != RIG_TD_NEED_MORE) {
            return early;
        }
    }
    if (r->buffered < unit_size(r)) {
        return RIG_TD_NEED_MORE;
    }
    switch (r->stage) {
    case RIG_TD_STAGE_HEADER:
        return finish_header(r);
    case RIG_TD_STAGE_EVENTS:
        return finish_event(r);
    case RIG_TD_STAGE_SAMPLES:
        return finish_sample(r);
    case RIG_TD_STAGE_BLOCK_CRC:
        return finish_block(r);
    default:
        return finish_trailer(r);
    }
}

rig_td_result rig_td_reader_feed(rig_td_reader *r, const uint8_t *data, size_t length,
                                 size_t *consumed)
{
    *consumed = 0;
    if (r->stage == RIG_TD_STAGE_FAILED) {
        return r->error;
    }
    if (r->block_pending > 0) {
        return release_sample(r);
    }
    if (r->stage == RIG_TD_STAGE_DONE) {
        return length == 0 ? RIG_TD_COMPLETE
                           : fail(r, RIG_TD_ERR_TRAILING_DATA, r->offset, "end of file");
    }
    /* A version 2 block is taken sample by sample without returning, up to its CRC. */
    for (;;) {
        size_t used = 0;
        rig_td_result result = take_unit(r, data, *consumed, length, &used);
        *consumed += used;
        if (result != RIG_TD_NEED_MORE || *consumed == length) {
            return result;
        }
    }
}

uint32_t rig_td_reader_pending(const rig_td_reader *r)
{
    return r->stage == RIG_TD_STAGE_FAILED ? 0 : r->block_pending;
}

rig_td_result rig_td_reader_finish(rig_td_reader *r)
{
    if (r->stage == RIG_TD_STAGE_FAILED) {
        return r->error;
    }
    if (r->stage != RIG_TD_STAGE_DONE) {
        return fail(r, RIG_TD_ERR_TRUNCATED, r->offset, "end of file");
    }
    return RIG_TD_COMPLETE;
}

rig_td_result rig_td_check_device(const rig_td_header *header,
                                  const rig_td_device_expectation *device, uint16_t *joint)
{
    *joint = 0;
    if (header->joint_count != device->joint_count) {
        return RIG_TD_ERR_JOINT_COUNT_MISMATCH;
    }
    if (header->period_ns != device->period_ns) {
        return RIG_TD_ERR_PERIOD_MISMATCH;
    }
    for (uint16_t j = 0; j < header->joint_count; j++) {
        double device_limit = device->accel_limit[j];
        if (device_limit > 0.0 && header->accel_limit[j] > device_limit) {
            *joint = j;
            return RIG_TD_ERR_LIMIT_MISMATCH;
        }
    }
    if (device->robot_model != NULL && device->robot_model[0] != '\0' &&
        strncmp(device->robot_model, header->robot_model, RIG_TD_NAME_SIZE) != 0) {
        return RIG_TD_ERR_MODEL_MISMATCH;
    }
    return RIG_TD_HEADER;
}
