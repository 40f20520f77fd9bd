#ifndef TIM_MODEL_H
#define TIM_MODEL_H

/* A register model of a general-purpose timer in encoder mode (RM0090 18.3.12) for host tests:
 * QEMU's TIM2-5 count virtual time whatever the slave mode, and TIM1/8 are stubs, so encoder
 * counting cannot be emulated there. The model counts quadrature edges into CNT, up or down,
 * wrapping between 0 and ARR, only when CEN = 1 and SMS = 011 with both inputs mapped straight
 * (CC1S = CC2S = 01); CC1P inverts the direction. */

#include <stdint.h>

#include "stm32f4_regs.h"

typedef struct tim_model {
    stm32f4_tim_regs regs;
} tim_model;

void tim_model_reset(tim_model *m);
/* The encoder moves by `edges` quadrature edges (+: TI1 leads TI2). */
void tim_model_turn(tim_model *m, int32_t edges);

#endif
