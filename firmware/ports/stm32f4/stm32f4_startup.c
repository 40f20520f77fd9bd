/* Start-up of the STM32F405/407 image: the vector table and the reset handler (ARM DDI 0403,
 * B1.5: exception model; RM0090 section 12.2: the F405's 82 interrupt lines). */
#include <stdint.h>
#include <string.h>

#include "stm32f4_port.h"
#include "stm32f4_system_regs.h"

/* Symbols of stm32f405.ld. */
extern uint32_t rig_data_load, rig_data_start, rig_data_end, rig_bss_start, rig_bss_end;
extern uint32_t rig_stack_top;

int main(void);
void rig_reset_handler(void);
void rig_start(void);
void rig_unexpected_handler(void);
/* CAN1's interrupts (TX, RX0, RX1): the CANopen back-end's (stm32f4_backend_can.c); in an
 * image without it they are unexpected. */
void rig_port_can1_handler(void) __attribute__((weak, alias("rig_unexpected_handler")));

/* The FPU first: CPACR is 0 at reset, and the first FP instruction would fault. In assembly,
 * so that no compiler may schedule a floating-point instruction ahead of it. */
__attribute__((naked)) void rig_reset_handler(void)
{
    __asm volatile("ldr r0, =0xE000ED88\n\t" /* SCB_CPACR */
                   "ldr r1, [r0]\n\t"
                   "orr r1, r1, #0x00F00000\n\t" /* CP10 and CP11: full access */
                   "str r1, [r0]\n\t"
                   "dsb\n\t"
                   "isb\n\t"
                   "b rig_start\n\t"
                   ".ltorg");
}

void rig_start(void)
{
    size_t data_bytes = (size_t)((uintptr_t)&rig_data_end - (uintptr_t)&rig_data_start);
    memcpy(&rig_data_start, &rig_data_load, data_bytes);
    size_t bss_bytes = (size_t)((uintptr_t)&rig_bss_end - (uintptr_t)&rig_bss_start);
    memset(&rig_bss_start, 0, bss_bytes);

    /* MemManage, BusFault and UsageFault get their own handlers instead of escalating. */
    SCB_SHCSR |= SCB_SHCSR_FAULTS_ENABLE;
    (void)main();
    rig_port_fatal("main returned", 0u);
}

/* An interrupt nothing enabled: a wiring or memory error, handled as a fault. */
void rig_unexpected_handler(void)
{
    uint32_t ipsr;
    __asm volatile("mrs %0, ipsr" : "=r"(ipsr));
    rig_port_fatal("unexpected interrupt", ipsr);
}

static void hard_fault(void) { rig_port_fatal("HardFault, HFSR", SCB_HFSR); }
static void mem_manage_fault(void) { rig_port_fatal("MemManage fault, CFSR", SCB_CFSR); }
static void bus_fault(void) { rig_port_fatal("BusFault, CFSR", SCB_CFSR); }
static void usage_fault(void) { rig_port_fatal("UsageFault, CFSR", SCB_CFSR); }
static void nmi(void) { rig_port_fatal("NMI", 0u); }

#define RIG_IRQ_COUNT 82u
typedef void (*rig_vector)(void);

__attribute__((section(".isr_vector"), used))
static const rig_vector vector_table[16u + RIG_IRQ_COUNT] = {
    [0] = (rig_vector)(uintptr_t)&rig_stack_top,
    [1] = rig_reset_handler,
    [2] = nmi,
    [3] = hard_fault,
    [4] = mem_manage_fault,
    [5] = bus_fault,
    [6] = usage_fault,
    [7 ... 10] = rig_unexpected_handler, /* reserved */
    [11] = rig_unexpected_handler,       /* SVCall: the port makes no supervisor calls */
    [12] = rig_unexpected_handler,       /* DebugMonitor */
    [13] = rig_unexpected_handler,       /* reserved */
    [14] = rig_unexpected_handler,       /* PendSV */
    [15] = rig_port_tick_handler,        /* SysTick */
    [16 ... 16u + CAN1_TX_IRQ - 1u] = rig_unexpected_handler,
    [16u + CAN1_TX_IRQ ... 16u + CAN1_RX1_IRQ] = rig_port_can1_handler,
    [16u + CAN1_RX1_IRQ + 1u ... 16u + USART1_IRQ - 1u] = rig_unexpected_handler,
    [16u + USART1_IRQ] = rig_port_usart1_handler,
    [16u + USART2_IRQ] = rig_port_usart2_handler,
    [16u + USART2_IRQ + 1u ... 16u + RIG_IRQ_COUNT - 1u] = rig_unexpected_handler,
};
