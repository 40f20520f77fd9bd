/* The behaviour of bxCAN that stm32f4_bxcan.c relies on, from RM0090 (Rev 11) section 32.
 * Not modelled: sleep and wake-up beyond leaving sleep, time-triggered mode, the filter match
 * index (FMI) and the priority rules between overlapping filters (first match in bank order
 * here; the driver never configures overlapping filters), interrupts, bus-off recovery with
 * ABOM = 0 (the driver sets ABOM). */
#include "bxcan_model.h"

#include <string.h>

#define TSR_BOX_BITS 0xFu /* RQCP, TXOK, ALST, TERR of one mailbox */

static unsigned fifo_of(const bxcan_model *m, const volatile uint32_t *reg)
{
    return reg == &m->regs.RF0R ? 0u : 1u;
}

static void publish_rx_mailbox(bxcan_model *m, unsigned f)
{
    if (m->fifo_count[f] == 0) {
        return; /* the output mailbox's content is undefined when the FIFO is empty */
    }
    const rig_can_frame *fr = &m->fifo[f][0];
    stm32f4_can_rx_mailbox *box = &m->regs.rx[f];
    uint32_t rir = (fr->flags & RIG_CAN_FLAG_EFF)
                       ? ((fr->id << STM32F4_CAN_IR_EXID_SHIFT) | STM32F4_CAN_IR_IDE)
                       : (fr->id << STM32F4_CAN_IR_STID_SHIFT);
    if (fr->flags & RIG_CAN_FLAG_RTR) {
        rir |= STM32F4_CAN_IR_RTR;
    }
    box->RIR = rir;
    box->RDTR = fr->len;
    uint8_t d[8] = {0};
    memcpy(d, fr->data, fr->len);
    box->RDLR = (uint32_t)d[0] | ((uint32_t)d[1] << 8) | ((uint32_t)d[2] << 16) | ((uint32_t)d[3] << 24);
    box->RDHR = (uint32_t)d[4] | ((uint32_t)d[5] << 8) | ((uint32_t)d[6] << 16) | ((uint32_t)d[7] << 24);
}

/* The model's state into the status registers, as the hardware shows it. */
static void publish(bxcan_model *m)
{
    if (m->absent) {
        memset(&m->regs, 0, sizeof m->regs);
        return;
    }
    /* MSR: INAK, SLAK; SAMP and RX read recessive (32.9.2) */
    m->regs.MSR = (m->init ? STM32F4_CAN_MSR_INAK : 0u) | (m->sleep ? STM32F4_CAN_MSR_SLAK : 0u) |
                  0x0C00u;
    /* TSR: TMEx for each empty mailbox, CODE the lowest empty one (32.9.2) */
    uint32_t tsr = m->tsr_done;
    uint32_t code = 0;
    bool found = false;
    for (unsigned b = 0; b < 3; b++) {
        if (!m->tx_pending[b]) {
            tsr |= STM32F4_CAN_TSR_TME0 << b;
            if (!found) {
                code = b;
                found = true;
            }
        }
    }
    m->regs.TSR = tsr | (code << STM32F4_CAN_TSR_CODE_SHIFT);
    /* RFxR: FMP, FULL, FOVR (32.7.5) */
    for (unsigned f = 0; f < 2; f++) {
        uint32_t r = m->fifo_count[f] | (m->full[f] ? STM32F4_CAN_RFR_FULL : 0u) |
                     (m->fovr[f] ? STM32F4_CAN_RFR_FOVR : 0u);
        if (f == 0) {
            m->regs.RF0R = r;
        } else {
            m->regs.RF1R = r;
        }
        publish_rx_mailbox(m, f);
    }
    /* ESR: the counters and the flags they imply (32.7.6: warning at 96, passive above 127,
     * bus-off above 255) */
    unsigned tec = m->tec > 255u ? 255u : m->tec;
    uint32_t esr = ((uint32_t)m->rec << STM32F4_CAN_ESR_REC_SHIFT) |
                   ((uint32_t)tec << STM32F4_CAN_ESR_TEC_SHIFT) |
                   ((uint32_t)m->lec << STM32F4_CAN_ESR_LEC_SHIFT);
    if (m->tec >= 96u || m->rec >= 96u) {
        esr |= STM32F4_CAN_ESR_EWGF;
    }
    if (m->tec > 127u || m->rec > 127u) {
        esr |= STM32F4_CAN_ESR_EPVF;
    }
    if (m->bus_off) {
        esr |= STM32F4_CAN_ESR_BOFF;
    }
    m->regs.ESR = esr;
}

void bxcan_model_reset(bxcan_model *m)
{
    memset(m, 0, sizeof *m);
    m->filter_block = &m->regs;
    m->first_bank = 0;
    m->bank_count = 14;
    m->regs.MCR = 0x00010002u; /* DBF, SLEEP */
    m->regs.BTR = 0x01230000u;
    m->regs.FMR = 0x2A1C0E01u; /* FINIT, CAN2SB = 14 */
    m->sleep = true;
    publish(m);
}

static void take_mailbox(bxcan_model *m, unsigned b)
{
    const stm32f4_can_tx_mailbox *box = &m->regs.tx[b];
    rig_can_frame *f = &m->tx_frame[b];
    memset(f, 0, sizeof *f);
    uint32_t tir = box->TIR;
    if (tir & STM32F4_CAN_IR_IDE) {
        f->flags |= RIG_CAN_FLAG_EFF;
        f->id = tir >> STM32F4_CAN_IR_EXID_SHIFT;
    } else {
        f->id = tir >> STM32F4_CAN_IR_STID_SHIFT;
    }
    if (tir & STM32F4_CAN_IR_RTR) {
        f->flags |= RIG_CAN_FLAG_RTR;
    }
    uint32_t dlc = box->TDTR & STM32F4_CAN_DTR_DLC_MASK;
    f->len = (uint8_t)(dlc > 8u ? 8u : dlc);
    uint8_t d[8];
    for (unsigned i = 0; i < 4; i++) {
        d[i] = (uint8_t)(box->TDLR >> (8u * i));
        d[4 + i] = (uint8_t)(box->TDHR >> (8u * i));
    }
    memcpy(f->data, d, f->len);
}

void bxcan_model_on_write(void *user, volatile uint32_t *reg)
{
    bxcan_model *m = user;
    if (m->absent) {
        *reg = 0; /* the stub ignores writes */
        return;
    }
    if (reg == &m->regs.TSR) {
        /* 32.9.2: writing 1 to RQCPx clears RQCPx, TXOKx, ALSTx, TERRx; ABRQx aborts a
         * pending request, which then completes without TXOK. */
        uint32_t w = *reg;
        for (unsigned b = 0; b < 3; b++) {
            uint32_t shift = STM32F4_CAN_TSR_MAILBOX_SHIFT(b);
            if (w & (STM32F4_CAN_TSR_RQCP0 << shift)) {
                m->tsr_done &= ~(TSR_BOX_BITS << shift);
            }
            if ((w & (STM32F4_CAN_TSR_ABRQ0 << shift)) && m->tx_pending[b]) {
                m->tx_pending[b] = false;
                m->regs.tx[b].TIR &= ~STM32F4_CAN_TIR_TXRQ;
                m->tsr_done = (m->tsr_done & ~(TSR_BOX_BITS << shift)) |
                              (STM32F4_CAN_TSR_RQCP0 << shift);
            }
        }
    } else if (reg == &m->regs.RF0R || reg == &m->regs.RF1R) {
        /* 32.7.5: RFOM releases the output mailbox (the next frame moves up, FMP counts
         * down); FULL and FOVR are cleared by writing 1. */
        unsigned f = fifo_of(m, reg);
        uint32_t w = *reg;
        if ((w & STM32F4_CAN_RFR_RFOM) && m->fifo_count[f] > 0) {
            memmove(&m->fifo[f][0], &m->fifo[f][1], 2 * sizeof m->fifo[f][0]);
            m->fifo_count[f]--;
        }
        if (w & STM32F4_CAN_RFR_FULL) {
            m->full[f] = false;
        }
        if (w & STM32F4_CAN_RFR_FOVR) {
            m->fovr[f] = false;
        }
    } else if (reg == &m->regs.ESR) {
        m->lec = (*reg & STM32F4_CAN_ESR_LEC_MASK) >> STM32F4_CAN_ESR_LEC_SHIFT; /* LEC is rw */
    } else {
        for (unsigned b = 0; b < 3; b++) {
            /* 32.7.1: TXRQ makes the mailbox pending; its TME clears at once. A pending
             * mailbox is write-protected. */
            if (reg == &m->regs.tx[b].TIR && (*reg & STM32F4_CAN_TIR_TXRQ) && !m->tx_pending[b]) {
                take_mailbox(m, b);
                m->tx_pending[b] = true;
                m->tx_order[b] = m->tx_sequence++;
            }
        }
        /* MCR is plain read/write: its requests take effect at the next step. */
    }
    publish(m);
}

void bxcan_model_on_wait(void *user)
{
    bxcan_model_step(user);
}

static int next_mailbox(const bxcan_model *m)
{
    bool by_order = (m->regs.MCR & STM32F4_CAN_MCR_TXFP) != 0;
    int best = -1;
    for (unsigned b = 0; b < 3; b++) {
        if (!m->tx_pending[b]) {
            continue;
        }
        if (best < 0) {
            best = (int)b;
            continue;
        }
        /* 32.7.1, transmit priority: by request order with TXFP, else by identifier */
        bool earlier = by_order ? m->tx_order[b] < m->tx_order[best]
                                : m->tx_frame[b].id < m->tx_frame[best].id;
        if (earlier) {
            best = (int)b;
        }
    }
    return best;
}

static void check_bus_off(bxcan_model *m)
{
    if (m->tec > 255u && !m->bus_off) {
        m->bus_off = true;
        m->bus_off_steps = 0;
    }
}

static void transmit_one(bxcan_model *m)
{
    int b = next_mailbox(m);
    if (b < 0) {
        return;
    }
    uint32_t shift = STM32F4_CAN_TSR_MAILBOX_SHIFT((unsigned)b);
    m->tx_attempts++;
    if (m->no_ack) {
        /* 32.7.6 and ISO 11898-1 fault confinement: an ACK error adds 8 to TEC, except for an
         * error-passive transmitter, so a lone node stops at passive and never goes bus-off.
         * NART = 0: the mailbox stays pending and is tried again. */
        m->lec = STM32F4_CAN_LEC_ACK;
        if (m->tec <= 127u) {
            m->tec += 8u;
        }
        m->tsr_done |= STM32F4_CAN_TSR_TERR0 << shift;
        check_bus_off(m);
        return;
    }
    m->tx_pending[b] = false;
    m->regs.tx[b].TIR &= ~STM32F4_CAN_TIR_TXRQ;
    m->tsr_done = (m->tsr_done & ~(TSR_BOX_BITS << shift)) |
                  ((STM32F4_CAN_TSR_RQCP0 | STM32F4_CAN_TSR_TXOK0) << shift);
    m->lec = STM32F4_CAN_LEC_NONE; /* cleared by a transfer without error */
    if (m->tec > 0) {
        m->tec--;
    }
    if (m->sent_count < BXCAN_MODEL_LOG) {
        m->sent[m->sent_count] = m->tx_frame[b];
    }
    m->sent_count++;
    if (m->on_transmit) {
        m->on_transmit(m->user, &m->tx_frame[b]);
    }
}

void bxcan_model_step(bxcan_model *m)
{
    m->steps++;
    if (m->absent) {
        publish(m);
        return;
    }
    uint32_t mcr = m->regs.MCR;
    /* 32.4.1-32.4.3: INRQ enters initialization (acknowledged by INAK); clearing it leaves once
     * 11 recessive bits were seen; SLEEP cleared leaves sleep. */
    if (!(mcr & STM32F4_CAN_MCR_SLEEP)) {
        m->sleep = false;
    }
    if (mcr & STM32F4_CAN_MCR_INRQ) {
        m->init = true;
    } else if (m->init && !m->bus_dominant) {
        m->init = false;
    } else if ((mcr & STM32F4_CAN_MCR_SLEEP) && !m->init) {
        m->sleep = true;
    }
    bool on_bus = !m->init && !m->sleep;
    if (on_bus && m->bus_off) {
        /* 32.7.6: with ABOM, recovery after 128 occurrences of 11 recessive bits; a step
         * stands for one occurrence here */
        if ((mcr & STM32F4_CAN_MCR_ABOM) && !m->bus_dominant && ++m->bus_off_steps >= 128u) {
            m->bus_off = false;
            m->tec = 0;
            m->rec = 0;
        }
    } else if (on_bus) {
        transmit_one(m);
    }
    publish(m);
}

void bxcan_model_transmit_error(bxcan_model *m, unsigned lec)
{
    m->lec = lec;
    m->tec += 8u;
    check_bus_off(m);
    publish(m);
}

/* ---- acceptance filtering, 32.7.4 ----------------------------------------------------- */

static uint32_t key32(const rig_can_frame *f)
{
    uint32_t k = (f->flags & RIG_CAN_FLAG_EFF)
                     ? ((f->id << STM32F4_CAN_IR_EXID_SHIFT) | STM32F4_CAN_IR_IDE)
                     : (f->id << STM32F4_CAN_IR_STID_SHIFT);
    return k | ((f->flags & RIG_CAN_FLAG_RTR) ? STM32F4_CAN_IR_RTR : 0u);
}

static uint32_t key16(const rig_can_frame *f)
{
    /* STID[10:0], RTR, IDE, EXID[17:15] */
    bool ext = (f->flags & RIG_CAN_FLAG_EFF) != 0;
    uint32_t stid = ext ? (f->id >> 18) & 0x7FFu : f->id & 0x7FFu;
    uint32_t exid_top = ext ? (f->id >> 15) & 0x7u : 0u;
    return (stid << 5) | ((f->flags & RIG_CAN_FLAG_RTR) ? STM32F4_CAN_F16_RTR : 0u) |
           (ext ? STM32F4_CAN_F16_IDE : 0u) | exid_top;
}

static bool bank_matches(const stm32f4_can_regs *fb, unsigned b, const rig_can_frame *f)
{
    uint32_t bit = 1u << b;
    bool list = (fb->FM1R & bit) != 0;
    bool scale32 = (fb->FS1R & bit) != 0;
    uint32_t r1 = fb->bank[b].FR1, r2 = fb->bank[b].FR2;
    if (scale32) {
        uint32_t k = key32(f);
        return list ? (k == r1 || k == r2) : ((k ^ r1) & r2 & ~1u) == 0;
    }
    uint32_t k = key16(f);
    if (list) {
        return k == (r1 & 0xFFFFu) || k == (r1 >> 16) || k == (r2 & 0xFFFFu) || k == (r2 >> 16);
    }
    return ((k ^ r1) & (r1 >> 16) & 0xFFFFu) == 0 || ((k ^ r2) & (r2 >> 16) & 0xFFFFu) == 0;
}

int bxcan_model_deliver(bxcan_model *m, const rig_can_frame *frame)
{
    const stm32f4_can_regs *fb = m->filter_block;
    if (m->absent || m->init || m->sleep || m->bus_off || (fb->FMR & STM32F4_CAN_FMR_FINIT)) {
        return -1; /* not on the bus, or filters in initialization: reception is off */
    }
    for (unsigned b = m->first_bank; b < m->first_bank + m->bank_count; b++) {
        if (!(fb->FA1R & (1u << b)) || !bank_matches(fb, b, frame)) {
            continue;
        }
        unsigned f = (fb->FFA1R & (1u << b)) ? 1u : 0u;
        if (m->fifo_count[f] < 3u) {
            m->fifo[f][m->fifo_count[f]++] = *frame;
            m->full[f] = m->fifo_count[f] == 3u;
        } else {
            /* 32.7.5 overrun: RFLM = 0 overwrites the last frame, RFLM = 1 drops the new one */
            m->fovr[f] = true;
            if (!(m->regs.MCR & STM32F4_CAN_MCR_RFLM)) {
                m->fifo[f][2] = *frame;
            }
        }
        m->lec = STM32F4_CAN_LEC_NONE;
        if (m->rec > 0) {
            m->rec--;
        }
        publish(m);
        return (int)f;
    }
    return -1;
}
