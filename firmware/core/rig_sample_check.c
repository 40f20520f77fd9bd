#include "rig_sample_check.h"

#include <math.h>
#include <string.h>

void rig_sample_check_init(rig_sample_check *check, uint16_t joint_count, double period_s,
                           const double *accel_limit, const double *position_min,
                           const double *position_max)
{
    memset(check, 0, sizeof *check);
    check->joint_count = joint_count;
    check->period_s = period_s;
    for (int j = 0; j < joint_count; j++) {
        check->accel_limit[j] = accel_limit[j];
        check->step_limit[j] =
            accel_limit[j] * period_s * period_s * (1.0 + RIG_SAMPLE_ACCEL_TOLERANCE);
        check->position_min[j] = position_min ? position_min[j] : -(double)INFINITY;
        check->position_max[j] = position_max ? position_max[j] : (double)INFINITY;
    }
}

static rig_sample_verdict report(rig_sample_problem *problem, rig_sample_verdict verdict,
                                 uint32_t sample, int joint, double value, double limit)
{
    problem->verdict = verdict;
    problem->sample = sample;
    problem->joint = joint;
    problem->value = value;
    problem->limit = limit;
    return verdict;
}

/* The second difference a, b, c of joint j against its limit. */
static int accel_within(const rig_sample_check *check, int j, double a, double b, double c)
{
    return fabs(c - 2.0 * b + a) <= check->step_limit[j];
}

static double accel_of(const rig_sample_check *check, double a, double b, double c)
{
    return (c - 2.0 * b + a) / (check->period_s * check->period_s);
}

rig_sample_verdict rig_sample_check_push(rig_sample_check *check, const double *q,
                                         rig_sample_problem *problem)
{
    uint32_t k = check->count;
    for (int j = 0; j < check->joint_count; j++) {
        if (!isfinite(q[j])) {
            return report(problem, RIG_SAMPLE_NON_FINITE, k, j, q[j], 0.0);
        }
        if (q[j] < check->position_min[j]) {
            return report(problem, RIG_SAMPLE_OUT_OF_RANGE, k, j, q[j], check->position_min[j]);
        }
        if (q[j] > check->position_max[j]) {
            return report(problem, RIG_SAMPLE_OUT_OF_RANGE, k, j, q[j], check->position_max[j]);
        }
    }
    /* Before the first sample the plan is held at it, so q[-1] = q[-2] = q[0]. */
    const double *q1 = k > 0 ? check->previous[0] : q;
    const double *q2 = k > 1 ? check->previous[1] : q1;
    for (int j = 0; j < check->joint_count; j++) {
        if (!accel_within(check, j, q2[j], q1[j], q[j])) {
            return report(problem, RIG_SAMPLE_ACCEL, k, j, accel_of(check, q2[j], q1[j], q[j]),
                          check->accel_limit[j]);
        }
    }
    size_t bytes = (size_t)check->joint_count * sizeof(double);
    memcpy(check->previous[1], check->previous[0], bytes);
    memcpy(check->previous[0], q, bytes);
    check->count = k + 1u;
    return RIG_SAMPLE_OK;
}

rig_sample_verdict rig_sample_check_finish(const rig_sample_check *check,
                                           rig_sample_problem *problem)
{
    if (check->count < 2u) {
        return RIG_SAMPLE_OK; /* one sample held is at rest */
    }
    /* Held after the last sample: q[N] = q[N-1], whose second difference is
     * q[N-2] - q[N-1]; the next one, q[N+1], adds nothing (q[N-1] - 2 q[N-1] + q[N-1] = 0). */
    const double *last = check->previous[0], *before = check->previous[1];
    for (int j = 0; j < check->joint_count; j++) {
        if (!accel_within(check, j, before[j], last[j], last[j])) {
            return report(problem, RIG_SAMPLE_ACCEL, check->count, j,
                          accel_of(check, before[j], last[j], last[j]), check->accel_limit[j]);
        }
    }
    return RIG_SAMPLE_OK;
}

const char *rig_sample_verdict_name(rig_sample_verdict verdict)
{
    switch (verdict) {
    case RIG_SAMPLE_OK: return "ok";
    case RIG_SAMPLE_NON_FINITE: return "not a finite number";
    case RIG_SAMPLE_OUT_OF_RANGE: return "outside the joint's position range";
    case RIG_SAMPLE_ACCEL: return "second difference beyond the acceleration limit";
    }
    return "unknown";
}
