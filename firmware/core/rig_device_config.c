#include <float.h>
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <string.h>

#include "rig_device_config.h"

/* What a field must be, a sentence fragment for the host's messages (device files, rig-image).
 * A generator reports the field and the joint only, so its build (RIG_CONFIG_TEXT 0, the
 * cross build's) keeps none of these sentences in flash: 0.8 KB. */
#ifndef RIG_CONFIG_TEXT
#define RIG_CONFIG_TEXT 1
#endif
#if RIG_CONFIG_TEXT
#define ALLOWED(text) text
#else
#define ALLOWED(text) ""
#endif

/* A field that is wrong and what it must be instead (a sentence fragment for messages). */
typedef struct problem {
    const char *field;
    const char *allowed;
} problem;

static const problem no_problem = {NULL, NULL};

static int float_finite(double x)
{
    return isfinite(x) && fabs(x) < (double)FLT_MAX;
}

/* Above 0, and a float32: the tick keeps its limits in float32 (docs/runtime.md, "Numbers") */
static int positive(double x)
{
    return float_finite(x) && x > 0.0;
}

static int within(double x, double low, double high)
{
    return isfinite(x) && x >= low && x <= high;
}

/* The velocity-mode loop the runtime closes each tick, w[k] = Kp (u[k] - theta[k]) into the
 * amplifier's velocity loop Kv/(s + Kv) (docs/compensator.md): stable if both roots of
 * z^2 - trace z + det lie inside the unit circle (Jury: |det| < 1, 1 -+ trace + det > 0). */
static int sampled_loop_stable(double kp, double kv, double period_s)
{
    double decay = exp(-kv * period_s);
    double one_minus_decay = -expm1(-kv * period_s);
    double gamma0 = period_s - one_minus_decay / kv;
    double a00 = 1.0 - kp * gamma0, a01 = one_minus_decay / kv;
    double a10 = -kp * one_minus_decay, a11 = decay;
    double trace = a00 + a11;
    double det = a00 * a11 - a01 * a10;
    return isfinite(trace) && isfinite(det) && fabs(det) < 1.0 && 1.0 - trace + det > 0.0 &&
           1.0 + trace + det > 0.0;
}

static problem joint_problem(const rig_device_config *config, int j)
{
    const rig_joint_config *c = &config->joint[j];
    static const char gain[] = ALLOWED("a gain from 0.1 to 1e5 1/s");
    if (!within(c->kp, RIG_GAIN_MIN, RIG_GAIN_MAX)) return (problem){"kp", gain};
    if (!within(c->kv, RIG_GAIN_MIN, RIG_GAIN_MAX)) return (problem){"kv", gain};
    if (c->compensator != RIG_COMPENSATOR_OFF && c->compensator != RIG_COMPENSATOR_POLE_ZERO &&
        c->compensator != RIG_COMPENSATOR_PREVIEW_INVERSE) {
        return (problem){"compensator", ALLOWED("off, pole-zero or preview-inverse")};
    }
    bool poles = c->compensator == RIG_COMPENSATOR_POLE_ZERO;
    static const char pole[] = ALLOWED("a stable pole from -1e5 to -0.1 1/s");
    if (poles && !within(-c->mu1, RIG_POLE_MIN, RIG_POLE_MAX)) return (problem){"mu1", pole};
    if (poles && !within(-c->mu2, RIG_POLE_MIN, RIG_POLE_MAX)) return (problem){"mu2", pole};
    static const char above_zero[] = ALLOWED("a number above 0 and below 3.4e38 (float32)");
    if (!positive(c->accel_limit)) return (problem){"accel_limit", above_zero};
    /* the tick's settle bound, a share of accel_limit / kv, in float32 too */
    if (!float_finite(c->accel_limit / c->kv)) {
        return (problem){"accel_limit",
                         ALLOWED("with kv, accel_limit / kv below 3.4e38 (float32)")};
    }
    if (!isfinite(c->position_min) || !isfinite(c->position_max) ||
        !(c->position_min < c->position_max)) {
        return (problem){"position_min/position_max",
                         ALLOWED("finite, position_min below position_max")};
    }
    if (!positive(c->following_error_limit)) return (problem){"following_error_limit", above_zero};
    if (!positive(c->start_tolerance)) return (problem){"start_tolerance", above_zero};
    /* Otherwise a start the arm check accepts would fault as following error at once. */
    if (c->start_tolerance > c->following_error_limit) {
        return (problem){"start_tolerance", ALLOWED("at most following_error_limit")};
    }
    if (!positive(c->encoder_frozen_motion)) return (problem){"encoder_frozen_motion", above_zero};
    if (config->mode == RIG_OUTPUT_VELOCITY) {
        if (!positive(c->volts_per_rad_s)) return (problem){"volts_per_rad_s", above_zero};
        if (!float_finite(c->kp * c->volts_per_rad_s)) { /* the tick's volts per radian */
            return (problem){"volts_per_rad_s",
                             ALLOWED("with kp, kp * volts_per_rad_s below 3.4e38 (float32)")};
        }
        if (!positive(c->volts_limit)) return (problem){"volts_limit", above_zero};
    }
    return no_problem;
}

static problem device_problem(const rig_device_config *config)
{
    if (config->joint_count < 1 || config->joint_count > RIG_MAX_JOINTS) {
        return (problem){"joint_count", ALLOWED("1 to RIG_MAX_JOINTS joints")};
    }
    if (config->period_ns < RIG_TD_MIN_PERIOD_NS || config->period_ns > RIG_TD_MAX_PERIOD_NS) {
        return (problem){"period", ALLOWED("50 us to 1 s")};
    }
    if (config->mode != RIG_OUTPUT_POSITION && config->mode != RIG_OUTPUT_VELOCITY) {
        return (problem){"mode", ALLOWED("position or velocity")};
    }
    /* Bounded in time, not ticks: the arm moves blind until the fault. */
    if (config->feedback_stale_ticks < 1 ||
        (config->feedback_stale_ticks > 1 &&
         (uint64_t)config->feedback_stale_ticks * config->period_ns > RIG_FEEDBACK_STALE_MAX_NS)) {
        return (problem){"feedback_stale_ticks",
                         ALLOWED("at least 1 tick, and more only up to 0.1 s")};
    }
    if (config->saturation_fault_ticks < 1) {
        return (problem){"saturation_fault_ticks", ALLOWED("at least 1")};
    }
    if (config->encoder_frozen_ticks < 1) {
        return (problem){"encoder_frozen_ticks", ALLOWED("at least 1")};
    }
    return no_problem;
}

/* Every value in its own range: what needs no design (and no libm). */
static problem values_problem(const rig_device_config *config, int *joint)
{
    *joint = -1;
    problem p = device_problem(config);
    for (int j = 0; p.field == NULL && j < config->joint_count; j++) {
        p = joint_problem(config, j);
        if (p.field != NULL) *joint = j;
    }
    return p;
}

static const char unusable_poles[] = ALLOWED(
    "poles for which eq. (15) at period_s has finite float32 coefficients, a stable filter, "
    "and poles that float32 keeps within 1 % (slow poles at a short period are not: faster "
    "poles or a longer period_s)");

/* Eq. (15) as the runtime runs it at this period, for a joint whose values are in range. */
static problem design_problem(const rig_device_config *config, int j,
                              rig_compensator_coefficients *out)
{
    const rig_joint_config *c = &config->joint[j];
    double period_s = (double)config->period_ns * 1e-9;
    if (config->mode == RIG_OUTPUT_VELOCITY && !sampled_loop_stable(c->kp, c->kv, period_s)) {
        return (problem){"kp", ALLOWED("small enough for the position loop the runtime closes "
                                       "each period (velocity mode) to be stable: lower kp or "
                                       "period_s")};
    }
    /* In velocity mode the runtime closes the sampled Kp loop itself, so F(z) cancels that
     * loop's poles, not the continuous servo's (docs/compensator.md). */
    rig_compensator_loop loop = config->mode == RIG_OUTPUT_VELOCITY ? RIG_LOOP_SAMPLED_KP
                                                                     : RIG_LOOP_IN_DRIVE;
    if (rig_compensator_design_coefficients(c->compensator, loop, c->kp, c->kv, c->mu1, c->mu2,
                                            period_s, out) != 0) {
        return (problem){"mu1/mu2", unusable_poles};
    }
    return no_problem;
}

static int report(problem p, int joint, int *joint_out, const char **field,
                  const char **allowed)
{
    *joint_out = p.field == NULL ? -1 : joint;
    *field = p.field;
    *allowed = p.allowed;
    return p.field == NULL ? 0 : -1;
}

int rig_device_config_design(const rig_device_config *config,
                             rig_compensator_coefficients out[RIG_MAX_JOINTS], int *joint,
                             const char **field, const char **allowed)
{
    int at;
    problem p = values_problem(config, &at);
    for (int j = 0; p.field == NULL && j < config->joint_count; j++) {
        p = design_problem(config, j, &out[j]);
        at = j;
    }
    return report(p, at, joint, field, allowed);
}

int rig_device_config_explain_designed(const rig_device_config *config,
                                       const rig_compensator_coefficients *coefficients,
                                       int *joint, const char **field, const char **allowed)
{
    int at;
    problem p = values_problem(config, &at);
    for (int j = 0; p.field == NULL && j < config->joint_count; j++) {
        if (!rig_compensator_coefficients_usable(config->joint[j].compensator,
                                                 &coefficients[j])) {
            p = (problem){"compensator_coefficients", unusable_poles};
        }
        at = j;
    }
    return report(p, at, joint, field, allowed);
}

int rig_device_config_explain(const rig_device_config *config, int *joint, const char **field,
                              const char **allowed)
{
    rig_compensator_coefficients designed[RIG_MAX_JOINTS];
    return rig_device_config_design(config, designed, joint, field, allowed);
}

int rig_device_config_check(const rig_device_config *config, int *joint, const char **field)
{
    const char *allowed;
    return rig_device_config_explain(config, joint, field, &allowed);
}

rig_td_device_expectation rig_device_config_expectation(const rig_device_config *config)
{
    rig_td_device_expectation e;
    memset(&e, 0, sizeof e);
    e.joint_count = config->joint_count;
    e.period_ns = config->period_ns;
    for (int j = 0; j < config->joint_count; j++) e.accel_limit[j] = config->joint[j].accel_limit;
    e.robot_model = config->robot_model;
    return e;
}
