#include "stm32f4_tick.h"

#include "stm32f4_system_regs.h"

int rig_stm32f4_tick_start(uint32_t core_hz, uint32_t period_ns)
{
    uint64_t cycles_x1e9 = (uint64_t)core_hz * period_ns;
    uint32_t source = SYST_CSR_CLKSOURCE_CORE;
    uint64_t cycles = cycles_x1e9 / 1000000000u;
    if (cycles_x1e9 % 1000000000u != 0u) return -1;
    if (cycles - 1u > SYST_RVR_MAX) {
        /* The other source, HCLK/8 (RM0090 section 6.2). */
        if (cycles % 8u != 0u || cycles / 8u - 1u > SYST_RVR_MAX) return -1;
        cycles /= 8u;
        source = 0u;
    }
    if (cycles < 2u) return -1;
    SYST_CSR = 0u;
    SYST_RVR = (uint32_t)(cycles - 1u); /* the counter runs RVR..0: RVR + 1 cycles a period */
    SYST_CVR = 0u;
    SCB_SHPR3 = (SCB_SHPR3 & 0x00FFFFFFu) | (0x40u << 24); /* above USART1 (0x80) */
    SYST_CSR = source | SYST_CSR_TICKINT | SYST_CSR_ENABLE;
    return 0;
}

void rig_stm32f4_tick_stop(void)
{
    SYST_CSR = 0u;
}

void rig_stm32f4_tick_cost_start(rig_tick_cost *cost)
{
    cost->ticks = cost->min = cost->max = 0u;
    cost->sum = 0u;
    RCC_APB1ENR |= RCC_APB1ENR_TIM2EN;
    TIM2_PSC = 0u;
    TIM2_ARR = 0xFFFFFFFFu;
    TIM2_EGR = 1u; /* load the prescaler */
    TIM2_CR1 = TIM_CR1_CEN;
}
