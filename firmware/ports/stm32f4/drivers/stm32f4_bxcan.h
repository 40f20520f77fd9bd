#ifndef STM32F4_BXCAN_H
#define STM32F4_BXCAN_H

/* One bxCAN controller of the F405 (RM0090 section 32), register level, for the CANopen
 * master: classic frames in and out as rig_can_frame, the controller's error state as error
 * frames carrying RIG_CAN_ERR_* bits, as the SocketCAN layer reports them on Linux.
 *
 * Set-up (stm32f4_bxcan_open):
 *   - leaves sleep and requests initialization (MCR.INRQ), waiting for MSR.INAK (32.4.1);
 *   - MCR: TXFP = 1, frames go out in the order they were queued, not by identifier, so a
 *     tick's RPDOs leave before its SYNC (0x080, the lowest identifier, would overtake them);
 *     ABOM = 1, the controller leaves bus-off by itself after 128 x 11 recessive bits
 *     (32.7.6), as `restart-ms` does on Linux: the master latches the bus-off fault until the
 *     runtime's reset, so recovery never resumes motion by itself, and no software path is
 *     needed to come back; NART = 0, lost arbitration and errors retransmit; RFLM = 0, a full
 *     FIFO keeps the newest frame;
 *   - BTR from a timing (32.7.7); filter banks in 16-bit list mode for exact identifiers and
 *     16-bit mask mode for the rest (32.7.4), each to FIFO0 or FIFO1;
 *   - leaves initialization, waiting for INAK to clear (the controller has seen 11 recessive
 *     bits: it is on the bus).
 * Every wait is bounded by a number of polls. Where the controller is absent (QEMU's stub
 * reads 0, an unclocked peripheral reads 0) INAK never comes and open returns -ENODEV.
 *
 * Queues: the controller has three transmit mailboxes and two receive FIFOs of three frames
 * (32.7.1, 32.7.5). One tick of a three-axis master sends four frames (three RPDOs and the
 * SYNC) and gets three TPDOs back, faster than the bus carries them, so frames wait in two
 * software rings, STM32F4_BXCAN_TX_RING and STM32F4_BXCAN_RX_RING deep, and
 * stm32f4_bxcan_service moves them: finished mailboxes collected (RQCPx), queued frames into
 * empty mailboxes, received frames out of the FIFOs (RFOM). With by_interrupt the image calls
 * service from the controller's interrupts (CAN1_TX = IRQ 19, CAN1_RX0 = 20, CAN1_RX1 = 21;
 * open enables TMEIE, FMPIE0, FMPIE1) at the same priority as the interrupt that runs the
 * tick, which calls send and receive: then neither preempts the other, and the rings need no
 * lock. Without interrupts (tests, or at most two axes) send and receive call service
 * themselves; frames then move only when they are called.
 *
 * Every function returns 0 (or a count) or a negative errno, as rig_socketcan does. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_can_frame.h"
#include "stm32f4_regs.h"

#ifndef STM32F4_BXCAN_RX_RING
#define STM32F4_BXCAN_RX_RING 32u
#endif
#ifndef STM32F4_BXCAN_TX_RING
#define STM32F4_BXCAN_TX_RING 32u
#endif
#define STM32F4_BXCAN_MAX_FILTERS 64u
#define STM32F4_BXCAN_DEFAULT_POLLS 100000u

/* Bit timing in time quanta: tq = prescaler / f_APB1; a bit is 1 + bs1 + bs2 tq and is
 * sampled after 1 + bs1 (32.7.7). */
typedef struct stm32f4_bxcan_timing {
    uint16_t prescaler; /* 1..1024 */
    uint8_t bs1;        /* 1..16 tq */
    uint8_t bs2;        /* 1..8 tq */
    uint8_t sjw;        /* 1..4 tq, <= bs2 */
} stm32f4_bxcan_timing;

/* 1 Mbit/s from APB1 = 42 MHz: 3 / 42 MHz = 71.4 ns per tq, 14 tq per bit, sampled at
 * 12/14 = 85.7 %: the closest to CiA's recommended 87.5 % that 42 MHz allows (14 or 7 tq per
 * bit; 87.5 % needs a multiple of 8). */
#define STM32F4_BXCAN_1MBIT_APB1_42MHZ ((stm32f4_bxcan_timing){3u, 11u, 2u, 1u})

typedef struct stm32f4_bxcan_filter {
    uint16_t id;   /* 11-bit identifier */
    uint16_t mask; /* identifier bits that must match: 0x7FF is exactly id (list mode) */
    uint8_t fifo;  /* 0 or 1 */
} stm32f4_bxcan_filter;

typedef struct stm32f4_bxcan_config {
    stm32f4_can_regs *can;     /* the controller: CAN1 or CAN2 */
    stm32f4_can_regs *filters; /* CAN1's block, which holds the filter banks of both */
    uint8_t first_bank;        /* CAN1: 0, CAN2: 14 (the reset split, FMR.CAN2SB = 14, kept) */
    uint8_t bank_count;        /* 14 each */
    stm32f4_bxcan_timing timing;
    bool by_interrupt;         /* the port calls stm32f4_bxcan_service from the interrupts */
    uint32_t wait_polls;       /* bound on each wait for the controller; 0: the default */
    /* Called at every poll of a bounded wait (the image: feed the watchdog, or NULL). A host
     * test steps its register model here. */
    void (*on_wait)(void *user);
    /* Called after every register write the controller acts on (MCR, TSR, RFxR, TIxR, ESR),
     * with the register written. NULL on the device; a register model needs it to see
     * write-1-to-clear and request bits as the hardware does. */
    void (*on_write)(void *user, volatile uint32_t *reg);
    void *user;
} stm32f4_bxcan_config;

typedef struct stm32f4_bxcan_stats {
    uint32_t tx_frames;      /* completed with TXOK */
    uint32_t tx_failed;      /* completed without TXOK (aborted) */
    uint32_t tx_busy;        /* sends refused: the transmit ring was full */
    uint32_t rx_frames;
    uint32_t rx_overruns;    /* FOVR seen: the hardware lost a frame */
    uint32_t ring_overflows; /* received frames dropped because the receive ring was full */
    uint32_t bus_off;        /* times BOFF was seen set */
    uint32_t error_frames;   /* error reports handed out */
} stm32f4_bxcan_stats;

/* ESR as numbers. */
typedef struct stm32f4_bxcan_error_state {
    uint8_t tec, rec;  /* transmit and receive error counters */
    uint8_t lec;       /* last error code, STM32F4_CAN_LEC_* */
    bool warning;      /* EWGF */
    bool passive;      /* EPVF */
    bool bus_off;      /* BOFF */
} stm32f4_bxcan_error_state;

typedef struct stm32f4_bxcan {
    stm32f4_bxcan_config config;
    rig_can_frame rx_ring[STM32F4_BXCAN_RX_RING];
    uint32_t rx_head, rx_tail; /* free-running: head - tail frames held */
    rig_can_frame tx_ring[STM32F4_BXCAN_TX_RING];
    uint32_t tx_head, tx_tail;
    uint32_t reported_esr;       /* EWGF | EPVF | BOFF as last reported */
    uint32_t reported_overruns;  /* rx_overruns + ring_overflows as last reported */
    stm32f4_bxcan_stats stats;
    bool open;
} stm32f4_bxcan;

/* BTR for a timing (SJW, TS2, TS1, BRP; no loop-back, not silent), or 0 when a field is out of
 * range. The bit rate is f_APB1 / (prescaler (1 + bs1 + bs2)). */
uint32_t stm32f4_bxcan_btr(stm32f4_bxcan_timing timing);

/* Sets the controller up (see above) with these receive filters (none: every frame, to
 * FIFO0). Returns 0; -EINVAL for a bad configuration or filter; -ENOSPC when the filters need
 * more banks than bank_count; -ENODEV when the controller never acknowledges initialization
 * (absent, unclocked, or emulated by a stub); -ETIMEDOUT when it never gets onto the bus (no
 * 11 recessive bits: a missing transceiver, a shorted bus). On an error the controller is left
 * in (or asked back to) initialization mode, off the bus. */
int stm32f4_bxcan_open(stm32f4_bxcan *dev, const stm32f4_bxcan_config *config,
                       const stm32f4_bxcan_filter *filters, unsigned filter_count);

/* Queues one frame behind those queued before it and fills what mailboxes are empty. 0;
 * -ENOBUFS when the transmit ring is full (counted in tx_busy; the caller retries next tick);
 * -EINVAL for a length above 8 or an error frame; -ENETDOWN if not open. */
int stm32f4_bxcan_send(stm32f4_bxcan *dev, const rig_can_frame *frame);

/* Collects finished transmissions into the stats, moves queued frames into empty mailboxes
 * and received frames into the receive ring, and counts overruns. The interrupt handlers'
 * body. */
void stm32f4_bxcan_service(stm32f4_bxcan *dev);

/* One frame: an error report first if the error state changed (RIG_CAN_FLAG_ERR with
 * RIG_CAN_ERR_* bits: BOFF set -> BUS_OFF, BOFF cleared -> RESTARTED, EPVF -> PASSIVE,
 * EWGF -> WARNING, LEC = ACK -> NO_ACK, other LECs and lost frames -> OTHER), else the oldest
 * received frame. Returns 1 with *frame filled, 0 if nothing, -ENETDOWN if not open. */
int stm32f4_bxcan_receive(stm32f4_bxcan *dev, rig_can_frame *frame);

stm32f4_bxcan_error_state stm32f4_bxcan_errors(const stm32f4_bxcan *dev);

/* Transmission for a fatal path (RM0090 32.7.1, "Transmission handling"), which cannot trust
 * the rings (a fault may have struck inside stm32f4_bxcan_service) nor take an interrupt: the
 * mailboxes written directly, every wait bounded by *polls, one budget the calls share (each
 * read of TSR that finds a wait unfinished takes one; none left ends it). The rings are left
 * as they are: close empties them.
 *   abort_pending: ABRQx on the three mailboxes; a pending request is dropped, one already on
 *                  the bus ends in success or abort ("Transmit abort"), either way empty.
 *   send_direct:   waits for an empty mailbox (TMEx), then writes TIxR, TDTxR, TDLxR, TDHxR
 *                  and sets TXRQ; with TXFP (open sets it) frames leave in the order sent.
 *                  0; -ETIMEDOUT when no mailbox emptied within the budget (a bus that never
 *                  acknowledges, bus-off, an absent controller); -EINVAL; -ENETDOWN if not
 *                  open.
 *   wait_sent:     waits until the three mailboxes are empty: every request completed (with
 *                  TXOK, or aborted). False when the budget ran out. */
void stm32f4_bxcan_abort_pending(const stm32f4_bxcan *dev);
int stm32f4_bxcan_send_direct(const stm32f4_bxcan *dev, const rig_can_frame *frame,
                              uint32_t *polls);
bool stm32f4_bxcan_wait_sent(const stm32f4_bxcan *dev, uint32_t *polls);

/* Aborts pending transmissions, empties the rings and returns the controller to
 * initialization mode (off the bus), bounded like open. */
void stm32f4_bxcan_close(stm32f4_bxcan *dev);

#endif
