/* The discretised compensator of eq. (15): its design, its error against the continuous
 * design, and the float32 tick against a double-precision reference filter. */
#include <complex.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <cmocka.h>

#include "rig_compensator.h"
#include "rig_plant.h"

#define KP 23.0
#define KV 150.0
#define MU -60.0
#define T 0.001
#define PI 3.14159265358979323846

static double complex imaginary(double x)
{
    return CMPLX(0.0, x);
}

/* A minimum-jerk move: smooth position, velocity and acceleration. */
static double move(double t)
{
    const double amplitude = 0.5, duration = 0.6;
    if (t <= 0.0) return 0.0;
    if (t >= duration) return amplitude;
    double s = t / duration;
    return amplitude * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

/* x'' + a1 x' + a0 x = r(t), output c0 x + c1 x' + d r: one RK4 step of length h at t. */
typedef struct {
    double a1, a0, c1, c0, d;
    double x1, x2;
} second_order;

static void rk4(second_order *f, double t, double h)
{
    double k1a = f->x2, k1b = move(t) - f->a0 * f->x1 - f->a1 * f->x2;
    double x1 = f->x1 + 0.5 * h * k1a, x2 = f->x2 + 0.5 * h * k1b;
    double k2a = x2, k2b = move(t + 0.5 * h) - f->a0 * x1 - f->a1 * x2;
    x1 = f->x1 + 0.5 * h * k2a;
    x2 = f->x2 + 0.5 * h * k2b;
    double k3a = x2, k3b = move(t + 0.5 * h) - f->a0 * x1 - f->a1 * x2;
    x1 = f->x1 + h * k3a;
    x2 = f->x2 + h * k3b;
    double k4a = x2, k4b = move(t + h) - f->a0 * x1 - f->a1 * x2;
    f->x1 += h / 6.0 * (k1a + 2 * k2a + 2 * k3a + k4a);
    f->x2 += h / 6.0 * (k1b + 2 * k2b + 2 * k3b + k4b);
}

static double output(const second_order *f, double t)
{
    return f->c0 * f->x1 + f->c1 * f->x2 + f->d * move(t);
}

/* Continuous F(s) of eq. (15) as d + (c1 s + c0) / (s^2 + a1 s + a0). */
static second_order continuous_compensator(void)
{
    double a1 = -(MU + MU), a0 = MU * MU, k = MU * MU / (KP * KV);
    second_order f = {a1, a0, k * (KV - a1), k * (KP * KV - a0), k, 0.0, 0.0};
    return f;
}

/* The target of the design: F G = mu1 mu2 / ((s - mu1)(s - mu2)). */
static second_order desired_response(void)
{
    second_order f = {-(MU + MU), MU * MU, 0.0, MU * MU, 0.0, 0.0, 0.0};
    return f;
}

static void zeros_sit_on_the_sampled_plant_poles(void **state)
{
    (void)state;
    rig_compensator_design d;
    assert_int_equal(rig_compensator_design_matched(KP, KV, MU, MU, T, &d), 0);
    double root = sqrt(KV * KV - 4.0 * KP * KV);
    double p1 = 0.5 * (-KV + root), p2 = 0.5 * (-KV - root);
    double z[2] = {exp(p1 * T), exp(p2 * T)};
    for (int i = 0; i < 2; i++) {
        double numerator = d.b0 * z[i] * z[i] + d.b1 * z[i] + d.b2;
        assert_true(fabs(numerator) < 1e-12);
    }
    double pole = exp(MU * T);
    assert_true(fabs(pole * pole + d.a1 * pole + d.a2) < 1e-12);
    double dc = (d.b0 + d.b1 + d.b2) / (1.0 + d.a1 + d.a2);
    assert_true(fabs(dc - 1.0) < 1e-12);
}

static void handles_complex_servo_poles(void **state)
{
    (void)state;
    /* Kv^2 < 4 Kp Kv: an underdamped servo; the zeros are a complex pair. */
    rig_compensator_design d;
    assert_int_equal(rig_compensator_design_matched(100.0, 50.0, -80.0, -90.0, T, &d), 0);
    double complex p = -25.0 + imaginary(sqrt(100.0 * 50.0 - 625.0));
    double complex z = cexp(p * T);
    assert_true(cabs(d.b0 * z * z + d.b1 * z + d.b2) < 1e-12);
}

static void frequency_response_follows_the_continuous_design(void **state)
{
    (void)state;
    rig_compensator_design d;
    rig_compensator_design_matched(KP, KV, MU, MU, T, &d);
    const double hz[] = {0.5, 1.0, 2.0, 5.0, 10.0, 20.0};
    double worst = 0.0;
    for (size_t i = 0; i < sizeof hz / sizeof hz[0]; i++) {
        double w = 2.0 * PI * hz[i];
        double complex s = imaginary(w), z = cexp(s * T);
        double complex continuous = MU * MU * (s * s + KV * s + KP * KV) /
                                    (KP * KV * (s - MU) * (s - MU));
        double complex discrete = (d.b0 * z * z + d.b1 * z + d.b2) / (z * z + d.a1 * z + d.a2);
        double error = cabs(discrete - continuous) / cabs(continuous);
        printf("# |F(e^jwT) - F(jw)| / |F(jw)| at %5.1f Hz: %.2e\n", hz[i], error);
        if (hz[i] <= 10.0 && error > worst) worst = error;
    }
    assert_true(worst < 0.05);
}

static void time_response_error_against_the_continuous_design(void **state)
{
    (void)state;
    rig_compensator comp;
    assert_int_equal(rig_compensator_init(&comp, RIG_COMPENSATOR_POLE_ZERO, KP, KV, MU, MU, T), 0);
    rig_compensator_reset(&comp, 0.0);
    second_order f = continuous_compensator();
    const int fine = 50;
    double worst = 0.0, peak_correction = 0.0;
    for (int k = 0; k < 1000; k++) {
        double t = k * T;
        double u = rig_compensator_step(&comp, move(t));
        double error = fabs(u - output(&f, t));
        worst = error > worst ? error : worst;
        double correction = fabs(u - move(t));
        peak_correction = correction > peak_correction ? correction : peak_correction;
        for (int i = 0; i < fine; i++) rk4(&f, t + i * T / fine, T / fine);
    }
    printf("# compensator output vs continuous F(s): max error %.3e rad, peak correction "
           "u - r %.3e rad (%.1f %%)\n", worst, peak_correction, 100.0 * worst / peak_correction);
    assert_true(worst < 0.1 * peak_correction);
}

static void compensated_servo_follows_the_designed_response(void **state)
{
    (void)state;
    rig_compensator comp;
    rig_compensator_init(&comp, RIG_COMPENSATOR_POLE_ZERO, KP, KV, MU, MU, T);
    rig_compensator_reset(&comp, 0.0);
    rig_plant plant;
    rig_plant_init(&plant, KP, KV, T, 0.0);
    second_order m = desired_response();
    double worst = 0.0, worst_lag = 0.0;
    for (int k = 0; k < 1000; k++) {
        double t = k * T;
        double target = output(&m, t);
        double error = fabs(plant.position - target);
        worst = error > worst ? error : worst;
        double lag = fabs(plant.position - move(t));
        worst_lag = lag > worst_lag ? lag : worst_lag;
        rig_plant_step_position(&plant, rig_compensator_step(&comp, move(t)));
        for (int i = 0; i < 50; i++) rk4(&m, t + i * T / 50, T / 50);
    }
    printf("# servo with F(z) vs mu1 mu2/((s-mu1)(s-mu2)): max error %.3e rad; its lag behind "
           "r: %.3e rad\n", worst, worst_lag);
    assert_true(worst < 0.05 * worst_lag);
}

/* What the tick would do without the increment form: float32 direct form on r itself. */
typedef struct {
    float b0, b1, b2, a1, a2, x1, x2, y1, y2;
} naive_float_filter;

static float naive_step(naive_float_filter *f, float x)
{
    float y = f->b0 * x + f->b1 * f->x1 + f->b2 * f->x2 - f->a1 * f->y1 - f->a2 * f->y2;
    f->x2 = f->x1; f->x1 = x; f->y2 = f->y1; f->y1 = y;
    return y;
}

static void float32_increment_form_matches_double_filter(void **state)
{
    (void)state;
    rig_compensator_design d;
    rig_compensator_design_matched(KP, KV, MU, MU, T, &d);
    rig_compensator comp;
    rig_compensator_init(&comp, RIG_COMPENSATOR_POLE_ZERO, KP, KV, MU, MU, T);
    const double offset = 2.9; /* far from zero, where a float32 radian is 2.4e-7 coarse */
    rig_compensator_reset(&comp, offset);
    naive_float_filter naive = {(float)d.b0, (float)d.b1, (float)d.b2, (float)d.a1, (float)d.a2,
                                (float)offset, (float)offset, (float)offset, (float)offset};
    double x1 = 0.0, x2 = 0.0, y1 = 0.0, y2 = 0.0; /* double direct form on r - offset */
    double worst = 0.0, worst_naive = 0.0;
    for (int k = 0; k < 5000; k++) {
        double r = offset + move((k % 1500) * T) * (k / 1500 % 2 ? -1.0 : 1.0);
        double x = r - offset;
        double y = d.b0 * x + d.b1 * x1 + d.b2 * x2 - d.a1 * y1 - d.a2 * y2;
        x2 = x1; x1 = x; y2 = y1; y1 = y;
        double error = fabs(rig_compensator_step(&comp, r) - (offset + y));
        worst = error > worst ? error : worst;
        double naive_error = fabs((double)naive_step(&naive, (float)r) - (offset + y));
        worst_naive = naive_error > worst_naive ? naive_error : worst_naive;
    }
    printf("# float32 tick vs double filter: max difference %.3e rad (float32 on r itself: "
           "%.3e rad)\n", worst, worst_naive);
    assert_true(worst < 2e-6);
    assert_true(worst < 0.1 * worst_naive);
}

static void disabled_compensator_passes_reference_through(void **state)
{
    (void)state;
    rig_compensator comp;
    assert_int_equal(rig_compensator_init(&comp, RIG_COMPENSATOR_OFF, 0.0, 0.0, 0.0, 0.0, 0.0), 0);
    for (int k = 0; k < 10; k++) {
        assert_true(rig_compensator_step(&comp, 0.1 * k) == 0.1 * k);
    }
}

static void refuses_unusable_parameters(void **state)
{
    (void)state;
    rig_compensator comp;
    assert_int_equal(rig_compensator_init(&comp, RIG_COMPENSATOR_POLE_ZERO, 0.0, KV, MU, MU, T), -1);
    assert_int_equal(rig_compensator_init(&comp, RIG_COMPENSATOR_POLE_ZERO, KP, -1.0, MU, MU, T), -1);
    assert_int_equal(rig_compensator_init(&comp, RIG_COMPENSATOR_POLE_ZERO, KP, KV, 60.0, MU, T), -1);
    assert_int_equal(rig_compensator_init(&comp, RIG_COMPENSATOR_POLE_ZERO, KP, KV, MU, NAN, T), -1);
    assert_int_equal(rig_compensator_init(&comp, RIG_COMPENSATOR_POLE_ZERO, KP, KV, MU, MU, 0.0), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(zeros_sit_on_the_sampled_plant_poles),
        cmocka_unit_test(handles_complex_servo_poles),
        cmocka_unit_test(frequency_response_follows_the_continuous_design),
        cmocka_unit_test(time_response_error_against_the_continuous_design),
        cmocka_unit_test(compensated_servo_follows_the_designed_response),
        cmocka_unit_test(float32_increment_form_matches_double_filter),
        cmocka_unit_test(disabled_compensator_passes_reference_through),
        cmocka_unit_test(refuses_unusable_parameters),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
