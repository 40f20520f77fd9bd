#ifndef RIG_LINK_FRAME_H
#define RIG_LINK_FRAME_H

/* The frame of the serial link (docs/serial-link.md), both directions:
 *
 *   raw frame:  version u8 | type u8 | sequence u32 | length u16 | payload[length] | crc u32
 *   on the wire: 0x00 | COBS(raw frame) | 0x00
 *
 * Little-endian fields; crc is the project's CRC-32 (rig_crc32.h) of every byte before it.
 * COBS (Consistent Overhead Byte Stuffing) removes every 0x00 from the frame, so 0x00 only
 * ever delimits: a receiver that starts mid-frame, or loses bytes, is back in step at the next
 * delimiter. Empty frames (two delimiters in a row) are ignored, which lets a sender lead
 * every frame with a delimiter and so end any partial frame a receiver is stuck in.
 *
 * The decoder checks, in this order: the frame fits the buffer, its COBS is well formed, it
 * holds at least a header and a CRC, the CRC matches, the version is this one, and the length
 * field matches the bytes received. Each failure is a rig_link_reason the server sends back in
 * a refusal; nothing of a refused frame is acted on.
 *
 * No heap, no recursion, no floating point; work per call is bounded by the bytes given. */

#include <stddef.h>
#include <stdint.h>

#define RIG_LINK_VERSION 1u
#define RIG_LINK_HEADER_SIZE 8u /* version, type, sequence, length */
#define RIG_LINK_CRC_SIZE 4u
/* The largest payload: a telemetry record of RIG_MAX_JOINTS joints, or a plan chunk. */
#define RIG_LINK_MAX_PAYLOAD 320u
#define RIG_LINK_MAX_RAW (RIG_LINK_HEADER_SIZE + RIG_LINK_MAX_PAYLOAD + RIG_LINK_CRC_SIZE)
/* COBS adds one byte per 254 and one at the start; two delimiters frame it. */
#define RIG_LINK_MAX_ENCODED (RIG_LINK_MAX_RAW + RIG_LINK_MAX_RAW / 254u + 1u + 2u)

/* Why a frame or a command was refused: the reason code of a refusal frame. One list for the
 * whole protocol; the decoder returns the frame-level ones (1 to 6). */
typedef enum rig_link_reason {
    RIG_LINK_OK = 0,
    RIG_LINK_FRAME_TOO_LONG = 1,   /* more bytes than RIG_LINK_MAX_ENCODED before a delimiter */
    RIG_LINK_BAD_COBS = 2,         /* a COBS code byte points past the end of the frame */
    RIG_LINK_TRUNCATED = 3,        /* shorter than a header and a CRC */
    RIG_LINK_BAD_CRC = 4,
    RIG_LINK_BAD_VERSION = 5,      /* detail: the version received */
    RIG_LINK_BAD_LENGTH = 6,       /* the length field does not match the bytes received */
    RIG_LINK_UNKNOWN_COMMAND = 7,  /* detail: the type received */
    RIG_LINK_BAD_SEQUENCE = 8,     /* replayed or out of order; detail: the sequence expected */
    RIG_LINK_BAD_PAYLOAD = 9,      /* wrong payload size or a value out of range */
    RIG_LINK_WRONG_STATE = 10,     /* the runtime does not allow it now; detail: its state */
    RIG_LINK_NO_PLAN = 11,         /* arm with no committed, valid plan in the partition */
    RIG_LINK_UPLOAD_OFFSET = 12,   /* a chunk not at the next offset, or beyond the size */
    RIG_LINK_PLAN_INVALID = 13,    /* commit: the taught-data reader or the sample check
                                      refused it; detail: rig_td_result or the sample index */
    RIG_LINK_PLAN_MISMATCH = 14,   /* arm: the runtime refused the plan and is in FAULT */
    RIG_LINK_STORE_FAILED = 15,    /* the plan partition could not be erased, written or read */
    RIG_LINK_REASON_COUNT = 16
} rig_link_reason;

typedef struct rig_link_frame {
    uint8_t version;
    uint8_t type;
    uint32_t sequence;
    uint16_t length; /* payload bytes */
    uint8_t payload[RIG_LINK_MAX_PAYLOAD];
} rig_link_frame;

/* Writes 0x00, COBS(raw frame), 0x00 into out (RIG_LINK_MAX_ENCODED bytes are always enough).
 * Returns the bytes written, or 0 if frame->length exceeds RIG_LINK_MAX_PAYLOAD or out_size is
 * too small. The version written is frame->version, so that a test can send a wrong one. */
size_t rig_link_encode(const rig_link_frame *frame, uint8_t *out, size_t out_size);

typedef struct rig_link_decoder {
    uint8_t buffer[RIG_LINK_MAX_ENCODED]; /* the bytes since the last delimiter */
    size_t filled;
    int overflowed; /* more than the buffer held: discard until the next delimiter */
} rig_link_decoder;

typedef enum rig_link_decode_result {
    RIG_LINK_DECODE_NEED_MORE = 0, /* every byte given was taken; no frame ended */
    RIG_LINK_DECODE_FRAME = 1,     /* a frame ended and checked: *frame holds it */
    RIG_LINK_DECODE_REFUSED = 2    /* a frame ended and failed a check: *reason says which */
} rig_link_decode_result;

void rig_link_decoder_init(rig_link_decoder *decoder);

/* Takes bytes until a frame ends (at a delimiter) or the bytes are used up; *consumed says how
 * many were taken, so call again with the rest. On RIG_LINK_DECODE_REFUSED, *reason is the
 * check that failed and *detail what was found (the version, for RIG_LINK_BAD_VERSION), and
 * *frame holds whatever header fields could be read (type and sequence, 0 if none). */
rig_link_decode_result rig_link_decoder_feed(rig_link_decoder *decoder, const uint8_t *data,
                                             size_t length, size_t *consumed,
                                             rig_link_frame *frame, rig_link_reason *reason,
                                             uint32_t *detail);

/* A fixed English phrase for each reason ("bad CRC", ...). */
const char *rig_link_reason_text(rig_link_reason reason);

#endif
