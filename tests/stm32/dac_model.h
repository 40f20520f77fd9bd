#ifndef DAC_MODEL_H
#define DAC_MODEL_H

/* A register model of the DAC (RM0090 section 14) for host tests; QEMU's netduinoplus2 stubs
 * the DAC (reads 0, ignores writes). It implements what the driver relies on: with TENx = 0,
 * DHR12Rx moves to DORx one APB1 cycle after the write (14.3.4), one step here; the pin shows
 * VREF+ x DOR / 4095 while the channel is enabled (14.3.5), and nothing driven when not. */

#include <stdbool.h>

#include "stm32f4_regs.h"

typedef struct dac_model {
    stm32f4_dac_regs regs;
    float vref;     /* VREF+, V */
} dac_model;

void dac_model_reset(dac_model *m);
void dac_model_step(dac_model *m);
/* The pin voltage of channel 0 or 1; false when the channel is disabled (undriven). */
bool dac_model_pin(const dac_model *m, unsigned channel, float *volts);

#endif
