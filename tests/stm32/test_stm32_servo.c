/* The DAC, the encoder timers and the velocity-mode HAL on register models. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "dac_model.h"
#include "stm32f4_dac.h"
#include "stm32f4_encoder.h"
#include "stm32f4_servo_hal.h"
#include "tim_model.h"

static const double pi = 3.14159265358979323846;

static void assert_near(double got, double want, double tolerance)
{
    if (!(fabs(got - want) <= tolerance)) {
        fail_msg("%.17g is not within %.3g of %.17g", got, tolerance, want);
    }
}

static void volts_map_to_codes_at_the_ends_and_zero(void **state)
{
    (void)state;
    assert_int_equal(stm32f4_dac_code_for_volts(-5.0f), 1);
    assert_int_equal(stm32f4_dac_code_for_volts(0.0f), 2048);
    assert_int_equal(stm32f4_dac_code_for_volts(5.0f), 4095);
    /* one code is 5/2047 V: half of it rounds away from zero, just under stays */
    float lsb = 5.0f / 2047.0f;
    assert_int_equal(stm32f4_dac_code_for_volts(0.51f * lsb), 2049);
    assert_int_equal(stm32f4_dac_code_for_volts(0.49f * lsb), 2048);
    assert_int_equal(stm32f4_dac_code_for_volts(-0.51f * lsb), 2047);
    assert_int_equal(stm32f4_dac_code_for_volts(-0.49f * lsb), 2048);
    /* the map is symmetric about the zero code */
    for (float v = 0.0f; v <= 5.0f; v += 0.00137f) {
        assert_int_equal(stm32f4_dac_code_for_volts(-v), 4096 - stm32f4_dac_code_for_volts(v));
    }
}

static void volts_beyond_the_stage_clamp_and_nan_is_zero(void **state)
{
    (void)state;
    assert_int_equal(stm32f4_dac_code_for_volts(5.2f), 4095);
    assert_int_equal(stm32f4_dac_code_for_volts(1e30f), 4095);
    assert_int_equal(stm32f4_dac_code_for_volts(-5.2f), 1);
    assert_int_equal(stm32f4_dac_code_for_volts(-INFINITY), 1);
    assert_int_equal(stm32f4_dac_code_for_volts(NAN), 2048);
}

static void every_code_maps_back_within_half_a_step(void **state)
{
    (void)state;
    float lsb = 5.0f / 2047.0f, worst = 0.0f;
    for (float v = -5.0f; v <= 5.0f; v += 0.000731f) {
        uint16_t code = stm32f4_dac_code_for_volts(v);
        float err = fabsf(stm32f4_dac_volts_for_code(code) - v);
        worst = err > worst ? err : worst;
    }
    printf("volts -> code -> volts: worst error %.4g V, half a step %.4g V\n", (double)worst,
           (double)(0.5f * lsb));
    assert_true(worst <= 0.5f * lsb * 1.0001f);
    assert_true(worst > 0.45f * lsb); /* the sweep does reach the rounding boundary */
}

static void enable_brings_the_channel_up_at_zero_volts(void **state)
{
    (void)state;
    dac_model dac;
    dac_model_reset(&dac);
    dac.regs.CR = STM32F4_DAC_CR_EN1 | STM32F4_DAC_CR_BOFF1; /* channel 1 left set up */
    stm32f4_dac_enable(&dac.regs, STM32F4_DAC_CHANNEL_2);
    /* channel 2: enabled, buffer on, no trigger; channel 1 untouched */
    assert_int_equal(dac.regs.CR, STM32F4_DAC_CR_EN1 | STM32F4_DAC_CR_BOFF1 | (1u << 16));
    dac_model_step(&dac);
    assert_int_equal(dac.regs.DOR2, 2048);
    float pin;
    assert_true(dac_model_pin(&dac, 1, &pin));
    /* 2048/4095 of VREF+: the stage's offset, 0 V out */
    assert_near((double)pin, 3.3 * 2048.0 / 4095.0, 1e-6);
}

static void a_write_reaches_dor_after_one_cycle(void **state)
{
    (void)state;
    dac_model dac;
    dac_model_reset(&dac);
    stm32f4_dac_enable(&dac.regs, STM32F4_DAC_CHANNEL_1);
    dac_model_step(&dac);
    stm32f4_dac_write(&dac.regs, STM32F4_DAC_CHANNEL_1, 4095);
    assert_int_equal(dac.regs.DOR1, 2048); /* not yet */
    dac_model_step(&dac);
    assert_int_equal(dac.regs.DOR1, 4095);
    stm32f4_dac_write(&dac.regs, STM32F4_DAC_CHANNEL_1, 0x1FFF); /* 12 bits only */
    dac_model_step(&dac);
    assert_int_equal(dac.regs.DOR1, 0xFFF);
}

static void encoder_unwraps_across_the_16_bit_wrap_both_ways(void **state)
{
    (void)state;
    tim_model tim;
    tim_model_reset(&tim);
    tim.regs.CNT = 1234; /* left over: start must zero it */
    stm32f4_encoder enc;
    stm32f4_encoder_start(&enc, &tim.regs, false, 3);
    assert_int_equal(tim.regs.SMCR & 7u, 3);
    assert_int_equal(tim.regs.CCMR1, 0x3131u); /* CC1S = CC2S = 01, IC1F = IC2F = 3 */
    assert_int_equal(tim.regs.CCER, 0);
    assert_int_equal(tim.regs.ARR, 0xFFFF);
    assert_int_equal(tim.regs.CR1, 1);
    assert_int_equal(stm32f4_encoder_update(&enc), 0);
    /* backwards through 0: CNT wraps to 0xFFFF and below */
    tim_model_turn(&tim, -5);
    assert_int_equal(tim.regs.CNT, 0xFFFB);
    assert_int_equal(stm32f4_encoder_update(&enc), -5);
    /* steps of 32767 (the most a tick may move) go round the counter several times */
    int64_t expect = -5;
    for (int k = 0; k < 7; k++) {
        tim_model_turn(&tim, -32767);
        expect -= 32767;
        assert_int_equal(stm32f4_encoder_update(&enc), expect);
    }
    for (int k = 0; k < 20; k++) {
        tim_model_turn(&tim, 32767);
        expect += 32767;
        assert_int_equal(stm32f4_encoder_update(&enc), expect);
    }
    assert_int_equal(expect, 13 * 32767 - 5); /* beyond 16 bits, and past the start */
    /* more than half a counter between two updates aliases: the reason for every tick */
    tim_model_turn(&tim, 40000);
    assert_int_equal(stm32f4_encoder_update(&enc), expect + 40000 - 65536);
}

static void inverted_encoder_counts_the_other_way(void **state)
{
    (void)state;
    tim_model tim;
    tim_model_reset(&tim);
    stm32f4_encoder enc;
    stm32f4_encoder_start(&enc, &tim.regs, true, 0);
    tim_model_turn(&tim, 100);
    assert_int_equal(stm32f4_encoder_update(&enc), -100);
}

typedef struct rig {
    dac_model dac;
    tim_model tim[2];
    stm32f4_servo_config config;
    stm32f4_servo_hal hal;
} rig;

static void rig_init(rig *r, uint16_t joints)
{
    memset(r, 0, sizeof *r);
    dac_model_reset(&r->dac);
    r->config.joint_count = joints;
    r->config.dac = &r->dac.regs;
    r->config.volts_limit = 5.0f;
    for (int j = 0; j < 2; j++) {
        tim_model_reset(&r->tim[j]);
        r->config.joint[j].encoder_timer = &r->tim[j].regs;
        r->config.joint[j].counts_per_rad = 4.0 * 4096.0 / (2.0 * pi); /* 4096 lines */
        r->config.joint[j].zero_position = 0.25 * j;
    }
}

static void servo_hal_commands_volts_and_reports_radians(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, 2);
    assert_int_equal(stm32f4_servo_hal_open(&r.hal, &r.config), RIG_HAL_OK);
    rig_hal h = stm32f4_servo_hal_as_hal(&r.hal);
    dac_model_step(&r.dac);
    assert_int_equal(r.dac.regs.DOR1, 2048);
    assert_int_equal(r.dac.regs.DOR2, 2048);

    rig_hal_command cmd = {.mode = RIG_OUTPUT_VELOCITY};
    cmd.volts[0] = -5.0f;
    cmd.volts[1] = 1.25f;
    assert_int_equal(h.ops->write_command(h.context, &cmd), RIG_HAL_OK);
    dac_model_step(&r.dac);
    assert_int_equal(r.dac.regs.DOR1, 1);
    assert_int_equal(r.dac.regs.DOR2, 2048 + 512); /* 511.75 rounds to 512 */

    tim_model_turn(&r.tim[0], 4096); /* a quarter turn */
    tim_model_turn(&r.tim[1], -16384);
    rig_hal_feedback fb;
    assert_int_equal(h.ops->read_feedback(h.context, &fb), RIG_HAL_OK);
    assert_int_equal(fb.fresh_mask, 3u);
    /* fixed point (rig_position.h): within a step or two of 2^-32 rad */
    assert_near(rig_pos_to_rad(fb.position[0]), pi / 2.0, 1e-9);
    assert_near(rig_pos_to_rad(fb.position[1]), 0.25 - 2.0 * pi, 1e-9);
}

static void servo_hal_goes_to_zero_volts_on_position_mode_null_and_safe(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, 2);
    r.config.volts_limit = 4.0f;
    assert_int_equal(stm32f4_servo_hal_open(&r.hal, &r.config), RIG_HAL_OK);
    rig_hal h = stm32f4_servo_hal_as_hal(&r.hal);
    rig_hal_command cmd = {.mode = RIG_OUTPUT_VELOCITY};
    cmd.volts[0] = 4.5f; /* beyond the device's 4 V: held at 4 V */
    cmd.volts[1] = -3.0f;
    assert_int_equal(h.ops->write_command(h.context, &cmd), RIG_HAL_OK);
    dac_model_step(&r.dac);
    assert_int_equal(r.dac.regs.DOR1, stm32f4_dac_code_for_volts(4.0f));
    assert_int_equal(r.dac.regs.DOR2, stm32f4_dac_code_for_volts(-3.0f));

    stm32f4_servo_hal_safe(&r.hal);
    dac_model_step(&r.dac);
    assert_int_equal(r.dac.regs.DOR1, 2048);
    assert_int_equal(r.dac.regs.DOR2, 2048);
    float pin;
    assert_true(dac_model_pin(&r.dac, 0, &pin)); /* still driven, at the stage's zero */
    assert_true(stm32f4_dac_volts_for_code((uint16_t)r.dac.regs.DOR1) == 0.0f);

    assert_int_equal(h.ops->write_command(h.context, &cmd), RIG_HAL_OK);
    cmd.mode = RIG_OUTPUT_POSITION;
    assert_int_equal(h.ops->write_command(h.context, &cmd), RIG_HAL_ERR_ARGUMENT);
    dac_model_step(&r.dac);
    assert_int_equal(r.dac.regs.DOR1, 2048);

    cmd.mode = RIG_OUTPUT_VELOCITY;
    assert_int_equal(h.ops->write_command(h.context, &cmd), RIG_HAL_OK);
    assert_int_equal(h.ops->write_command(h.context, NULL), RIG_HAL_OK);
    dac_model_step(&r.dac);
    assert_int_equal(r.dac.regs.DOR2, 2048);
}

static void servo_hal_refuses_what_it_cannot_serve(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, 3); /* two DAC channels */
    assert_int_equal(stm32f4_servo_hal_open(&r.hal, &r.config), RIG_HAL_ERR_ARGUMENT);
    rig_init(&r, 0);
    assert_int_equal(stm32f4_servo_hal_open(&r.hal, &r.config), RIG_HAL_ERR_ARGUMENT);
    rig_init(&r, 1);
    r.config.volts_limit = 5.5f; /* beyond the stage */
    assert_int_equal(stm32f4_servo_hal_open(&r.hal, &r.config), RIG_HAL_ERR_ARGUMENT);
    rig_init(&r, 1);
    r.config.joint[0].counts_per_rad = NAN;
    assert_int_equal(stm32f4_servo_hal_open(&r.hal, &r.config), RIG_HAL_ERR_ARGUMENT);
    rig_init(&r, 1);
    r.config.joint[0].counts_per_rad = INFINITY;
    assert_int_equal(stm32f4_servo_hal_open(&r.hal, &r.config), RIG_HAL_ERR_ARGUMENT);
    rig_init(&r, 1);
    r.config.joint[0].counts_per_rad = 1e-12; /* 2^32 / 1e-12 steps a count: beyond int64 */
    assert_int_equal(stm32f4_servo_hal_open(&r.hal, &r.config), RIG_HAL_ERR_ARGUMENT);
    rig_init(&r, 1);
    r.config.joint[0].counts_per_rad = 1e10;
    assert_int_equal(stm32f4_servo_hal_open(&r.hal, &r.config), RIG_HAL_ERR_ARGUMENT);
    rig_init(&r, 1);
    r.config.joint[0].zero_position = NAN; /* would be RIG_POS_MIN added to every position */
    assert_int_equal(stm32f4_servo_hal_open(&r.hal, &r.config), RIG_HAL_ERR_ARGUMENT);
    rig_init(&r, 1);
    r.config.joint[0].zero_position = -INFINITY;
    assert_int_equal(stm32f4_servo_hal_open(&r.hal, &r.config), RIG_HAL_ERR_ARGUMENT);
    rig_init(&r, 2);
    r.config.joint[1].encoder_timer = NULL;
    assert_int_equal(stm32f4_servo_hal_open(&r.hal, &r.config), RIG_HAL_ERR_ARGUMENT);
    assert_int_equal(r.dac.regs.CR, 0); /* nothing touched */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(volts_map_to_codes_at_the_ends_and_zero),
        cmocka_unit_test(volts_beyond_the_stage_clamp_and_nan_is_zero),
        cmocka_unit_test(every_code_maps_back_within_half_a_step),
        cmocka_unit_test(enable_brings_the_channel_up_at_zero_volts),
        cmocka_unit_test(a_write_reaches_dor_after_one_cycle),
        cmocka_unit_test(encoder_unwraps_across_the_16_bit_wrap_both_ways),
        cmocka_unit_test(inverted_encoder_counts_the_other_way),
        cmocka_unit_test(servo_hal_commands_volts_and_reports_radians),
        cmocka_unit_test(servo_hal_goes_to_zero_volts_on_position_mode_null_and_safe),
        cmocka_unit_test(servo_hal_refuses_what_it_cannot_serve),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
