/* The image's back-end for CiA 402 drives (stm32f4_backend.h): the CANopen master
 * (hal/socketcan/rig_can_master.c) through its rig_hal adapter (rig_can_hal.c) on CAN1's bxCAN
 * controller (drivers/stm32f4_bxcan.c, bound as "can1" by drivers/stm32f4_can_socketcan.c).
 *
 * Pins and clock: CAN1 on PB8 (RX) and PB9 (TX), alternate function 9 (DS8626 table 9), its
 * clock from APB1 (RCC_APB1ENR.CAN1EN, RM0090 section 7.3.13), 42 MHz after the clock set-up:
 * 1 Mbit/s (STM32F4_BXCAN_1MBIT_APB1_42MHZ).
 *
 * The controller's interrupts (CAN1_TX, CAN1_RX0, CAN1_RX1: IRQ 19-21, RM0090 table 61) move
 * frames between the mailboxes and the driver's rings, at the tick's priority (0x40), so that
 * neither preempts the other and the rings need no lock (stm32f4_bxcan.h). So every call of
 * the CAN HAL after open is made from the SysTick handler: the drives' bring-up too, one
 * cycle per period (bring_up_step), while the main loop waits for its outcome.
 *
 * The master's clock (rig_socketcan_now_us) counts periods: microseconds in steps of one
 * period, which is the resolution of its timeouts (tens to thousands of ms) and of its round
 * trip statistics. */
#include "stm32f4_backend.h"

#include <errno.h>
#include <stdatomic.h>

#include "rig_can_hal.h"
#include "rig_divide.h"
#include "stm32f4_can_socketcan.h"
#include "stm32f4_port.h"
#include "stm32f4_system_regs.h"
#include "stm32f4_tick.h"

const char rig_backend_name[] = "CANopen master on bxCAN";
const rig_record_hal rig_backend_record_hal = RIG_RECORD_HAL_CAN;

#define RCC_APB1ENR_CAN1EN (1u << 25)
#define RCC_AHB1ENR_GPIOBEN (1u << 1)
#define GPIOB_MODER RIG_REG(0x40020400u)
#define GPIOB_AFRH RIG_REG(0x40020424u)

static stm32f4_bxcan can1;
static rig_can_hal can_hal;
static rig_can_hal_config can_config;
static uint64_t clock_us;   /* written by the SysTick handler only */
static uint32_t period_us;

/* The drives' bring-up, run by the SysTick handler; the main loop reads the outcome. */
typedef enum bring_up_state {
    BRING_UP_IDLE = 0,
    BRING_UP_RUNNING = 1,
    BRING_UP_READY = 2,
    BRING_UP_FAILED = 3
} bring_up_state;
static volatile bring_up_state bring_up;
static uint32_t bring_up_ticks_left;
static int bring_up_result; /* rig_can_hal_bring_up's last return */

/* One cycle of the bring-up (rig_can_hal_bring_up for one tick: feedback, the master's
 * start-up steps, its frames out, then SYNC). */
static void bring_up_step(void)
{
    bring_up_result = rig_can_hal_bring_up(&can_hal, 1u, 0u);
    if (bring_up_result == RIG_HAL_OK) {
        bring_up = BRING_UP_READY;
    } else if (bring_up_result != RIG_HAL_ERR_DRIVE || can_hal.master.fault != RIG_CAN_FAULT_NONE ||
               --bring_up_ticks_left == 0u) {
        bring_up = BRING_UP_FAILED; /* the bus, a drive's fault, or out of time */
    }
}

void rig_port_can1_handler(void)
{
    stm32f4_bxcan_service(&can1);
}

uint64_t rig_socketcan_now_us(void)
{
    /* 64 bits are two loads: the tick masked, so that none lands between them. */
    uint32_t mask = rig_stm32f4_mask_tick();
    uint64_t now = clock_us;
    rig_stm32f4_unmask_tick(mask);
    return now;
}

void rig_backend_count_tick(bool runtime_ticking)
{
    clock_us += period_us;
    if (bring_up == BRING_UP_RUNNING) {
        atomic_signal_fence(memory_order_acquire); /* bring_up_ticks_left, set before */
        bring_up_step();
    } else if (bring_up == BRING_UP_READY && !runtime_ticking) {
        /* Between the bring-up's end and the runtime's first tick (the main loop has yet to
         * start it, and a USART interrupt may delay that): the same cycle, targets held, so
         * that no period goes without its SYNC and the master's heartbeat. A fault found here
         * is the runtime's first read_feedback's. */
        (void)rig_can_hal_bring_up(&can_hal, 1u, 0u);
    }
}

int rig_backend_init(const rig_device_record *record, rig_hal *hal, const char **why)
{
    if (record->device.mode != RIG_OUTPUT_POSITION) {
        *why = "the CANopen master streams positions (CiA 402 CSP): output_mode must be position";
        return -1;
    }
    /* A fatal error quick-stops the drives and takes CAN1 off the bus (rig_backend_safe);
     * when those frames cannot get out, the drives stop only by their consumer of the
     * master's heartbeat, so an image without that heartbeat is never started. */
    if (record->can.master_heartbeat_ms == 0u) {
        *why = "the CANopen image needs the master's heartbeat (master_heartbeat_ms above 0): "
               "after a fatal error the drives stop by it";
        return -1;
    }
    if (rig_can_master_config_check(&record->can) != RIG_CAN_OK) {
        *why = "the CANopen master refuses its configuration (node ids, scales, period)";
        return -1;
    }
    can_config = (rig_can_hal_config){.master = record->can, .ifname = "can1",
                                      .lockstep = false, .lockstep_timeout_ms = 0u};
    period_us = record->can.period_us;
    const stm32f4_bxcan_config bxcan = {
        .can = (stm32f4_can_regs *)STM32F4_CAN1_BASE,
        .filters = (stm32f4_can_regs *)STM32F4_CAN1_BASE,
        .first_bank = 0u,
        .bank_count = 14u, /* CAN1's share at the reset split (FMR.CAN2SB = 14) */
        .timing = STM32F4_BXCAN_1MBIT_APB1_42MHZ,
        .by_interrupt = true,
        .wait_polls = 0u,
        .on_wait = NULL,
        .on_write = NULL,
        .user = NULL};
    if (stm32f4_can_socketcan_bind(can_config.ifname, &can1, &bxcan) != 0) {
        *why = "CAN1 cannot be bound";
        return -1;
    }
    *hal = rig_can_hal_as_hal(&can_hal);
    return 0;
}

static void pin_af9(unsigned pin)
{
    GPIOB_MODER = (GPIOB_MODER & ~(3u << (2u * pin))) | (2u << (2u * pin)); /* alternate */
    GPIOB_AFRH = (GPIOB_AFRH & ~(0xFu << (4u * (pin - 8u)))) | (9u << (4u * (pin - 8u)));
}

int rig_backend_start(const char **why)
{
    RCC_AHB1ENR |= RCC_AHB1ENR_GPIOBEN;
    RCC_APB1ENR |= RCC_APB1ENR_CAN1EN;
    /* A read back before the first access: the clock takes two cycles to reach the
     * peripheral (ES0182, "Delay after an RCC peripheral clock enabling"). */
    (void)RCC_APB1ENR;
    pin_af9(8u);
    pin_af9(9u);
    int rc = rig_can_hal_open(&can_hal, &can_config);
    if (rc != RIG_HAL_OK) {
        int io = can_hal.last_io_error;
        *why = rc != RIG_HAL_ERR_IO ? "the CANopen master refuses the record's configuration"
               : io == -ENODEV
                   ? "CAN bus absent: CAN1 never acknowledged initialization (MSR.INAK; no "
                     "controller, not clocked, or an emulator without bxCAN)"
               : io == -ETIMEDOUT
                   ? "CAN bus not ready: CAN1 never saw 11 recessive bits (transceiver, wiring)"
                   : "CAN1 could not be opened";
        return -1;
    }
    for (uint32_t irq = CAN1_TX_IRQ; irq <= CAN1_RX1_IRQ; irq++) {
        NVIC_IPR_BYTE(irq) = 0x40u; /* the tick's: neither preempts the other */
        NVIC_ISER(irq / 32u) = 1u << (irq % 32u);
    }
    /* Every drive through boot-up, its SDO configuration and the CiA 402 walk, by the SysTick
     * handler; the master's own timeouts end a stuck axis first, this bound is the last
     * resort. */
    const rig_can_master_config *m = &can_config.master;
    uint64_t budget_ms = (uint64_t)m->boot_timeout_ms + m->enable_timeout_ms +
                         (uint64_t)RIG_CAN_SDO_STEPS_MAX * m->sdo_timeout_ms;
    uint64_t ticks = rig_divide_u64(budget_ms * 1000u, period_us, NULL) + 1u;
    bring_up_ticks_left = ticks < UINT32_MAX ? (uint32_t)ticks : UINT32_MAX; /* saturated */
    atomic_signal_fence(memory_order_release); /* the bound is set before the handler runs */
    bring_up = BRING_UP_RUNNING;
    while (bring_up == BRING_UP_RUNNING) {
        __asm volatile("wfi" ::: "memory"); /* until the next tick */
    }
    atomic_signal_fence(memory_order_acquire); /* the handler's bring_up_result, after */
    if (bring_up == BRING_UP_FAILED) {
        *why = bring_up_result == RIG_HAL_ERR_IO ? "CAN bus error during the drives' start-up"
               : can_hal.master.fault != RIG_CAN_FAULT_NONE
                   ? rig_can_fault_name(can_hal.master.fault)
                   : "the drives did not reach operation enabled in time";
        /* The drives that came up quick-stopped, then off the bus. */
        rig_backend_safe();
        return -1;
    }
    return 0;
}

/* The fatal path's bound on its polls of TSR (stm32f4_can_socketcan_stop_now): a poll is 13
 * instructions (wait_bits in the image's disassembly), a load from APB1 among them, so some 15
 * to 30 cycles (an estimate, not measured on a part): 50,000 polls are 4 to 9 ms at 168 MHz,
 * against about 1 ms that seven frames (six RPDOs and the SYNC, at most 135 bits each) take on
 * an idle 1 Mbit/s bus, and the watchdog's 100 ms. */
#define FATAL_TX_POLLS 50000u

/* No more bring-up, CAN1's interrupts off, every started drive told to quick-stop now (its
 * ramp 0x6085, then 0x605A's switch on disabled) with the target it was sent last, and off the
 * bus (pending frames aborted, the controller back in initialization mode, RM0090 section
 * 32.4.1): no more targets. If those frames cannot get out within FATAL_TX_POLLS, the drives'
 * consumer of the master's heartbeat (0x1016, with 0x6007 = quick stop) still stops them
 * within drive_consumer_timeout_ms. PRIMASK is set throughout (from thread mode the tick could
 * still run, and send); a fault handler runs above it anyway. */
void rig_backend_safe(void)
{
    uint32_t mask = rig_stm32f4_mask_tick();
    bring_up = BRING_UP_IDLE;
    for (uint32_t irq = CAN1_TX_IRQ; irq <= CAN1_RX1_IRQ; irq++) {
        NVIC_ICER(irq / 32u) = 1u << (irq % 32u);
    }
    if (can1.open) {
        (void)stm32f4_can_socketcan_stop_now(&can1, &can_hal.master, FATAL_TX_POLLS);
    }
    rig_stm32f4_unmask_tick(mask);
}
