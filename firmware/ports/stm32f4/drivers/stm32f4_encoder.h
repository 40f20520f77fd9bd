#ifndef STM32F4_ENCODER_H
#define STM32F4_ENCODER_H

/* A quadrature encoder on a general-purpose timer in encoder mode (RM0090 section 18.3.12):
 * SMS = 011 counts every edge of TI1 and TI2 (4 counts per line), CC1S = CC2S = 01 takes the
 * inputs straight, ARR = 0xFFFF lets the counter wrap through its 16 bits. Each tick the
 * counter is read and the difference to the last reading, taken modulo 2^16, is added to a
 * 64-bit count: correct as long as the joint moves less than 32768 counts per tick, which the
 * caller must ensure by calling stm32f4_encoder_update every tick. TIM2 and TIM5 have 32-bit
 * counters; with ARR = 0xFFFF they wrap at 16 bits like the others, so one path serves all. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_position.h"

#include "stm32f4_regs.h"

typedef struct stm32f4_encoder {
    stm32f4_tim_regs *tim;
    uint16_t last;  /* the counter at the last update */
    int64_t count;  /* counts since start, unwrapped */
} stm32f4_encoder;

/* Stops the timer, sets encoder mode with the given input filter (IC1F/IC2F in TIMx_CCMR1,
 * 0..15) and direction (invert: count the other way), zeroes the counter and starts it. */
void stm32f4_encoder_start(stm32f4_encoder *encoder, stm32f4_tim_regs *tim, bool invert,
                           uint8_t input_filter);

/* Reads the counter and returns the unwrapped count. Integer only: this runs in the tick. */
int64_t stm32f4_encoder_update(stm32f4_encoder *encoder);

/* The one place counts become positions, in the runtime's fixed point (rig_position.h):
 * rig_pos per count as a whole part and a 32-bit fraction, and the position at count 0, set
 * once from doubles (stm32f4_encoder_scale_init, at open); per tick integer only. */
typedef struct stm32f4_encoder_scale {
    int64_t per_count_whole;  /* floor(2^32 rad_per_count) */
    uint32_t per_count_frac;  /* the rest, in 2^-32 of a rig_pos step */
    rig_pos zero;             /* the position at count 0 */
} stm32f4_encoder_scale;

void stm32f4_encoder_scale_init(stm32f4_encoder_scale *scale, double rad_per_count,
                                double zero_rad);
/* zero + count x rad_per_count, within one step of 2^-32 rad (floor of the fraction's part). */
rig_pos stm32f4_encoder_position(int64_t count, const stm32f4_encoder_scale *scale);

#endif
