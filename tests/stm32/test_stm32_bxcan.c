/* The bxCAN driver on the register model (bxcan_model.c): set-up, its bounded waits, frames
 * both ways, filters, mailboxes, overrun and the error states. */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "bxcan_model.h"
#include "stm32f4_bxcan.h"

typedef struct fixture {
    bxcan_model model;
    stm32f4_bxcan_config config;
    stm32f4_bxcan dev;
} fixture;

static fixture fx;

static void setup_model(bool by_interrupt)
{
    memset(&fx, 0, sizeof fx);
    bxcan_model_reset(&fx.model);
    fx.config = (stm32f4_bxcan_config){
        .can = &fx.model.regs,
        .filters = &fx.model.regs,
        .first_bank = 0,
        .bank_count = 14,
        .timing = STM32F4_BXCAN_1MBIT_APB1_42MHZ,
        .by_interrupt = by_interrupt,
        .wait_polls = 50,
        .on_wait = bxcan_model_on_wait,
        .on_write = bxcan_model_on_write,
        .user = &fx.model,
    };
}

static void open_accepting_everything(bool by_interrupt)
{
    setup_model(by_interrupt);
    assert_int_equal(stm32f4_bxcan_open(&fx.dev, &fx.config, NULL, 0), 0);
}

static rig_can_frame frame(uint32_t id, uint8_t flags, uint8_t len, uint8_t first)
{
    rig_can_frame f = {.id = id, .flags = flags, .len = len};
    for (uint8_t i = 0; i < len; i++) {
        f.data[i] = (uint8_t)(first + i);
    }
    return f;
}

static void assert_same_frame(const rig_can_frame *a, const rig_can_frame *b)
{
    assert_int_equal(a->id, b->id);
    assert_int_equal(a->flags, b->flags);
    assert_int_equal(a->len, b->len);
    assert_memory_equal(a->data, b->data, a->len);
}

static void bit_timing_is_1_mbit_from_42_mhz(void **state)
{
    (void)state;
    stm32f4_bxcan_timing t = STM32F4_BXCAN_1MBIT_APB1_42MHZ;
    /* SJW 1 tq (0), TS2 2 tq (1), TS1 11 tq (10), BRP 3 (2) */
    assert_int_equal(stm32f4_bxcan_btr(t), 0x001A0002u);
    unsigned tq_per_bit = 1u + t.bs1 + t.bs2;
    assert_int_equal(42000000u % (t.prescaler * tq_per_bit), 0);
    assert_int_equal(42000000u / (t.prescaler * tq_per_bit), 1000000u);
    printf("1 Mbit/s: %u tq per bit, sampled at %u/%u = %.1f %%\n", tq_per_bit, 1u + t.bs1,
           tq_per_bit, 100.0 * (1.0 + t.bs1) / tq_per_bit);
    assert_int_equal(stm32f4_bxcan_btr((stm32f4_bxcan_timing){3, 17, 2, 1}), 0);
    assert_int_equal(stm32f4_bxcan_btr((stm32f4_bxcan_timing){3, 11, 9, 1}), 0);
    assert_int_equal(stm32f4_bxcan_btr((stm32f4_bxcan_timing){0, 11, 2, 1}), 0);
    assert_int_equal(stm32f4_bxcan_btr((stm32f4_bxcan_timing){1025, 11, 2, 1}), 0);
    assert_int_equal(stm32f4_bxcan_btr((stm32f4_bxcan_timing){3, 11, 2, 3}), 0); /* SJW > BS2 */
}

static void open_sets_the_controller_up_and_joins_the_bus(void **state)
{
    (void)state;
    setup_model(true);
    stm32f4_bxcan_filter f[] = {{0x181, 0x7FF, 0}, {0x581, 0x7FF, 0}};
    assert_int_equal(stm32f4_bxcan_open(&fx.dev, &fx.config, f, 2), 0);
    uint32_t mcr = fx.model.regs.MCR;
    assert_int_equal(mcr, STM32F4_CAN_MCR_DBF | STM32F4_CAN_MCR_ABOM | STM32F4_CAN_MCR_TXFP);
    assert_false(fx.model.init);
    assert_false(fx.model.sleep);
    assert_int_equal(fx.model.regs.BTR, 0x001A0002u);
    assert_int_equal(fx.model.regs.IER, STM32F4_CAN_IER_TMEIE | STM32F4_CAN_IER_FMPIE0 |
                                            STM32F4_CAN_IER_FMPIE1);
    /* one 16-bit list bank, FIFO0, active; filters out of initialization; CAN2SB kept */
    assert_int_equal(fx.model.regs.FMR, 0x2A1C0E00u);
    assert_int_equal(fx.model.regs.FA1R, 1u);
    assert_int_equal(fx.model.regs.FM1R, 1u);
    assert_int_equal(fx.model.regs.FS1R, 0u);
    assert_int_equal(fx.model.regs.FFA1R, 0u);
    assert_int_equal(fx.model.regs.bank[0].FR1, (0x181u << 5) | ((0x581u << 5) << 16));
    assert_int_equal(fx.model.regs.bank[0].FR2, (0x181u << 5) | ((0x181u << 5) << 16));
}

static void open_reports_no_device_when_inak_never_comes(void **state)
{
    (void)state;
    setup_model(false);
    fx.model.absent = true; /* QEMU's stub: reads 0, ignores writes */
    bxcan_model_step(&fx.model);
    unsigned before = fx.model.steps;
    assert_int_equal(stm32f4_bxcan_open(&fx.dev, &fx.config, NULL, 0), -ENODEV);
    assert_int_equal(fx.model.steps - before, fx.config.wait_polls); /* bounded, exactly */
    rig_can_frame f = frame(0x80, 0, 0, 0);
    assert_int_equal(stm32f4_bxcan_send(&fx.dev, &f), -ENETDOWN);
    assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &f), -ENETDOWN);
    stm32f4_bxcan_service(&fx.dev); /* harmless */
}

static void open_times_out_off_the_bus_when_it_never_sees_recessive_bits(void **state)
{
    (void)state;
    setup_model(false);
    fx.model.bus_dominant = true;
    assert_int_equal(stm32f4_bxcan_open(&fx.dev, &fx.config, NULL, 0), -ETIMEDOUT);
    assert_true(fx.model.regs.MCR & STM32F4_CAN_MCR_INRQ); /* asked back to initialization */
    assert_true(fx.model.init);
}

static void open_refuses_bad_configurations_without_touching_the_controller(void **state)
{
    (void)state;
    setup_model(false);
    stm32f4_bxcan_filter bad_id = {0x800, 0x7FF, 0};
    assert_int_equal(stm32f4_bxcan_open(&fx.dev, &fx.config, &bad_id, 1), -EINVAL);
    stm32f4_bxcan_filter bad_fifo = {0x100, 0x7FF, 2};
    assert_int_equal(stm32f4_bxcan_open(&fx.dev, &fx.config, &bad_fifo, 1), -EINVAL);
    /* 14 banks hold 56 exact identifiers per controller: one more does not fit */
    stm32f4_bxcan_filter many[57];
    for (unsigned i = 0; i < 57; i++) {
        many[i] = (stm32f4_bxcan_filter){(uint16_t)(0x100 + i), 0x7FF, (uint8_t)(i % 2)};
    }
    assert_int_equal(stm32f4_bxcan_open(&fx.dev, &fx.config, many, 56), 0);
    setup_model(false);
    assert_int_equal(stm32f4_bxcan_open(&fx.dev, &fx.config, many, 57), -ENOSPC);
    fx.config.timing.bs1 = 0;
    assert_int_equal(stm32f4_bxcan_open(&fx.dev, &fx.config, NULL, 0), -EINVAL);
    setup_model(false);
    fx.config.first_bank = 20; /* 20 + 14 > 28 */
    assert_int_equal(stm32f4_bxcan_open(&fx.dev, &fx.config, NULL, 0), -EINVAL);
    assert_int_equal(fx.model.regs.MCR, 0x00010002u); /* still the reset value */
}

static void frames_go_out_with_rm0090_mailbox_layout(void **state)
{
    (void)state;
    open_accepting_everything(false);
    rig_can_frame std = frame(0x123, 0, 6, 0xA0);
    assert_int_equal(stm32f4_bxcan_send(&fx.dev, &std), 0);
    /* mailbox 0 holds it, pending: STID in 31:21, TXRQ; DLC; bytes little-endian */
    assert_int_equal(fx.model.regs.tx[0].TIR, (0x123u << 21) | 1u);
    assert_int_equal(fx.model.regs.tx[0].TDTR, 6);
    assert_int_equal(fx.model.regs.tx[0].TDLR, 0xA3A2A1A0u);
    assert_int_equal(fx.model.regs.tx[0].TDHR & 0xFFFFu, 0xA5A4u);
    assert_int_equal(fx.model.regs.TSR & STM32F4_CAN_TSR_TME_ALL, 6u << 26);

    rig_can_frame ext = frame(0x1ABCDEF5, RIG_CAN_FLAG_EFF, 8, 0x10);
    assert_int_equal(stm32f4_bxcan_send(&fx.dev, &ext), 0);
    assert_int_equal(fx.model.regs.tx[1].TIR, (0x1ABCDEF5u << 3) | 4u | 1u); /* EXID, IDE */
    rig_can_frame rtr = frame(0x701, RIG_CAN_FLAG_RTR, 0, 0);
    rtr.len = 1; /* a remote frame asks for 1 byte: DLC 1, no data */
    assert_int_equal(stm32f4_bxcan_send(&fx.dev, &rtr), 0);
    assert_int_equal(fx.model.regs.tx[2].TIR, (0x701u << 21) | 2u | 1u); /* RTR */
    assert_int_equal(fx.model.regs.tx[2].TDTR, 1);

    for (int i = 0; i < 3; i++) {
        bxcan_model_step(&fx.model);
    }
    assert_int_equal(fx.model.sent_count, 3);
    assert_same_frame(&fx.model.sent[0], &std);
    assert_same_frame(&fx.model.sent[1], &ext);
    assert_int_equal(fx.model.sent[2].id, 0x701);
    assert_int_equal(fx.model.sent[2].flags, RIG_CAN_FLAG_RTR);
    assert_int_equal(fx.model.sent[2].len, 1);

    rig_can_frame bad = frame(0x1, 0, 0, 0);
    bad.len = 9;
    assert_int_equal(stm32f4_bxcan_send(&fx.dev, &bad), -EINVAL);
    bad.len = 0;
    bad.flags = RIG_CAN_FLAG_ERR;
    assert_int_equal(stm32f4_bxcan_send(&fx.dev, &bad), -EINVAL);
}

static void frames_come_in_as_they_were_on_the_bus(void **state)
{
    (void)state;
    open_accepting_everything(false);
    rig_can_frame in[] = {frame(0x181, 0, 6, 0x31), frame(0x12345678, RIG_CAN_FLAG_EFF, 8, 0x90),
                          frame(0x7FF, RIG_CAN_FLAG_RTR, 0, 0), frame(0x000, 0, 0, 0)};
    for (unsigned i = 0; i < 4; i++) {
        assert_int_equal(bxcan_model_deliver(&fx.model, &in[i]), 0);
        rig_can_frame out;
        assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 1);
        assert_same_frame(&out, &in[i]);
    }
    rig_can_frame out;
    assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 0);
    assert_int_equal(fx.dev.stats.rx_frames, 4);
    assert_int_equal(fx.model.regs.RF0R & STM32F4_CAN_RFR_FMP_MASK, 0); /* all released */
}

static void frames_beyond_the_mailboxes_wait_in_order(void **state)
{
    (void)state;
    open_accepting_everything(false);
    unsigned queued = 3u + STM32F4_BXCAN_TX_RING;
    for (unsigned i = 0; i < queued; i++) {
        rig_can_frame f = frame(0x200u + i, 0, 1, (uint8_t)i);
        assert_int_equal(stm32f4_bxcan_send(&fx.dev, &f), 0);
    }
    assert_int_equal(fx.model.regs.TSR & STM32F4_CAN_TSR_TME_ALL, 0); /* three in mailboxes */
    rig_can_frame f = frame(0x7FF, 0, 0, 0);
    assert_int_equal(stm32f4_bxcan_send(&fx.dev, &f), -ENOBUFS);
    assert_int_equal(fx.dev.stats.tx_busy, 1);
    bxcan_model_step(&fx.model); /* one frame time: mailbox 0 is sent */
    uint32_t tsr = fx.model.regs.TSR;
    assert_true(tsr & STM32F4_CAN_TSR_TME0);
    assert_int_equal(tsr & 3u, STM32F4_CAN_TSR_RQCP0 | STM32F4_CAN_TSR_TXOK0);
    rig_can_frame in;
    assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &in), 0); /* polled: services */
    assert_int_equal(fx.dev.stats.tx_frames, 1);
    assert_false(fx.model.regs.TSR & STM32F4_CAN_TSR_TME0); /* refilled from the ring */
    for (unsigned i = 1; i < queued; i++) {
        bxcan_model_step(&fx.model);
        stm32f4_bxcan_service(&fx.dev);
    }
    assert_int_equal(fx.model.sent_count, queued);
    for (unsigned i = 0; i < queued; i++) {
        assert_int_equal(fx.model.sent[i].id, 0x200u + i);
    }
    assert_int_equal(fx.dev.stats.tx_frames, queued);
    assert_int_equal(fx.model.regs.TSR & STM32F4_CAN_TSR_TME_ALL, STM32F4_CAN_TSR_TME_ALL);
}

static void the_sync_leaves_after_the_rpdos_queued_before_it(void **state)
{
    (void)state;
    open_accepting_everything(false);
    rig_can_frame rpdo1 = frame(0x201, 0, 6, 0), rpdo2 = frame(0x202, 0, 6, 0);
    rig_can_frame sync = frame(0x080, 0, 0, 0);
    assert_int_equal(stm32f4_bxcan_send(&fx.dev, &rpdo1), 0);
    assert_int_equal(stm32f4_bxcan_send(&fx.dev, &rpdo2), 0);
    assert_int_equal(stm32f4_bxcan_send(&fx.dev, &sync), 0);
    for (int i = 0; i < 3; i++) {
        bxcan_model_step(&fx.model);
    }
    /* TXFP = 1: in request order. By identifier (TXFP = 0) the SYNC would go first. */
    assert_int_equal(fx.model.sent[0].id, 0x201);
    assert_int_equal(fx.model.sent[1].id, 0x202);
    assert_int_equal(fx.model.sent[2].id, 0x080);
}

/* The identifiers rig_can_hal_master_filters gives for nodes 1..6: TPDO1, SDO response,
 * heartbeat, EMCY. */
static unsigned master_filters(stm32f4_bxcan_filter *f)
{
    static const uint16_t cob[] = {0x180, 0x580, 0x700, 0x080};
    unsigned n = 0;
    for (uint16_t node = 1; node <= 6; node++) {
        for (unsigned c = 0; c < 4; c++) {
            f[n++] = (stm32f4_bxcan_filter){(uint16_t)(cob[c] + node), 0x7FF, 0};
        }
    }
    return n;
}

static void filters_accept_exactly_the_master_identifiers(void **state)
{
    (void)state;
    setup_model(false);
    stm32f4_bxcan_filter f[24];
    unsigned n = master_filters(f);
    assert_int_equal(stm32f4_bxcan_open(&fx.dev, &fx.config, f, n), 0);
    assert_int_equal(fx.model.regs.FA1R, 0x3Fu); /* 24 identifiers in 6 list banks */
    unsigned accepted = 0;
    for (uint32_t id = 0; id < 0x800; id++) {
        bool wanted = false;
        for (unsigned i = 0; i < n; i++) {
            wanted = wanted || f[i].id == id;
        }
        rig_can_frame in = frame(id, 0, 2, 7);
        int fifo = bxcan_model_deliver(&fx.model, &in);
        assert_int_equal(fifo, wanted ? 0 : -1);
        if (fifo == 0) {
            accepted++;
            rig_can_frame out;
            assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 1);
            assert_int_equal(out.id, id);
        }
        /* remote and extended frames with these bits are not the master's */
        rig_can_frame rtr = frame(id, RIG_CAN_FLAG_RTR, 0, 0);
        assert_int_equal(bxcan_model_deliver(&fx.model, &rtr), -1);
        rig_can_frame ext = frame(id << 18, RIG_CAN_FLAG_EFF, 0, 0);
        assert_int_equal(bxcan_model_deliver(&fx.model, &ext), -1);
    }
    printf("filters: %u of 2048 standard identifiers accepted, %u configured\n", accepted, n);
    assert_int_equal(accepted, n);
}

static void a_mask_filter_takes_a_range_into_fifo1(void **state)
{
    (void)state;
    setup_model(false);
    stm32f4_bxcan_filter f[] = {{0x181, 0x7FF, 0}, {0x700, 0x780, 1}}; /* 0x700..0x77F */
    assert_int_equal(stm32f4_bxcan_open(&fx.dev, &fx.config, f, 2), 0);
    assert_int_equal(fx.model.regs.FM1R, 1u); /* bank 0 list, bank 1 mask */
    assert_int_equal(fx.model.regs.FFA1R, 2u);
    for (uint32_t id = 0; id < 0x800; id++) {
        rig_can_frame in = frame(id, 0, 0, 0);
        int expect = id == 0x181 ? 0 : (id >= 0x700 && id <= 0x77F ? 1 : -1);
        assert_int_equal(bxcan_model_deliver(&fx.model, &in), expect);
        rig_can_frame out;
        if (expect >= 0) {
            assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 1);
            assert_int_equal(out.id, id);
        }
    }
}

static void an_overrun_is_reported_and_the_newest_frame_kept(void **state)
{
    (void)state;
    open_accepting_everything(false); /* polled: nothing drains between receives */
    for (uint8_t i = 0; i < 4; i++) {
        rig_can_frame in = frame(0x181u + i, 0, 1, i);
        assert_int_equal(bxcan_model_deliver(&fx.model, &in), 0);
    }
    assert_true(fx.model.regs.RF0R & STM32F4_CAN_RFR_FOVR);
    rig_can_frame out;
    assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 1);
    assert_int_equal(out.flags, RIG_CAN_FLAG_ERR);
    assert_int_equal(out.id, RIG_CAN_ERR_OTHER);
    assert_int_equal(fx.dev.stats.rx_overruns, 1);
    assert_false(fx.model.regs.RF0R & STM32F4_CAN_RFR_FOVR); /* cleared */
    uint32_t ids[3];
    for (int i = 0; i < 3; i++) {
        assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 1);
        ids[i] = out.id;
    }
    /* RFLM = 0: the fourth frame overwrote the third */
    assert_int_equal(ids[0], 0x181);
    assert_int_equal(ids[1], 0x182);
    assert_int_equal(ids[2], 0x184);
    assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 0);
}

static void draining_from_the_interrupt_keeps_up_with_six_tpdos(void **state)
{
    (void)state;
    open_accepting_everything(true);
    for (uint8_t node = 1; node <= 6; node++) {
        rig_can_frame in = frame(0x180u + node, 0, 6, node);
        assert_int_equal(bxcan_model_deliver(&fx.model, &in), 0);
        stm32f4_bxcan_service(&fx.dev); /* what the FMP0 interrupt does */
    }
    for (uint32_t node = 1; node <= 6; node++) {
        rig_can_frame out;
        assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 1);
        assert_int_equal(out.id, 0x180u + node);
    }
    assert_int_equal(fx.dev.stats.rx_overruns, 0);
    /* the same six without the interrupt overrun the three-deep FIFO */
    open_accepting_everything(false);
    for (uint8_t node = 1; node <= 6; node++) {
        rig_can_frame in = frame(0x180u + node, 0, 6, node);
        bxcan_model_deliver(&fx.model, &in);
    }
    rig_can_frame out;
    assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 1);
    assert_int_equal(out.flags, RIG_CAN_FLAG_ERR);
}

static void the_ring_overflow_is_counted_and_reported(void **state)
{
    (void)state;
    open_accepting_everything(true);
    for (uint32_t i = 0; i < STM32F4_BXCAN_RX_RING + 2u; i++) {
        rig_can_frame in = frame(0x100u + i, 0, 0, 0);
        bxcan_model_deliver(&fx.model, &in);
        stm32f4_bxcan_service(&fx.dev);
    }
    assert_int_equal(fx.dev.stats.ring_overflows, 2);
    rig_can_frame out;
    assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 1);
    assert_int_equal(out.flags, RIG_CAN_FLAG_ERR);
    for (uint32_t i = 0; i < STM32F4_BXCAN_RX_RING; i++) {
        assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 1);
        assert_int_equal(out.id, 0x100u + i);
    }
    assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 0);
}

static void bus_off_is_reported_and_the_restart_after_recovery(void **state)
{
    (void)state;
    open_accepting_everything(false);
    rig_can_frame out;
    for (int i = 0; i < 12; i++) {
        bxcan_model_transmit_error(&fx.model, STM32F4_CAN_LEC_BIT_DOMINANT);
    }
    /* TEC 96: warning */
    assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 1);
    assert_int_equal(out.flags, RIG_CAN_FLAG_ERR);
    assert_int_equal(out.id, RIG_CAN_ERR_WARNING | RIG_CAN_ERR_OTHER);
    assert_int_equal(stm32f4_bxcan_errors(&fx.dev).tec, 96);
    assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 0); /* nothing new */
    for (int i = 0; i < 20; i++) {
        bxcan_model_transmit_error(&fx.model, STM32F4_CAN_LEC_BIT_DOMINANT);
    }
    /* TEC 256: bus-off (and passive on the way) */
    assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 1);
    assert_int_equal(out.id, RIG_CAN_ERR_BUS_OFF | RIG_CAN_ERR_PASSIVE | RIG_CAN_ERR_OTHER);
    stm32f4_bxcan_error_state e = stm32f4_bxcan_errors(&fx.dev);
    assert_true(e.bus_off);
    assert_true(e.passive);
    assert_int_equal(fx.dev.stats.bus_off, 1);
    /* bus-off: nothing goes out, nothing comes in */
    rig_can_frame f = frame(0x201, 0, 6, 0);
    assert_int_equal(stm32f4_bxcan_send(&fx.dev, &f), 0);
    assert_int_equal(bxcan_model_deliver(&fx.model, &f), -1);
    for (int i = 0; i < 127; i++) {
        bxcan_model_step(&fx.model);
    }
    assert_int_equal(fx.model.sent_count, 0);
    assert_true(stm32f4_bxcan_errors(&fx.dev).bus_off);
    bxcan_model_step(&fx.model); /* the 128th: ABOM brings it back */
    assert_int_equal(stm32f4_bxcan_receive(&fx.dev, &out), 1);
    assert_int_equal(out.id, RIG_CAN_ERR_RESTARTED);
    assert_int_equal(stm32f4_bxcan_errors(&fx.dev).tec, 0);
    bxcan_model_step(&fx.model);
    assert_int_equal(fx.model.sent_count, 1); /* the pending frame goes out after recovery */
}

static void a_lone_node_reports_no_ack_and_stays_error_passive(void **state)
{
    (void)state;
    open_accepting_everything(false);
    fx.model.no_ack = true;
    rig_can_frame f = frame(0x080, 0, 0, 0);
    assert_int_equal(stm32f4_bxcan_send(&fx.dev, &f), 0);
    uint32_t seen = 0;
    for (int i = 0; i < 100; i++) {
        bxcan_model_step(&fx.model);
        rig_can_frame out;
        while (stm32f4_bxcan_receive(&fx.dev, &out) == 1) {
            assert_int_equal(out.flags, RIG_CAN_FLAG_ERR);
            seen |= out.id;
        }
    }
    assert_int_equal(seen, RIG_CAN_ERR_NO_ACK | RIG_CAN_ERR_WARNING | RIG_CAN_ERR_PASSIVE);
    stm32f4_bxcan_error_state e = stm32f4_bxcan_errors(&fx.dev);
    printf("lone node after 100 attempts: TEC %u, passive %d, bus-off %d\n", e.tec, e.passive,
           e.bus_off);
    assert_int_equal(e.tec, 128);
    assert_false(e.bus_off);
    assert_int_equal(fx.model.sent_count, 0);
    assert_false(fx.model.regs.TSR & STM32F4_CAN_TSR_TME0); /* still pending, retried */
}

static void close_aborts_what_is_pending_and_leaves_the_bus(void **state)
{
    (void)state;
    open_accepting_everything(true);
    rig_can_frame f = frame(0x201, 0, 6, 0);
    assert_int_equal(stm32f4_bxcan_send(&fx.dev, &f), 0);
    assert_int_equal(stm32f4_bxcan_send(&fx.dev, &f), 0);
    stm32f4_bxcan_close(&fx.dev);
    assert_true(fx.model.init);
    assert_int_equal(fx.model.regs.TSR & STM32F4_CAN_TSR_TME_ALL, STM32F4_CAN_TSR_TME_ALL);
    assert_int_equal(fx.model.regs.IER, 0);
    assert_int_equal(fx.model.sent_count, 0);
    assert_int_equal(stm32f4_bxcan_send(&fx.dev, &f), -ENETDOWN);
}

static void can2_uses_can1s_filter_banks_from_14(void **state)
{
    (void)state;
    static bxcan_model can1, can2;
    bxcan_model_reset(&can1);
    bxcan_model_reset(&can2);
    can2.filter_block = &can1.regs;
    can2.first_bank = 14;
    stm32f4_bxcan_config c = {
        .can = &can2.regs, .filters = &can1.regs, .first_bank = 14, .bank_count = 14,
        .timing = STM32F4_BXCAN_1MBIT_APB1_42MHZ, .wait_polls = 10,
        .on_wait = bxcan_model_on_wait, .on_write = bxcan_model_on_write, .user = &can2,
    };
    stm32f4_bxcan dev;
    stm32f4_bxcan_filter f = {0x185, 0x7FF, 1};
    assert_int_equal(stm32f4_bxcan_open(&dev, &c, &f, 1), 0);
    assert_int_equal(can1.regs.FA1R, 1u << 14);
    assert_int_equal(can1.regs.FFA1R, 1u << 14);
    rig_can_frame in = frame(0x185, 0, 2, 1);
    assert_int_equal(bxcan_model_deliver(&can2, &in), 1);
    assert_int_equal(bxcan_model_deliver(&can1, &in), -1); /* CAN1 has not even left sleep */
    rig_can_frame out;
    assert_int_equal(stm32f4_bxcan_receive(&dev, &out), 1);
    assert_same_frame(&out, &in);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bit_timing_is_1_mbit_from_42_mhz),
        cmocka_unit_test(open_sets_the_controller_up_and_joins_the_bus),
        cmocka_unit_test(open_reports_no_device_when_inak_never_comes),
        cmocka_unit_test(open_times_out_off_the_bus_when_it_never_sees_recessive_bits),
        cmocka_unit_test(open_refuses_bad_configurations_without_touching_the_controller),
        cmocka_unit_test(frames_go_out_with_rm0090_mailbox_layout),
        cmocka_unit_test(frames_come_in_as_they_were_on_the_bus),
        cmocka_unit_test(frames_beyond_the_mailboxes_wait_in_order),
        cmocka_unit_test(the_sync_leaves_after_the_rpdos_queued_before_it),
        cmocka_unit_test(filters_accept_exactly_the_master_identifiers),
        cmocka_unit_test(a_mask_filter_takes_a_range_into_fifo1),
        cmocka_unit_test(an_overrun_is_reported_and_the_newest_frame_kept),
        cmocka_unit_test(draining_from_the_interrupt_keeps_up_with_six_tpdos),
        cmocka_unit_test(the_ring_overflow_is_counted_and_reported),
        cmocka_unit_test(bus_off_is_reported_and_the_restart_after_recovery),
        cmocka_unit_test(a_lone_node_reports_no_ack_and_stays_error_passive),
        cmocka_unit_test(close_aborts_what_is_pending_and_leaves_the_bus),
        cmocka_unit_test(can2_uses_can1s_filter_banks_from_14),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
