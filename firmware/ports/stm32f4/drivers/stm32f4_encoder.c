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

void stm32f4_encoder_scale_init(stm32f4_encoder_scale *scale, double rad_per_count,
                                double zero_rad)
{
    double per_count = rad_per_count * RIG_POS_ONE_RAD; /* rig_pos steps per count */
    double whole = (double)(int64_t)per_count;           /* per_count > 0: truncation is floor */
    scale->per_count_whole = (int64_t)whole;
    scale->per_count_frac = (uint32_t)((per_count - whole) * 4294967296.0);
    scale->zero = rig_pos_from_rad(zero_rad);
}

rig_pos stm32f4_encoder_position(int64_t count, const stm32f4_encoder_scale *scale)
{
    /* count x frac / 2^32 without 96 bits: count = high 2^32 + low, each product fits. */
    int64_t high = count >> 32; /* arithmetic: the floor for a negative count */
    uint32_t low = (uint32_t)((uint64_t)count & 0xffffffffu);
    int64_t fraction = high * (int64_t)scale->per_count_frac +
                       (int64_t)(((uint64_t)low * scale->per_count_frac) >> 32);
    return scale->zero + count * scale->per_count_whole + fraction;
}
