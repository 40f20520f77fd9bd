/* The simulated servo of eq. (4) against its analytic responses, and the sim HAL's options. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "rig_plant.h"
#include "rig_sim_hal.h"

/* Unit step of Kp Kv / (s^2 + Kv s + Kp Kv) from rest. */
static double analytic_step(double kp, double kv, double t)
{
    double disc = kv * kv - 4.0 * kp * kv;
    if (disc > 0.0) {
        double p1 = 0.5 * (-kv + sqrt(disc)), p2 = 0.5 * (-kv - sqrt(disc));
        return 1.0 + (p2 * exp(p1 * t) - p1 * exp(p2 * t)) / (p1 - p2);
    }
    double sigma = 0.5 * kv, wd = 0.5 * sqrt(-disc);
    return 1.0 - exp(-sigma * t) * (cos(wd * t) + sigma / wd * sin(wd * t));
}

static double worst_step_error(double kp, double kv, double period)
{
    rig_plant plant;
    assert_int_equal(rig_plant_init(&plant, kp, kv, period, 0.0), 0);
    double worst = 0.0;
    for (int k = 1; k <= 400; k++) {
        rig_plant_step_position(&plant, 1.0);
        double error = fabs(plant.position - analytic_step(kp, kv, k * period));
        worst = error > worst ? error : worst;
    }
    return worst;
}

static void position_mode_matches_analytic_step_response(void **state)
{
    (void)state;
    const double periods[] = {0.0005, 0.001, 0.004, 0.02};
    for (size_t i = 0; i < 4; i++) {
        double overdamped = worst_step_error(23.0, 150.0, periods[i]);
        double underdamped = worst_step_error(100.0, 50.0, periods[i]);
        printf("# T = %.4f s: max |theta - analytic| %.2e (paper gains), %.2e (underdamped)\n",
               periods[i], overdamped, underdamped);
        assert_true(overdamped < 2e-13); /* measured 2.4e-14 */
        assert_true(underdamped < 2e-13); /* measured 2.3e-14 */
    }
}

static void velocity_mode_matches_analytic_response(void **state)
{
    (void)state;
    const double kv = 150.0, w = 0.8, period = 0.001;
    rig_plant plant;
    rig_plant_init(&plant, 23.0, kv, period, 0.25);
    double worst = 0.0;
    for (int k = 1; k <= 300; k++) {
        rig_plant_step_velocity(&plant, w);
        double t = k * period;
        double position = 0.25 + w * t - w * (1.0 - exp(-kv * t)) / kv;
        double velocity = w * (1.0 - exp(-kv * t));
        worst = fmax(worst, fmax(fabs(plant.position - position), fabs(plant.velocity - velocity)));
    }
    printf("# velocity loop: max error against the analytic ramp response %.2e\n", worst);
    assert_true(worst < 5e-14); /* measured 5.8e-15 */
}

static void plant_refuses_bad_parameters(void **state)
{
    (void)state;
    rig_plant plant;
    assert_int_equal(rig_plant_init(&plant, 0.0, 150.0, 0.001, 0.0), -1);
    assert_int_equal(rig_plant_init(&plant, 23.0, NAN, 0.001, 0.0), -1);
    assert_int_equal(rig_plant_init(&plant, 23.0, 150.0, -0.001, 0.0), -1);
    assert_int_equal(rig_plant_init(&plant, 23.0, 150.0, 0.001, INFINITY), -1);
}

static rig_sim_config one_joint(rig_output_mode mode)
{
    rig_sim_config c;
    memset(&c, 0, sizeof c);
    c.joint_count = 1;
    c.period_s = 0.001;
    c.mode = mode;
    c.joint[0].kp = 23.0;
    c.joint[0].kv = 150.0;
    c.joint[0].velocity_per_volt = 0.5;
    c.joint[0].dac_range_volts = 5.0;
    return c;
}

static rig_hal_feedback tick(rig_hal hal, const rig_hal_command *cmd)
{
    rig_hal_feedback fb;
    hal.ops->read_feedback(hal.context, &fb);
    hal.ops->write_command(hal.context, cmd);
    return fb;
}

static void sim_advances_only_between_command_and_next_read(void **state)
{
    (void)state;
    rig_sim sim;
    rig_sim_config c = one_joint(RIG_OUTPUT_POSITION);
    assert_int_equal(rig_sim_init(&sim, &c, NULL), 0);
    rig_hal hal = rig_sim_hal(&sim);
    rig_hal_feedback fb;
    hal.ops->read_feedback(hal.context, &fb);
    hal.ops->read_feedback(hal.context, &fb); /* no command: no time passes */
    assert_true(fb.position[0] == 0);
    assert_int_equal(fb.fresh_mask, 1);
    rig_hal_command cmd = {.mode = RIG_OUTPUT_POSITION, .position = {(rig_pos)RIG_POS_ONE_RAD}}; /* 1 rad */
    hal.ops->write_command(hal.context, &cmd);
    hal.ops->read_feedback(hal.context, &fb);
    /* measured 6.9e-17 */
    /* the runtime's fixed point: within half a step (2^-33 rad) of the plant's double */
    assert_true(fabs(rig_pos_to_rad(fb.position[0]) - analytic_step(23.0, 150.0, 0.001)) <
                0.5 / RIG_POS_ONE_RAD + 5e-16);
    assert_int_equal(sim.steps, 1);
}

static void dac_quantises_and_clamps(void **state)
{
    (void)state;
    rig_sim_joint_config j = {.dac_range_volts = 5.0, .dac_bits = 12};
    double lsb = 10.0 / 4096.0;
    assert_true(fabs(rig_sim_dac_output(&j, 1.0) - round(1.0 / lsb) * lsb) < 1e-15);
    assert_true(rig_sim_dac_output(&j, 7.0) == 5.0);
    assert_true(rig_sim_dac_output(&j, -9.0) == -5.0);
    j.dac_bits = 0;
    assert_true(rig_sim_dac_output(&j, 1.2345) == 1.2345);
}

static void encoder_quantises_feedback(void **state)
{
    (void)state;
    rig_sim sim;
    rig_sim_config c = one_joint(RIG_OUTPUT_POSITION);
    c.joint[0].initial_position = 0.0123;
    c.joint[0].encoder_counts_per_rev = 4096;
    rig_sim_init(&sim, &c, NULL);
    rig_hal hal = rig_sim_hal(&sim);
    rig_hal_feedback fb;
    hal.ops->read_feedback(hal.context, &fb);
    double count = 2.0 * 3.14159265358979323846 / 4096.0;
    assert_true(fabs(rig_pos_to_rad(fb.position[0]) - 8.0 * count) < 0.5 / RIG_POS_ONE_RAD + 1e-15);
    assert_true(rig_sim_position(&sim, 0) == 0.0123);
}

static void velocity_mode_scales_volts_to_speed(void **state)
{
    (void)state;
    rig_sim sim;
    rig_sim_config c = one_joint(RIG_OUTPUT_VELOCITY);
    rig_sim_init(&sim, &c, NULL);
    rig_hal hal = rig_sim_hal(&sim);
    rig_hal_command cmd = {.mode = RIG_OUTPUT_VELOCITY, .volts = {2.0f}};
    for (int k = 0; k < 200; k++) tick(hal, &cmd);
    rig_hal_feedback fb;
    hal.ops->read_feedback(hal.context, &fb);
    /* 2 V x 0.5 rad/s/V = 1 rad/s once the velocity loop has settled (Kv = 150/s). */
    /* exp(-30) = 9.4e-14 left to settle */
    assert_true(fabs(rig_sim_velocity(&sim, 0) - 1.0) < 1e-12);
    cmd.volts[0] = 20.0f; /* beyond the DAC: clamps at 5 V */
    for (int k = 0; k < 200; k++) tick(hal, &cmd);
    assert_true(fabs(rig_sim_velocity(&sim, 0) - 2.5) < 1e-12); /* measured 1.6e-13 */
}

static void drive_velocity_limit_caps_speed(void **state)
{
    (void)state;
    rig_sim sim;
    rig_sim_config c = one_joint(RIG_OUTPUT_POSITION);
    c.joint[0].drive_velocity_limit = 0.3;
    rig_sim_init(&sim, &c, NULL);
    rig_hal hal = rig_sim_hal(&sim);
    rig_hal_command cmd = {.mode = RIG_OUTPUT_POSITION, .position = {2 * (rig_pos)RIG_POS_ONE_RAD}}; /* 2 rad */
    double fastest = 0.0;
    for (int k = 0; k < 500; k++) {
        tick(hal, &cmd);
        fastest = fmax(fastest, fabs(rig_sim_velocity(&sim, 0)));
    }
    printf("# drive limited to 0.3 rad/s: fastest %.6f rad/s\n", fastest);
    assert_true(fastest <= 0.3 + 1e-9);
    assert_true(fastest > 0.29);
}

static void torque_limit_caps_acceleration(void **state)
{
    (void)state;
    const rig_output_mode modes[] = {RIG_OUTPUT_POSITION, RIG_OUTPUT_VELOCITY};
    for (int m = 0; m < 2; m++) {
        rig_sim sim;
        rig_sim_config c = one_joint(modes[m]);
        c.joint[0].accel_saturation = 4.0;
        rig_sim_init(&sim, &c, NULL);
        rig_hal hal = rig_sim_hal(&sim);
        rig_hal_command cmd = {.mode = modes[m], .position = {(rig_pos)RIG_POS_ONE_RAD}, .volts = {2.0f}};
        double previous = 0.0, peak = 0.0;
        for (int k = 0; k < 300; k++) {
            tick(hal, &cmd);
            double v = rig_sim_velocity(&sim, 0);
            peak = fmax(peak, fabs(v - previous) / 0.001);
            previous = v;
        }
        printf("# torque limit 4 rad/s^2 (%s mode): peak acceleration %.6f rad/s^2\n",
               m ? "velocity" : "position", peak);
        assert_true(peak <= 4.0 + 1e-9);
        assert_true(peak > 3.99);
    }
}

static void silent_and_faulted_joints_are_reported(void **state)
{
    (void)state;
    rig_sim sim;
    rig_sim_config c = one_joint(RIG_OUTPUT_POSITION);
    c.joint_count = 2;
    c.joint[1] = c.joint[0];
    rig_sim_init(&sim, &c, NULL);
    rig_hal hal = rig_sim_hal(&sim);
    rig_hal_feedback fb;
    sim.silent_mask = 2;
    assert_int_equal(hal.ops->read_feedback(hal.context, &fb), RIG_HAL_OK);
    assert_int_equal(fb.fresh_mask, 1);
    sim.silent_mask = 0;
    sim.drive_fault_mask = 1;
    sim.drive_fault_code = 0x7500;
    assert_int_equal(hal.ops->read_feedback(hal.context, &fb), RIG_HAL_ERR_DRIVE);
    assert_int_equal(fb.drive_fault_mask, 1);
    assert_int_equal(fb.drive_fault_code[0], 0x7500);
}

static void sim_refuses_unusable_joint(void **state)
{
    (void)state;
    rig_sim sim;
    rig_sim_config c = one_joint(RIG_OUTPUT_VELOCITY);
    c.joint_count = 2;
    c.joint[1] = c.joint[0];
    c.joint[1].velocity_per_volt = 0.0;
    int bad = 99;
    assert_int_equal(rig_sim_init(&sim, &c, &bad), -1);
    assert_int_equal(bad, 1);
    c.joint_count = 0;
    assert_int_equal(rig_sim_init(&sim, &c, &bad), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(position_mode_matches_analytic_step_response),
        cmocka_unit_test(velocity_mode_matches_analytic_response),
        cmocka_unit_test(plant_refuses_bad_parameters),
        cmocka_unit_test(sim_advances_only_between_command_and_next_read),
        cmocka_unit_test(dac_quantises_and_clamps),
        cmocka_unit_test(encoder_quantises_feedback),
        cmocka_unit_test(velocity_mode_scales_volts_to_speed),
        cmocka_unit_test(drive_velocity_limit_caps_speed),
        cmocka_unit_test(torque_limit_caps_acceleration),
        cmocka_unit_test(silent_and_faulted_joints_are_reported),
        cmocka_unit_test(sim_refuses_unusable_joint),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
