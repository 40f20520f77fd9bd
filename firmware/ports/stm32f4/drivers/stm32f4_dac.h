#ifndef STM32F4_DAC_H
#define STM32F4_DAC_H

/* The F405's 12-bit DAC (RM0090 section 14) as two +/-5 V outputs: each channel 12-bit
 * right-aligned (DHR12Rx), output buffer on, no trigger, so a write reaches the pin one APB1
 * cycle later (14.3.4). The board's analogue stage (docs/stm32-drivers.md) maps the DAC's
 * 0..VREF+ to +/-5 V so that:
 *
 *     volts = (code - 2048) * 5 V / 2047        code 1 -> -5 V, 2048 -> 0 V, 4095 -> +5 V
 *
 * Code 0 (-5.0024 V) is never written. Float only: this runs in the tick. */

#include <stdint.h>

#include "stm32f4_regs.h"

#define STM32F4_DAC_ZERO_CODE 2048u  /* 0 V out of the stage: the safe output */
#define STM32F4_DAC_MIN_CODE 1u      /* -5 V */
#define STM32F4_DAC_MAX_CODE 4095u   /* +5 V */
#define STM32F4_DAC_STAGE_VOLTS 5.0f /* the stage spans +/- this */
#define STM32F4_DAC_CODES_PER_VOLT (2047.0f / 5.0f)

typedef enum stm32f4_dac_channel {
    STM32F4_DAC_CHANNEL_1 = 0, /* PA4 */
    STM32F4_DAC_CHANNEL_2 = 1  /* PA5 */
} stm32f4_dac_channel;

/* The code for a voltage at the stage's output: rounded to the nearest code (half away from
 * zero), clamped to +/-5 V; NaN gives the zero code. */
uint16_t stm32f4_dac_code_for_volts(float volts);

/* The stage's output for a code (the inverse, for reports and tests). */
float stm32f4_dac_volts_for_code(uint16_t code);

/* Writes the zero code, then enables the channel with its output buffer and no trigger, so
 * the output comes up at 0 V. The rest of CR (the other channel) is kept. */
void stm32f4_dac_enable(stm32f4_dac_regs *dac, stm32f4_dac_channel channel);

/* Writes a 12-bit code (masked to 12 bits) to the channel's DHR12Rx. */
void stm32f4_dac_write(stm32f4_dac_regs *dac, stm32f4_dac_channel channel, uint16_t code);

#endif
