#include "stm32f4_bxcan.h"

#include <errno.h>
#include <string.h>

/* Free-running ring indices wrap at 2^32, which a power-of-two capacity divides. */
_Static_assert((STM32F4_BXCAN_RX_RING & (STM32F4_BXCAN_RX_RING - 1u)) == 0, "RX ring: 2^n");
_Static_assert((STM32F4_BXCAN_TX_RING & (STM32F4_BXCAN_TX_RING - 1u)) == 0, "TX ring: 2^n");

static void write_reg(const stm32f4_bxcan *dev, volatile uint32_t *reg, uint32_t value)
{
    *reg = value;
    if (dev->config.on_write) {
        dev->config.on_write(dev->config.user, reg);
    }
}

/* Polls until (*reg & mask) == want, or with `any` until any bit of mask is set; each poll
 * that finds it unfinished takes one of *polls, and none left ends the wait (false). */
static bool wait_bits(const stm32f4_bxcan *dev, const volatile uint32_t *reg, uint32_t mask,
                      uint32_t want, bool any, uint32_t *polls)
{
    for (;;) {
        uint32_t v = *reg & mask;
        if (v == want || (any && v != 0u)) {
            return true;
        }
        if (*polls == 0u) {
            return false;
        }
        (*polls)--;
        if (dev->config.on_wait) {
            dev->config.on_wait(dev->config.user);
        }
    }
}

/* Polls until (MSR & mask) == want, at most wait_polls times. */
static bool wait_msr(const stm32f4_bxcan *dev, uint32_t mask, uint32_t want)
{
    uint32_t polls = dev->config.wait_polls;
    return wait_bits(dev, &dev->config.can->MSR, mask, want, false, &polls);
}

uint32_t stm32f4_bxcan_btr(stm32f4_bxcan_timing t)
{
    if (t.prescaler < 1u || t.prescaler > 1024u || t.bs1 < 1u || t.bs1 > 16u || t.bs2 < 1u ||
        t.bs2 > 8u || t.sjw < 1u || t.sjw > 4u || t.sjw > t.bs2) {
        return 0;
    }
    return ((uint32_t)(t.sjw - 1u) << STM32F4_CAN_BTR_SJW_SHIFT) |
           ((uint32_t)(t.bs2 - 1u) << STM32F4_CAN_BTR_TS2_SHIFT) |
           ((uint32_t)(t.bs1 - 1u) << STM32F4_CAN_BTR_TS1_SHIFT) |
           ((uint32_t)(t.prescaler - 1u) << STM32F4_CAN_BTR_BRP_SHIFT);
}

/* ---- filters (RM0090 32.7.4) ------------------------------------------------------------ */

static uint32_t entry16(uint16_t id)
{
    /* RTR = 0, IDE = 0: data frames with a standard identifier only */
    return ((uint32_t)id & 0x7FFu) << STM32F4_CAN_F16_STID_SHIFT;
}

static uint32_t mask16(uint16_t mask)
{
    /* RTR and IDE must match (0) too; EXID[17:15] do not exist for standard frames */
    return entry16(mask) | STM32F4_CAN_F16_RTR | STM32F4_CAN_F16_IDE;
}

typedef struct bank_plan {
    uint32_t fr1, fr2;
    bool list;
    bool scale32;
    uint8_t fifo;
} bank_plan;

static bool is_exact(const stm32f4_bxcan_filter *f)
{
    return (f->mask & 0x7FFu) == 0x7FFu;
}

/* Appends a bank of n entries (of 4 in a list bank, 2 in a mask bank; the rest repeat the
 * first, which matches nothing new). False when the controller has no bank left. */
static bool add_bank(bank_plan *plan, unsigned *used, unsigned room, uint32_t *slot, unsigned n,
                     bool list, uint8_t fifo)
{
    if (*used == room) {
        return false;
    }
    for (unsigned k = n; k < (list ? 4u : 2u); k++) {
        slot[k] = slot[0];
    }
    bank_plan *b = &plan[(*used)++];
    b->list = list;
    b->scale32 = false;
    b->fifo = fifo;
    /* list: two identifiers per register; mask: one identifier/mask pair per register */
    b->fr1 = list ? (slot[0] | (slot[1] << 16)) : slot[0];
    b->fr2 = list ? (slot[2] | (slot[3] << 16)) : slot[1];
    return true;
}

/* Packs the filters of one FIFO: exact ones four to a 16-bit list bank, masked ones two to a
 * 16-bit mask bank. Returns the banks used, or -1 when they do not fit in room. */
static int plan_fifo(const stm32f4_bxcan_filter *filters, unsigned count, uint8_t fifo,
                     bank_plan *plan, unsigned room)
{
    unsigned used = 0;
    for (unsigned pass = 0; pass < 2; pass++) {
        bool list = pass == 0;
        unsigned per_bank = list ? 4u : 2u;
        uint32_t slot[4];
        unsigned n = 0;
        for (unsigned i = 0; i < count; i++) {
            const stm32f4_bxcan_filter *f = &filters[i];
            if (f->fifo != fifo || is_exact(f) != list) {
                continue;
            }
            slot[n++] = list ? entry16(f->id)
                             : (entry16(f->id & f->mask) | (mask16(f->mask) << 16));
            if (n == per_bank) {
                if (!add_bank(plan, &used, room, slot, n, list, fifo)) {
                    return -1;
                }
                n = 0;
            }
        }
        if (n > 0 && !add_bank(plan, &used, room, slot, n, list, fifo)) {
            return -1;
        }
    }
    return (int)used;
}

static int plan_filters(const stm32f4_bxcan_config *c, const stm32f4_bxcan_filter *filters,
                        unsigned count, bank_plan *plan)
{
    if (count == 0) {
        /* one 32-bit mask bank with a zero mask: every frame to FIFO0 */
        plan[0] = (bank_plan){.fr1 = 0, .fr2 = 0, .list = false, .scale32 = true, .fifo = 0};
        return 1;
    }
    if (count > STM32F4_BXCAN_MAX_FILTERS) {
        return -EINVAL;
    }
    for (unsigned i = 0; i < count; i++) {
        if (filters[i].id > 0x7FFu || filters[i].fifo > 1u) {
            return -EINVAL;
        }
    }
    int used0 = plan_fifo(filters, count, 0, plan, c->bank_count);
    if (used0 < 0) {
        return -ENOSPC;
    }
    int used1 = plan_fifo(filters, count, 1, plan + used0, c->bank_count - (unsigned)used0);
    if (used1 < 0) {
        return -ENOSPC;
    }
    return used0 + used1;
}

/* Writes the planned banks with the filters in initialization mode (FMR.FINIT); banks of this
 * controller that are not planned are deactivated. Bank registers change only while FINIT is
 * set or the bank is inactive. */
static void write_filters(const stm32f4_bxcan *dev, const bank_plan *plan, unsigned used)
{
    stm32f4_can_regs *f = dev->config.filters;
    uint32_t mine = 0;
    for (unsigned b = 0; b < dev->config.bank_count; b++) {
        mine |= 1u << (dev->config.first_bank + b);
    }
    f->FMR |= STM32F4_CAN_FMR_FINIT;
    f->FA1R &= ~mine;
    uint32_t list = 0, scale32 = 0, fifo1 = 0, active = 0;
    for (unsigned i = 0; i < used; i++) {
        unsigned b = dev->config.first_bank + i;
        f->bank[b].FR1 = plan[i].fr1;
        f->bank[b].FR2 = plan[i].fr2;
        list |= plan[i].list ? 1u << b : 0u;
        scale32 |= plan[i].scale32 ? 1u << b : 0u;
        fifo1 |= plan[i].fifo ? 1u << b : 0u;
        active |= 1u << b;
    }
    f->FM1R = (f->FM1R & ~mine) | list;
    f->FS1R = (f->FS1R & ~mine) | scale32;
    f->FFA1R = (f->FFA1R & ~mine) | fifo1;
    f->FA1R |= active;
    f->FMR &= ~STM32F4_CAN_FMR_FINIT;
}

/* ---- set-up (RM0090 32.4) --------------------------------------------------------------- */

static bool enter_init(const stm32f4_bxcan *dev)
{
    stm32f4_can_regs *can = dev->config.can;
    write_reg(dev, &can->MCR, (can->MCR & ~STM32F4_CAN_MCR_SLEEP) | STM32F4_CAN_MCR_INRQ);
    return wait_msr(dev, STM32F4_CAN_MSR_INAK | STM32F4_CAN_MSR_SLAK, STM32F4_CAN_MSR_INAK);
}

int stm32f4_bxcan_open(stm32f4_bxcan *dev, const stm32f4_bxcan_config *config,
                       const stm32f4_bxcan_filter *filters, unsigned filter_count)
{
    memset(dev, 0, sizeof *dev);
    uint32_t btr = stm32f4_bxcan_btr(config->timing);
    if (config->can == NULL || config->filters == NULL || btr == 0 || config->bank_count == 0 ||
        config->first_bank + config->bank_count > STM32F4_CAN_FILTER_BANKS ||
        (filter_count > 0 && filters == NULL)) {
        return -EINVAL;
    }
    dev->config = *config;
    if (dev->config.wait_polls == 0) {
        dev->config.wait_polls = STM32F4_BXCAN_DEFAULT_POLLS;
    }
    bank_plan plan[STM32F4_CAN_FILTER_BANKS];
    int used = plan_filters(&dev->config, filters, filter_count, plan);
    if (used < 0) {
        return used;
    }
    if (!enter_init(dev)) {
        return -ENODEV;
    }
    stm32f4_can_regs *can = dev->config.can;
    write_reg(dev, &can->MCR, STM32F4_CAN_MCR_DBF | STM32F4_CAN_MCR_ABOM | STM32F4_CAN_MCR_TXFP |
                                  STM32F4_CAN_MCR_INRQ);
    can->BTR = btr;
    can->IER = config->by_interrupt
                   ? (STM32F4_CAN_IER_TMEIE | STM32F4_CAN_IER_FMPIE0 | STM32F4_CAN_IER_FMPIE1)
                   : 0u;
    write_filters(dev, plan, (unsigned)used);
    write_reg(dev, &can->MCR, can->MCR & ~STM32F4_CAN_MCR_INRQ);
    if (!wait_msr(dev, STM32F4_CAN_MSR_INAK, 0)) {
        (void)enter_init(dev);
        return -ETIMEDOUT;
    }
    write_reg(dev, &can->ESR, (uint32_t)STM32F4_CAN_LEC_SOFTWARE << STM32F4_CAN_ESR_LEC_SHIFT);
    dev->open = true;
    return 0;
}

void stm32f4_bxcan_abort_pending(const stm32f4_bxcan *dev)
{
    write_reg(dev, &dev->config.can->TSR,
              (STM32F4_CAN_TSR_ABRQ0 << STM32F4_CAN_TSR_MAILBOX_SHIFT(0)) |
                  (STM32F4_CAN_TSR_ABRQ0 << STM32F4_CAN_TSR_MAILBOX_SHIFT(1)) |
                  (STM32F4_CAN_TSR_ABRQ0 << STM32F4_CAN_TSR_MAILBOX_SHIFT(2)));
}

void stm32f4_bxcan_close(stm32f4_bxcan *dev)
{
    if (dev->config.can == NULL) {
        return;
    }
    stm32f4_can_regs *can = dev->config.can;
    stm32f4_bxcan_abort_pending(dev);
    can->IER = 0;
    (void)enter_init(dev);
    dev->tx_tail = dev->tx_head;
    dev->rx_tail = dev->rx_head;
    dev->open = false;
}

/* ---- transmission (RM0090 32.7.1) ------------------------------------------------------- */

static uint32_t pack(const uint8_t *d)
{
    return (uint32_t)d[0] | ((uint32_t)d[1] << 8) | ((uint32_t)d[2] << 16) | ((uint32_t)d[3] << 24);
}

static void unpack(uint32_t w, uint8_t *d)
{
    d[0] = (uint8_t)w;
    d[1] = (uint8_t)(w >> 8);
    d[2] = (uint8_t)(w >> 16);
    d[3] = (uint8_t)(w >> 24);
}

/* Writes a frame into mailbox m and requests its transmission (32.7.1: identifier, DLC and
 * data first, then TXRQ). */
static void load_mailbox(const stm32f4_bxcan *dev, uint32_t m, const rig_can_frame *frame)
{
    stm32f4_can_tx_mailbox *box = &dev->config.can->tx[m];
    uint32_t tir = (frame->flags & RIG_CAN_FLAG_EFF)
                       ? (((frame->id & 0x1FFFFFFFu) << STM32F4_CAN_IR_EXID_SHIFT) | STM32F4_CAN_IR_IDE)
                       : ((frame->id & 0x7FFu) << STM32F4_CAN_IR_STID_SHIFT);
    if (frame->flags & RIG_CAN_FLAG_RTR) {
        tir |= STM32F4_CAN_IR_RTR;
    }
    uint8_t data[RIG_CAN_MAX_DLEN] = {0};
    memcpy(data, frame->data, frame->len);
    write_reg(dev, &box->TIR, tir);
    box->TDTR = frame->len;
    box->TDLR = pack(&data[0]);
    box->TDHR = pack(&data[4]);
    write_reg(dev, &box->TIR, tir | STM32F4_CAN_TIR_TXRQ);
}

/* Queued frames into empty mailboxes, oldest first. With TXFP the controller sends them in
 * the order requested, so the queue's order is the bus's. */
static void refill(stm32f4_bxcan *dev)
{
    while (dev->tx_tail != dev->tx_head) {
        uint32_t tsr = dev->config.can->TSR;
        if ((tsr & STM32F4_CAN_TSR_TME_ALL) == 0) {
            return;
        }
        uint32_t m = (tsr & STM32F4_CAN_TSR_CODE_MASK) >> STM32F4_CAN_TSR_CODE_SHIFT;
        if (m > 2u) {
            return; /* CODE 3 does not exist while a mailbox is empty */
        }
        load_mailbox(dev, m, &dev->tx_ring[dev->tx_tail % STM32F4_BXCAN_TX_RING]);
        dev->tx_tail++;
    }
}

int stm32f4_bxcan_send(stm32f4_bxcan *dev, const rig_can_frame *frame)
{
    if (!dev->open) {
        return -ENETDOWN;
    }
    if (frame->len > RIG_CAN_MAX_DLEN || (frame->flags & RIG_CAN_FLAG_ERR)) {
        return -EINVAL;
    }
    if (dev->tx_head - dev->tx_tail >= STM32F4_BXCAN_TX_RING) {
        dev->stats.tx_busy++;
        return -ENOBUFS;
    }
    dev->tx_ring[dev->tx_head % STM32F4_BXCAN_TX_RING] = *frame;
    dev->tx_head++;
    refill(dev);
    return 0;
}

int stm32f4_bxcan_send_direct(const stm32f4_bxcan *dev, const rig_can_frame *frame,
                              uint32_t *polls)
{
    if (!dev->open) {
        return -ENETDOWN;
    }
    if (frame->len > RIG_CAN_MAX_DLEN || (frame->flags & RIG_CAN_FLAG_ERR)) {
        return -EINVAL;
    }
    volatile uint32_t *tsr = &dev->config.can->TSR;
    if (!wait_bits(dev, tsr, STM32F4_CAN_TSR_TME_ALL, STM32F4_CAN_TSR_TME_ALL, true, polls)) {
        return -ETIMEDOUT;
    }
    /* The lowest empty mailbox, by TMEx (CODE would need a check for its value 3); with TXFP
     * the order of the requests is the bus's, whichever mailbox each is in. */
    uint32_t empty = (*tsr & STM32F4_CAN_TSR_TME_ALL) / STM32F4_CAN_TSR_TME0;
    load_mailbox(dev, (empty & 1u) ? 0u : (empty & 2u) ? 1u : 2u, frame);
    return 0;
}

bool stm32f4_bxcan_wait_sent(const stm32f4_bxcan *dev, uint32_t *polls)
{
    return wait_bits(dev, &dev->config.can->TSR, STM32F4_CAN_TSR_TME_ALL,
                     STM32F4_CAN_TSR_TME_ALL, false, polls);
}

/* Counts the mailboxes whose request completed and clears their RQCP (with TXOK, ALST,
 * TERR: write 1 to RQCP, 32.9.2). */
static void collect_transmissions(stm32f4_bxcan *dev)
{
    stm32f4_can_regs *can = dev->config.can;
    uint32_t tsr = can->TSR;
    uint32_t clear = 0;
    for (uint32_t m = 0; m < 3u; m++) {
        uint32_t shift = STM32F4_CAN_TSR_MAILBOX_SHIFT(m);
        if (tsr & (STM32F4_CAN_TSR_RQCP0 << shift)) {
            if (tsr & (STM32F4_CAN_TSR_TXOK0 << shift)) {
                dev->stats.tx_frames++;
            } else {
                dev->stats.tx_failed++;
            }
            clear |= STM32F4_CAN_TSR_RQCP0 << shift;
        }
    }
    if (clear) {
        write_reg(dev, &can->TSR, clear);
    }
}

/* ---- reception (RM0090 32.7.3, 32.7.5) -------------------------------------------------- */

static void read_mailbox(const stm32f4_can_rx_mailbox *box, rig_can_frame *f)
{
    memset(f, 0, sizeof *f);
    uint32_t rir = box->RIR;
    if (rir & STM32F4_CAN_IR_IDE) {
        f->flags |= RIG_CAN_FLAG_EFF;
        f->id = (rir >> STM32F4_CAN_IR_EXID_SHIFT) & 0x1FFFFFFFu;
    } else {
        f->id = (rir >> STM32F4_CAN_IR_STID_SHIFT) & 0x7FFu;
    }
    if (rir & STM32F4_CAN_IR_RTR) {
        f->flags |= RIG_CAN_FLAG_RTR;
    }
    uint32_t dlc = box->RDTR & STM32F4_CAN_DTR_DLC_MASK;
    f->len = (uint8_t)(dlc > RIG_CAN_MAX_DLEN ? RIG_CAN_MAX_DLEN : dlc); /* DLC 9..15: 8 bytes */
    uint8_t data[RIG_CAN_MAX_DLEN];
    unpack(box->RDLR, &data[0]);
    unpack(box->RDHR, &data[4]);
    memcpy(f->data, data, f->len);
}

static void drain_fifo(stm32f4_bxcan *dev, unsigned fifo)
{
    stm32f4_can_regs *can = dev->config.can;
    volatile uint32_t *rfr = fifo == 0 ? &can->RF0R : &can->RF1R;
    /* Each frame is released with RFOM, and FMP counts down once the hardware has done so;
     * a FIFO holds three, so at most three rounds plus what arrives meanwhile. */
    for (unsigned round = 0; round < 8u && (*rfr & STM32F4_CAN_RFR_FMP_MASK) != 0; round++) {
        if (dev->rx_head - dev->rx_tail < STM32F4_BXCAN_RX_RING) {
            read_mailbox(&can->rx[fifo], &dev->rx_ring[dev->rx_head % STM32F4_BXCAN_RX_RING]);
            dev->rx_head++;
        } else {
            dev->stats.ring_overflows++;
        }
        write_reg(dev, rfr, STM32F4_CAN_RFR_RFOM);
    }
    if (*rfr & STM32F4_CAN_RFR_FOVR) {
        dev->stats.rx_overruns++;
        write_reg(dev, rfr, STM32F4_CAN_RFR_FOVR | STM32F4_CAN_RFR_FULL);
    }
}

void stm32f4_bxcan_service(stm32f4_bxcan *dev)
{
    if (!dev->open) {
        return;
    }
    collect_transmissions(dev);
    refill(dev);
    drain_fifo(dev, 0);
    drain_fifo(dev, 1);
}

stm32f4_bxcan_error_state stm32f4_bxcan_errors(const stm32f4_bxcan *dev)
{
    uint32_t esr = dev->config.can != NULL ? dev->config.can->ESR : 0u;
    stm32f4_bxcan_error_state s = {
        .tec = (uint8_t)(esr >> STM32F4_CAN_ESR_TEC_SHIFT),
        .rec = (uint8_t)(esr >> STM32F4_CAN_ESR_REC_SHIFT),
        .lec = (uint8_t)((esr & STM32F4_CAN_ESR_LEC_MASK) >> STM32F4_CAN_ESR_LEC_SHIFT),
        .warning = (esr & STM32F4_CAN_ESR_EWGF) != 0,
        .passive = (esr & STM32F4_CAN_ESR_EPVF) != 0,
        .bus_off = (esr & STM32F4_CAN_ESR_BOFF) != 0,
    };
    return s;
}

/* The change in the error state since the last report, as RIG_CAN_ERR_* bits (32.7.6). */
static uint32_t error_report(stm32f4_bxcan *dev)
{
    stm32f4_can_regs *can = dev->config.can;
    uint32_t esr = can->ESR;
    uint32_t flags = esr & (STM32F4_CAN_ESR_EWGF | STM32F4_CAN_ESR_EPVF | STM32F4_CAN_ESR_BOFF);
    uint32_t rose = flags & ~dev->reported_esr;
    uint32_t fell = dev->reported_esr & ~flags;
    dev->reported_esr = flags;
    uint32_t bits = 0;
    if (rose & STM32F4_CAN_ESR_BOFF) {
        bits |= RIG_CAN_ERR_BUS_OFF;
        dev->stats.bus_off++;
    }
    if (fell & STM32F4_CAN_ESR_BOFF) {
        bits |= RIG_CAN_ERR_RESTARTED; /* ABOM brought it back */
    }
    if (rose & STM32F4_CAN_ESR_EPVF) {
        bits |= RIG_CAN_ERR_PASSIVE;
    }
    if (rose & STM32F4_CAN_ESR_EWGF) {
        bits |= RIG_CAN_ERR_WARNING;
    }
    uint32_t lec = (esr & STM32F4_CAN_ESR_LEC_MASK) >> STM32F4_CAN_ESR_LEC_SHIFT;
    if (lec != STM32F4_CAN_LEC_NONE && lec != STM32F4_CAN_LEC_SOFTWARE) {
        bits |= lec == STM32F4_CAN_LEC_ACK ? RIG_CAN_ERR_NO_ACK : RIG_CAN_ERR_OTHER;
        /* 7 is never set by the hardware: the next error code written is a new one */
        write_reg(dev, &can->ESR, STM32F4_CAN_LEC_SOFTWARE << STM32F4_CAN_ESR_LEC_SHIFT);
    }
    uint32_t lost = dev->stats.rx_overruns + dev->stats.ring_overflows;
    if (lost != dev->reported_overruns) {
        bits |= RIG_CAN_ERR_OTHER;
        dev->reported_overruns = lost;
    }
    return bits;
}

int stm32f4_bxcan_receive(stm32f4_bxcan *dev, rig_can_frame *frame)
{
    if (!dev->open) {
        return -ENETDOWN;
    }
    if (!dev->config.by_interrupt) {
        stm32f4_bxcan_service(dev);
    }
    uint32_t bits = error_report(dev);
    if (bits != 0) {
        memset(frame, 0, sizeof *frame);
        frame->flags = RIG_CAN_FLAG_ERR;
        frame->id = bits;
        dev->stats.error_frames++;
        return 1;
    }
    if (dev->rx_tail == dev->rx_head) {
        return 0;
    }
    *frame = dev->rx_ring[dev->rx_tail % STM32F4_BXCAN_RX_RING];
    dev->rx_tail++;
    dev->stats.rx_frames++;
    return 1;
}
