/* The discretised compensator of eq. (15): its design, its error against the continuous
 * design, and the float32 tick against a double-precision reference filter. */
#include <complex.h>
#include <stdbool.h>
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
        assert_true(fabs(numerator) < 1e-15); /* measured 1.1e-16 */
    }
    double pole = exp(MU * T);
    assert_true(fabs(pole * pole + d.a1 * pole + d.a2) < 1e-15); /* measured 0 */
    double dc = (d.b0 + d.b1 + d.b2) / (1.0 + d.a1 + d.a2);
    assert_true(fabs(dc - 1.0) < 1e-15); /* measured 0 */
}

static void handles_complex_servo_poles(void **state)
{
    (void)state;
    /* Kv^2 < 4 Kp Kv: an underdamped servo; the zeros are a complex pair. */
    rig_compensator_design d;
    assert_int_equal(rig_compensator_design_matched(100.0, 50.0, -80.0, -90.0, T, &d), 0);
    double complex p = -25.0 + imaginary(sqrt(100.0 * 50.0 - 625.0));
    double complex z = cexp(p * T);
    assert_true(cabs(d.b0 * z * z + d.b1 * z + d.b2) < 1e-15); /* measured 0 */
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
    assert_true(worst < 5e-4); /* measured 1.6e-4 */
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
           "u - r %.3e rad (%.3f %%)\n", worst, peak_correction, 100.0 * worst / peak_correction);
    assert_true(worst < 1e-3 * peak_correction); /* measured 2.5e-4 of it */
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
    assert_true(worst < 0.03 * worst_lag); /* measured 1.5e-2 of it */
}

/* The velocity loop alone, Kv/(s + Kv) then an integrator, discretised by hal/sim's matrix
 * exponential (independent of the closed form in rig_compensator.c), and the loop the runtime
 * closes around it each tick: A_cl = Phi_v - Kp Gamma_v [1 0]. */
static void sampled_closed_loop(double kp, double kv, double period_s, double a_cl[2][2],
                                double gamma[2])
{
    const double a[2][2] = {{0.0, 1.0}, {0.0, -kv}};
    const double b[2] = {0.0, kv};
    rig_plant_step step;
    rig_plant_discretise(a, b, period_s, &step);
    for (int i = 0; i < 2; i++) {
        a_cl[i][0] = step.phi[i][0] - kp * step.gamma[i];
        a_cl[i][1] = step.phi[i][1];
        gamma[i] = step.gamma[i];
    }
}

/* The two roots of c2 z^2 + c1 z + c0, the one with the larger real part (then imaginary
 * part) first. */
static void quadratic_roots(double c2, double c1, double c0, double complex roots[2])
{
    double complex root = csqrt(CMPLX(c1 * c1 - 4.0 * c2 * c0, 0.0));
    double complex x = (-c1 + root) / (2.0 * c2), y = (-c1 - root) / (2.0 * c2);
    bool swap = creal(y) > creal(x) || (creal(y) == creal(x) && cimag(y) > cimag(x));
    roots[0] = swap ? y : x;
    roots[1] = swap ? x : y;
}

static void eigenvalues(const double m[2][2], double complex out[2])
{
    quadratic_roots(1.0, -(m[0][0] + m[1][1]), m[0][0] * m[1][1] - m[0][1] * m[1][0], out);
}

static void check_sampled_loop_design(double kp, double kv, double mu1, double mu2,
                                      double period_s)
{
    rig_compensator_design d;
    assert_int_equal(rig_compensator_design_sampled_loop(kp, kv, mu1, mu2, period_s, &d), 0);
    double a_cl[2][2], gamma[2];
    sampled_closed_loop(kp, kv, period_s, a_cl, gamma);
    double complex eig[2], zeros[2];
    eigenvalues(a_cl, eig);
    quadratic_roots(d.b0, d.b1, d.b2, zeros);
    for (int i = 0; i < 2; i++) {
        /* The eigenvalue also satisfies A_cl v = lambda v: check it is one, independently of
         * the characteristic polynomial (v = [a01, lambda - a00]). */
        double complex v0 = a_cl[0][1], v1 = eig[i] - a_cl[0][0];
        /* measured 1.3e-16 */
        assert_true(cabs(a_cl[1][0] * v0 + a_cl[1][1] * v1 - eig[i] * v1) < 1e-15);
        printf("# Kp=%g Kv=%g T=%g ms: zero %d of F(z) %.15f%+.15fi, eig(A_cl) %.15f%+.15fi "
               "(s = %.2f%+.2fi 1/s)\n", kp, kv, period_s * 1e3, i, creal(zeros[i]),
               cimag(zeros[i]), creal(eig[i]), cimag(eig[i]), creal(clog(eig[i])) / period_s,
               cimag(clog(eig[i])) / period_s);
        assert_true(cabs(zeros[i] - eig[i]) < 1e-14); /* measured 1.1e-15 */
    }
    double complex pole[2];
    quadratic_roots(1.0, d.a1, d.a2, pole);
    double complex want[2] = {cexp(mu1 * period_s), cexp(mu2 * period_s)};
    if (creal(want[1]) > creal(want[0])) {
        double complex t = want[0];
        want[0] = want[1];
        want[1] = t;
    }
    for (int i = 0; i < 2; i++) {
        assert_true(cabs(pole[i] - want[i]) < 5e-14); /* measured 4.6e-15 */
        assert_true(cabs(pole[i] * pole[i] + d.a1 * pole[i] + d.a2) < 1e-15); /* measured 1.1e-16 */
    }
    double dc = (d.b0 + d.b1 + d.b2) / (1.0 + d.a1 + d.a2);
    assert_true(fabs(dc - 1.0) < 5e-13); /* measured 5.0e-14 */
}

static void sampled_loop_zeros_are_the_closed_loop_eigenvalues(void **state)
{
    (void)state;
    check_sampled_loop_design(KP, KV, MU, MU, 0.001);
    check_sampled_loop_design(KP, KV, MU, MU, 0.004);
    check_sampled_loop_design(KP, KV, -40.0, -90.0, 0.002);
    /* An underdamped servo: A_cl's eigenvalues are a complex pair. */
    check_sampled_loop_design(100.0, 50.0, -80.0, -90.0, 0.001);
    double a_cl[2][2], gamma[2];
    sampled_closed_loop(100.0, 50.0, 0.001, a_cl, gamma);
    double complex eig[2];
    eigenvalues(a_cl, eig);
    assert_true(fabs(cimag(eig[0])) > 0.01);
}

/* A minimum-jerk move of 0.5 rad over 1 s. */
static double slow_move(double t)
{
    if (t <= 0.0) return 0.0;
    if (t >= 1.0) return 0.5;
    return 0.5 * t * t * t * (10.0 - 15.0 * t + 6.0 * t * t);
}

typedef struct {
    double rms, peak;
} error_figures;

static void accumulate(error_figures *f, double error)
{
    f->rms += error * error; /* the sum of squares until finish() */
    f->peak = fabs(error) > f->peak ? fabs(error) : f->peak;
}

static void finish(error_figures *f, int count)
{
    f->rms = sqrt(f->rms / count);
}

typedef struct {
    error_figures held;       /* theta - the target driven by the held reference r[k] */
    error_figures continuous; /* theta - the target driven by the smooth reference r(t) */
    error_figures lag;        /* theta - r */
} tracking_figures;

static void advance_target(const rig_plant_step *target, double y[2], double r)
{
    double y0 = target->phi[0][0] * y[0] + target->phi[0][1] * y[1] + target->gamma[0] * r;
    double y1 = target->phi[1][0] * y[0] + target->phi[1][1] * y[1] + target->gamma[1] * r;
    y[0] = y0;
    y[1] = y1;
}

/* The sampled loop of velocity mode, tick by tick, without the runtime: read theta[k], u[k]
 * from the compensator, w[k] = Kp (u[k] - theta[k]) held over the period on the exact plant.
 * Against two ideals: the target mu1 mu2/((s - mu1)(s - mu2)) driven by the held reference
 * r[k] and discretised exactly (ZOH), which is what a perfect cancellation leaves; and the
 * same target driven by the smooth reference r(t) (fine steps, midpoint input). With
 * half_advance the compensator is fed (r[k] + r[k+1]) / 2, the reference half a period ahead
 * (one sample of look-ahead), which offsets the hold's average delay. */
static tracking_figures sampled_loop_tracking(rig_compensator_loop loop, double period_s,
                                              bool half_advance)
{
    rig_compensator comp;
    assert_int_equal(rig_compensator_init_loop(&comp, RIG_COMPENSATOR_POLE_ZERO, loop, KP, KV, MU,
                                               MU, period_s), 0);
    rig_compensator_reset(&comp, 0.0);
    rig_plant plant;
    assert_int_equal(rig_plant_init(&plant, KP, KV, period_s, 0.0), 0);
    const double target_a[2][2] = {{0.0, 1.0}, {-MU * MU, MU + MU}};
    const double target_b[2] = {0.0, MU * MU};
    const int fine = 100;
    rig_plant_step held_target, fine_target;
    rig_plant_discretise(target_a, target_b, period_s, &held_target);
    rig_plant_discretise(target_a, target_b, period_s / fine, &fine_target);
    double held[2] = {0.0, 0.0}, smooth[2] = {0.0, 0.0};
    const int ticks = (int)lround(1.5 / period_s);
    tracking_figures f = {{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}};
    for (int k = 0; k < ticks; k++) {
        double t = k * period_s, r = slow_move(t);
        accumulate(&f.held, plant.position - held[0]);
        accumulate(&f.continuous, plant.position - smooth[0]);
        accumulate(&f.lag, plant.position - r);
        double fed = half_advance ? 0.5 * (r + slow_move(t + period_s)) : r;
        double u = rig_compensator_step(&comp, fed);
        rig_plant_step_velocity(&plant, KP * (u - plant.position));
        advance_target(&held_target, held, r);
        for (int i = 0; i < fine; i++) {
            advance_target(&fine_target, smooth, slow_move(t + (i + 0.5) * period_s / fine));
        }
    }
    finish(&f.held, ticks);
    finish(&f.continuous, ticks);
    finish(&f.lag, ticks);
    return f;
}

/* Measured within a factor 2 either way: tight enough that a regression shows. */
static void assert_measured(double measured, double expected)
{
    assert_true(measured > 0.5 * expected && measured < 2.0 * expected);
}

static void sampled_loop_design_tracks_the_target_in_velocity_mode(void **state)
{
    (void)state;
    /* Measured (docs/compensator.md has the table), RMS then peak, rad. */
    static const struct {
        double period_ms;
        double old_held[2], new_held[2];             /* against the held-reference target */
        double old_continuous[2], new_continuous[2]; /* against the smooth-reference target */
        double advanced_continuous[2];               /* new design, r half a period ahead */
        double old_lag_rms, new_lag_rms;             /* theta - r */
    } expected[] = {
        {1.0, {2.43e-4, 4.64e-4}, {1.19e-6, 2.27e-6}, {3.55e-5, 6.17e-5}, {2.42e-4, 4.64e-4},
         {1.23e-6, 2.38e-6}, 1.6222e-2, 1.6460e-2},
        {2.0, {4.88e-4, 9.34e-4}, {4.84e-6, 9.29e-6}, {7.08e-5, 1.25e-4}, {4.82e-4, 9.24e-4},
         {4.96e-6, 9.59e-6}, 1.6224e-2, 1.6700e-2},
        {4.0, {9.86e-4, 1.89e-3}, {1.90e-5, 3.65e-5}, {1.42e-4, 2.58e-4}, {9.54e-4, 1.83e-3},
         {1.95e-5, 3.77e-5}, 1.6221e-2, 1.7171e-2},
    };
    for (size_t i = 0; i < sizeof expected / sizeof expected[0]; i++) {
        double period_s = expected[i].period_ms * 1e-3;
        tracking_figures old = sampled_loop_tracking(RIG_LOOP_IN_DRIVE, period_s, false);
        tracking_figures new = sampled_loop_tracking(RIG_LOOP_SAMPLED_KP, period_s, false);
        tracking_figures advanced = sampled_loop_tracking(RIG_LOOP_SAMPLED_KP, period_s, true);
        printf("# T=%.0f ms: vs target with held r: old RMS %.3e peak %.3e, new RMS %.3e peak "
               "%.3e rad\n", expected[i].period_ms, old.held.rms, old.held.peak, new.held.rms,
               new.held.peak);
        printf("# T=%.0f ms: vs target with smooth r: old RMS %.3e peak %.3e, new RMS %.3e peak "
               "%.3e rad\n", expected[i].period_ms, old.continuous.rms, old.continuous.peak,
               new.continuous.rms, new.continuous.peak);
        printf("# T=%.0f ms: vs target with smooth r, new with r half a period ahead: RMS %.3e "
               "peak %.3e rad; theta - r RMS %.4e rad\n", expected[i].period_ms,
               advanced.continuous.rms, advanced.continuous.peak, advanced.lag.rms);
        printf("# T=%.0f ms: theta - r: old RMS %.6e peak %.4e, new RMS %.6e peak %.4e rad\n",
               expected[i].period_ms, old.lag.rms, old.lag.peak, new.lag.rms, new.lag.peak);
        /* What the design is for: the sampled loop with the new F(z) is the target, driven by
         * the held reference, up to O(T^2); the old one is off by O(T). */
        assert_true(new.held.rms < 0.05 * old.held.rms);
        assert_true(new.held.peak < 0.05 * old.held.peak);
        assert_measured(new.held.rms, expected[i].new_held[0]);
        assert_measured(new.held.peak, expected[i].new_held[1]);
        assert_measured(old.held.rms, expected[i].old_held[0]);
        assert_measured(old.held.peak, expected[i].old_held[1]);
        /* What it costs: the hold delays the reference by T/2, and the old design's
         * mis-cancellation happened to offset most of it. Against the target driven by the
         * smooth reference, and in theta - r, the old design is the closer one. */
        assert_true(old.continuous.rms < 0.2 * new.continuous.rms);
        assert_true(old.lag.rms < new.lag.rms);
        assert_measured(old.continuous.rms, expected[i].old_continuous[0]);
        assert_measured(old.continuous.peak, expected[i].old_continuous[1]);
        assert_measured(new.continuous.rms, expected[i].new_continuous[0]);
        assert_measured(new.continuous.peak, expected[i].new_continuous[1]);
        /* The expected lags are rounded to 5 digits (measured within 5e-7 of them). */
        assert_true(fabs(old.lag.rms - expected[i].old_lag_rms) < 2e-6);
        assert_true(fabs(new.lag.rms - expected[i].new_lag_rms) < 2e-6);
        /* Both, with one sample of look-ahead: the smooth-reference target up to O(T^2). */
        assert_true(advanced.continuous.rms < 0.2 * old.continuous.rms);
        assert_measured(advanced.continuous.rms, expected[i].advanced_continuous[0]);
        assert_measured(advanced.continuous.peak, expected[i].advanced_continuous[1]);
        assert_true(fabs(advanced.lag.rms - expected[i].old_lag_rms) < 5e-5); /* 2.1e-5 at 4 ms */
    }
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
    assert_true(worst < 2e-6);               /* measured 5.3e-7 */
    assert_true(worst < 0.02 * worst_naive); /* measured 6.7e-3 of it */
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
    assert_int_equal(rig_compensator_init_loop(&comp, RIG_COMPENSATOR_POLE_ZERO,
                                               (rig_compensator_loop)2, KP, KV, MU, MU, T), -1);
    assert_int_equal(rig_compensator_init_loop(&comp, RIG_COMPENSATOR_POLE_ZERO,
                                               RIG_LOOP_SAMPLED_KP, KP, 0.0, MU, MU, T), -1);
    assert_int_equal(rig_compensator_init_loop(&comp, RIG_COMPENSATOR_POLE_ZERO,
                                               RIG_LOOP_SAMPLED_KP, KP, KV, MU, 0.0, T), -1);
    assert_int_equal(rig_compensator_init_loop(&comp, RIG_COMPENSATOR_POLE_ZERO,
                                               RIG_LOOP_SAMPLED_KP, KP, KV, MU, MU, INFINITY), -1);
    rig_compensator_design d;
    assert_int_equal(rig_compensator_design_sampled_loop(KP, KV, MU, MU, -T, &d), -1);
    assert_int_equal(rig_compensator_design_sampled_loop(NAN, KV, MU, MU, T, &d), -1);
}

/* The coefficients a generator gets in its record are judged as the tick rounds them: G(z)'s
 * poles inside the unit circle, decided exactly (Jury, |a1| < 1 + a2), also where 1 + a2 is
 * below float32's resolution. Against an exact reference (1 + a2 - |a1| in double, exact for
 * floats with |a2| >= 2^-29), on pairs within a few ulps of the stability boundary. */
static void usable_coefficients_are_decided_exactly(void **state)
{
    (void)state;
    uint64_t seed = 0x9E3779B97F4A7C15u;
    int naive_wrong = 0, stable = 0;
    for (int i = 0; i < 200000; i++) {
        seed = seed * 6364136223846793005u + 1442695040888963407u;
        float a2 = (float)((double)(seed >> 11) / 9007199254740992.0 * 2.0 - 1.0);
        if (!(fabs((double)a2) >= 0x1p-29) || a2 >= 1.0f || a2 <= -1.0f) continue;
        float a1 = (float)(1.0 + (double)a2);
        for (int k = (int)(seed % 7u) - 3; k > 0; k--) a1 = nextafterf(a1, 4.0f);
        for (int k = (int)(seed % 7u) - 3; k < 0; k++) a1 = nextafterf(a1, 0.0f);
        if (seed & (1u << 20)) a1 = -a1;
        bool exact = 1.0 + (double)a2 - fabs((double)a1) > 0.0;
        bool naive = 1.0f + a2 > fabsf(a1);
        rig_compensator_coefficients c = {0.25f, -0.25f, a1, a2, 0.0f, 0.0f};
        assert_int_equal(rig_compensator_coefficients_usable(RIG_COMPENSATOR_POLE_ZERO, &c),
                         exact);
        naive_wrong += naive != exact;
        stable += exact;
    }
    /* The pairs are hard: float32's own sum gets a share of them wrong, and both verdicts
     * occur. */
    assert_true(naive_wrong > 1000);
    assert_true(stable > 20000 && stable < 180000);
    /* A double pole on the unit circle (an integrator twice), and one just inside. */
    rig_compensator_coefficients on = {0.25f, -0.25f, -2.0f, 0.99999994f, 0.0f, 0.0f};
    assert_false(rig_compensator_coefficients_usable(RIG_COMPENSATOR_POLE_ZERO, &on));
    on.a1 = -1.99999988f;
    assert_true(rig_compensator_coefficients_usable(RIG_COMPENSATOR_POLE_ZERO, &on));
    on.a2 = 1.0f;
    assert_false(rig_compensator_coefficients_usable(RIG_COMPENSATOR_POLE_ZERO, &on));
    on = (rig_compensator_coefficients){NAN, 0.0f, -1.0f, 0.5f, 0.0f, 0.0f};
    assert_false(rig_compensator_coefficients_usable(RIG_COMPENSATOR_POLE_ZERO, &on));
    rig_compensator_coefficients preview = {0.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f};
    assert_false(rig_compensator_coefficients_usable(RIG_COMPENSATOR_PREVIEW_INVERSE, &preview));
    preview.accel_gain = 2.0f;
    assert_true(rig_compensator_coefficients_usable(RIG_COMPENSATOR_PREVIEW_INVERSE, &preview));
    assert_false(rig_compensator_coefficients_usable((rig_compensator_mode)7, &preview));
}

/* The worst difference between the tick's float32 filter (rig_compensator_step, on a unit step
 * of the reference) and the double design run exactly, over ten of the slow pole's time
 * constants, as a share of the design's peak. */
static double rounded_step_error(double mu1, double mu2, double period_s)
{
    rig_compensator_design d;
    assert_int_equal(rig_compensator_design_matched(KP, KV, mu1, mu2, period_s, &d), 0);
    rig_compensator comp;
    if (rig_compensator_init(&comp, RIG_COMPENSATOR_POLE_ZERO, KP, KV, mu1, mu2, period_s) != 0) {
        return NAN;
    }
    rig_compensator_reset(&comp, 0.0);
    long n = lround(10.0 / fmin(-mu1, -mu2) / period_s);
    double x1 = 0.0, x2 = 0.0, y1 = 0.0, y2 = 0.0, worst = 0.0, peak = 0.0;
    for (long k = 0; k < n; k++) {
        double y = d.b0 + d.b1 * x1 + d.b2 * x2 - d.a1 * y1 - d.a2 * y2; /* x = 1 */
        x2 = x1; x1 = 1.0; y2 = y1; y1 = y;
        worst = fmax(worst, fabs(rig_compensator_step(&comp, 1.0) - y));
        peak = fmax(peak, fabs(y));
    }
    return worst / peak;
}

/* Slow poles at a short period sit near z = 1, where float32 moves them: mu = -0.1 1/s at
 * 50 us rounds G(z) onto a double pole at z = 1 (a double integrator: refused as unstable),
 * and at 1 ms into a complex pair whose step response is 87 % off the design's. Refused when
 * rounding moves (1 - z1)(1 - z2) or 1 - z1 z2 by more than 1 %; what is accepted has its
 * float32 step response within about half of that. */
static void slow_poles_at_a_short_period_are_refused(void **state)
{
    (void)state;
    const struct { double mu1, mu2, period_s; bool usable; } cases[] = {
        {-60, -60, 1e-3, true},    {-60, -60, 50e-6, true}, {-60, -90, 50e-6, true},
        {-10, -10, 1e-3, true},    {-3, -3, 1e-3, true},    {-1000, -1000, 1e-3, true},
        {-1, -1, 1e-3, false},     {-5, -5, 1e-4, false},   {-0.1, -0.1, 1e-3, false},
        {-0.1, -0.2, 1e-4, false}, {-0.3, -0.3, 50e-6, false}, {-0.1, -0.1, 50e-6, false}};
    double worst_accepted = 0.0;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        rig_compensator_coefficients c;
        int got = rig_compensator_design_coefficients(RIG_COMPENSATOR_POLE_ZERO,
                                                      RIG_LOOP_IN_DRIVE, KP, KV, cases[i].mu1,
                                                      cases[i].mu2, cases[i].period_s, &c);
        assert_int_equal(got, cases[i].usable ? 0 : -1);
        if (cases[i].usable) {
            double e = rounded_step_error(cases[i].mu1, cases[i].mu2, cases[i].period_s);
            printf("# mu %g, %g at %g s: float32 step response within %.2g of the design's\n",
                   cases[i].mu1, cases[i].mu2, cases[i].period_s, e);
            worst_accepted = fmax(worst_accepted, e);
        }
    }
    assert_true(worst_accepted < 0.005); /* measured 1.6e-3 (-3 1/s at 1 ms) */
    /* The double design alone is finite at the slowest: the refusal is float32's. */
    rig_compensator_design d;
    assert_int_equal(rig_compensator_design_matched(KP, KV, -0.1, -0.1, 50e-6, &d), 0);
    assert_true(isfinite(d.a1) && isfinite(d.a2));
    /* The design, once through the coefficients, is the filter the tick runs. */
    rig_compensator comp;
    assert_int_equal(rig_compensator_init(&comp, RIG_COMPENSATOR_POLE_ZERO, KP, KV, MU, MU, T), 0);
    rig_compensator_coefficients designed;
    assert_int_equal(rig_compensator_design_coefficients(RIG_COMPENSATOR_POLE_ZERO,
                                                         RIG_LOOP_IN_DRIVE, KP, KV, MU, MU, T,
                                                         &designed), 0);
    assert_memory_equal(&comp.c, &designed, sizeof designed);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(zeros_sit_on_the_sampled_plant_poles),
        cmocka_unit_test(handles_complex_servo_poles),
        cmocka_unit_test(frequency_response_follows_the_continuous_design),
        cmocka_unit_test(time_response_error_against_the_continuous_design),
        cmocka_unit_test(compensated_servo_follows_the_designed_response),
        cmocka_unit_test(sampled_loop_zeros_are_the_closed_loop_eigenvalues),
        cmocka_unit_test(sampled_loop_design_tracks_the_target_in_velocity_mode),
        cmocka_unit_test(float32_increment_form_matches_double_filter),
        cmocka_unit_test(disabled_compensator_passes_reference_through),
        cmocka_unit_test(refuses_unusable_parameters),
        cmocka_unit_test(usable_coefficients_are_decided_exactly),
        cmocka_unit_test(slow_poles_at_a_short_period_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
