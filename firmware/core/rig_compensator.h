#ifndef RIG_COMPENSATOR_H
#define RIG_COMPENSATOR_H

/* The pole-zero cancellation compensator of eq. (15), for one joint:
 *     F(s) = mu1 mu2 (s^2 + Kv s + Kp Kv) / (Kp Kv (s - mu1)(s - mu2)),
 * which cancels the servo's poles (eq. 4) and puts new ones at mu1, mu2 < 0, unity DC gain.
 *
 * In position mode, discretised by matched pole-zero mapping (z = e^(s T) for every pole and
 * zero, gain set so that F(1) = 1): the zeros land exactly on the poles of the
 * zero-order-hold sampled plant, e^(p T), so the cancellation that (15) is built on survives
 * sampling. docs/compensator.md has the derivation and the measured error against the
 * continuous design.
 *
 * In velocity mode the runtime closes the position loop itself, sampled: each tick it sends
 * w[k] = Kp (u[k] - theta[k]), held for a period, into the amplifier's velocity loop. The
 * poles of that sampled loop are not e^(p T) of the continuous servo, so for it F(z)'s zeros
 * are put on the sampled loop's own poles instead (rig_compensator_design_sampled_loop).
 * That makes the loop exactly the designed response to the held reference; it lags the
 * smooth reference by T/2 more than the matched design does (docs/compensator.md).
 *
 * The tick runs in float32 on increments: F(z) = 1 + (1 - z^-1) G(z), so
 *     u[k] = r[k] + G(z) (r[k] - r[k-1]),
 * where the float32 filter G only carries the (small) correction and the reference itself
 * stays in fixed point (rig_position.h): the increment is a difference of fixed-point
 * positions, exact, converted to float32 only then. Run in float32 on r directly, rounding
 * would put 1e-7 rad of noise on u. */

#include <stdbool.h>

#include "rig_position.h"

typedef enum rig_compensator_mode {
    RIG_COMPENSATOR_OFF = 0,       /* u = r */
    RIG_COMPENSATOR_POLE_ZERO = 1, /* the paper's eq. (15) */
    /* Beyond the paper: the plan is known ahead, so the servo can be inverted outright,
     * u = r + r'/Kp + r''/(Kp Kv) (the inverse of eq. 4), with r' and r'' from the samples
     * around t_k + t_s/2 (the zero-order hold delays by half a period). It needs two samples
     * of look-ahead and removes the servo's lag instead of shortening it. */
    RIG_COMPENSATOR_PREVIEW_INVERSE = 2
} rig_compensator_mode;

/* Where the servo's position loop is closed, which decides where F(z)'s zeros go. */
typedef enum rig_compensator_loop {
    /* The drive closes both loops continuously (position mode, CiA 402 CSP): F(z)'s zeros at
     * e^(p T) for the roots p of s^2 + Kv s + Kp Kv (rig_compensator_design_matched). */
    RIG_LOOP_IN_DRIVE = 0,
    /* The runtime closes the position loop each tick, w[k] = Kp (u[k] - theta[k]) held over
     * the period (velocity mode, the paper's set-up): F(z)'s zeros at the eigenvalues of the
     * sampled closed loop (rig_compensator_design_sampled_loop). */
    RIG_LOOP_SAMPLED_KP = 1
} rig_compensator_loop;

/* What the tick runs on, designed once from the servo model at the period
 * (rig_compensator_design_coefficients, in double, with libm). The host designs; a generator
 * gets them designed, in its device record (firmware/device_record), and only checks them
 * (rig_compensator_init_coefficients), so that no libm and no design code is in its flash. */
typedef struct rig_compensator_coefficients {
    /* Pole-zero: G(z) = (g0 + g1 z^-1) / (1 + a1 z^-1 + a2 z^-2), F(z) = 1 + (1 - z^-1) G(z). */
    float g0, g1, a1, a2;
    /* Preview inverse: 1/(Kp t_s) and 1/(2 t_s^2 Kp Kv). */
    float rate_gain, accel_gain;
} rig_compensator_coefficients;

typedef struct rig_compensator {
    rig_compensator_mode mode;
    rig_compensator_coefficients c;
    /* G(z)'s state, transposed direct form II */
    float s1, s2;
    rig_pos previous_reference;
} rig_compensator;

/* The designed F(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2), in double. */
typedef struct rig_compensator_design {
    double b0, b1, b2, a1, a2;
} rig_compensator_design;

/* Returns 0, or -1 if the gains, poles or period are not usable (non-positive gains,
 * non-negative or non-finite poles, non-positive period). */
int rig_compensator_design_matched(double kp, double kv, double mu1, double mu2,
                                   double period_s, rig_compensator_design *design);

/* Eq. (15) for the sampled position loop of velocity mode. The plant the runtime faces is
 * x = [theta, omega], the velocity loop Kv/(s + Kv) then an integrator, discretised exactly
 * with w held over T: x[k+1] = Phi_v x[k] + Gamma_v w[k]; with w[k] = Kp (u[k] - theta[k])
 * the loop is x[k+1] = A_cl x[k] + Kp Gamma_v u[k], A_cl = Phi_v - Kp Gamma_v [1 0].
 * F(z)'s numerator is z^2 - trace(A_cl) z + det(A_cl) (its roots are A_cl's eigenvalues, a
 * real or a complex pair), its poles e^(mu1 T), e^(mu2 T), and F(1) = 1. Returns 0, or -1
 * under the same conditions as rig_compensator_design_matched. */
int rig_compensator_design_sampled_loop(double kp, double kv, double mu1, double mu2,
                                        double period_s, rig_compensator_design *design);

/* The tick's coefficients for mode (all 0 for RIG_COMPENSATOR_OFF): for
 * RIG_COMPENSATOR_POLE_ZERO, loop picks the design (RIG_LOOP_IN_DRIVE the matched one,
 * RIG_LOOP_SAMPLED_KP the sampled-loop one). Returns 0, or -1 if the mode, the loop or a
 * parameter is not usable, or the coefficients as float32 are not
 * (rig_compensator_coefficients_usable: finite, a stable filter), or rounding them to float32
 * moved G(z)'s poles off the design (1 % of (1 - z1)(1 - z2) or of 1 - z1 z2: slow poles at a
 * short period). */
int rig_compensator_design_coefficients(rig_compensator_mode mode, rig_compensator_loop loop,
                                        double kp, double kv, double mu1, double mu2,
                                        double period_s, rig_compensator_coefficients *out);

/* Whether coefficients designed elsewhere can run in mode: finite, G(z)'s poles inside the
 * unit circle (Jury: |a2| < 1, |a1| < 1 + a2) for pole-zero, positive gains for the preview
 * inverse. What a generator can check of its record's coefficients without the design. */
bool rig_compensator_coefficients_usable(rig_compensator_mode mode,
                                         const rig_compensator_coefficients *c);

/* Sets up the compensator on coefficients designed elsewhere (a generator's, from its record);
 * returns 0, or -1 if the mode is unknown or the coefficients are not usable in it. */
int rig_compensator_init_coefficients(rig_compensator *comp, rig_compensator_mode mode,
                                      const rig_compensator_coefficients *c);

/* Designs and sets up the compensator; RIG_COMPENSATOR_OFF passes the reference through (u = r). For
 * RIG_COMPENSATOR_POLE_ZERO, loop picks the design: RIG_LOOP_IN_DRIVE the matched one,
 * RIG_LOOP_SAMPLED_KP the sampled-loop one; the other modes ignore it. Returns 0, or -1 if
 * the mode, the loop or a parameter is not usable. */
int rig_compensator_init_loop(rig_compensator *comp, rig_compensator_mode mode,
                              rig_compensator_loop loop, double kp, double kv, double mu1,
                              double mu2, double period_s);

/* rig_compensator_init_loop with RIG_LOOP_IN_DRIVE. */
int rig_compensator_init(rig_compensator *comp, rig_compensator_mode mode, double kp, double kv,
                         double mu1, double mu2, double period_s);

/* Starts from rest at reference r0 (no transient at the first sample). */
void rig_compensator_reset_q(rig_compensator *comp, rig_pos r0);

/* One tick of eq. (15) (or of OFF): the compensated reference u[k] for the reference r[k],
 * in the tick's numbers (fixed point in, float32 inside). */
rig_pos rig_compensator_step_q(rig_compensator *comp, rig_pos reference);

/* The same in radians, for a host program: converts to and from the fixed point around the
 * tick's own step (OFF passes the reference through untouched). Not for the tick. */
void rig_compensator_reset(rig_compensator *comp, double r0);
double rig_compensator_step(rig_compensator *comp, double reference);

/* One tick of RIG_COMPENSATOR_PREVIEW_INVERSE: window holds r[k-1], r[k], r[k+1], r[k+2]. */
rig_pos rig_compensator_preview(const rig_compensator *comp, const rig_pos window[4]);

#endif
