#ifndef RIG_COMPENSATOR_H
#define RIG_COMPENSATOR_H

/* The pole-zero cancellation compensator of eq. (15), for one joint:
 *     F(s) = mu1 mu2 (s^2 + Kv s + Kp Kv) / (Kp Kv (s - mu1)(s - mu2)),
 * which cancels the servo's poles (eq. 4) and puts new ones at mu1, mu2 < 0, unity DC gain.
 *
 * Discretised by matched pole-zero mapping (z = e^(s T) for every pole and zero, gain set so
 * that F(1) = 1): the zeros land exactly on the poles of the zero-order-hold sampled plant,
 * e^(p T), so the cancellation that (15) is built on survives sampling. docs/compensator.md
 * has the derivation and the measured error against the continuous design.
 *
 * The tick runs in float32 on increments: F(z) = 1 + (1 - z^-1) G(z), so
 *     u[k] = r[k] + G(z) (r[k] - r[k-1]),
 * where the float32 filter G only carries the (small) correction and the reference itself
 * stays in double. Run in float32 on r directly, rounding would put 1e-7 rad of noise on u. */

#include <stdbool.h>

typedef enum rig_compensator_mode {
    RIG_COMPENSATOR_OFF = 0,       /* u = r */
    RIG_COMPENSATOR_POLE_ZERO = 1, /* the paper's eq. (15) */
    /* Beyond the paper: the plan is known ahead, so the servo can be inverted outright,
     * u = r + r'/Kp + r''/(Kp Kv) (the inverse of eq. 4), with r' and r'' from the samples
     * around t_k + t_s/2 (the zero-order hold delays by half a period). It needs two samples
     * of look-ahead and removes the servo's lag instead of shortening it. */
    RIG_COMPENSATOR_PREVIEW_INVERSE = 2
} rig_compensator_mode;

typedef struct rig_compensator {
    rig_compensator_mode mode;
    double kp, kv;
    /* G(z) = (g0 + g1 z^-1) / (1 + a1 z^-1 + a2 z^-2), transposed direct form II. */
    float g0, g1, a1, a2;
    float s1, s2;
    double previous_reference;
} rig_compensator;

/* The designed F(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2), in double. */
typedef struct rig_compensator_design {
    double b0, b1, b2, a1, a2;
} rig_compensator_design;

/* Returns 0, or -1 if the gains, poles or period are not usable (non-positive gains,
 * non-negative or non-finite poles, non-positive period). */
int rig_compensator_design_matched(double kp, double kv, double mu1, double mu2,
                                   double period_s, rig_compensator_design *design);

/* Sets up the compensator; RIG_COMPENSATOR_OFF passes the reference through (u = r). */
int rig_compensator_init(rig_compensator *comp, rig_compensator_mode mode, double kp, double kv,
                         double mu1, double mu2, double period_s);

/* Starts from rest at reference r0 (no transient at the first sample). */
void rig_compensator_reset(rig_compensator *comp, double r0);

/* One tick of eq. (15) (or of OFF): the compensated reference u[k] for the reference r[k]. */
double rig_compensator_step(rig_compensator *comp, double reference);

/* One tick of RIG_COMPENSATOR_PREVIEW_INVERSE: window holds r[k-1], r[k], r[k+1], r[k+2]. */
double rig_compensator_preview(const rig_compensator *comp, const double window[4],
                               double period_s);

#endif
