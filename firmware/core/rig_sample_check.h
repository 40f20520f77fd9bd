#ifndef RIG_SAMPLE_CHECK_H
#define RIG_SAMPLE_CHECK_H

/* The check every plan sample passes before it may reach a servo, one sample at a time:
 * finite, inside the joint's position range, and a second difference
 * (q[k] - 2 q[k-1] + q[k-2]) / t_s^2 within the joint's acceleration limit.
 *
 * The plan is checked as the runtime plays it: held at its first sample before it starts and
 * at its last sample after it ends, so "starts and ends at rest" is the same second-difference
 * test at both ends (q[-1] = q[-2] = q[0] and q[N] = q[N+1] = q[N-1]).
 *
 * One implementation for the runtime (each pushed sample, O(joints)), rig-td validate,
 * rig-play and rig-simulate (the whole plan, before arming). Constant memory. */

#include <stdint.h>

#include "rig_joints.h"

typedef enum rig_sample_verdict {
    RIG_SAMPLE_OK = 0,
    RIG_SAMPLE_NON_FINITE = 1,   /* NaN or infinite */
    RIG_SAMPLE_OUT_OF_RANGE = 2, /* outside [position_min, position_max] */
    RIG_SAMPLE_ACCEL = 3         /* second difference beyond the acceleration limit */
} rig_sample_verdict;

typedef struct rig_sample_problem {
    rig_sample_verdict verdict;
    uint32_t sample; /* index of the offending sample (for ACCEL, the last of the three) */
    int joint;       /* 0-based */
    double value;    /* the position (rad) or the acceleration (rad/s^2) found */
    double limit;    /* what it was held against */
} rig_sample_problem;

typedef struct rig_sample_check {
    uint16_t joint_count;
    double period_s;
    double accel_limit[RIG_MAX_JOINTS];  /* rad/s^2 */
    double step_limit[RIG_MAX_JOINTS];   /* the same as a second difference, rad */
    double position_min[RIG_MAX_JOINTS]; /* rad; -inf/+inf when there is no range */
    double position_max[RIG_MAX_JOINTS];
    double previous[2][RIG_MAX_JOINTS];  /* q[k-1], q[k-2] */
    uint32_t count;                      /* samples accepted so far */
} rig_sample_check;

/* A second difference may exceed the limit by this much relative: the rounding of the
 * difference itself, not a margin. */
#define RIG_SAMPLE_ACCEL_TOLERANCE 1e-9

/* position_min and position_max may be NULL: no range to check. */
void rig_sample_check_init(rig_sample_check *check, uint16_t joint_count, double period_s,
                           const double *accel_limit, const double *position_min,
                           const double *position_max);

/* Checks the next sample. RIG_SAMPLE_OK accepts it; anything else leaves the check as it was
 * (the sample is not accepted) and fills *problem. */
rig_sample_verdict rig_sample_check_push(rig_sample_check *check, const double *positions,
                                         rig_sample_problem *problem);

/* The plan's end: the last sample held must keep the limit (the plan ends at rest). */
rig_sample_verdict rig_sample_check_finish(const rig_sample_check *check,
                                           rig_sample_problem *problem);

const char *rig_sample_verdict_name(rig_sample_verdict verdict);

#endif
