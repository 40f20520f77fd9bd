#include "stm32f4_dac.h"

uint16_t stm32f4_dac_code_for_volts(float volts)
{
    if (!(volts == volts)) { /* NaN: no libm here, and a NaN must not reach the pin */
        return STM32F4_DAC_ZERO_CODE;
    }
    if (volts > STM32F4_DAC_STAGE_VOLTS) {
        volts = STM32F4_DAC_STAGE_VOLTS;
    } else if (volts < -STM32F4_DAC_STAGE_VOLTS) {
        volts = -STM32F4_DAC_STAGE_VOLTS;
    }
    float steps = volts * STM32F4_DAC_CODES_PER_VOLT; /* within +/-2047 */
    int32_t rounded = steps >= 0.0f ? (int32_t)(steps + 0.5f) : -(int32_t)(0.5f - steps);
    return (uint16_t)((int32_t)STM32F4_DAC_ZERO_CODE + rounded);
}

float stm32f4_dac_volts_for_code(uint16_t code)
{
    return (float)((int32_t)code - (int32_t)STM32F4_DAC_ZERO_CODE) / STM32F4_DAC_CODES_PER_VOLT;
}

static volatile uint32_t *holding_register(stm32f4_dac_regs *dac, stm32f4_dac_channel channel)
{
    return channel == STM32F4_DAC_CHANNEL_1 ? &dac->DHR12R1 : &dac->DHR12R2;
}

void stm32f4_dac_enable(stm32f4_dac_regs *dac, stm32f4_dac_channel channel)
{
    stm32f4_dac_write(dac, channel, STM32F4_DAC_ZERO_CODE);
    uint32_t shift = channel == STM32F4_DAC_CHANNEL_1 ? 0u : STM32F4_DAC_CR_CH2_SHIFT;
    /* BOFF = 0 keeps the output buffer, TEN = 0 takes DHR without a trigger (14.3.2, 14.3.6);
     * no wave, no DMA: every field of the channel but EN is zero. */
    uint32_t cr = dac->CR & ~(STM32F4_DAC_CR_CH1_MASK << shift);
    dac->CR = cr | (STM32F4_DAC_CR_EN1 << shift);
}

void stm32f4_dac_write(stm32f4_dac_regs *dac, stm32f4_dac_channel channel, uint16_t code)
{
    *holding_register(dac, channel) = (uint32_t)code & STM32F4_DAC_DATA_MASK;
}
