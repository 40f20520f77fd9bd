#include "stm32f4_encoder.h"

void stm32f4_encoder_start(stm32f4_encoder *encoder, stm32f4_tim_regs *tim, bool invert,
                           uint8_t input_filter)
{
    uint32_t filter = (uint32_t)input_filter & 0xFu;
    tim->CR1 = 0; /* counter stopped while it is set up */
    tim->SMCR = (tim->SMCR & ~STM32F4_TIM_SMCR_SMS_MASK) | STM32F4_TIM_SMCR_SMS_ENCODER3;
    tim->CCMR1 = STM32F4_TIM_CCMR1_CC1S_TI1 | (filter << STM32F4_TIM_CCMR1_IC1F_SHIFT) |
                 STM32F4_TIM_CCMR1_CC2S_TI2 | (filter << STM32F4_TIM_CCMR1_IC2F_SHIFT);
    /* Inverting TI1 alone reverses the direction; CC1NP/CC2NP stay 0 as encoder mode needs. */
    tim->CCER = invert ? STM32F4_TIM_CCER_CC1P : 0u;
    tim->PSC = 0;
    tim->ARR = 0xFFFFu;
    tim->CNT = 0;
    tim->CR1 = STM32F4_TIM_CR1_CEN;
    encoder->tim = tim;
    encoder->last = (uint16_t)(tim->CNT & 0xFFFFu);
    encoder->count = 0;
}

int64_t stm32f4_encoder_update(stm32f4_encoder *encoder)
{
    uint16_t now = (uint16_t)(encoder->tim->CNT & 0xFFFFu);
    uint16_t step = (uint16_t)(now - encoder->last); /* modulo 2^16 */
    int32_t delta = step >= 0x8000u ? (int32_t)step - 0x10000 : (int32_t)step;
    encoder->last = now;
    encoder->count += delta;
    return encoder->count;
}

double stm32f4_encoder_radians(int64_t count, double rad_per_count, double zero_rad)
{
    return zero_rad + (double)count * rad_per_count;
}
