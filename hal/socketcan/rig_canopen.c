#include "rig_canopen.h"

#include <string.h>

void rig_co_put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

void rig_co_put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
    p[2] = (uint8_t)((v >> 16) & 0xFFu);
    p[3] = (uint8_t)(v >> 24);
}

uint16_t rig_co_get_u16(const uint8_t *p)
{
    return (uint16_t)(p[0] | (p[1] << 8));
}

uint32_t rig_co_get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
           ((uint32_t)p[3] << 24);
}

/* Two's complement without relying on implementation-defined conversions. */
static uint32_t i32_to_u32(int32_t v)
{
    return v < 0 ? (uint32_t)(-(v + 1)) ^ 0xFFFFFFFFu : (uint32_t)v;
}

static int32_t u32_to_i32(uint32_t v)
{
    return v > 0x7FFFFFFFu ? -(int32_t)(~v) - 1 : (int32_t)v;
}

bool rig_co_is_base_data_frame(const rig_can_frame *frame)
{
    return frame->flags == 0u && frame->id <= 0x7FFu && frame->len <= RIG_CAN_MAX_DLEN;
}

static bool node_valid(uint8_t node)
{
    return node >= RIG_CO_NODE_MIN && node <= RIG_CO_NODE_MAX;
}

static void frame_start(rig_can_frame *frame, uint32_t id, uint8_t len)
{
    memset(frame, 0, sizeof *frame);
    frame->id = id;
    frame->len = len;
}

uint8_t rig_co_node_of(const rig_can_frame *frame, uint32_t cob)
{
    if (!rig_co_is_base_data_frame(frame) || frame->id <= cob ||
        frame->id > cob + RIG_CO_NODE_MAX) {
        return 0;
    }
    return (uint8_t)(frame->id - cob);
}

int rig_co_encode_nmt(rig_can_frame *frame, uint8_t command, uint8_t node)
{
    if (node > RIG_CO_NODE_MAX) {
        return RIG_CO_ERR_ARGUMENT;
    }
    frame_start(frame, RIG_CO_COB_NMT, 2);
    frame->data[0] = command;
    frame->data[1] = node;
    return RIG_CO_OK;
}

void rig_co_encode_sync(rig_can_frame *frame)
{
    frame_start(frame, RIG_CO_COB_SYNC, 0);
}

void rig_co_encode_sync_counter(rig_can_frame *frame, uint8_t counter)
{
    frame_start(frame, RIG_CO_COB_SYNC, 1);
    frame->data[0] = counter;
}

int rig_co_encode_heartbeat(rig_can_frame *frame, uint8_t node, uint8_t state)
{
    if (!node_valid(node)) {
        return RIG_CO_ERR_ARGUMENT;
    }
    frame_start(frame, RIG_CO_COB_HEARTBEAT + node, 1);
    frame->data[0] = state;
    return RIG_CO_OK;
}

int rig_co_decode_heartbeat(const rig_can_frame *frame, uint8_t *node, uint8_t *state)
{
    uint8_t n = rig_co_node_of(frame, RIG_CO_COB_HEARTBEAT);
    if (n == 0) {
        return RIG_CO_ERR_NOT_MINE;
    }
    if (frame->len != 1) {
        return RIG_CO_ERR_MALFORMED;
    }
    /* Bit 7 is the legacy node-guarding toggle; a heartbeat keeps it 0. */
    uint8_t s = frame->data[0];
    if (s != RIG_CO_NMT_STATE_BOOTUP && s != RIG_CO_NMT_STATE_STOPPED &&
        s != RIG_CO_NMT_STATE_OPERATIONAL && s != RIG_CO_NMT_STATE_PRE_OPERATIONAL) {
        return RIG_CO_ERR_MALFORMED;
    }
    *node = n;
    *state = s;
    return RIG_CO_OK;
}

int rig_co_encode_emcy(rig_can_frame *frame, uint8_t node, uint16_t code, uint8_t reg)
{
    if (!node_valid(node)) {
        return RIG_CO_ERR_ARGUMENT;
    }
    frame_start(frame, RIG_CO_COB_EMCY + node, 8);
    rig_co_put_u16(frame->data, code);
    frame->data[2] = reg;
    return RIG_CO_OK;
}

int rig_co_decode_emcy(const rig_can_frame *frame, uint8_t *node, uint16_t *code, uint8_t *reg)
{
    uint8_t n = rig_co_node_of(frame, RIG_CO_COB_EMCY);
    if (n == 0) {
        return RIG_CO_ERR_NOT_MINE;
    }
    if (frame->len != 8) {
        return RIG_CO_ERR_MALFORMED;
    }
    *node = n;
    *code = rig_co_get_u16(frame->data);
    *reg = frame->data[2];
    return RIG_CO_OK;
}

/* Command specifier bytes of the expedited transfers (CiA 301, 7.2.4.3). */
#define SDO_CCS_DOWNLOAD 1u
#define SDO_CCS_UPLOAD 2u
#define SDO_SCS_UPLOAD 2u
#define SDO_SCS_DOWNLOAD 3u
#define SDO_CCS_UPLOAD_SEGMENT 3u
#define SDO_SCS_UPLOAD_SEGMENT 0u
#define SDO_BIT_TOGGLE 0x10u
#define SDO_BIT_LAST 0x01u
#define SDO_CS_ABORT 4u
#define SDO_BIT_EXPEDITED 0x02u
#define SDO_BIT_SIZE 0x01u

int rig_co_encode_sdo(rig_can_frame *frame, uint8_t node, const rig_co_sdo *sdo, bool to_server)
{
    if (!node_valid(node)) {
        return RIG_CO_ERR_ARGUMENT;
    }
    uint8_t cmd;
    bool with_data = false;
    switch (sdo->kind) {
    case RIG_CO_SDO_DOWNLOAD_REQUEST:
        to_server = true;
        with_data = true;
        cmd = (uint8_t)(SDO_CCS_DOWNLOAD << 5);
        break;
    case RIG_CO_SDO_DOWNLOAD_RESPONSE:
        to_server = false;
        cmd = (uint8_t)(SDO_SCS_DOWNLOAD << 5);
        break;
    case RIG_CO_SDO_UPLOAD_REQUEST:
        to_server = true;
        cmd = (uint8_t)(SDO_CCS_UPLOAD << 5);
        break;
    case RIG_CO_SDO_UPLOAD_RESPONSE:
        to_server = false;
        with_data = true;
        cmd = (uint8_t)(SDO_SCS_UPLOAD << 5);
        break;
    case RIG_CO_SDO_ABORT:
        cmd = (uint8_t)(SDO_CS_ABORT << 5);
        break;
    case RIG_CO_SDO_UPLOAD_SEGMENTED:
        frame_start(frame, RIG_CO_COB_SDO_TX + node, 8);
        frame->data[0] = (uint8_t)(SDO_SCS_UPLOAD << 5 | SDO_BIT_SIZE);
        rig_co_put_u16(&frame->data[1], sdo->index);
        frame->data[3] = sdo->subindex;
        rig_co_put_u32(&frame->data[4], sdo->value);
        return RIG_CO_OK;
    case RIG_CO_SDO_SEGMENT_REQUEST:
        frame_start(frame, RIG_CO_COB_SDO_RX + node, 8);
        frame->data[0] = (uint8_t)(SDO_CCS_UPLOAD_SEGMENT << 5 | (sdo->toggle ? SDO_BIT_TOGGLE : 0u));
        return RIG_CO_OK;
    case RIG_CO_SDO_SEGMENT:
        if (sdo->size > 7) {
            return RIG_CO_ERR_ARGUMENT;
        }
        frame_start(frame, RIG_CO_COB_SDO_TX + node, 8);
        frame->data[0] = (uint8_t)(SDO_SCS_UPLOAD_SEGMENT << 5 |
                                   (sdo->toggle ? SDO_BIT_TOGGLE : 0u) |
                                   (uint8_t)((7u - sdo->size) << 1) |
                                   (sdo->last ? SDO_BIT_LAST : 0u));
        memcpy(&frame->data[1], sdo->bytes, sdo->size);
        return RIG_CO_OK;
    default:
        return RIG_CO_ERR_ARGUMENT;
    }
    if (with_data) {
        if (sdo->size < 1 || sdo->size > 4) {
            return RIG_CO_ERR_ARGUMENT;
        }
        cmd = (uint8_t)(cmd | ((4u - sdo->size) << 2) | SDO_BIT_EXPEDITED | SDO_BIT_SIZE);
    }
    frame_start(frame, (to_server ? RIG_CO_COB_SDO_RX : RIG_CO_COB_SDO_TX) + node, 8);
    frame->data[0] = cmd;
    rig_co_put_u16(&frame->data[1], sdo->index);
    frame->data[3] = sdo->subindex;
    if (with_data || sdo->kind == RIG_CO_SDO_ABORT) {
        uint32_t v = sdo->value;
        if (with_data && sdo->size < 4) {
            v &= (1u << (8u * sdo->size)) - 1u;
        }
        rig_co_put_u32(&frame->data[4], v);
    }
    return RIG_CO_OK;
}

/* Size and value of an expedited transfer's data, from its command byte. */
static int sdo_expedited_data(const rig_can_frame *frame, rig_co_sdo *sdo)
{
    uint8_t cmd = frame->data[0];
    if ((cmd & SDO_BIT_EXPEDITED) == 0) {
        return RIG_CO_ERR_MALFORMED; /* a segmented transfer: never started by rig */
    }
    sdo->size_indicated = (cmd & SDO_BIT_SIZE) != 0;
    sdo->size = sdo->size_indicated ? (uint8_t)(4u - ((cmd >> 2) & 3u)) : 4u;
    uint32_t v = rig_co_get_u32(&frame->data[4]);
    if (sdo->size < 4) {
        v &= (1u << (8u * sdo->size)) - 1u;
    }
    sdo->value = v;
    return RIG_CO_OK;
}

int rig_co_decode_sdo(const rig_can_frame *frame, uint8_t *node, bool *to_server, rig_co_sdo *sdo)
{
    uint8_t n = rig_co_node_of(frame, RIG_CO_COB_SDO_RX);
    bool server_bound = true;
    if (n == 0) {
        n = rig_co_node_of(frame, RIG_CO_COB_SDO_TX);
        server_bound = false;
    }
    if (n == 0) {
        return RIG_CO_ERR_NOT_MINE;
    }
    if (frame->len != 8) {
        return RIG_CO_ERR_MALFORMED;
    }
    memset(sdo, 0, sizeof *sdo);
    sdo->index = rig_co_get_u16(&frame->data[1]);
    sdo->subindex = frame->data[3];
    uint8_t cs = (uint8_t)(frame->data[0] >> 5);
    int rc = RIG_CO_OK;
    if (cs == SDO_CS_ABORT) {
        sdo->kind = RIG_CO_SDO_ABORT;
        sdo->value = rig_co_get_u32(&frame->data[4]);
    } else if (server_bound && cs == SDO_CCS_DOWNLOAD) {
        sdo->kind = RIG_CO_SDO_DOWNLOAD_REQUEST;
        rc = sdo_expedited_data(frame, sdo);
    } else if (server_bound && cs == SDO_CCS_UPLOAD) {
        sdo->kind = RIG_CO_SDO_UPLOAD_REQUEST;
    } else if (server_bound && cs == SDO_CCS_UPLOAD_SEGMENT) {
        sdo->kind = RIG_CO_SDO_SEGMENT_REQUEST;
        sdo->toggle = (frame->data[0] & SDO_BIT_TOGGLE) != 0;
        sdo->index = 0; /* a segment names no object */
        sdo->subindex = 0;
    } else if (!server_bound && cs == SDO_SCS_DOWNLOAD) {
        sdo->kind = RIG_CO_SDO_DOWNLOAD_RESPONSE;
    } else if (!server_bound && cs == SDO_SCS_UPLOAD && !(frame->data[0] & SDO_BIT_EXPEDITED)) {
        sdo->kind = RIG_CO_SDO_UPLOAD_SEGMENTED;
        sdo->size_indicated = (frame->data[0] & SDO_BIT_SIZE) != 0;
        sdo->value = sdo->size_indicated ? rig_co_get_u32(&frame->data[4]) : 0u;
    } else if (!server_bound && cs == SDO_SCS_UPLOAD) {
        sdo->kind = RIG_CO_SDO_UPLOAD_RESPONSE;
        rc = sdo_expedited_data(frame, sdo);
    } else if (!server_bound && cs == SDO_SCS_UPLOAD_SEGMENT) {
        uint8_t cmd = frame->data[0];
        sdo->kind = RIG_CO_SDO_SEGMENT;
        sdo->toggle = (cmd & SDO_BIT_TOGGLE) != 0;
        sdo->last = (cmd & SDO_BIT_LAST) != 0;
        sdo->size = (uint8_t)(7u - ((cmd >> 1) & 7u));
        memcpy(sdo->bytes, &frame->data[1], 7);
        sdo->index = 0;
        sdo->subindex = 0;
    } else {
        rc = RIG_CO_ERR_MALFORMED;
    }
    if (rc != RIG_CO_OK) {
        return rc;
    }
    *node = n;
    *to_server = server_bound;
    return RIG_CO_OK;
}

static int encode_pdo(rig_can_frame *frame, uint32_t cob, uint8_t node, uint16_t word,
                      int32_t value)
{
    if (!node_valid(node)) {
        return RIG_CO_ERR_ARGUMENT;
    }
    frame_start(frame, cob + node, RIG_CO_PDO_LEN);
    rig_co_put_u16(frame->data, word);
    rig_co_put_u32(&frame->data[2], i32_to_u32(value));
    return RIG_CO_OK;
}

/* The first 6 bytes of a PDO: a frame of exactly 6 bytes if `exact`, of 6 or more if not. */
static int decode_pdo(const rig_can_frame *frame, uint32_t cob, bool exact, uint8_t *node,
                      uint16_t *word, int32_t *value)
{
    uint8_t n = rig_co_node_of(frame, cob);
    if (n == 0) {
        return RIG_CO_ERR_NOT_MINE;
    }
    if (frame->len < RIG_CO_PDO_LEN || (exact && frame->len != RIG_CO_PDO_LEN)) {
        return RIG_CO_ERR_MALFORMED;
    }
    *node = n;
    *word = rig_co_get_u16(frame->data);
    *value = u32_to_i32(rig_co_get_u32(&frame->data[2]));
    return RIG_CO_OK;
}

int rig_co_encode_rpdo(rig_can_frame *frame, uint8_t node, uint16_t controlword, int32_t target)
{
    return encode_pdo(frame, RIG_CO_COB_RPDO1, node, controlword, target);
}

int rig_co_decode_rpdo(const rig_can_frame *frame, uint8_t *node, uint16_t *controlword,
                       int32_t *target)
{
    return decode_pdo(frame, RIG_CO_COB_RPDO1, true, node, controlword, target);
}

int rig_co_encode_tpdo(rig_can_frame *frame, uint8_t node, uint16_t statusword, int32_t actual)
{
    return encode_pdo(frame, RIG_CO_COB_TPDO1, node, statusword, actual);
}

int rig_co_decode_tpdo(const rig_can_frame *frame, uint8_t *node, uint16_t *statusword,
                       int32_t *actual, uint8_t *extra)
{
    int rc = decode_pdo(frame, RIG_CO_COB_TPDO1, false, node, statusword, actual);
    if (rc == RIG_CO_OK) {
        *extra = (uint8_t)(frame->len - RIG_CO_PDO_LEN);
    }
    return rc;
}
