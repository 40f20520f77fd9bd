#include "rig_supervisor.h"

#include <math.h>
#include <string.h>

rig_stop_category rig_fault_category(rig_fault_reason reason)
{
    switch (reason) {
    case RIG_FAULT_FOLLOWING_ERROR:
    case RIG_FAULT_SATURATION:
    case RIG_FAULT_PLAN_UNDERRUN:
    case RIG_FAULT_POSITION_LIMIT:
    case RIG_FAULT_BAD_SAMPLE:
    case RIG_FAULT_DRIVE_ERROR:
        return RIG_STOP_CATEGORY_1; /* the reference is still valid: stop along it */
    case RIG_FAULT_NONE:
        return RIG_STOP_CATEGORY_2;
    case RIG_FAULT_FEEDBACK_STALE:
    case RIG_FAULT_ENCODER_FROZEN:
    case RIG_FAULT_DRIVE:
    case RIG_FAULT_HAL:
    case RIG_FAULT_STOP_OVERRUN:
    case RIG_FAULT_PLAN_MISMATCH:
        break;
    }
    return RIG_STOP_CATEGORY_0;
}

void rig_supervisor_init(rig_supervisor *sup, const rig_device_config *config)
{
    memset(sup, 0, sizeof *sup);
    double period_s = (double)config->period_ns * 1e-9;
    for (int j = 0; j < config->joint_count; j++) {
        const rig_joint_config *c = &config->joint[j];
        sup->joint[j].kp_period = (float)(c->kp * period_s);
        sup->joint[j].frozen_motion = (float)c->encoder_frozen_motion;
        sup->joint[j].following_limit = (float)c->following_error_limit;
    }
}

void rig_supervisor_reset(rig_supervisor *sup)
{
    rig_supervisor keep = *sup;
    memset(sup, 0, sizeof *sup);
    for (int j = 0; j < RIG_MAX_JOINTS; j++) {
        sup->joint[j].kp_period = keep.joint[j].kp_period;
        sup->joint[j].frozen_motion = keep.joint[j].frozen_motion;
        sup->joint[j].following_limit = keep.joint[j].following_limit;
    }
    sup->feedback = keep.feedback; /* the joints are where they were measured */
    sup->have_feedback = keep.have_feedback;
}

static bool raise(rig_fault *event, rig_fault_reason reason, int joint, float value,
                  float limit, uint32_t detail)
{
    memset(event, 0, sizeof *event);
    event->reason = reason;
    event->joint = joint;
    event->value = value;
    event->limit = limit;
    event->detail = detail;
    return true;
}

/* A joint reports "fresh" positions that do not change while it is driven along a moving
 * reference: the encoder (or its link) is frozen. Two conditions, each over the ticks since
 * the reading last changed, and both past encoder_frozen_motion:
 *   - the reference travelled that far: a joint held still (feed hold, override 0, a joint
 *     the plan does not move) is never judged, whatever small command holds it there;
 *   - the position loop's velocity command, Kp |u - theta|, integrates to that far: the motion
 *     the joint was told to make, so a servo slow to start (theta grows as t^4 while r grows
 *     as t^2) is not taken for a frozen one.
 * Only a driven joint is judged. */
static bool frozen(rig_supervisor_joint *s, const rig_device_config *config, rig_pos position,
                   rig_pos last, const rig_pos *reference, const rig_pos *commanded, bool judged)
{
    /* r and u by pointer: read only where they are used (by value, GCC at -Os loads both
     * ahead of the test and keeps them on the stack) */
    if (!judged || position != last) {
        s->unchanged_ticks = 0;
        s->expected_motion = 0.0f;
        s->reference_at_change = *reference;
        return false;
    }
    s->unchanged_ticks++;
    s->expected_motion += s->kp_period * fabsf(rig_pos_delta_f(*commanded - position));
    float travelled = fabsf(rig_pos_delta_f(*reference - s->reference_at_change));
    return s->unchanged_ticks >= config->encoder_frozen_ticks &&
           travelled > s->frozen_motion && s->expected_motion > s->frozen_motion;
}

bool rig_supervise_feedback(rig_supervisor *sup, const rig_device_config *config,
                            int status, const rig_hal_feedback *fb, const rig_pos *reference,
                            const rig_pos *commanded, bool driven, rig_fault *event)
{
    if (status == RIG_HAL_ERR_BUSY) {
        sup->busy_reads++;
    } else if (status != RIG_HAL_OK && status != RIG_HAL_ERR_DRIVE) {
        return raise(event, RIG_FAULT_HAL, -1, (float)status, 0.0f, (uint32_t)-status);
    }
    bool found = false;
    uint32_t fresh = 0;
    uint32_t reported = fb->fresh_mask; /* read once: sup->feedback may be *fb's type */
    bool judged = driven && sup->driven; /* this tick and the last drove the joints */
    int stale = -1; /* the first joint without fresh feedback for too long */
    /* All positions first, checks after: whatever is found, the hold uses this tick's. */
    for (int j = 0; j < config->joint_count; j++) {
        rig_supervisor_joint *s = &sup->joint[j];
        rig_pos position = fb->position[j];
        /* An end of rig_pos's range is what a back-end's conversion makes of a non-number
         * (rig_position.h): no position, so never a measurement a hold could copy. */
        bool usable = position > RIG_POS_MIN && position < RIG_POS_MAX;
        if ((reported & (1u << j)) && usable) {
            if (frozen(s, config, position, sup->feedback.position[j], &reference[j],
                       &commanded[j], judged) && !found) {
                found = raise(event, RIG_FAULT_ENCODER_FROZEN, j, s->expected_motion,
                              s->frozen_motion, s->unchanged_ticks);
            }
            sup->feedback.position[j] = position;
            s->stale_ticks = 0;
            fresh |= 1u << j;
        } else if (++s->stale_ticks >= config->feedback_stale_ticks && stale < 0) {
            stale = j; /* a fresh joint's count is 0, never at the limit (at least 1) */
        }
    }
    sup->feedback.fresh_mask = fresh;
    sup->driven = driven;
    uint32_t all = (1u << config->joint_count) - 1u;
    if (!sup->have_feedback && (fresh & all) == all) {
        sup->have_feedback = true;
    }
    uint32_t faulted = fb->drive_fault_mask & all;
    if (faulted != 0) {
        int j = 0;
        while (!(faulted & (1u << j))) j++; /* the lowest joint's */
        return raise(event, RIG_FAULT_DRIVE, j, 0.0f, 0.0f, fb->drive_fault_code[j]);
    }
    if (status == RIG_HAL_ERR_DRIVE) {
        return raise(event, RIG_FAULT_DRIVE, -1, 0.0f, 0.0f, 0);
    }
    if (!found && stale >= 0) {
        found = raise(event, RIG_FAULT_FEEDBACK_STALE, stale,
                      (float)sup->joint[stale].stale_ticks,
                      (float)config->feedback_stale_ticks, 0);
    }
    if (!found && fb->stop == RIG_HAL_STOP_CONTROLLED) {
        found = raise(event, RIG_FAULT_DRIVE_ERROR, fb->stop_joint, 0.0f, 0.0f, fb->stop_code);
    }
    return found;
}

bool rig_supervise_following(const rig_supervisor *sup, const rig_device_config *config,
                             const rig_pos *reference, float scale, rig_fault *event)
{
    for (int j = 0; j < config->joint_count; j++) {
        float error = fabsf(rig_pos_delta_f(reference[j] - sup->feedback.position[j]));
        float limit = sup->joint[j].following_limit * scale;
        if (!(error <= limit)) {
            return raise(event, RIG_FAULT_FOLLOWING_ERROR, j, error, limit, 0);
        }
    }
    return false;
}

bool rig_supervise_position(const rig_device_config *config, const rig_pos *u,
                            const rig_pos *minimum, const rig_pos *maximum, rig_fault *event)
{
    for (int j = 0; j < config->joint_count; j++) {
        if (u[j] < minimum[j]) {
            return raise(event, RIG_FAULT_POSITION_LIMIT, j, rig_pos_delta_f(u[j]),
                         rig_pos_delta_f(minimum[j]), 0);
        }
        if (u[j] > maximum[j]) {
            return raise(event, RIG_FAULT_POSITION_LIMIT, j, rig_pos_delta_f(u[j]),
                         rig_pos_delta_f(maximum[j]), 0);
        }
    }
    return false;
}

bool rig_supervise_saturation(rig_supervisor *sup, const rig_device_config *config,
                              uint32_t saturated, const float *volts, rig_fault *event)
{
    /* A count is above 0 only for a joint clamped last tick: with none then or now, every
     * count is 0 and stays 0 (the usual tick). */
    uint32_t counting = saturated | sup->saturated_last;
    sup->saturated_last = saturated;
    if (counting == 0) {
        return false;
    }
    for (int j = 0; j < config->joint_count; j++) {
        rig_supervisor_joint *s = &sup->joint[j];
        s->saturated_ticks = (saturated & (1u << j)) ? s->saturated_ticks + 1u : 0u;
    }
    for (int j = 0; j < config->joint_count; j++) {
        /* A count of at least 1 (the limit's least) is a command clamped this tick: its
         * magnitude is the bound itself. */
        if (sup->joint[j].saturated_ticks >= config->saturation_fault_ticks) {
            return raise(event, RIG_FAULT_SATURATION, j, volts[j], fabsf(volts[j]), 0);
        }
    }
    return false;
}

bool rig_supervise_write(rig_supervisor *sup, const rig_device_config *config, int status,
                         rig_fault *event)
{
    /* A transmit queue that stays full sends nothing, safe commands included. Counted as a
     * debt that each sent command pays back one of, so that mostly-BUSY (two in three)
     * escalates too, and an occasional BUSY never does. */
    if (status == RIG_HAL_ERR_BUSY) {
        sup->busy_writes++;
        if (++sup->busy_write_debt >= config->feedback_stale_ticks) {
            return raise(event, RIG_FAULT_HAL, -1, (float)sup->busy_write_debt,
                         (float)config->feedback_stale_ticks, (uint32_t)-status);
        }
        return false;
    }
    if (sup->busy_write_debt > 0) sup->busy_write_debt--;
    if (status != RIG_HAL_OK) {
        return raise(event, RIG_FAULT_HAL, -1, (float)status, 0.0f, (uint32_t)-status);
    }
    return false;
}
