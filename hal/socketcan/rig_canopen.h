#ifndef RIG_CANOPEN_H
#define RIG_CANOPEN_H

/* CiA 301 framing: the pre-defined connection set, NMT, SYNC, heartbeat, EMCY, expedited SDO
 * and the fixed PDO mapping rig uses. Pure encode/decode functions on rig_can_frame: no state,
 * no I/O, plain C11 (string.h, stdint.h), so the Cortex-M build uses the same code.
 *
 * The PDO mapping rig uses (docs/can-bus.md; the master writes or checks it at start-up):
 *   RPDO1, COB-ID 0x200 + node, 6 bytes: controlword 0x6040 (u16), target position 0x607A (i32)
 *   TPDO1, COB-ID 0x180 + node, 6 bytes: statusword 0x6041 (u16), position actual 0x6064 (i32)
 * both synchronous (transmission type 1: latched / sent on every SYNC). All multi-byte values
 * are little-endian, as CiA 301 says. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_can_frame.h"

/* Function codes of the pre-defined connection set (COB-ID = base + node id). */
#define RIG_CO_COB_NMT 0x000u
#define RIG_CO_COB_SYNC 0x080u
#define RIG_CO_COB_EMCY 0x080u /* + node 1..127 */
#define RIG_CO_COB_TPDO1 0x180u
#define RIG_CO_COB_RPDO1 0x200u
#define RIG_CO_COB_SDO_TX 0x580u /* server -> client (the drive answers) */
#define RIG_CO_COB_SDO_RX 0x600u /* client -> server (the master asks) */
#define RIG_CO_COB_HEARTBEAT 0x700u

#define RIG_CO_NODE_MIN 1u
#define RIG_CO_NODE_MAX 127u

/* NMT commands (byte 0 of the NMT frame). */
#define RIG_CO_NMT_START 0x01u
#define RIG_CO_NMT_STOP 0x02u
#define RIG_CO_NMT_PRE_OPERATIONAL 0x80u
#define RIG_CO_NMT_RESET_NODE 0x81u
#define RIG_CO_NMT_RESET_COMMUNICATION 0x82u

/* NMT states as a heartbeat reports them. */
#define RIG_CO_NMT_STATE_BOOTUP 0x00u
#define RIG_CO_NMT_STATE_STOPPED 0x04u
#define RIG_CO_NMT_STATE_OPERATIONAL 0x05u
#define RIG_CO_NMT_STATE_PRE_OPERATIONAL 0x7Fu

/* Objects the master configures or checks (CiA 301 and CiA 402). */
#define RIG_CO_OBJ_DEVICE_TYPE 0x1000u
#define RIG_CO_OBJ_DEVICE_NAME 0x1008u /* manufacturer device name, a visible string */
#define RIG_CO_OBJ_HEARTBEAT_CONSUMER 0x1016u /* sub 1: node << 16 | time in ms */
#define RIG_CO_OBJ_HEARTBEAT_PRODUCER 0x1017u
#define RIG_CO_OBJ_IDENTITY 0x1018u /* sub 1 vendor, 2 product, 3 revision, 4 serial */
#define RIG_CO_OBJ_SYNC_OVERFLOW 0x1019u /* synchronous counter overflow value (0: none) */
#define RIG_CO_SYNC_COUNTER_MAX 240u
#define RIG_CO_OBJ_RPDO1_COMM 0x1400u /* sub 1: COB-ID, sub 2: transmission type */
#define RIG_CO_OBJ_RPDO1_MAP 0x1600u  /* sub 0: entry count, subs 1..: entries */
#define RIG_CO_OBJ_TPDO1_COMM 0x1800u
#define RIG_CO_OBJ_TPDO1_MAP 0x1A00u
#define RIG_CO_OBJ_ABORT_CONNECTION 0x6007u /* what the drive does when the master is lost */
#define RIG_CO_OBJ_QUICK_STOP_OPTION 0x605Au
#define RIG_CO_OBJ_QUICK_STOP_DECEL 0x6085u /* u32, counts/s^2: the quick stop's ramp */
#define RIG_CO_OBJ_CONTROLWORD 0x6040u
#define RIG_CO_OBJ_STATUSWORD 0x6041u
#define RIG_CO_OBJ_MODES_OF_OPERATION 0x6060u
#define RIG_CO_OBJ_MODES_DISPLAY 0x6061u
#define RIG_CO_OBJ_POSITION_ACTUAL 0x6064u
#define RIG_CO_OBJ_TARGET_POSITION 0x607Au
#define RIG_CO_OBJ_INTERPOLATION_PERIOD 0x60C2u /* sub 1: value (u8), sub 2: index (i8) */
#define RIG_CO_OBJ_ERROR_CODE 0x603Fu

#define RIG_CO_MODE_CSP 8 /* cyclic synchronous position */
#define RIG_CO_DEVICE_TYPE_CIA402 0x00020192u /* 0x1000 of a CiA 402 servo drive */
#define RIG_CO_ABORT_CONNECTION_QUICK_STOP 3 /* 0x6007: quick stop when the master is lost */
#define RIG_CO_QUICK_STOP_TO_DISABLED 2      /* 0x605A: quick stop ramp, then switch on disabled */
#define RIG_CO_EMCY_HEARTBEAT 0x8130u        /* EMCY: life guard or heartbeat error */

/* PDO communication and mapping parameters (CiA 301, 7.5.2.35 to 7.5.2.38). */
#define RIG_CO_PDO_COB_INVALID 0x80000000u /* COB-ID bit 31: the PDO does not exist */
#define RIG_CO_PDO_COB_NO_RTR 0x40000000u  /* COB-ID bit 30: no remote request */
#define RIG_CO_PDO_SYNC_EVERY 1u          /* transmission type: synchronous, every SYNC */
#define RIG_CO_PDO_MAP_MAX 8u              /* entries in one mapping object */
/* A mapping entry: index (16 bits), subindex (8), length in bits (8). */
#define RIG_CO_MAP_ENTRY(index, subindex, bits) \
    (((uint32_t)(index) << 16) | ((uint32_t)(subindex) << 8) | (uint32_t)(bits))

/* SDO abort codes the simulator uses. */
#define RIG_CO_SDO_ABORT_TIMEOUT 0x05040000u
#define RIG_CO_SDO_ABORT_COMMAND 0x05040001u
#define RIG_CO_SDO_ABORT_READ_ONLY 0x06010002u
#define RIG_CO_SDO_ABORT_UNSUPPORTED 0x06010000u
#define RIG_CO_SDO_ABORT_NO_OBJECT 0x06020000u
#define RIG_CO_SDO_ABORT_NOT_MAPPABLE 0x06040041u
#define RIG_CO_SDO_ABORT_PDO_LENGTH 0x06040042u
#define RIG_CO_SDO_ABORT_LENGTH 0x06070010u
#define RIG_CO_SDO_ABORT_NO_SUBINDEX 0x06090011u
#define RIG_CO_SDO_ABORT_RANGE 0x06090030u
#define RIG_CO_SDO_ABORT_STATE 0x08000022u

#define RIG_CO_PDO_LEN 6u

typedef enum rig_co_error {
    RIG_CO_OK = 0,
    RIG_CO_ERR_ARGUMENT = -1,  /* a value that cannot be encoded (node id, length) */
    RIG_CO_ERR_MALFORMED = -2, /* the frame is not what its identifier promises */
    RIG_CO_ERR_NOT_MINE = -3   /* a valid frame, but not of the asked-for kind or node */
} rig_co_error;

/* Little-endian helpers. */
void rig_co_put_u16(uint8_t *p, uint16_t v);
void rig_co_put_u32(uint8_t *p, uint32_t v);
uint16_t rig_co_get_u16(const uint8_t *p);
uint32_t rig_co_get_u32(const uint8_t *p);

/* A data frame with an 11-bit identifier (not RTR, not error, not extended). */
bool rig_co_is_base_data_frame(const rig_can_frame *frame);

/* NMT: command to node (0 = all nodes). */
int rig_co_encode_nmt(rig_can_frame *frame, uint8_t command, uint8_t node);
/* SYNC without counter (DLC 0), or with one (DLC 1, 1..the overflow value 0x1019). */
void rig_co_encode_sync(rig_can_frame *frame);
void rig_co_encode_sync_counter(rig_can_frame *frame, uint8_t counter);
/* Heartbeat / boot-up (state RIG_CO_NMT_STATE_BOOTUP) of node. */
int rig_co_encode_heartbeat(rig_can_frame *frame, uint8_t node, uint8_t state);
/* Decodes a heartbeat or boot-up: *node and *state. */
int rig_co_decode_heartbeat(const rig_can_frame *frame, uint8_t *node, uint8_t *state);

/* EMCY: error code (0 = error reset), error register (0x1001), 5 manufacturer bytes zero. */
int rig_co_encode_emcy(rig_can_frame *frame, uint8_t node, uint16_t code, uint8_t reg);
int rig_co_decode_emcy(const rig_can_frame *frame, uint8_t *node, uint16_t *code, uint8_t *reg);

/* Expedited SDO, and the segmented upload (a read of more than 4 bytes: the device name
 * 0x1008). A request carries index/subindex and, for a download (write), 1..4 bytes. */
typedef enum rig_co_sdo_kind {
    RIG_CO_SDO_DOWNLOAD_REQUEST = 0, /* write: client -> server, with data */
    RIG_CO_SDO_DOWNLOAD_RESPONSE = 1,/* write acknowledged: server -> client */
    RIG_CO_SDO_UPLOAD_REQUEST = 2,   /* read: client -> server */
    RIG_CO_SDO_UPLOAD_RESPONSE = 3,  /* read answered, expedited with data: server -> client */
    RIG_CO_SDO_ABORT = 4,            /* either direction: data holds the abort code */
    RIG_CO_SDO_UPLOAD_SEGMENTED = 5, /* read answered without data: segments follow (server ->
                                        client); value: the size, if size_indicated */
    RIG_CO_SDO_SEGMENT_REQUEST = 6,  /* upload segment request, with its toggle (client ->
                                        server; no index) */
    RIG_CO_SDO_SEGMENT = 7           /* upload segment: toggle, size 0..7 bytes in bytes[],
                                        last (server -> client; no index) */
} rig_co_sdo_kind;

typedef struct rig_co_sdo {
    rig_co_sdo_kind kind;
    uint16_t index;
    uint8_t subindex;
    uint8_t size;   /* 1..4 data bytes (download request, upload response) */
    uint32_t value; /* the data, little-endian zero-extended; the abort code for ABORT */
    bool size_indicated; /* decoded: the frame gave the size (an unsized one says 4) */
    bool toggle;         /* segments: the toggle bit */
    bool last;           /* RIG_CO_SDO_SEGMENT: no more segments */
    uint8_t bytes[7];    /* RIG_CO_SDO_SEGMENT: its data */
} rig_co_sdo;

/* Encodes sdo to node: the request COB-ID (0x600+) for requests, the response one (0x580+)
 * for responses; an abort goes the way to_server says. */
int rig_co_encode_sdo(rig_can_frame *frame, uint8_t node, const rig_co_sdo *sdo, bool to_server);
/* Decodes an SDO frame of either direction. *to_server says which COB-ID range it came on.
 * Expedited transfers, the segmented upload and aborts are understood: a segmented download
 * or a block transfer is RIG_CO_ERR_MALFORMED (rig never starts one). */
int rig_co_decode_sdo(const rig_can_frame *frame, uint8_t *node, bool *to_server, rig_co_sdo *sdo);

/* The PDO mapping rig uses (the master configures or verifies it at start-up). A TPDO longer
 * than 6 bytes is accepted: its first 6 bytes are the mapped ones (CiA 301 lets a consumer
 * use the bytes it mapped); *extra says how many more came. */
int rig_co_encode_rpdo(rig_can_frame *frame, uint8_t node, uint16_t controlword, int32_t target);
int rig_co_decode_rpdo(const rig_can_frame *frame, uint8_t *node, uint16_t *controlword,
                       int32_t *target);
int rig_co_encode_tpdo(rig_can_frame *frame, uint8_t node, uint16_t statusword, int32_t actual);
int rig_co_decode_tpdo(const rig_can_frame *frame, uint8_t *node, uint16_t *statusword,
                       int32_t *actual, uint8_t *extra);

/* The node id of a frame in the pre-defined set for base `cob`, or 0 if it is not one. */
uint8_t rig_co_node_of(const rig_can_frame *frame, uint32_t cob);

#endif
