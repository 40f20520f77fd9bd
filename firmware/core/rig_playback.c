#include "rig_playback.h"

#include <math.h>

#include "rig_sample_check.h" /* RIG_SAMPLE_ACCEL_TOLERANCE: the samples are held to the same */
#include <stddef.h>
#include <string.h>

void rig_playback_init(rig_playback *p, uint16_t joint_count, double period_s,
                       const double *accel_limit)
{
    memset(p, 0, sizeof *p);
    p->joint_count = joint_count;
    for (int j = 0; j < joint_count; j++) {
        p->step_limit[j] = accel_limit[j] * period_s * period_s;
    }
}

void rig_playback_place(rig_playback *p, uint32_t index, const double *at, const double *before,
                        double rate)
{
    size_t bytes = (size_t)p->joint_count * sizeof(double);
    p->index = index;
    p->phase = 0.0;
    p->rate = rate;
    memcpy(p->position, at, bytes);
    memcpy(p->previous, before, bytes);
}

/* Q at x = tau - index, x in [0, 3]: on segment floor(x), exact at the samples themselves
 * (x = 1 gives q[index + 1] bit for bit, so a plan played at rate 1 is the plan). */
static double path_at(const double *const w[RIG_PLAYBACK_WINDOW], int j, double x)
{
    int s = x < 1.0 ? 0 : (x < 2.0 ? 1 : 2);
    return w[s][j] + (x - (double)s) * (w[s + 1][j] - w[s][j]);
}

static int allowed(const rig_playback *p, const double *const w[RIG_PLAYBACK_WINDOW], double x,
                   double share)
{
    for (int j = 0; j < p->joint_count; j++) {
        double second = path_at(w, j, x) - 2.0 * p->position[j] + p->previous[j];
        if (!(fabs(second) <= share * p->step_limit[j] * (1.0 + RIG_SAMPLE_ACCEL_TOLERANCE))) {
            return 0;
        }
    }
    return 1;
}

/* The x in [lo, hi] on segment s (x - s in [0, 1]) whose second difference is allowed for
 * every joint: an interval, since Q is linear there. Returns 0 if it is empty. */
static int allowed_interval(const rig_playback *p, const double *const w[RIG_PLAYBACK_WINDOW],
                            int s, double share, double *lo, double *hi)
{
    for (int j = 0; j < p->joint_count; j++) {
        double predicted = 2.0 * p->position[j] - p->previous[j];
        /* The edges at the limit itself: a stop brakes at the limit, not at its tolerance. */
        double limit = share * p->step_limit[j];
        double below = predicted - limit - w[s][j];
        double above = predicted + limit - w[s][j];
        double slope = w[s + 1][j] - w[s][j];
        if (slope == 0.0) {
            if (below > 0.0 || above < 0.0) return 0;
            continue;
        }
        double a = (double)s + below / slope, b = (double)s + above / slope;
        if (slope < 0.0) {
            double t = a;
            a = b;
            b = t;
        }
        *lo = fmax(*lo, a);
        *hi = fmin(*hi, b);
        if (!(*lo <= *hi)) return 0;
    }
    return 1;
}

static double clamp(double x, double lo, double hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

/* The allowed x nearest the wanted one, in [first, last]. */
static double choose(const rig_playback *p, const double *const w[RIG_PLAYBACK_WINDOW],
                     double first, double last, double wanted, double share)
{
    if (allowed(p, w, wanted, share)) {
        return wanted; /* the usual case: the plan at its rate, or a rate change within limits */
    }
    double best = -1.0;
    for (int s = 0; s < 2; s++) {
        double lo = fmax(first, (double)s), hi = fmin(last, (double)s + 1.0);
        if (lo > hi || !allowed_interval(p, w, s, share, &lo, &hi)) continue;
        double x = clamp(wanted, lo, hi);
        if (best < 0.0 || fabs(x - wanted) < fabs(best - wanted)) best = x;
    }
    /* Rounding can empty both intervals at an edge, and a share below 1 can ask for less than
     * the plan itself needs; the constant rate is always within the full limits. */
    return best >= 0.0 ? best : fmin(first + p->rate, last);
}

uint32_t rig_playback_step(rig_playback *p, const double *const w[RIG_PLAYBACK_WINDOW],
                           double target, double share)
{
    double first = p->phase, last = p->phase + 1.0;
    double x = choose(p, w, first, last, clamp(first + target, first, last), share);
    for (int j = 0; j < p->joint_count; j++) {
        p->previous[j] = p->position[j];
        p->position[j] = path_at(w, j, x);
    }
    p->rate = x - first;
    uint32_t moved = x >= 2.0 ? 2u : (x >= 1.0 ? 1u : 0u);
    p->index += moved;
    p->phase = x - (double)moved;
    return moved;
}

double rig_playback_ahead(const rig_playback *p, const double *const w[RIG_PLAYBACK_WINDOW],
                          int joint, int ahead)
{
    return path_at(w, joint, p->phase + (double)ahead * p->rate);
}

rig_stop_need rig_playback_stop_need(const double *samples, uint32_t count, uint16_t joint_count,
                                     double period_s, const double *accel_limit, double share)
{
    rig_stop_need worst = {0, 0, 0};
    rig_playback p;
    rig_playback_init(&p, joint_count, period_s, accel_limit);
    size_t stride = joint_count;
    for (uint32_t k = 1; k + 1u < count; k++) {
        rig_playback_place(&p, k, samples + k * stride, samples + (k - 1u) * stride, 1.0);
        uint32_t ticks = 0;
        /* Bounded: the rate falls every tick it can, and the constant rate is the fallback,
         * so a plan that cannot stop within its own length is reported by its length. */
        while (p.rate > 0.0 && p.index + 1u < count) {
            const double *w[RIG_PLAYBACK_WINDOW];
            for (uint32_t i = 0; i < RIG_PLAYBACK_WINDOW; i++) {
                uint32_t at = p.index + i < count ? p.index + i : count - 1u;
                w[i] = samples + at * stride;
            }
            rig_playback_step(&p, w, 0.0, share);
            ticks++;
        }
        /* The window beyond the index, and one sample more: a stop that starts part-way
         * along a segment (after a feed override or a hold) reads one further. */
        uint32_t ahead = p.index - k + RIG_PLAYBACK_WINDOW;
        if (ahead > worst.samples_ahead || (ahead == worst.samples_ahead && ticks > worst.ticks)) {
            worst.samples_ahead = ahead;
            worst.ticks = ticks;
            worst.from_sample = k;
        }
    }
    return worst;
}
