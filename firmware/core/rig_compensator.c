#include "rig_compensator.h"

#include <float.h>
#include <math.h>

/* z^2 + c1 z + c0 with roots e^(p1 T), e^(p2 T), where p1, p2 are the roots of
 * s^2 + bs s + cs (real or a complex pair). Returns c1, c0. */
static void matched_quadratic(double bs, double cs, double period_s, double *c1, double *c0)
{
    double discriminant = bs * bs - 4.0 * cs;
    if (discriminant >= 0.0) {
        double root = sqrt(discriminant);
        double z1 = exp(0.5 * (-bs + root) * period_s);
        double z2 = exp(0.5 * (-bs - root) * period_s);
        *c1 = -(z1 + z2);
        *c0 = z1 * z2;
    } else {
        double decay = exp(-0.5 * bs * period_s);
        double omega = 0.5 * sqrt(-discriminant);
        *c1 = -2.0 * decay * cos(omega * period_s);
        *c0 = decay * decay;
    }
}

static int usable(double x)
{
    return isfinite(x) && x > 0.0;
}

/* F(z) = gain (z^2 + n1 z + n0) / (z^2 + a1 z + a0) for the poles mu1, mu2 (matched,
 * z = e^(mu T)), with the gain that makes F(1) = 1; numerator_at_one is 1 + n1 + n0. */
static void finish_design(double n1, double n0, double numerator_at_one, double mu1, double mu2,
                          double period_s, rig_compensator_design *d)
{
    /* Poles: mu1, mu2, i.e. s^2 - (mu1 + mu2) s + mu1 mu2 = 0. */
    double a1, a0;
    matched_quadratic(-(mu1 + mu2), mu1 * mu2, period_s, &a1, &a0);
    /* Unity DC gain, as (15) has: F(1) = 1. */
    double gain = (1.0 + a1 + a0) / numerator_at_one;
    d->b0 = gain;
    d->b1 = gain * n1;
    d->b2 = gain * n0;
    d->a1 = a1;
    d->a2 = a0;
}

static int usable_design_parameters(double kp, double kv, double mu1, double mu2,
                                    double period_s)
{
    return usable(kp) && usable(kv) && usable(-mu1) && usable(-mu2) && usable(period_s);
}

int rig_compensator_design_matched(double kp, double kv, double mu1, double mu2,
                                   double period_s, rig_compensator_design *d)
{
    if (!usable_design_parameters(kp, kv, mu1, mu2, period_s)) {
        return -1;
    }
    /* Zeros: the servo's poles, s^2 + Kv s + Kp Kv = 0 (eq. 4, erratum applied). */
    double n1, n0;
    matched_quadratic(kv, kp * kv, period_s, &n1, &n0);
    finish_design(n1, n0, 1.0 + n1 + n0, mu1, mu2, period_s, d);
    return 0;
}

int rig_compensator_design_sampled_loop(double kp, double kv, double mu1, double mu2,
                                        double period_s, rig_compensator_design *d)
{
    if (!usable_design_parameters(kp, kv, mu1, mu2, period_s)) {
        return -1;
    }
    /* Eq. (15) cancels the poles of the loop the runtime faces; in velocity mode that loop is
     * sampled, so its poles are A_cl's eigenvalues, not e^(p T) of the continuous servo.
     * The velocity loop, theta' = omega, omega' = Kv (w - omega), with w held over T:
     *     Phi_v = [1, (1 - e)/Kv; 0, e],  Gamma_v = [T - (1 - e)/Kv; 1 - e],  e = e^(-Kv T).
     * (expm1 keeps 1 - e exact when Kv T is small.) */
    double decay = exp(-kv * period_s);
    double one_minus_decay = -expm1(-kv * period_s);
    double phi01 = one_minus_decay / kv;
    double gamma0 = period_s - phi01;
    double gamma1 = one_minus_decay;
    /* A_cl = Phi_v - Kp Gamma_v [1 0]: the loop the runtime closes with w = Kp (u - theta). */
    double a00 = 1.0 - kp * gamma0, a01 = phi01;
    double a10 = -kp * gamma1, a11 = decay;
    double trace = a00 + a11;
    double det = a00 * a11 - a01 * a10;
    /* Zeros: the eigenvalues of A_cl, the roots of z^2 - trace z + det (real or complex).
     * At z = 1 the numerator is det(I - A_cl) = Kp T (1 - e), computed without cancellation. */
    finish_design(-trace, det, kp * period_s * one_minus_decay, mu1, mu2, period_s, d);
    return 0;
}

static bool float_finite(double x)
{
    return isfinite(x) && fabs(x) <= (double)FLT_MAX;
}

/* Whether G(z)'s denominator as rounded to float32 is still the design's, z^2 + a1 z + a2 with
 * roots z_i = e^(mu_i T): its value at z = 1, (1 - z1)(1 - z2), and 1 - a2 = 1 - z1 z2 both
 * within POLE_ROUNDING_SHARE of the design's. Slow poles at a short period sit so near z = 1
 * that float32 moves them by more than their distance from it (mu = -0.3 1/s at 50 us: a
 * double real pole becomes a pair with damping 0.06). The float32 filter's step response is
 * then off the design's by about half the share (tests/unit/test_compensator.c). */
#define POLE_ROUNDING_SHARE 0.01

static bool near_share(double rounded, double designed)
{
    return fabs(rounded - designed) <= POLE_ROUNDING_SHARE * fabs(designed);
}

static bool keeps_its_poles(const rig_compensator_coefficients *c, double mu1, double mu2,
                            double period_s)
{
    /* 1 - e^(mu T) = -expm1(mu T), without the cancellation */
    double at_one = expm1(mu1 * period_s) * expm1(mu2 * period_s);
    double one_minus_a2 = -expm1((mu1 + mu2) * period_s);
    double a1 = (double)c->a1, a2 = (double)c->a2; /* exact: the sums below are of floats */
    return near_share(1.0 + a1 + a2, at_one) && near_share(1.0 - a2, one_minus_a2);
}

int rig_compensator_design_coefficients(rig_compensator_mode mode, rig_compensator_loop loop,
                                        double kp, double kv, double mu1, double mu2,
                                        double period_s, rig_compensator_coefficients *out)
{
    *out = (rig_compensator_coefficients){0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
    if (loop != RIG_LOOP_IN_DRIVE && loop != RIG_LOOP_SAMPLED_KP) {
        return -1;
    }
    if (mode == RIG_COMPENSATOR_OFF) {
        return 0;
    }
    if (mode == RIG_COMPENSATOR_PREVIEW_INVERSE) {
        if (!(usable(kp) && usable(kv) && usable(period_s))) {
            return -1;
        }
        double rate_gain = 1.0 / (kp * period_s);
        double accel_gain = 1.0 / (2.0 * period_s * period_s * kp * kv);
        if (!float_finite(rate_gain) || !float_finite(accel_gain)) {
            return -1;
        }
        out->rate_gain = (float)rate_gain;
        out->accel_gain = (float)accel_gain;
        return rig_compensator_coefficients_usable(mode, out) ? 0 : -1;
    }
    if (mode != RIG_COMPENSATOR_POLE_ZERO) {
        return -1;
    }
    rig_compensator_design d;
    int designed = loop == RIG_LOOP_SAMPLED_KP
                       ? rig_compensator_design_sampled_loop(kp, kv, mu1, mu2, period_s, &d)
                       : rig_compensator_design_matched(kp, kv, mu1, mu2, period_s, &d);
    /* F(z) - 1 = (1 - z^-1) G(z): the numerator of F - 1 vanishes at z = 1 because F(1) = 1,
     * and dividing it by (1 - z^-1) leaves g0 + g1 z^-1. */
    double g0 = d.b0 - 1.0, g1 = d.a2 - d.b2;
    if (designed != 0 || !float_finite(g0) || !float_finite(g1) || !float_finite(d.a1) ||
        !float_finite(d.a2) || !isfinite(d.b1)) {
        return -1;
    }
    out->g0 = (float)g0;
    out->g1 = (float)g1;
    out->a1 = (float)d.a1;
    out->a2 = (float)d.a2;
    if (!rig_compensator_coefficients_usable(mode, out)) {
        return -1;
    }
    return keeps_its_poles(out, mu1, mu2, period_s) ? 0 : -1;
}

/* inside_jury_band's exactness needs IEEE single arithmetic as written: no reassociation, no
 * excess precision. */
#if defined(__FAST_MATH__)
#error "rig_compensator.c: inside_jury_band is exact only without -ffast-math"
#endif
_Static_assert(FLT_EVAL_METHOD == 0, "float32 arithmetic evaluated in float32");

static bool finite_f(float x)
{
    return x >= -FLT_MAX && x <= FLT_MAX; /* false for NaN too */
}

/* 1 + a2 > |a1|, decided exactly in float32 for |a2| < 1. Slow poles at a short period sit
 * within 1e-8 of z = 1 (1 + a1 + a2 = (1 - z1)(1 - z2)), below float32's resolution at 1, so
 * the sum rounded would decide nothing. Here s + e = 1 + a2 exactly (Fast2Sum, as |a2| < 1),
 * and d = s - |a1| is exact wherever it could change the answer (Sterbenz: |a1| within a
 * factor 2 of s); elsewhere |d| > s/2, far beyond |e| <= ulp(s)/2. */
static bool inside_jury_band(float a1, float a2)
{
    float s = 1.0f + a2;
    float e = a2 - (s - 1.0f);
    float d = s - fabsf(a1);
    return d > -e;
}

bool rig_compensator_coefficients_usable(rig_compensator_mode mode,
                                         const rig_compensator_coefficients *c)
{
    switch (mode) {
    case RIG_COMPENSATOR_OFF: return true;
    case RIG_COMPENSATOR_PREVIEW_INVERSE:
        return finite_f(c->rate_gain) && c->rate_gain > 0.0f && finite_f(c->accel_gain) &&
               c->accel_gain > 0.0f;
    case RIG_COMPENSATOR_POLE_ZERO:
        /* G(z)'s poles inside the unit circle (Jury: |a2| < 1, |a1| < 1 + a2) with the
         * coefficients the tick runs, rounded to float32: a filter whose poles are not would
         * run away in the tick. */
        return finite_f(c->g0) && finite_f(c->g1) && finite_f(c->a1) && c->a2 < 1.0f &&
               c->a2 > -1.0f && inside_jury_band(c->a1, c->a2);
    }
    return false;
}

int rig_compensator_init_coefficients(rig_compensator *comp, rig_compensator_mode mode,
                                      const rig_compensator_coefficients *c)
{
    comp->mode = RIG_COMPENSATOR_OFF;
    comp->c = (rig_compensator_coefficients){0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
    rig_compensator_reset_q(comp, 0);
    if (!rig_compensator_coefficients_usable(mode, c)) {
        return -1;
    }
    comp->mode = mode;
    comp->c = *c;
    return 0;
}

int rig_compensator_init_loop(rig_compensator *comp, rig_compensator_mode mode,
                              rig_compensator_loop loop, double kp, double kv, double mu1,
                              double mu2, double period_s)
{
    rig_compensator_coefficients c;
    if (rig_compensator_design_coefficients(mode, loop, kp, kv, mu1, mu2, period_s, &c) != 0) {
        (void)rig_compensator_init_coefficients(comp, RIG_COMPENSATOR_OFF, &c);
        return -1;
    }
    return rig_compensator_init_coefficients(comp, mode, &c);
}

int rig_compensator_init(rig_compensator *comp, rig_compensator_mode mode, double kp, double kv,
                         double mu1, double mu2, double period_s)
{
    return rig_compensator_init_loop(comp, mode, RIG_LOOP_IN_DRIVE, kp, kv, mu1, mu2, period_s);
}

void rig_compensator_reset_q(rig_compensator *comp, rig_pos r0)
{
    comp->s1 = 0.0f;
    comp->s2 = 0.0f;
    comp->previous_reference = r0;
}

/* reference + correction; a correction that is not a number, or beyond rig_pos's range
 * (infinite), gives RIG_POS_MIN, a non-number's rig_pos (rig_position.h), which the tick's
 * position check refuses and replaces by the reference, as it did the double tick's NaN. */
static rig_pos corrected(rig_pos reference, float correction)
{
    if (!(correction > -268435456.0f && correction < 268435456.0f)) {
        return RIG_POS_MIN;
    }
    return reference + rig_pos_from_f_within(correction); /* the range checked just now */
}

rig_pos rig_compensator_step_q(rig_compensator *comp, rig_pos reference)
{
    if (comp->mode != RIG_COMPENSATOR_POLE_ZERO) {
        return reference;
    }
    float increment = rig_pos_delta_f(reference - comp->previous_reference);
    comp->previous_reference = reference;
    float correction = comp->c.g0 * increment + comp->s1;
    comp->s1 = comp->c.g1 * increment - comp->c.a1 * correction + comp->s2;
    comp->s2 = -comp->c.a2 * correction;
    return corrected(reference, correction);
}

void rig_compensator_reset(rig_compensator *comp, double r0)
{
    rig_compensator_reset_q(comp, rig_pos_from_rad(r0));
}

double rig_compensator_step(rig_compensator *comp, double reference)
{
    if (comp->mode != RIG_COMPENSATOR_POLE_ZERO) {
        return reference;
    }
    return rig_pos_to_rad(rig_compensator_step_q(comp, rig_pos_from_rad(reference)));
}

rig_pos rig_compensator_preview(const rig_compensator *comp, const rig_pos window[4])
{
    /* u = r + r'/Kp + r''/(Kp Kv), centred on t_k + T/2: the held command acts, on average,
     * half a period late. Differences in fixed point first, then float32. */
    float rate = rig_pos_delta_f(window[2] - window[1]);
    float accel = rig_pos_delta_f((window[3] - window[2]) - (window[1] - window[0]));
    return corrected(window[1], 0.5f * rate + rate * comp->c.rate_gain + accel * comp->c.accel_gain);
}
