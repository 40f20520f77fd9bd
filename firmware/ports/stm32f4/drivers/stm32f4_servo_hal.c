#include "stm32f4_servo_hal.h"

#include <string.h>

static bool usable_scale(double counts_per_rad)
{
    /* Within what an encoder can be, without libm (NaN fails the comparison): at least 1e-3
     * counts per radian keeps the Q32 steps per count (2^32 / counts_per_rad, 4.3e12 at
     * most) far inside int64 (below 4.7e-10 the conversion would overflow); at most 1e9
     * (more than any encoder's) keeps a count at least 4 steps of 2^-32 rad. */
    return counts_per_rad >= 1e-3 && counts_per_rad <= 1e9;
}

static bool usable_zero(double zero_rad)
{
    /* finite and within rig_pos's range (2^28 rad): NaN fails the comparison, and so would
     * become RIG_POS_MIN, an offset every position would carry */
    return zero_rad > -268435456.0 && zero_rad < 268435456.0;
}

static bool usable(const stm32f4_servo_config *config)
{
    if (config->joint_count == 0 || config->joint_count > STM32F4_SERVO_MAX_JOINTS ||
        config->dac == NULL) {
        return false;
    }
    if (!(config->volts_limit > 0.0f && config->volts_limit <= STM32F4_DAC_STAGE_VOLTS)) {
        return false;
    }
    for (uint16_t j = 0; j < config->joint_count; j++) {
        const stm32f4_servo_joint_config *c = &config->joint[j];
        if (c->encoder_timer == NULL || !usable_scale(c->counts_per_rad) ||
            !usable_zero(c->zero_position) || c->input_filter > 15u) {
            return false;
        }
    }
    return true;
}

static stm32f4_dac_channel channel_of(uint16_t joint)
{
    return joint == 0 ? STM32F4_DAC_CHANNEL_1 : STM32F4_DAC_CHANNEL_2;
}

int stm32f4_servo_hal_open(stm32f4_servo_hal *hal, const stm32f4_servo_config *config)
{
    if (!usable(config)) {
        return RIG_HAL_ERR_ARGUMENT;
    }
    memset(hal, 0, sizeof *hal);
    hal->config = *config;
    for (uint16_t j = 0; j < config->joint_count; j++) {
        const stm32f4_servo_joint_config *c = &config->joint[j];
        stm32f4_encoder_scale_init(&hal->scale[j], 1.0 / c->counts_per_rad, c->zero_position);
        hal->code[j] = STM32F4_DAC_ZERO_CODE;
        stm32f4_dac_enable(config->dac, channel_of(j));
        stm32f4_encoder_start(&hal->encoder[j], c->encoder_timer, c->invert_encoder,
                              c->input_filter);
    }
    return RIG_HAL_OK;
}

void stm32f4_servo_hal_safe(stm32f4_servo_hal *hal)
{
    for (uint16_t j = 0; j < hal->config.joint_count; j++) {
        hal->code[j] = STM32F4_DAC_ZERO_CODE;
        stm32f4_dac_write(hal->config.dac, channel_of(j), STM32F4_DAC_ZERO_CODE);
    }
}

static int read_feedback(void *context, rig_hal_feedback *feedback)
{
    stm32f4_servo_hal *hal = context;
    memset(feedback, 0, sizeof *feedback);
    for (uint16_t j = 0; j < hal->config.joint_count; j++) {
        int64_t count = stm32f4_encoder_update(&hal->encoder[j]);
        feedback->position[j] = stm32f4_encoder_position(count, &hal->scale[j]);
        feedback->fresh_mask |= 1u << j;
    }
    return RIG_HAL_OK;
}

static int write_command(void *context, const rig_hal_command *command)
{
    stm32f4_servo_hal *hal = context;
    if (command == NULL || command->mode != RIG_OUTPUT_VELOCITY) {
        stm32f4_servo_hal_safe(hal);
        return command == NULL ? RIG_HAL_OK : RIG_HAL_ERR_ARGUMENT;
    }
    float limit = hal->config.volts_limit;
    for (uint16_t j = 0; j < hal->config.joint_count; j++) {
        float volts = command->volts[j];
        /* The runtime hands volts within the bound already; the clamp keeps a broken caller
         * inside the device's limit too (a NaN becomes 0 V in the conversion). */
        volts = volts > limit ? limit : (volts < -limit ? -limit : volts);
        hal->code[j] = stm32f4_dac_code_for_volts(volts);
        stm32f4_dac_write(hal->config.dac, channel_of(j), hal->code[j]);
    }
    return RIG_HAL_OK;
}

static const rig_hal_ops ops = {
    .read_feedback = read_feedback,
    .write_command = write_command,
};

rig_hal stm32f4_servo_hal_as_hal(stm32f4_servo_hal *hal)
{
    rig_hal h = {.ops = &ops, .context = hal};
    return h;
}
