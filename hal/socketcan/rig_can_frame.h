#ifndef RIG_CAN_FRAME_H
#define RIG_CAN_FRAME_H

/* A classic CAN frame as the protocol logic sees it, independent of any driver: the socket
 * layer converts struct can_frame to and from this, a Cortex-M port converts its controller's
 * mailboxes. Error frames carry rig's own error bits (below) in `id`, so that the protocol
 * logic never needs <linux/can/error.h>. */

#include <stdint.h>

#define RIG_CAN_MAX_DLEN 8u

/* flags */
#define RIG_CAN_FLAG_EFF 0x01u /* 29-bit identifier */
#define RIG_CAN_FLAG_RTR 0x02u /* remote transmission request */
#define RIG_CAN_FLAG_ERR 0x04u /* an error frame: id holds RIG_CAN_ERR_* bits */

/* Error bits of an error frame (RIG_CAN_FLAG_ERR), mapped from the controller's report. */
#define RIG_CAN_ERR_BUS_OFF 0x01u      /* the controller went bus-off */
#define RIG_CAN_ERR_PASSIVE 0x02u      /* error passive (rx or tx counter above 127) */
#define RIG_CAN_ERR_WARNING 0x04u      /* error warning (a counter above 96) */
#define RIG_CAN_ERR_NO_ACK 0x08u       /* a frame we sent was not acknowledged */
#define RIG_CAN_ERR_RESTARTED 0x10u    /* the controller restarted after bus-off */
#define RIG_CAN_ERR_OTHER 0x20u        /* protocol violation, bus error, lost arbitration... */

typedef struct rig_can_frame {
    uint32_t id;   /* 11-bit (or 29-bit with RIG_CAN_FLAG_EFF) identifier, or error bits */
    uint8_t flags; /* RIG_CAN_FLAG_* */
    uint8_t len;   /* 0..8 */
    uint8_t data[RIG_CAN_MAX_DLEN];
} rig_can_frame;

/* A bounded list of frames to send, filled by the protocol logic and emptied by the port in
 * order. Sized for one tick of a master with RIG_MAX_JOINTS axes: per axis one NMT or SDO
 * request and one RPDO, plus the SYNC, with room to spare. */
#define RIG_CAN_OUTBOX_CAPACITY 40u

typedef struct rig_can_outbox {
    rig_can_frame frame[RIG_CAN_OUTBOX_CAPACITY];
    uint32_t count;
    uint32_t overflow; /* frames refused because the outbox was full (a sizing bug) */
} rig_can_outbox;

#endif
