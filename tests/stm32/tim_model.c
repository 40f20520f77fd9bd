#include "tim_model.h"

#include <stdbool.h>
#include <string.h>

void tim_model_reset(tim_model *m)
{
    memset(m, 0, sizeof *m);
    m->regs.ARR = 0xFFFFu; /* the 16-bit timers' reset value (TIM2 and TIM5 reset to 2^32-1) */
}

void tim_model_turn(tim_model *m, int32_t edges)
{
    const stm32f4_tim_regs *r = &m->regs;
    bool counting = (r->CR1 & STM32F4_TIM_CR1_CEN) &&
                    (r->SMCR & STM32F4_TIM_SMCR_SMS_MASK) == STM32F4_TIM_SMCR_SMS_ENCODER3 &&
                    (r->CCMR1 & 0x303u) == (STM32F4_TIM_CCMR1_CC1S_TI1 | STM32F4_TIM_CCMR1_CC2S_TI2);
    if (!counting) {
        return;
    }
    if (r->CCER & STM32F4_TIM_CCER_CC1P) {
        edges = -edges;
    }
    /* 18.3.12: the counter runs between 0 and ARR in either direction */
    int64_t span = (int64_t)r->ARR + 1;
    int64_t cnt = ((int64_t)r->CNT + edges) % span;
    if (cnt < 0) {
        cnt += span;
    }
    m->regs.CNT = (uint32_t)cnt;
}
