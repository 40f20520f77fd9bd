#ifndef BXCAN_MODEL_H
#define BXCAN_MODEL_H

/* A register model of one bxCAN controller (RM0090 section 32) for host tests: QEMU's
 * netduinoplus2 maps bxCAN to a stub that reads 0 and ignores writes, so the driver is tested
 * against this instead. It implements exactly the behaviour the driver relies on, each with
 * the section it follows (bxcan_model.c). The driver sees `regs`; the model reacts to its
 * writes through bxcan_model_on_write (the driver's on_write hook) and lets time pass in
 * bxcan_model_step (the on_wait hook, and the test between calls): one step is one frame time
 * on the bus. A second controller (CAN2) points `filter_block` at CAN1's model. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_can_frame.h"
#include "stm32f4_regs.h"

#define BXCAN_MODEL_LOG 256u

typedef struct bxcan_model {
    stm32f4_can_regs regs;              /* what the driver reads and writes */
    const stm32f4_can_regs *filter_block; /* whose banks filter this controller's frames */
    unsigned first_bank, bank_count;    /* this controller's banks */

    /* The controller's own state, published into regs. */
    bool init;                 /* in initialization mode (INAK) */
    bool sleep;                /* in sleep mode (SLAK) */
    unsigned tec, rec;
    bool bus_off;
    unsigned bus_off_steps;    /* steps spent bus-off (recovery after 128) */
    unsigned lec;
    bool tx_pending[3];
    rig_can_frame tx_frame[3]; /* what each pending mailbox holds, taken at TXRQ */
    uint32_t tx_order[3];      /* request sequence, for TXFP = 1 */
    uint32_t tx_sequence;
    uint32_t tsr_done;         /* RQCP/TXOK/ALST/TERR bits of the three mailboxes */
    rig_can_frame fifo[2][3];
    unsigned fifo_count[2];
    bool fovr[2], full[2];

    /* The environment, set by the test. */
    bool absent;               /* a stub, as in QEMU: every register reads 0, INAK never sets */
    bool bus_dominant;         /* never 11 recessive bits: cannot leave initialization */
    bool no_ack;               /* nobody else on the bus: every transmission misses its ACK */
    /* Called with every frame the controller put on the bus (after its ACK). */
    void (*on_transmit)(void *user, const rig_can_frame *frame);
    void *user;

    /* What happened, for the assertions. */
    rig_can_frame sent[BXCAN_MODEL_LOG]; /* the first BXCAN_MODEL_LOG frames sent */
    unsigned sent_count;                  /* all frames sent */
    unsigned steps;
    unsigned tx_attempts;
} bxcan_model;

/* The reset state (32.9.2: MCR 0x00010002, MSR 0x00000C02, TSR 0x1C000000, ESR 0,
 * BTR 0x01230000, FMR 0x2A1C0E01): asleep, CAN1's filter banks, 0..13. */
void bxcan_model_reset(bxcan_model *m);

/* The driver's on_write hook (user = the model). */
void bxcan_model_on_write(void *user, volatile uint32_t *reg);

/* The driver's on_wait hook: one step. */
void bxcan_model_on_wait(void *user);

/* Time passes: one frame time. Mode requests are acknowledged, one pending mailbox is sent. */
void bxcan_model_step(bxcan_model *m);

/* A frame from another node arrives. Returns the FIFO it went to, or -1 if the controller
 * did not take it (not on the bus, or no filter matched). */
int bxcan_model_deliver(bxcan_model *m, const rig_can_frame *frame);

/* One of our transmissions failed with error code lec (e.g. a bit error from a disturbed
 * bus, 32.7.6): TEC += 8, with EWGF, EPVF and BOFF following the counters. */
void bxcan_model_transmit_error(bxcan_model *m, unsigned lec);

#endif
