#ifndef RIG_PLAYBACK_H
#define RIG_PLAYBACK_H

/* Playback of the plan at a time scale: how the runtime stops, holds, resumes and scales its
 * speed without leaving the path or breaking a joint's acceleration limit.
 *
 * The taught data is the path: the polyline Q(tau) through the samples q[0], q[1], ... with
 * tau measured in samples. Each tick the reference is r[n] = Q(tau_n), and tau advances by the
 * rate lambda_n = tau_n - tau_(n-1) in [0, 1] samples per tick (1: the plan as planned). The
 * next tau is the one nearest tau_n + target whose second difference
 *     r[n+1] - 2 r[n] + r[n-1]
 * is within a_j t_s^2 for every joint j: in plan time, q'' lambda^2 + q' lambda' within the
 * limit. With target 0 that is the hardest stop along the path the limits allow; with a feed
 * override it is a rate change as fast as the limits allow, and no faster.
 *
 * Why it can never get stuck: keeping the rate constant is always allowed. With a constant
 * lambda <= 1, r[n+1] - 2 r[n] + r[n-1] is a weighted sum of the plan's own second differences
 * with non-negative weights adding up to lambda, so it is within the limits whenever the
 * plan's samples are (rig_sample_check). So every state has a feasible next step, and every
 * reference lies on the polyline, between two samples that were checked.
 *
 * Numbers (rig_position.h): positions are rig_pos fixed point, so r[n] and its second difference
 * are exact integers; the phase, the rate, the limits and the differences the step compares
 * are float32. A sample is reached bit for bit (x = 1 is exact in float).
 *
 * Work per step: O(joints), two segments at most. No heap, no recursion, no clock. */

#include <stdint.h>

#include "rig_joints.h"
#include "rig_position.h"

/* Samples a step reads: q[index] .. q[index + RIG_PLAYBACK_WINDOW - 1] (two segments for the
 * step, one more for the preview compensator's look-ahead at the current rate). */
#define RIG_PLAYBACK_WINDOW 4

/* The gentlest controlled stop the runtime makes, as a share of the limits: after a
 * following error, when the servo is already behind, it is not asked for all it has. The
 * stop reserve a plan declares is computed for this stop, the longest. */
#define RIG_PLAYBACK_GENTLE_STOP 0.5f

typedef struct rig_playback {
    uint16_t joint_count;
    float step_limit[RIG_MAX_JOINTS];  /* a_j t_s^2: the largest second difference, rad */
    /* The same with the sample check's tolerance and the fixed point's rounding of the
     * samples (each within half a step, so a second difference within 2): what a plan
     * sample at the limit is allowed. */
    float step_allowed[RIG_MAX_JOINTS];
    uint32_t index;                    /* the sample the current segment starts at */
    float phase;                       /* tau - index, in [0, 1) */
    float rate;                        /* lambda of the last step, samples per tick */
    rig_pos position[RIG_MAX_JOINTS];  /* r[n] = Q(tau_n) */
    rig_pos previous[RIG_MAX_JOINTS];  /* r[n-1] */
} rig_playback;

void rig_playback_init(rig_playback *playback, uint16_t joint_count, double period_s,
                       const double *accel_limit);

/* Places the playback at sample `index`, with r[n] = at and r[n-1] = before, moving at `rate`
 * (0 at rest, 1 when entering the plan at full speed). */
void rig_playback_place(rig_playback *playback, uint32_t index, const rig_pos *at,
                        const rig_pos *before, float rate);

/* One tick. window[i] is q[index + i]; beyond the plan's last sample pass the last sample
 * again (the plan is held there). target is the wanted rate in [0, 1]; share (0, 1] scales
 * the limits for a gentler change (never below what the plan itself needs at a constant
 * rate). Returns how many samples the segment start moved on (0, 1 or 2): the caller may
 * drop them. */
uint32_t rig_playback_step(rig_playback *playback,
                           const rig_pos *const window[RIG_PLAYBACK_WINDOW], float target,
                           float share);

/* A point of the window's polyline, x = tau - index in [0, 3]: on the segment from
 * q[index + segment] to the next, `along` of the way. The same for every joint: found once
 * for all of them (rig_playback_ahead), then Q at it joint by joint. */
typedef struct rig_path_point {
    int segment;
    float along;
} rig_path_point;
rig_pos rig_playback_between(const rig_pos *const window[RIG_PLAYBACK_WINDOW], int joint,
                             rig_path_point x);
/* Q at x, exact at the samples themselves (x = 1 gives q[index + 1] bit for bit, so a plan
 * played at rate 1 is the plan); on a sample, the usual case, without a call. */
static inline rig_pos rig_playback_at(const rig_pos *const window[RIG_PLAYBACK_WINDOW], int joint,
                                      rig_path_point x)
{
    return x.along == 0.0f ? window[x.segment][joint] : rig_playback_between(window, joint, x);
}

/* tau_n + ahead * rate: where the reference goes next at the current rate (ahead = 1 or 2),
 * for the compensators' look-ahead (Q there by rig_playback_at). */
rig_path_point rig_playback_ahead(const rig_playback *playback, int ahead);

/* What a controlled stop needs, worst case over the plan: the playback's stop (target 0) at
 * `share` of the limits, run from every sample at full speed. The plan's stop reserve is
 * this at RIG_PLAYBACK_GENTLE_STOP, the longest stop the runtime makes. samples holds
 * count x joint_count positions in radians, sample-major (converted as push_sample does). */
typedef struct rig_stop_need {
    uint32_t samples_ahead; /* samples past the current one the stop reads, window included */
    uint32_t ticks;         /* ticks to rest */
    uint32_t from_sample;   /* where the worst one starts */
} rig_stop_need;

/* One of those stops: from sample k (1 <= k, k + 1 < count) at full speed, with the limits
 * of `initialized` (rig_playback_init) at `share`. source(context, i) gives q[i] (i < count)
 * in fixed point; it is asked for samples k - 1 .. k - 1 + samples_ahead only, so a caller
 * may produce the samples as they are asked for (the planner streams them). The last
 * RIG_PLAYBACK_WINDOW samples it returned must stay valid until it is called again: the
 * window is fetched anew only when the stop moves on. */
typedef const rig_pos *(*rig_stop_source)(void *context, uint32_t index);
rig_stop_need rig_playback_stop_from(rig_stop_source source, void *context, uint32_t count,
                                     uint32_t k, const rig_playback *initialized, float share);

/* Whether stop a needs more than stop b: more samples ahead, or as many and more ticks. */
int rig_stop_need_worse(const rig_stop_need *a, const rig_stop_need *b);

rig_stop_need rig_playback_stop_need(const double *samples, uint32_t count, uint16_t joint_count,
                                     double period_s, const double *accel_limit, float share);

#endif
