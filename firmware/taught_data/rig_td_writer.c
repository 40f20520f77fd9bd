#include <math.h>
#include <string.h>

#include "rig_crc32.h"
#include "rig_taught_data.h"
#include "rig_td_layout.h"

rig_td_result rig_td_writer_begin(rig_td_writer *w, const rig_td_header *header,
                                  uint8_t out[RIG_TD_HEADER_SIZE])
{
    memset(w, 0, sizeof *w);
    w->stage = RIG_TD_STAGE_FAILED;
    const char *field = NULL;
    uint32_t offset = 0;
    rig_td_result valid = rig_td_validate_header(header, &field, &offset);
    if (valid != RIG_TD_HEADER) {
        return valid;
    }
    w->header = *header;
    rig_td_encode_header(header, out);
    w->crc = rig_td_trailer_crc_start(header->format_version, out);
    w->block_crc = rig_td_block_crc_start(0);
    w->stage = header->event_count > 0 ? RIG_TD_STAGE_EVENTS : RIG_TD_STAGE_SAMPLES;
    return RIG_TD_HEADER;
}

rig_td_result rig_td_writer_event(rig_td_writer *w, const rig_td_event *event,
                                  uint8_t out[RIG_TD_EVENT_SIZE])
{
    if (w->stage != RIG_TD_STAGE_EVENTS) {
        return RIG_TD_ERR_WRITER_STATE;
    }
    rig_td_encode_event(event, out);
    const char *field = NULL;
    uint32_t at = 0;
    uint32_t previous = w->events_written > 0 ? w->previous_event_sample : 0u;
    rig_td_result valid = rig_td_validate_event(out, &w->header, previous, &field, &at);
    if (valid != RIG_TD_EVENT) {
        return valid;
    }
    uint32_t crc = rig_crc32(rig_td_event_crc_start(w->events_written), out,
                             RIG_TD_EVENT_DATA_SIZE);
    rig_td_put_u32(out + RIG_TD_EVENT_DATA_SIZE, crc);
    w->crc = rig_crc32(w->crc, out, RIG_TD_EVENT_DATA_SIZE);
    w->previous_event_sample = event->sample;
    w->events_written++;
    if (w->events_written == w->header.event_count) {
        w->stage = RIG_TD_STAGE_SAMPLES;
    }
    return RIG_TD_EVENT;
}

rig_td_result rig_td_writer_sample(rig_td_writer *w, const double *positions, uint8_t *out,
                                   size_t *written)
{
    *written = 0;
    if (w->stage != RIG_TD_STAGE_SAMPLES || w->samples_written >= w->header.sample_count) {
        return RIG_TD_ERR_WRITER_STATE;
    }
    uint16_t joints = w->header.joint_count;
    for (uint16_t j = 0; j < joints; j++) {
        if (!isfinite(positions[j])) {
            return RIG_TD_ERR_NON_FINITE_SAMPLE;
        }
    }
    size_t size = rig_td_sample_size(joints);
    for (uint16_t j = 0; j < joints; j++) {
        rig_td_put_f64(out + 8 * j, positions[j]);
    }
    w->crc = rig_crc32(w->crc, out, size);
    w->samples_written++;
    *written = size;
    if (w->header.format_version >= 2) {
        w->block_crc = rig_crc32(w->block_crc, out, size);
        w->block_filled++;
        if (w->block_filled == w->header.block_samples ||
            w->samples_written == w->header.sample_count) {
            /* The block's CRC (of its index and samples) is not part of the trailer's. */
            rig_td_put_u32(out + size, w->block_crc);
            w->block_filled = 0;
            w->block_index++;
            w->block_crc = rig_td_block_crc_start(w->block_index);
            *written = size + RIG_TD_BLOCK_CRC_SIZE;
        }
    }
    return RIG_TD_SAMPLE;
}

rig_td_result rig_td_writer_end(rig_td_writer *w, uint8_t out[RIG_TD_TRAILER_SIZE])
{
    if (w->stage != RIG_TD_STAGE_SAMPLES || w->samples_written != w->header.sample_count) {
        return RIG_TD_ERR_WRITER_STATE;
    }
    rig_td_put_u32(out, w->crc);
    w->stage = RIG_TD_STAGE_DONE;
    return RIG_TD_COMPLETE;
}

const char *rig_td_result_text(rig_td_result result)
{
    switch (result) {
    case RIG_TD_NEED_MORE: return "more input needed";
    case RIG_TD_HEADER: return "header complete";
    case RIG_TD_SAMPLE: return "sample complete";
    case RIG_TD_COMPLETE: return "file complete, CRC matches";
    case RIG_TD_ERR_BAD_MAGIC: return "not a taught-data file (bad magic)";
    case RIG_TD_ERR_UNKNOWN_VERSION: return "unknown format version";
    case RIG_TD_ERR_BAD_HEADER_SIZE: return "header size is not the one this version defines";
    case RIG_TD_ERR_BAD_JOINT_COUNT: return "joint count out of range";
    case RIG_TD_ERR_BAD_ENCODING: return "unknown sample encoding";
    case RIG_TD_ERR_BAD_PERIOD: return "sample period out of range";
    case RIG_TD_ERR_BAD_SAMPLE_COUNT: return "sample count out of range";
    case RIG_TD_ERR_BAD_LIMIT: return "acceleration limit not a positive finite number";
    case RIG_TD_ERR_BAD_NAME: return "identifier not printable NUL-padded ASCII";
    case RIG_TD_ERR_RESERVED_NONZERO: return "reserved bytes are not zero";
    case RIG_TD_ERR_HEADER_CRC: return "header CRC does not match";
    case RIG_TD_ERR_NON_FINITE_SAMPLE: return "sample is not a finite number";
    case RIG_TD_ERR_PAYLOAD_CRC: return "file CRC does not match";
    case RIG_TD_ERR_TRUNCATED: return "file ends early (truncated)";
    case RIG_TD_ERR_TRAILING_DATA: return "data after the end of the file";
    case RIG_TD_ERR_JOINT_COUNT_MISMATCH: return "plan's joint count differs from the device's";
    case RIG_TD_ERR_PERIOD_MISMATCH: return "plan's sample period differs from the device's";
    case RIG_TD_ERR_LIMIT_MISMATCH: return "plan claims an acceleration limit above the device's";
    case RIG_TD_ERR_MODEL_MISMATCH: return "plan was made for another robot model";
    case RIG_TD_ERR_BAD_ARGUMENT: return "bad argument";
    case RIG_TD_ERR_WRITER_STATE: return "writer used out of order or with the wrong sample count";
    case RIG_TD_ERR_BAD_BLOCK_SAMPLES: return "block size (samples per CRC block) out of range";
    case RIG_TD_ERR_BAD_STOP_SAMPLES: return "stop distance (samples) above the sample count";
    case RIG_TD_ERR_BLOCK_CRC: return "block CRC does not match (damaged block)";
    case RIG_TD_EVENT: return "event complete";
    case RIG_TD_ERR_BAD_EVENT_COUNT: return "event count out of range";
    case RIG_TD_ERR_EVENT_CRC: return "event CRC does not match (damaged event)";
    case RIG_TD_ERR_BAD_EVENT: return "event out of order or out of range";
    }
    return "unknown result";
}
