#ifndef RIG_LINK_MESSAGES_H
#define RIG_LINK_MESSAGES_H

/* The messages of the serial link: the frame types and the payload of each, byte by byte in
 * docs/serial-link.md. One implementation for the device (rig_link_server) and the host
 * (rig-link). Values are fixed-width integers; the runtime's doubles travel as their IEEE 754
 * bits (copied, not computed on), so the host sees exactly what the device computed. */

#include <stdint.h>

#include "rig_link_frame.h"
#include "rig_telemetry.h"

typedef enum rig_link_type {
    /* Host to device. Every command but STATUS must carry the sequence number the device
     * expects next (the one STATUS reports); STATUS carries any. */
    RIG_LINK_CMD_STATUS = 0x01,
    RIG_LINK_CMD_ARM = 0x02,
    RIG_LINK_CMD_START = 0x03,
    RIG_LINK_CMD_STOP = 0x04,          /* controlled stop along the path (category 2) */
    RIG_LINK_CMD_HOLD = 0x05,          /* feed hold */
    RIG_LINK_CMD_RESUME = 0x06,
    RIG_LINK_CMD_RESET = 0x07,         /* FAULT, DONE, STOPPED -> IDLE */
    RIG_LINK_CMD_FEED_OVERRIDE = 0x08, /* u16: fraction of the planned speed, 1/10000 units */
    RIG_LINK_CMD_TELEMETRY = 0x09,     /* u8: 1 streams telemetry records, 0 stops */
    RIG_LINK_CMD_DISARM = 0x0A,        /* ARMED -> IDLE */
    RIG_LINK_CMD_UPLOAD_BEGIN = 0x10,  /* u32 plan size: erases the partition */
    RIG_LINK_CMD_UPLOAD_CHUNK = 0x11,  /* u32 offset, then 1..RIG_LINK_CHUNK_MAX plan bytes */
    RIG_LINK_CMD_UPLOAD_COMMIT = 0x12, /* u32 CRC-32 of the whole plan: validates it */
    /* Device to host. A reply carries the sequence number of the command it answers. */
    RIG_LINK_REPLY_STATUS = 0x81,  /* the command was accepted; the status after it */
    RIG_LINK_REPLY_REFUSED = 0x82, /* the command or frame was refused; nothing was done */
    RIG_LINK_TELEMETRY = 0x83      /* one runtime telemetry record; sequence counts records */
} rig_link_type;

#define RIG_LINK_CHUNK_MAX 256u
#define RIG_LINK_OVERRIDE_ONE 10000u /* feed override 1.0 */

typedef enum rig_link_plan_state {
    RIG_LINK_PLAN_STATE_NONE = 0,      /* nothing uploaded since boot or since the last begin */
    RIG_LINK_PLAN_STATE_UPLOADING = 1, /* begun, not committed: never armed */
    RIG_LINK_PLAN_STATE_CHECKING = 2,  /* committed, being validated */
    RIG_LINK_PLAN_STATE_VALID = 3,     /* validated whole: may be armed */
    RIG_LINK_PLAN_STATE_INVALID = 4    /* the commit's validation refused it */
} rig_link_plan_state;

typedef struct rig_link_status {
    uint8_t state;       /* rig_state */
    uint8_t fault;       /* rig_fault_reason */
    uint8_t fault_joint; /* 0-based, 0xFF when not joint-specific */
    uint8_t plan_state;  /* rig_link_plan_state */
    uint32_t fault_detail;
    double fault_value; /* what was measured and what it was held against (copied as bits) */
    double fault_limit;
    uint32_t samples_played;
    uint32_t plan_samples; /* of the plan in the partition, once valid */
    uint32_t plan_size;    /* bytes */
    uint32_t plan_crc;     /* CRC-32 of the plan's bytes as stored, once valid */
    uint32_t next_sequence; /* what the next command must carry */
    uint32_t tick;          /* of the newest telemetry record sent, or 0 */
} rig_link_status;
#define RIG_LINK_STATUS_SIZE 48u

typedef struct rig_link_refusal {
    uint8_t command; /* the type refused, 0 if the frame was unreadable */
    uint8_t reason;  /* rig_link_reason */
    uint8_t kind;    /* a finer code, per reason (PLAN_INVALID: rig_link_plan_problem) */
    uint8_t joint;   /* 0-based, 0xFF when not joint-specific */
    uint32_t detail; /* what was found, per reason (rig_link_frame.h) */
    uint32_t where;  /* a byte offset or sample index, per reason */
} rig_link_refusal;
#define RIG_LINK_REFUSAL_SIZE 12u

/* Telemetry: tick u32, state u8, fault u8, saturated_mask u16, sample_index u32, rate f32
 * bits, plan_position f64 bits, joint_count u8, then reference, compensated, feedback and
 * command, joint_count f64 each. */
#define RIG_LINK_TELEMETRY_SIZE(joint_count) (25u + 32u * (unsigned)(joint_count))

/* Each put fills frame->type, ->length and ->payload (not version or sequence). */
void rig_link_put_status(rig_link_frame *frame, const rig_link_status *status);
void rig_link_put_refusal(rig_link_frame *frame, const rig_link_refusal *refusal);
void rig_link_put_telemetry(rig_link_frame *frame, const rig_telemetry_record *record,
                            uint16_t joint_count);

/* Each get returns 0, or -1 if the frame is not of that type or its length is wrong. */
int rig_link_get_status(const rig_link_frame *frame, rig_link_status *status);
int rig_link_get_refusal(const rig_link_frame *frame, rig_link_refusal *refusal);
/* *joint_count is set from the record; joints past it are left zero. */
int rig_link_get_telemetry(const rig_link_frame *frame, rig_telemetry_record *record,
                           uint16_t *joint_count);

#endif
