#ifndef STM32F4_TICK_H
#define STM32F4_TICK_H

/* The tick: SysTick, which QEMU models faithfully (TIM2-5 it does not, see
 * ../shared/design/qemu-stm32f405.md), interrupting once per period at the highest priority
 * the port uses. */

#include <stdint.h>

/* Returns 0, or -1 if the period cannot be made from the core clock (the reload must fit 24
 * bits: up to 99.8 ms from 168 MHz, up to 798 ms from 168/8 MHz) or is not a whole number of
 * clock cycles (the tick would drift from the plan's time). */
int rig_stm32f4_tick_start(uint32_t core_hz, uint32_t period_ns);
void rig_stm32f4_tick_stop(void);

/* Masks the tick for a few instructions (rig_runtime_arm/start/reset are between-ticks
 * calls): PRIMASK, so a tick that falls due meanwhile is taken at once afterwards, not lost. */
static inline uint32_t rig_stm32f4_mask_tick(void)
{
    uint32_t primask;
    __asm volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask)::"memory");
    return primask;
}

static inline void rig_stm32f4_unmask_tick(uint32_t primask)
{
    __asm volatile("msr primask, %0" ::"r"(primask) : "memory");
}

#endif
