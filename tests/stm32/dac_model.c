#include "dac_model.h"

#include <string.h>

void dac_model_reset(dac_model *m)
{
    memset(m, 0, sizeof *m); /* every DAC register resets to 0 (14.5) */
    m->vref = 3.3f;
}

void dac_model_step(dac_model *m)
{
    /* 14.3.4: without a trigger (TENx = 0) DHR is copied to DOR on the next APB1 cycle */
    if (!(m->regs.CR & STM32F4_DAC_CR_TEN1)) {
        m->regs.DOR1 = m->regs.DHR12R1 & STM32F4_DAC_DATA_MASK;
    }
    if (!(m->regs.CR & (STM32F4_DAC_CR_TEN1 << STM32F4_DAC_CR_CH2_SHIFT))) {
        m->regs.DOR2 = m->regs.DHR12R2 & STM32F4_DAC_DATA_MASK;
    }
}

bool dac_model_pin(const dac_model *m, unsigned channel, float *volts)
{
    uint32_t shift = channel == 0 ? 0u : STM32F4_DAC_CR_CH2_SHIFT;
    if (!(m->regs.CR & (STM32F4_DAC_CR_EN1 << shift))) {
        return false;
    }
    uint32_t dor = channel == 0 ? m->regs.DOR1 : m->regs.DOR2;
    *volts = m->vref * (float)dor / 4095.0f; /* 14.3.5 */
    return true;
}
