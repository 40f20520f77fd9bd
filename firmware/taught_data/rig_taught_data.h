#ifndef RIG_TAUGHT_DATA_H
#define RIG_TAUGHT_DATA_H

/* Taught data: the file the planner writes and the runtime plays. The byte layout is in
 * docs/taught-data-format.md; this header is its one implementation, used by the firmware,
 * the host tools and the tests alike.
 *
 * The reader is incremental: feed it chunks of any size (a file read in pieces, a plan in
 * flash, a stream from a link). It uses no heap, and checks every field as soon as it has it,
 * so a bad file is refused at the first byte that proves it bad, and always before its last
 * byte has been accepted. In a version 1 file a sample is returned as soon as its bytes are
 * in (only the trailer vouches for them). In a version 2 file the samples come in CRC-checked
 * blocks: the reader holds one block (at most RIG_TD_MAX_BLOCK_SAMPLES samples) and returns
 * none of its samples until the block's CRC has matched, so a device that plays what the
 * reader returns never plays a byte of a damaged block. A block's CRC covers its index too, so
 * a block out of place (swapped, repeated, or the one after a dropped block) fails the same
 * way. The trailer is the CRC-32 of the header and the sample bytes (not the block CRCs), a
 * check of the whole payload independent of the blocks'; in version 2 it leaves out the
 * header's own CRC (bytes 188 to 191), so that it ties the header to the samples. Version 3
 * is version 2 with an event track between the header and the samples: event records (an
 * output switched at a sample), each with its own CRC (of its index and bytes), returned one
 * by one once it has matched; the trailer covers their bytes too (not their CRCs). */

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "rig_joints.h"

#define RIG_TD_MAGIC_SIZE 8
/* The version written for a plan without events; the reader also reads 1 and 3. */
#define RIG_TD_FORMAT_VERSION 2
/* The version written for a plan with events (an event track before the samples). */
#define RIG_TD_EVENTS_VERSION 3
#define RIG_TD_HEADER_SIZE 192
#define RIG_TD_TRAILER_SIZE 4
#define RIG_TD_BLOCK_CRC_SIZE 4 /* version 2: after each block of samples */
/* Version 2: the most samples one CRC block may hold. The reader buffers one block, so this
 * bounds its memory: 32 samples x 8 joints x 8 bytes = 2 KB. */
#define RIG_TD_MAX_BLOCK_SAMPLES 32u
#define RIG_TD_NAME_SIZE 32
#define RIG_TD_SAMPLE_ENCODING_F64_RAD 1
/* Version 3: an event record (before the samples): sample u32, output u16, state u8,
 * reserved u8, value f64, then its CRC-32 (of its index, u32 little-endian, and the 16 bytes). */
#define RIG_TD_EVENT_SIZE 20
#define RIG_TD_EVENT_DATA_SIZE 16
#define RIG_TD_MAX_EVENTS 65536u /* an absurdity bound on event_count */
#define RIG_TD_MAX_OUTPUTS 16u   /* outputs 0 to 15 */

/* Bounds that catch absurd headers before any payload is trusted. */
#define RIG_TD_MIN_PERIOD_NS 50000u      /* 50 us */
#define RIG_TD_MAX_PERIOD_NS 1000000000u /* 1 s */
#define RIG_TD_MIN_SAMPLES 2u
#define RIG_TD_MAX_SAMPLES 0x04000000u /* 67 108 864: over 18 h at 1 ms */

extern const uint8_t rig_td_magic[RIG_TD_MAGIC_SIZE];

typedef struct rig_td_header {
    uint16_t format_version; /* 1, 2 or 3 */
    uint16_t joint_count;
    uint32_t period_ns;
    uint32_t sample_count;
    /* Version 2 (both 0 in a version 1 header, where their bytes are reserved):
     * stop_samples: how many samples ahead of the current one a controlled stop along the path
     * needs in the worst case (0 = unknown; at most sample_count);
     * block_samples: samples per CRC block, 1 to RIG_TD_MAX_BLOCK_SAMPLES (the last block of
     * the file may be shorter). */
    uint32_t stop_samples;
    uint32_t block_samples;
    /* Version 3 (0 before, where its bytes are reserved): how many event records follow the
     * header, before the samples (docs/taught-data-format.md, "Events"). */
    uint32_t event_count;
    /* The per-joint acceleration limits the plan honours, rad/s^2 (unused slots 0). */
    double accel_limit[RIG_TD_JOINT_SLOTS];
    /* NUL-terminated identifiers, at most RIG_TD_NAME_SIZE characters each. */
    char robot_model[RIG_TD_NAME_SIZE + 1];
    char planner[RIG_TD_NAME_SIZE + 1];
} rig_td_header;

typedef enum rig_td_result {
    RIG_TD_NEED_MORE = 0,  /* all of the chunk was taken; feed more */
    RIG_TD_HEADER = 1,     /* the header is complete and valid: reader->header is set */
    RIG_TD_SAMPLE = 2,     /* one sample is complete (version 2: and its block's CRC has
                            * matched): reader->sample holds it */
    RIG_TD_COMPLETE = 3,   /* the trailer's CRC matched: the file is whole */
    RIG_TD_EVENT = 4,      /* version 3: one event record is complete and its CRC has
                            * matched: reader->event holds it */
    RIG_TD_ERR_BAD_MAGIC = -1,
    RIG_TD_ERR_UNKNOWN_VERSION = -2,
    RIG_TD_ERR_BAD_HEADER_SIZE = -3,
    RIG_TD_ERR_BAD_JOINT_COUNT = -4,
    RIG_TD_ERR_BAD_ENCODING = -5,
    RIG_TD_ERR_BAD_PERIOD = -6,
    RIG_TD_ERR_BAD_SAMPLE_COUNT = -7,
    RIG_TD_ERR_BAD_LIMIT = -8,
    RIG_TD_ERR_BAD_NAME = -9,
    RIG_TD_ERR_RESERVED_NONZERO = -10,
    RIG_TD_ERR_HEADER_CRC = -11,
    RIG_TD_ERR_NON_FINITE_SAMPLE = -12,
    RIG_TD_ERR_PAYLOAD_CRC = -13,
    RIG_TD_ERR_TRUNCATED = -14,
    RIG_TD_ERR_TRAILING_DATA = -15,
    RIG_TD_ERR_JOINT_COUNT_MISMATCH = -16,
    RIG_TD_ERR_PERIOD_MISMATCH = -17,
    RIG_TD_ERR_LIMIT_MISMATCH = -18,
    RIG_TD_ERR_MODEL_MISMATCH = -19,
    RIG_TD_ERR_BAD_ARGUMENT = -20,
    RIG_TD_ERR_WRITER_STATE = -21,
    RIG_TD_ERR_BAD_BLOCK_SAMPLES = -22, /* block_samples 0 or above RIG_TD_MAX_BLOCK_SAMPLES */
    RIG_TD_ERR_BAD_STOP_SAMPLES = -23,  /* stop_samples above sample_count */
    /* A block's CRC does not match (a damaged block, or a block out of place: its CRC covers
     * its index): error_sample is the first sample of the block expected there, error_offset
     * the offset of the block's CRC. */
    RIG_TD_ERR_BLOCK_CRC = -24,
    RIG_TD_ERR_BAD_EVENT_COUNT = -25, /* version 3: event_count above RIG_TD_MAX_EVENTS */
    /* Version 3: an event record's CRC does not match (damaged, or out of place: its CRC
     * covers its index); error_sample is the event's index. */
    RIG_TD_ERR_EVENT_CRC = -26,
    /* Version 3: an event whose CRC matched but whose fields do not hold: its sample at or
     * past sample_count or before the previous event's, an output of RIG_TD_MAX_OUTPUTS or
     * more, a state other than 0 or 1, a reserved byte not zero, a value not finite;
     * error_field names the field, error_sample the event's index. */
    RIG_TD_ERR_BAD_EVENT = -27
} rig_td_result;

/* Version 3: switch output `output` on or off when playback reaches sample `sample` (a
 * program's M3/M5, M7/M8/M9; value: its S or T, else 0). */
typedef struct rig_td_event {
    uint32_t sample;
    uint16_t output;
    uint8_t on; /* 0 or 1 */
    double value;
} rig_td_event;

typedef enum rig_td_stage {
    RIG_TD_STAGE_HEADER,
    RIG_TD_STAGE_EVENTS, /* version 3: the event records after the header */
    RIG_TD_STAGE_SAMPLES,
    RIG_TD_STAGE_BLOCK_CRC, /* version 2: the 4 CRC bytes after a block */
    RIG_TD_STAGE_TRAILER,
    RIG_TD_STAGE_DONE,
    RIG_TD_STAGE_FAILED
} rig_td_stage;

typedef struct rig_td_reader {
    rig_td_stage stage;
    uint8_t buffer[RIG_TD_HEADER_SIZE]; /* the part of the header, sample or CRC seen so far */
    size_t buffered;
    uint64_t offset;       /* bytes accepted so far */
    uint32_t crc;          /* running CRC-32 of the header (v2: but its CRC) and sample bytes */
    uint32_t samples_read; /* samples returned (RIG_TD_SAMPLE) so far */
    uint32_t samples_received; /* samples whose bytes have all arrived */
    rig_td_header header;
    double sample[RIG_MAX_JOINTS];
    rig_td_event event;   /* version 3: the last event returned (RIG_TD_EVENT) */
    uint32_t events_read; /* version 3: events returned so far */
    /* Version 2: the current block, decoded, held until its CRC has matched and then handed
     * out one sample per RIG_TD_SAMPLE. */
    double block[RIG_TD_MAX_BLOCK_SAMPLES][RIG_MAX_JOINTS];
    uint32_t block_index;   /* index of the current block (0-based) */
    uint32_t block_first;   /* index of the current block's first sample */
    uint32_t block_filled;  /* samples of the current block received so far */
    uint32_t block_crc;     /* running CRC-32 of the block's index and its sample bytes */
    uint32_t block_next;    /* next sample of a checked block to return */
    uint32_t block_pending; /* samples of a checked block not yet returned */
    /* Where the last error was found: the byte offset of the offending field, its name and,
     * for sample errors, the sample index and joint (0-based). */
    rig_td_result error;
    uint64_t error_offset;
    const char *error_field;
    uint32_t error_sample;
    uint16_t error_joint;
} rig_td_reader;

void rig_td_reader_init(rig_td_reader *reader);

/* Takes bytes from data until a header, a sample or the end of the file is complete, or the
 * chunk is used up, or an error is found. *consumed says how many bytes were taken; call again
 * with the rest. After an error every further call returns the same error.
 *
 * Version 2: when a block's CRC matches, the call returns RIG_TD_SAMPLE with the block's first
 * sample and keeps the others (rig_td_reader_pending says how many). While samples are
 * pending, each call returns the next one (RIG_TD_SAMPLE, *consumed == 0) whatever data and
 * length are, and takes no byte. A caller that keeps feeding the rest of its chunk therefore
 * gets them in order; to drain them without more input (data may then be NULL):
 *
 *     while (rig_td_reader_feed(reader, NULL, 0, &consumed) == RIG_TD_SAMPLE) {
 *         play(reader->sample);
 *     }
 *
 * With no sample pending, a call with length 0 returns RIG_TD_NEED_MORE (RIG_TD_COMPLETE once
 * the file is complete). The trailer is only read once the last block has been drained, so
 * every sample is returned before RIG_TD_COMPLETE. */
rig_td_result rig_td_reader_feed(rig_td_reader *reader, const uint8_t *data, size_t length,
                                 size_t *consumed);

/* Version 2: samples of a checked block not yet returned (0 for version 1). */
uint32_t rig_td_reader_pending(const rig_td_reader *reader);

/* Call at the end of the input: RIG_TD_COMPLETE if the file was whole, else the error
 * (RIG_TD_ERR_TRUNCATED if it stopped early). */
rig_td_result rig_td_reader_finish(rig_td_reader *reader);

/* What a device accepts: a plan of another joint count or period, one that claims looser
 * acceleration limits than the device's, or one made for another robot model (when the
 * device names one) is refused. */
typedef struct rig_td_device_expectation {
    uint16_t joint_count;
    uint32_t period_ns;
    double accel_limit[RIG_MAX_JOINTS]; /* 0 means "no limit to check" */
    const char *robot_model;            /* NULL or "" means "any" */
} rig_td_device_expectation;

/* RIG_TD_HEADER if the plan fits the device, else the mismatch; *joint names the joint for
 * a limit mismatch. */
rig_td_result rig_td_check_device(const rig_td_header *header,
                                  const rig_td_device_expectation *device, uint16_t *joint);

/* Writer: the same layout, produced piece by piece into caller buffers, in the version that
 * header->format_version names (1 or 2). */
typedef struct rig_td_writer {
    rig_td_stage stage;
    rig_td_header header;
    uint32_t crc; /* running CRC-32 of the header (v2: but its CRC) and sample bytes */
    uint32_t samples_written;
    uint32_t block_index;  /* version 2: index of the current block */
    uint32_t block_filled; /* version 2: samples of the current block written so far */
    uint32_t block_crc;    /* version 2: running CRC-32 of the block's index and samples */
    uint32_t events_written;        /* version 3 */
    uint32_t previous_event_sample; /* version 3: of the last event written */
} rig_td_writer;

/* Checks the header as the reader would and encodes it. */
rig_td_result rig_td_writer_begin(rig_td_writer *writer, const rig_td_header *header,
                                  uint8_t out[RIG_TD_HEADER_SIZE]);
/* Version 3: encodes the next event record (RIG_TD_EVENT_SIZE bytes, its CRC included);
 * header->event_count of them, in order of sample, between begin and the first sample.
 * Refuses what the reader would (RIG_TD_ERR_BAD_EVENT) and an event too many or too late
 * (RIG_TD_ERR_WRITER_STATE). */
rig_td_result rig_td_writer_event(rig_td_writer *writer, const rig_td_event *event,
                                  uint8_t out[RIG_TD_EVENT_SIZE]);
/* The most bytes one rig_td_writer_sample call writes: a sample and a block CRC. */
#define RIG_TD_WRITER_SAMPLE_MAX(joint_count) \
    ((size_t)(joint_count) * 8u + RIG_TD_BLOCK_CRC_SIZE)
/* Encodes one sample of header->joint_count positions (radians) into out, which must hold
 * RIG_TD_WRITER_SAMPLE_MAX(joint_count) bytes, and sets *written to the bytes put there: the
 * sample's rig_td_sample_size(joint_count), plus, in version 2 when this sample ends a block
 * (every block_samples samples, and the last sample of the file), the block's 4 CRC bytes
 * (CRC-32 of the block's index, u32 little-endian, and its sample bytes).
 * Append exactly *written bytes. Refuses non-finite values and extra samples (*written 0). */
rig_td_result rig_td_writer_sample(rig_td_writer *writer, const double *positions, uint8_t *out,
                                   size_t *written);
/* Encodes the trailer (CRC-32 of the header, in version 2 bytes 0 to 187 only, and the sample
 * bytes) once every announced sample has been written. */
rig_td_result rig_td_writer_end(rig_td_writer *writer, uint8_t out[RIG_TD_TRAILER_SIZE]);

size_t rig_td_sample_size(uint16_t joint_count);
/* Version 2: the number of CRC blocks, ceil(sample_count / block_samples); 0 for version 1. */
uint32_t rig_td_block_count(const rig_td_header *header);
/* Total file size for a header's version, joint, sample, block and event counts. */
uint64_t rig_td_file_size(const rig_td_header *header);

/* A fixed English sentence for each result. */
const char *rig_td_result_text(rig_td_result result);

#endif
