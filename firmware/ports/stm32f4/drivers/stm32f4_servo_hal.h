#ifndef STM32F4_SERVO_HAL_H
#define STM32F4_SERVO_HAL_H

/* The paper's set-up on the F405 (RIG_OUTPUT_VELOCITY): per joint, a velocity command as a
 * voltage through the on-chip DAC and the +/-5 V stage (stm32f4_dac.h), and the position from
 * a quadrature encoder on a timer (stm32f4_encoder.h), behind the rig_hal interface.
 *
 * The F405 has two DAC channels, so this back-end serves at most two joints: joint 0 on
 * channel 1 (PA4), joint 1 on channel 2 (PA5). A six-joint arm in velocity mode needs external
 * DACs (not built); with CiA 402 drives the arm runs in position mode over bxCAN instead
 * (stm32f4_bxcan.h), which has no such limit.
 *
 *   read_feedback:  updates every encoder and converts its count to the runtime's fixed point
 *                   (stm32f4_encoder_position), integer only; every joint fresh.
 *   write_command:  volts -> code -> DHR12Rx; a NULL command writes 0 V. Position mode is
 *                   RIG_HAL_ERR_ARGUMENT (and the outputs go to 0 V).
 *
 * The port must have enabled the DAC and timer clocks (RCC APB1ENR) and set the pins (PA4/PA5
 * analogue, the encoder inputs to their timer's alternate function) before open. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_hal.h"
#include "stm32f4_dac.h"
#include "stm32f4_encoder.h"

#define STM32F4_SERVO_MAX_JOINTS 2u

typedef struct stm32f4_servo_joint_config {
    stm32f4_tim_regs *encoder_timer;
    double counts_per_rad;   /* encoder counts (4 per line) per joint radian, 1e-3 to 1e9 */
    double zero_position;    /* rad: the joint's position when the counter starts (homing) */
    bool invert_encoder;
    uint8_t input_filter;    /* IC1F/IC2F, 0..15 */
} stm32f4_servo_joint_config;

typedef struct stm32f4_servo_config {
    uint16_t joint_count;    /* 1..STM32F4_SERVO_MAX_JOINTS */
    stm32f4_dac_regs *dac;
    float volts_limit;       /* the device's bound, 0 < volts_limit <= 5 V (the stage's) */
    stm32f4_servo_joint_config joint[STM32F4_SERVO_MAX_JOINTS];
} stm32f4_servo_config;

typedef struct stm32f4_servo_hal {
    stm32f4_servo_config config;
    stm32f4_encoder encoder[STM32F4_SERVO_MAX_JOINTS];
    stm32f4_encoder_scale scale[STM32F4_SERVO_MAX_JOINTS]; /* from counts_per_rad, at open */
    uint16_t code[STM32F4_SERVO_MAX_JOINTS];        /* the last code written */
} stm32f4_servo_hal;

/* Checks the configuration, enables the DAC channels at 0 V and starts the encoders.
 * Returns RIG_HAL_OK, or RIG_HAL_ERR_ARGUMENT (nothing touched) when the configuration is not
 * usable: no joints or more than two, a missing register block, counts_per_rad outside
 * [1e-3, 1e9], a zero_position not finite or beyond 2^28 rad, a volts_limit outside (0, 5]. */
int stm32f4_servo_hal_open(stm32f4_servo_hal *hal, const stm32f4_servo_config *config);

rig_hal stm32f4_servo_hal_as_hal(stm32f4_servo_hal *hal);

/* 0 V on every channel: the zero code, with the channels left enabled (a disabled channel
 * leaves the stage's input undriven, and 0 V there is -5 V out). For close, the fault handlers, and any state where
 * the runtime does not command. No floating point. */
void stm32f4_servo_hal_safe(stm32f4_servo_hal *hal);

#endif
