#include "rig_playback.h"

#include "rig_sample_check.h" /* RIG_SAMPLE_ACCEL_TOLERANCE: the samples are held to the same */
#include <math.h>
#include <stddef.h>
#include <string.h>

void rig_playback_init(rig_playback *p, uint16_t joint_count, double period_s,
                       const double *accel_limit)
{
    memset(p, 0, sizeof *p);
    p->joint_count = joint_count;
    for (int j = 0; j < joint_count; j++) {
        double limit = accel_limit[j] * period_s * period_s;
        p->step_limit[j] = (float)limit;
        p->step_allowed[j] =
            (float)(limit * (1.0 + RIG_SAMPLE_ACCEL_TOLERANCE) + 2.0 / RIG_POS_ONE_RAD);
    }
}

void rig_playback_place(rig_playback *p, uint32_t index, const rig_pos *at, const rig_pos *before,
                        float rate)
{
    size_t bytes = (size_t)p->joint_count * sizeof(rig_pos);
    p->index = index;
    p->phase = 0.0f;
    p->rate = rate;
    memcpy(p->position, at, bytes);
    memcpy(p->previous, before, bytes);
}

/* x = tau - index, x in [0, 3], as the segment floor(x) and the way along it: the same for
 * every joint, so found once for all of them. */
static rig_path_point point_at(float x)
{
    int s = x < 1.0f ? 0 : (x < 2.0f ? 1 : 2);
    rig_path_point at = {s, x - (float)s};
    return at;
}

/* Q at x (rig_playback_at takes a sample itself without a call; here x = 1 gives q[index + 1]
 * bit for bit too, as 0 * a finite difference is 0). The segment's difference is
 * taken in fixed point and scaled in float32: its rounding is relative to the step along
 * the segment, not to the position. */
rig_pos rig_playback_between(const rig_pos *const w[RIG_PLAYBACK_WINDOW], int j,
                             rig_path_point x)
{
    rig_pos start = w[x.segment][j];
    return start + rig_pos_from_f(x.along * rig_pos_delta_f(w[x.segment + 1][j] - start));
}

/* Whether every joint's second difference at x is allowed; Q(x) of each joint in `at` (the
 * usual case goes on with them, rather than computing them again). */
static int allowed(const rig_playback *p, const rig_pos *const w[RIG_PLAYBACK_WINDOW], float x,
                   float share, rig_pos *at)
{
    rig_path_point point = point_at(x);
    for (int j = 0; j < p->joint_count; j++) {
        at[j] = rig_playback_at(w, j, point);
        float second = rig_pos_delta_f(at[j] - 2 * p->position[j] + p->previous[j]);
        if (!(fabsf(second) <= share * p->step_allowed[j])) {
            return 0;
        }
    }
    return 1;
}

/* The x in [lo, hi] on segment s (x - s in [0, 1]) whose second difference is allowed for
 * every joint: an interval, since Q is linear there. Returns 0 if it is empty. */
static int allowed_interval(const rig_playback *p, const rig_pos *const w[RIG_PLAYBACK_WINDOW],
                            int s, float share, float *lo, float *hi)
{
    for (int j = 0; j < p->joint_count; j++) {
        /* 2 r[n] - r[n-1] - q[s]: where the constant rate goes, from the segment's start */
        float predicted = rig_pos_delta_f(2 * p->position[j] - p->previous[j] - w[s][j]);
        float slope = rig_pos_delta_f(w[s + 1][j] - w[s][j]);
        /* The edges at the limit itself: a stop brakes at the limit, not at its tolerance;
         * less what float32 cannot place exactly along the segment, x's step (2.4e-7 near 3)
         * and the rounding of x times the segment, both relative to the segment's length;
         * and, absolute, rig_pos_from_f's rounding of r (2^-33 rad) in each of the second
         * difference's terms, with room to spare (4 steps of 2^-32 rad). */
        float limit = share * p->step_limit[j] - fabsf(slope) * 1e-6f - 4.0f * RIG_POS_RAD_F;
        limit = limit > 0.0f ? limit : 0.0f;
        float below = predicted - limit;
        float above = predicted + limit;
        if (slope == 0.0f) {
            if (below > 0.0f || above < 0.0f) return 0;
            continue;
        }
        float a = (float)s + below / slope, b = (float)s + above / slope;
        if (slope < 0.0f) {
            float t = a;
            a = b;
            b = t;
        }
        *lo = *lo > a ? *lo : a;
        *hi = *hi < b ? *hi : b;
        if (!(*lo <= *hi)) return 0;
    }
    return 1;
}

static float clamp(float x, float lo, float hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

/* The allowed x nearest the wanted one, in [first, last]; *at_known tells whether `at` holds
 * Q(x) (it does when the wanted x is allowed). */
static float choose(const rig_playback *p, const rig_pos *const w[RIG_PLAYBACK_WINDOW],
                    float first, float last, float wanted, float share, rig_pos *at,
                    int *at_known)
{
    *at_known = allowed(p, w, wanted, share, at);
    if (*at_known) {
        return wanted; /* the usual case: the plan at its rate, or a rate change within limits */
    }
    float best = -1.0f;
    for (int s = 0; s < 2; s++) {
        float lo = first > (float)s ? first : (float)s;
        float hi = last < (float)s + 1.0f ? last : (float)s + 1.0f;
        if (lo > hi || !allowed_interval(p, w, s, share, &lo, &hi)) continue;
        float x = clamp(wanted, lo, hi);
        if (best < 0.0f || fabsf(x - wanted) < fabsf(best - wanted)) best = x;
    }
    /* Rounding can empty both intervals at an edge, and a share below 1 can ask for less than
     * the plan itself needs; the constant rate is always within the full limits. */
    if (best >= 0.0f) return best;
    float constant = first + p->rate;
    return constant < last ? constant : last;
}

uint32_t rig_playback_step(rig_playback *p, const rig_pos *const w[RIG_PLAYBACK_WINDOW],
                           float target, float share)
{
    float first = p->phase, last = p->phase + 1.0f;
    rig_pos at[RIG_MAX_JOINTS];
    int at_known;
    float x = choose(p, w, first, last, clamp(first + target, first, last), share, at, &at_known);
    rig_path_point point = point_at(x);
    for (int j = 0; j < p->joint_count; j++) {
        p->previous[j] = p->position[j];
        p->position[j] = at_known ? at[j] : rig_playback_between(w, j, point);
    }
    p->rate = x - first;
    uint32_t moved = x >= 2.0f ? 2u : (x >= 1.0f ? 1u : 0u);
    p->index += moved;
    p->phase = x - (float)moved;
    return moved;
}

rig_path_point rig_playback_ahead(const rig_playback *p, int ahead)
{
    return point_at(p->phase + (float)ahead * p->rate);
}

rig_stop_need rig_playback_stop_from(rig_stop_source source, void *context, uint32_t count,
                                     uint32_t k, const rig_playback *initialized, float share)
{
    rig_playback p = *initialized;
    rig_pos at[RIG_MAX_JOINTS];
    memcpy(at, source(context, k), sizeof at);
    rig_playback_place(&p, k, at, source(context, k - 1u), 1.0f);
    uint32_t ticks = 0;
    /* Bounded: the rate falls every tick it can, and the constant rate is the fallback, so a
     * plan that cannot stop within its own length is reported by its length. */
    const rig_pos *w[RIG_PLAYBACK_WINDOW];
    uint32_t window_at = UINT32_MAX; /* the index w was fetched for: a slow stop stays there */
    while (p.rate > 0.0f && p.index + 1u < count) {
        if (p.index != window_at) {
            for (uint32_t i = 0; i < RIG_PLAYBACK_WINDOW; i++) {
                w[i] = source(context, p.index + i < count ? p.index + i : count - 1u);
            }
            window_at = p.index;
        }
        rig_playback_step(&p, w, 0.0f, share);
        ticks++;
    }
    /* The window beyond the index, and one sample more: a stop that starts part-way along a
     * segment (after a feed override or a hold) reads one further. */
    rig_stop_need need = {p.index - k + RIG_PLAYBACK_WINDOW, ticks, k};
    return need;
}

int rig_stop_need_worse(const rig_stop_need *a, const rig_stop_need *b)
{
    return a->samples_ahead > b->samples_ahead ||
           (a->samples_ahead == b->samples_ahead && a->ticks > b->ticks);
}

/* The plan's samples as push_sample queues them (fixed point), converted a few at a time
 * without a heap: a window's samples are consecutive, so each has its own slot. */
#define STOP_NEED_SLOTS (RIG_PLAYBACK_WINDOW + 1)

typedef struct converted_samples {
    const double *samples;
    uint16_t joint_count;
    uint32_t held[STOP_NEED_SLOTS];
    rig_pos q[STOP_NEED_SLOTS][RIG_MAX_JOINTS];
} converted_samples;

static const rig_pos *sample_at(void *context, uint32_t k)
{
    converted_samples *c = context;
    uint32_t slot = k % STOP_NEED_SLOTS;
    if (c->held[slot] != k) {
        for (int j = 0; j < c->joint_count; j++) {
            c->q[slot][j] = rig_pos_from_rad(c->samples[(size_t)k * c->joint_count + (size_t)j]);
        }
        c->held[slot] = k;
    }
    return c->q[slot];
}

rig_stop_need rig_playback_stop_need(const double *samples, uint32_t count, uint16_t joint_count,
                                     double period_s, const double *accel_limit, float share)
{
    rig_stop_need worst = {0, 0, 0};
    rig_playback p;
    rig_playback_init(&p, joint_count, period_s, accel_limit);
    converted_samples c;
    c.samples = samples;
    c.joint_count = joint_count;
    for (uint32_t i = 0; i < STOP_NEED_SLOTS; i++) c.held[i] = UINT32_MAX;
    for (uint32_t k = 1; k + 1u < count; k++) {
        rig_stop_need need = rig_playback_stop_from(sample_at, &c, count, k, &p, share);
        if (rig_stop_need_worse(&need, &worst)) worst = need;
    }
    return worst;
}
