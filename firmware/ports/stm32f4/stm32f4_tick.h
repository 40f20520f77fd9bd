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

/* What each tick costs, in TIM2 counts: with prescaler 0 a count is one APB1 timer clock
 * (84 MHz, two core cycles) on the part, and exactly one instruction under QEMU -icount
 * shift=0 (../shared/design/qemu-stm32f405.md). */
typedef struct rig_tick_cost {
    uint32_t ticks;
    uint32_t min, max;
    uint64_t sum;
} rig_tick_cost;

void rig_stm32f4_tick_cost_start(rig_tick_cost *cost);
static inline uint32_t rig_stm32f4_tick_cost_now(void)
{
    return *(volatile uint32_t *)0x40000024u; /* TIM2_CNT */
}
static inline void rig_stm32f4_tick_cost_add(rig_tick_cost *cost, uint32_t counts)
{
    if (cost->ticks == 0u || counts < cost->min) cost->min = counts;
    if (counts > cost->max) cost->max = counts;
    cost->sum += counts;
    cost->ticks++;
}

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
