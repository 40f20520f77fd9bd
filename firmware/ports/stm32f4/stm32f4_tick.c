#include "stm32f4_tick.h"

#include "rig_stm32f4_layout.h"
#include "stm32f4_system_regs.h"

int rig_stm32f4_tick_start(uint32_t core_hz, uint32_t period_ns)
{
    uint32_t reload;
    int core_clock;
    if (rig_stm32f4_systick_reload(core_hz, period_ns, &reload, &core_clock) != 0) return -1;
    uint32_t source = core_clock ? SYST_CSR_CLKSOURCE_CORE : 0u;
    SYST_CSR = 0u;
    SYST_RVR = reload;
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
