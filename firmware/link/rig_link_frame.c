#include "rig_link_frame.h"

#include <string.h>

#include "rig_crc32.h"
#include "rig_td_layout.h"

/* COBS of raw into out: each run of up to 254 non-zero bytes is preceded by a code byte, its
 * length + 1; a code below 0xFF also stands for the zero that followed the run. */
static size_t cobs_encode(const uint8_t *raw, size_t length, uint8_t *out)
{
    size_t code_at = 0;
    size_t written = 1;
    uint8_t code = 1;
    for (size_t i = 0; i < length; i++) {
        if (raw[i] != 0) {
            out[written++] = raw[i];
            code++;
        }
        if (raw[i] == 0 || code == 0xFF) {
            out[code_at] = code;
            code_at = written++;
            code = 1;
        }
    }
    out[code_at] = code;
    return written;
}

/* In place: the decoded bytes never overtake the encoded ones. Returns the decoded length, or
 * -1 if a code byte points past the end. */
static long cobs_decode_in_place(uint8_t *data, size_t length)
{
    size_t in = 0;
    size_t out = 0;
    while (in < length) {
        uint8_t code = data[in++];
        if (code == 0 || in + (size_t)(code - 1u) > length) return -1;
        for (uint8_t k = 1; k < code; k++) data[out++] = data[in++];
        if (code != 0xFF && in < length) data[out++] = 0;
    }
    return (long)out;
}

size_t rig_link_encode(const rig_link_frame *frame, uint8_t *out, size_t out_size)
{
    uint8_t raw[RIG_LINK_MAX_RAW];
    if (frame->length > RIG_LINK_MAX_PAYLOAD) return 0;
    size_t raw_size = RIG_LINK_HEADER_SIZE + frame->length + RIG_LINK_CRC_SIZE;
    size_t needed = raw_size + raw_size / 254u + 1u + 2u;
    if (out_size < needed) return 0;
    raw[0] = frame->version;
    raw[1] = frame->type;
    rig_td_put_u32(raw + 2, frame->sequence);
    rig_td_put_u16(raw + 6, frame->length);
    memcpy(raw + RIG_LINK_HEADER_SIZE, frame->payload, frame->length);
    size_t crc_at = RIG_LINK_HEADER_SIZE + frame->length;
    rig_td_put_u32(raw + crc_at, rig_crc32(0, raw, crc_at));
    out[0] = 0;
    size_t written = 1 + cobs_encode(raw, raw_size, out + 1);
    out[written++] = 0;
    return written;
}

void rig_link_decoder_init(rig_link_decoder *decoder)
{
    decoder->filled = 0;
    decoder->overflowed = 0;
}

/* The checks on one delimited frame, decoder->buffer[0..filled). */
static rig_link_decode_result check_frame(rig_link_decoder *decoder, rig_link_frame *frame,
                                          rig_link_reason *reason, uint32_t *detail)
{
    frame->type = 0;
    frame->sequence = 0;
    frame->length = 0;
    frame->version = 0;
    *detail = 0;
    if (decoder->overflowed) {
        *reason = RIG_LINK_FRAME_TOO_LONG;
        return RIG_LINK_DECODE_REFUSED;
    }
    long decoded = cobs_decode_in_place(decoder->buffer, decoder->filled);
    if (decoded < 0) {
        *reason = RIG_LINK_BAD_COBS;
        return RIG_LINK_DECODE_REFUSED;
    }
    size_t size = (size_t)decoded;
    const uint8_t *raw = decoder->buffer;
    if (size < RIG_LINK_HEADER_SIZE + RIG_LINK_CRC_SIZE) {
        *reason = RIG_LINK_TRUNCATED;
        *detail = (uint32_t)size;
        return RIG_LINK_DECODE_REFUSED;
    }
    size_t crc_at = size - RIG_LINK_CRC_SIZE;
    if (rig_crc32(0, raw, crc_at) != rig_td_get_u32(raw + crc_at)) {
        *reason = RIG_LINK_BAD_CRC;
        return RIG_LINK_DECODE_REFUSED;
    }
    /* The CRC vouches for the header from here on. */
    frame->version = raw[0];
    frame->type = raw[1];
    frame->sequence = rig_td_get_u32(raw + 2);
    uint16_t length = rig_td_get_u16(raw + 6);
    if (frame->version != RIG_LINK_VERSION) {
        *reason = RIG_LINK_BAD_VERSION;
        *detail = frame->version;
        return RIG_LINK_DECODE_REFUSED;
    }
    if ((size_t)length != crc_at - RIG_LINK_HEADER_SIZE || length > RIG_LINK_MAX_PAYLOAD) {
        *reason = RIG_LINK_BAD_LENGTH;
        *detail = length;
        return RIG_LINK_DECODE_REFUSED;
    }
    frame->length = length;
    memcpy(frame->payload, raw + RIG_LINK_HEADER_SIZE, length);
    *reason = RIG_LINK_OK;
    return RIG_LINK_DECODE_FRAME;
}

rig_link_decode_result rig_link_decoder_feed(rig_link_decoder *decoder, const uint8_t *data,
                                             size_t length, size_t *consumed,
                                             rig_link_frame *frame, rig_link_reason *reason,
                                             uint32_t *detail)
{
    *reason = RIG_LINK_OK;
    *detail = 0;
    for (size_t i = 0; i < length; i++) {
        uint8_t byte = data[i];
        if (byte != 0) {
            if (decoder->filled < sizeof decoder->buffer) {
                decoder->buffer[decoder->filled++] = byte;
            } else {
                decoder->overflowed = 1;
            }
            continue;
        }
        if (decoder->filled == 0 && !decoder->overflowed) continue; /* an empty frame */
        rig_link_decode_result result = check_frame(decoder, frame, reason, detail);
        rig_link_decoder_init(decoder);
        *consumed = i + 1;
        return result;
    }
    *consumed = length;
    return RIG_LINK_DECODE_NEED_MORE;
}

const char *rig_link_reason_text(rig_link_reason reason)
{
    switch (reason) {
    case RIG_LINK_OK: return "ok";
    case RIG_LINK_FRAME_TOO_LONG: return "frame too long";
    case RIG_LINK_BAD_COBS: return "bad COBS encoding";
    case RIG_LINK_TRUNCATED: return "truncated frame";
    case RIG_LINK_BAD_CRC: return "bad CRC";
    case RIG_LINK_BAD_VERSION: return "wrong protocol version";
    case RIG_LINK_BAD_LENGTH: return "length field does not match the frame";
    case RIG_LINK_UNKNOWN_COMMAND: return "unknown command";
    case RIG_LINK_BAD_SEQUENCE: return "replayed or out-of-order sequence number";
    case RIG_LINK_BAD_PAYLOAD: return "bad payload";
    case RIG_LINK_WRONG_STATE: return "not allowed in this state";
    case RIG_LINK_NO_PLAN: return "no valid plan committed";
    case RIG_LINK_UPLOAD_OFFSET: return "chunk not at the next offset";
    case RIG_LINK_PLAN_INVALID: return "plan invalid";
    case RIG_LINK_PLAN_MISMATCH: return "plan does not fit the device";
    case RIG_LINK_STORE_FAILED: return "plan partition could not be written or read";
    case RIG_LINK_REASON_COUNT: break;
    }
    return "unknown reason";
}
