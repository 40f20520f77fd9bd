#include "rig_runtime.h"

#include <math.h>
#include <stdatomic.h>
#include <string.h>

static double period_s(const rig_runtime *rt)
{
    return (double)rt->config.period_ns * 1e-9;
}

/* The port fills the FIFO and the tick empties it, possibly from a timer interrupt: the
 * fences keep a sample's bytes ahead of the index that publishes it. Clearing it (arm, stop,
 * reset) is only ever done between ticks. */
static uint32_t fifo_count(const rig_runtime *rt)
{
    uint32_t count = rt->fifo_head - rt->fifo_tail;
    atomic_signal_fence(memory_order_acquire);
    return count;
}

static void fifo_clear(rig_runtime *rt)
{
    rt->fifo_tail = rt->fifo_head;
}

/* The queued sample `ahead` places after the next one to play. */
static const double *fifo_peek_at(const rig_runtime *rt, uint32_t ahead)
{
    return rt->sample_fifo[(rt->fifo_tail + ahead) % RIG_SAMPLE_FIFO_CAPACITY];
}

static const double *fifo_peek(const rig_runtime *rt)
{
    return fifo_peek_at(rt, 0);
}

static void copy_positions(double *to, const double *from, int joints)
{
    memcpy(to, from, (size_t)joints * sizeof *to);
}

static void enter_fault(rig_runtime *rt, rig_fault_reason reason, int joint, double value,
                        double limit, uint32_t detail)
{
    if (rt->state == RIG_STATE_FAULT) {
        return; /* keep the first cause */
    }
    rt->state = RIG_STATE_FAULT;
    rt->fault.reason = reason;
    rt->fault.joint = joint;
    rt->fault.tick = rt->tick;
    rt->fault.value = value;
    rt->fault.limit = limit;
    rt->fault.detail = detail;
    /* Position mode holds where the joints are now, not where the plan wanted them; a joint
     * whose feedback is not fresh holds its last reference, not a position from long ago. */
    for (int j = 0; rt->have_feedback && j < rt->config.joint_count; j++) {
        bool fresh = (rt->feedback.fresh_mask & (1u << j)) != 0;
        rt->hold[j] = fresh ? rt->feedback.position[j] : rt->reference[j];
    }
}

static void restart_compensators(rig_runtime *rt, const double *at)
{
    for (int j = 0; j < rt->config.joint_count; j++) {
        rig_compensator_reset(&rt->compensator[j], at[j]);
        rt->reference_rate[j] = 0.0;
    }
}

rig_result rig_runtime_init(rig_runtime *rt, const rig_device_config *config, rig_hal hal)
{
    int joint;
    const char *field;
    if (hal.ops == NULL || hal.ops->read_feedback == NULL || hal.ops->write_command == NULL) {
        return RIG_ERR_ARGUMENT;
    }
    if (rig_device_config_check(config, &joint, &field) != 0) {
        return RIG_ERR_CONFIG;
    }
    memset(rt, 0, sizeof *rt);
    rt->config = *config;
    rt->hal = hal;
    rt->state = RIG_STATE_IDLE;
    rt->fault.joint = -1;
    for (int j = 0; j < config->joint_count; j++) {
        const rig_joint_config *c = &config->joint[j];
        if (rig_compensator_init(&rt->compensator[j], c->compensator, c->kp, c->kv, c->mu1,
                                 c->mu2, period_s(rt)) != 0) {
            return RIG_ERR_CONFIG;
        }
    }
    rig_telemetry_init(&rt->telemetry);
    return RIG_OK;
}

/* ---- transitions requested by the port (between ticks) ---- */

static rig_mismatch header_mismatch(const rig_runtime *rt, const rig_td_header *plan, int *joint)
{
    rig_td_device_expectation device = {
        .joint_count = rt->config.joint_count,
        .period_ns = rt->config.period_ns,
        .robot_model = rt->config.robot_model,
    };
    for (int j = 0; j < rt->config.joint_count; j++) {
        device.accel_limit[j] = rt->config.joint[j].accel_limit;
    }
    uint16_t bad_joint = 0;
    rig_td_result result = rig_td_check_device(plan, &device, &bad_joint);
    *joint = -1;
    switch (result) {
    case RIG_TD_ERR_JOINT_COUNT_MISMATCH: return RIG_MISMATCH_JOINT_COUNT;
    case RIG_TD_ERR_PERIOD_MISMATCH: return RIG_MISMATCH_PERIOD;
    case RIG_TD_ERR_LIMIT_MISMATCH: *joint = bad_joint; return RIG_MISMATCH_ACCEL_LIMIT;
    case RIG_TD_ERR_MODEL_MISMATCH: return RIG_MISMATCH_ROBOT_MODEL;
    default: return RIG_MISMATCH_NONE;
    }
}

static void refuse_plan(rig_runtime *rt, rig_mismatch why, int joint, double value, double limit)
{
    enter_fault(rt, RIG_FAULT_PLAN_MISMATCH, joint, value, limit, (uint32_t)why);
    fifo_clear(rt);
}

rig_result rig_runtime_arm(rig_runtime *rt, const rig_td_header *plan)
{
    if (rt->state != RIG_STATE_IDLE) {
        return RIG_ERR_STATE;
    }
    if (fifo_count(rt) == 0) {
        return RIG_ERR_ARGUMENT;
    }
    int joint;
    rig_mismatch why = header_mismatch(rt, plan, &joint);
    if (why != RIG_MISMATCH_NONE) {
        double value = joint >= 0 ? plan->accel_limit[joint] : 0.0;
        double limit = joint >= 0 ? rt->config.joint[joint].accel_limit : 0.0;
        if (why == RIG_MISMATCH_PERIOD) {
            value = (double)plan->period_ns;
            limit = (double)rt->config.period_ns;
        } else if (why == RIG_MISMATCH_JOINT_COUNT) {
            value = plan->joint_count;
            limit = rt->config.joint_count;
        }
        refuse_plan(rt, why, joint, value, limit);
        return RIG_ERR_MISMATCH;
    }
    if (!rt->have_feedback) {
        refuse_plan(rt, RIG_MISMATCH_NO_FEEDBACK, -1, 0.0, 0.0);
        return RIG_ERR_MISMATCH;
    }
    const double *first = fifo_peek(rt);
    for (int j = 0; j < rt->config.joint_count; j++) {
        double distance = fabs(rt->feedback.position[j] - first[j]);
        if (!(distance <= rt->config.joint[j].start_tolerance)) {
            refuse_plan(rt, RIG_MISMATCH_START_POSITION, j, distance,
                        rt->config.joint[j].start_tolerance);
            return RIG_ERR_MISMATCH;
        }
    }
    rt->plan_samples = plan->sample_count;
    rt->samples_played = 0;
    copy_positions(rt->hold, first, rt->config.joint_count);
    copy_positions(rt->reference, first, rt->config.joint_count);
    copy_positions(rt->previous_reference, first, rt->config.joint_count);
    restart_compensators(rt, first);
    rt->state = RIG_STATE_ARMED;
    return RIG_OK;
}

rig_result rig_runtime_start(rig_runtime *rt)
{
    if (rt->state != RIG_STATE_ARMED) {
        return RIG_ERR_STATE;
    }
    rt->state = RIG_STATE_RUNNING;
    return RIG_OK;
}

rig_result rig_runtime_disarm(rig_runtime *rt)
{
    if (rt->state != RIG_STATE_ARMED) {
        return RIG_ERR_STATE;
    }
    fifo_clear(rt);
    rt->state = RIG_STATE_IDLE;
    return RIG_OK;
}

rig_result rig_runtime_request_stop(rig_runtime *rt)
{
    if (rt->state != RIG_STATE_RUNNING) {
        return RIG_ERR_STATE;
    }
    /* Every joint sheds its speed in the same time, the slowest joint's, so the reference
     * stays on the line it was moving along and no joint exceeds its limit. */
    double stop_time = 0.0;
    for (int j = 0; j < rt->config.joint_count; j++) {
        double t = fabs(rt->reference_rate[j]) / rt->config.joint[j].accel_limit;
        stop_time = t > stop_time ? t : stop_time;
    }
    for (int j = 0; j < rt->config.joint_count; j++) {
        rt->stop_decel[j] = stop_time > 0.0 ? fabs(rt->reference_rate[j]) / stop_time : 0.0;
    }
    fifo_clear(rt);
    rt->state = RIG_STATE_STOPPING;
    return RIG_OK;
}

rig_result rig_runtime_reset(rig_runtime *rt)
{
    if (rt->state != RIG_STATE_FAULT && rt->state != RIG_STATE_DONE &&
        rt->state != RIG_STATE_STOPPED) {
        return RIG_ERR_STATE;
    }
    fifo_clear(rt);
    memset(&rt->fault, 0, sizeof rt->fault);
    rt->fault.joint = -1;
    for (int j = 0; j < rt->config.joint_count; j++) {
        rt->saturated_ticks[j] = 0;
        rt->stale_ticks[j] = 0;
    }
    if (rt->have_feedback) {
        copy_positions(rt->hold, rt->feedback.position, rt->config.joint_count);
    }
    rt->state = RIG_STATE_IDLE;
    return RIG_OK;
}

rig_result rig_runtime_push_sample(rig_runtime *rt, const double *positions)
{
    if (fifo_count(rt) >= RIG_SAMPLE_FIFO_CAPACITY) {
        return RIG_ERR_FULL;
    }
    for (int j = 0; j < rt->config.joint_count; j++) {
        if (!isfinite(positions[j])) {
            return RIG_ERR_ARGUMENT; /* nothing that is not a number goes near a servo */
        }
    }
    copy_positions(rt->sample_fifo[rt->fifo_head % RIG_SAMPLE_FIFO_CAPACITY], positions,
                   rt->config.joint_count);
    atomic_signal_fence(memory_order_release);
    rt->fifo_head = rt->fifo_head + 1u;
    return RIG_OK;
}

uint32_t rig_runtime_fifo_space(const rig_runtime *rt)
{
    return RIG_SAMPLE_FIFO_CAPACITY - fifo_count(rt);
}

/* ---- the tick ---- */

static void read_feedback(rig_runtime *rt)
{
    rig_hal_feedback fb;
    memset(&fb, 0, sizeof fb);
    int status = rt->hal.ops->read_feedback(rt->hal.context, &fb);
    if (status != RIG_HAL_OK && status != RIG_HAL_ERR_BUSY && status != RIG_HAL_ERR_DRIVE) {
        enter_fault(rt, RIG_FAULT_HAL, -1, (double)status, 0.0, (uint32_t)-status);
        return;
    }
    /* All positions first, faults after: a fault holds where every joint is now. */
    for (int j = 0; j < rt->config.joint_count; j++) {
        uint32_t bit = 1u << j;
        if ((fb.fresh_mask & bit) && isfinite(fb.position[j])) {
            rt->feedback.position[j] = fb.position[j];
            rt->stale_ticks[j] = 0;
        } else {
            fb.fresh_mask &= ~bit; /* a position that is not a number is no position */
            rt->stale_ticks[j]++;
        }
    }
    rt->feedback.fresh_mask = fb.fresh_mask;
    for (int j = 0; j < rt->config.joint_count; j++) {
        if (fb.drive_fault_mask & (1u << j)) {
            enter_fault(rt, RIG_FAULT_DRIVE, j, 0.0, 0.0, fb.drive_fault_code[j]);
        }
    }
    if (status == RIG_HAL_ERR_DRIVE && fb.drive_fault_mask == 0) {
        enter_fault(rt, RIG_FAULT_DRIVE, -1, 0.0, 0.0, 0);
    }
    if (!rt->have_feedback && fb.fresh_mask != 0) {
        uint32_t all = (1u << rt->config.joint_count) - 1u;
        if ((fb.fresh_mask & all) == all) {
            rt->have_feedback = true;
            copy_positions(rt->hold, rt->feedback.position, rt->config.joint_count);
        }
    }
}

static void supervise_feedback(rig_runtime *rt)
{
    for (int j = 0; j < rt->config.joint_count; j++) {
        if (rt->stale_ticks[j] >= rt->config.feedback_stale_ticks) {
            enter_fault(rt, RIG_FAULT_FEEDBACK_STALE, j, (double)rt->stale_ticks[j],
                        (double)rt->config.feedback_stale_ticks, 0);
        }
    }
}

static void play_next_sample(rig_runtime *rt)
{
    if (fifo_count(rt) == 0) {
        enter_fault(rt, RIG_FAULT_PLAN_UNDERRUN, -1, (double)rt->samples_played,
                    (double)rt->plan_samples, 0);
        return;
    }
    const double *sample = fifo_peek(rt);
    double t = period_s(rt);
    for (int j = 0; j < rt->config.joint_count; j++) {
        rt->reference_rate[j] = (sample[j] - rt->reference[j]) / t;
        rt->reference[j] = sample[j];
    }
    rt->fifo_tail = rt->fifo_tail + 1u;
    rt->samples_played++;
}

/* The stop ramp's rate one tick on: less by the joint's share of the deceleration. */
static double ramp_rate_after(double rate, double step)
{
    return fabs(rate) <= step ? 0.0 : rate - copysign(step, rate);
}

/* One tick of the stop ramp. */
static void ramp_down(rig_runtime *rt)
{
    double t = period_s(rt);
    bool moving = false;
    for (int j = 0; j < rt->config.joint_count; j++) {
        double rate = rt->reference_rate[j];
        double next = ramp_rate_after(rate, rt->stop_decel[j] * t);
        rt->reference[j] += 0.5 * (rate + next) * t;
        rt->reference_rate[j] = next;
        moving = moving || next != 0.0;
    }
    if (!moving) {
        copy_positions(rt->hold, rt->reference, rt->config.joint_count);
        rt->state = RIG_STATE_STOPPED;
    }
}

/* r[k] for this tick, by state. */
static void advance_reference(rig_runtime *rt)
{
    switch (rt->state) {
    case RIG_STATE_RUNNING:
        play_next_sample(rt);
        break;
    case RIG_STATE_STOPPING:
        ramp_down(rt);
        break;
    case RIG_STATE_IDLE:
    case RIG_STATE_FAULT:
        copy_positions(rt->reference, rt->hold, rt->config.joint_count);
        break;
    case RIG_STATE_ARMED:
    case RIG_STATE_DONE:
    case RIG_STATE_STOPPED:
        break; /* the reference stays where it is */
    }
}

static bool tracking(rig_state state)
{
    return state == RIG_STATE_ARMED || state == RIG_STATE_RUNNING ||
           state == RIG_STATE_STOPPING || state == RIG_STATE_DONE || state == RIG_STATE_STOPPED;
}

static void supervise_following(rig_runtime *rt)
{
    if (!tracking(rt->state)) {
        return;
    }
    for (int j = 0; j < rt->config.joint_count; j++) {
        double error = fabs(rt->reference[j] - rt->feedback.position[j]);
        double limit = rt->config.joint[j].following_error_limit;
        if (!(error <= limit)) {
            enter_fault(rt, RIG_FAULT_FOLLOWING_ERROR, j, error, limit, 0);
            return;
        }
    }
}

/* r[k+1] and r[k+2] of joint j, for the preview compensator: the queued samples, the stop
 * ramp's next two steps, or the held reference. False if a sample that is due is not queued. */
static bool look_ahead(const rig_runtime *rt, int j, double ahead[2])
{
    double r = rt->reference[j];
    ahead[0] = ahead[1] = r;
    if (rt->state == RIG_STATE_RUNNING) {
        uint32_t due = rt->plan_samples - rt->samples_played;
        uint32_t wanted = due < 2u ? due : 2u;
        if (fifo_count(rt) < wanted) {
            return false;
        }
        for (uint32_t i = 0; i < wanted; i++) {
            ahead[i] = fifo_peek_at(rt, i)[j];
        }
        if (wanted == 1u) {
            ahead[1] = ahead[0]; /* the plan ends at rest */
        }
    } else if (rt->state == RIG_STATE_STOPPING) {
        double t = period_s(rt), step = rt->stop_decel[j] * t, rate = rt->reference_rate[j];
        for (int i = 0; i < 2; i++) {
            double next = ramp_rate_after(rate, step);
            r += 0.5 * (rate + next) * t;
            ahead[i] = r;
            rate = next;
        }
    }
    return true;
}

static void compensate(rig_runtime *rt, double *u)
{
    for (int j = 0; j < rt->config.joint_count; j++) {
        rig_compensator *comp = &rt->compensator[j];
        double r = rt->reference[j];
        if (!tracking(rt->state)) {
            u[j] = r;
        } else if (comp->mode != RIG_COMPENSATOR_PREVIEW_INVERSE) {
            u[j] = rig_compensator_step(comp, r);
        } else {
            double ahead[2];
            if (!look_ahead(rt, j, ahead)) {
                enter_fault(rt, RIG_FAULT_PLAN_UNDERRUN, j, (double)fifo_count(rt), 2.0, 0);
                u[j] = r;
                continue;
            }
            double window[4] = {rt->previous_reference[j], r, ahead[0], ahead[1]};
            u[j] = rig_compensator_preview(comp, window, period_s(rt));
        }
    }
}

static void check_position_limits(rig_runtime *rt, const double *u)
{
    for (int j = 0; j < rt->config.joint_count; j++) {
        const rig_joint_config *c = &rt->config.joint[j];
        if (!(u[j] >= c->position_min)) { /* NaN fails here too */
            enter_fault(rt, RIG_FAULT_POSITION_LIMIT, j, u[j], c->position_min, 0);
        } else if (!(u[j] <= c->position_max)) {
            enter_fault(rt, RIG_FAULT_POSITION_LIMIT, j, u[j], c->position_max, 0);
        }
    }
}

/* Velocity mode: w = Kp (u - theta) as a voltage, clamped to the DAC bound (the paper's
 * +/-5 V). A bound held for saturation_fault_ticks ticks in a row is a fault. */
static uint16_t velocity_command(rig_runtime *rt, const double *u, rig_hal_command *cmd)
{
    uint16_t saturated = 0;
    for (int j = 0; j < rt->config.joint_count; j++) {
        const rig_joint_config *c = &rt->config.joint[j];
        double volts = 0.0;
        if (rt->state != RIG_STATE_FAULT && rt->state != RIG_STATE_IDLE) {
            volts = c->kp * (u[j] - rt->feedback.position[j]) * c->volts_per_rad_s;
        }
        if (fabs(volts) > c->volts_limit) {
            volts = copysign(c->volts_limit, volts);
            saturated = (uint16_t)(saturated | (1u << j));
            rt->saturated_ticks[j]++;
        } else {
            rt->saturated_ticks[j] = 0;
        }
        if (rt->saturated_ticks[j] >= rt->config.saturation_fault_ticks) {
            enter_fault(rt, RIG_FAULT_SATURATION, j, volts, c->volts_limit, 0);
        }
        cmd->volts[j] = (float)volts;
    }
    return saturated;
}

/* The safe command: 0 V (the amplifier holds zero speed), or the position held at the
 * fault. */
static void safe_command(rig_runtime *rt, rig_hal_command *cmd)
{
    for (int j = 0; j < rt->config.joint_count; j++) {
        cmd->volts[j] = 0.0f;
        cmd->position[j] = rt->hold[j];
    }
}

static uint16_t build_command(rig_runtime *rt, const double *u, rig_hal_command *cmd)
{
    memset(cmd, 0, sizeof *cmd);
    cmd->mode = rt->config.mode;
    if (rt->state == RIG_STATE_FAULT) {
        safe_command(rt, cmd);
        return 0;
    }
    if (rt->config.mode == RIG_OUTPUT_POSITION) {
        copy_positions(cmd->position, u, rt->config.joint_count);
        return 0;
    }
    uint16_t saturated = velocity_command(rt, u, cmd);
    if (rt->state == RIG_STATE_FAULT) {
        safe_command(rt, cmd);
    }
    return saturated;
}

static void send_command(rig_runtime *rt, const rig_hal_command *cmd)
{
    int status = rt->hal.ops->write_command(rt->hal.context, cmd);
    if (status != RIG_HAL_OK && status != RIG_HAL_ERR_BUSY) {
        enter_fault(rt, RIG_FAULT_HAL, -1, (double)status, 0.0, (uint32_t)-status);
    }
}

static void finish_plan_if_played(rig_runtime *rt)
{
    if (rt->state == RIG_STATE_RUNNING && rt->samples_played >= rt->plan_samples) {
        copy_positions(rt->hold, rt->reference, rt->config.joint_count);
        rt->state = RIG_STATE_DONE;
    }
}

static void record(rig_runtime *rt, const double *u, const rig_hal_command *cmd,
                   uint16_t saturated)
{
    rig_telemetry_record rec;
    memset(&rec, 0, sizeof rec);
    rec.tick = rt->tick;
    rec.state = (uint8_t)rt->state;
    rec.fault = (uint8_t)rt->fault.reason;
    rec.saturated_mask = saturated;
    rec.sample_index = rt->samples_played > 0 ? rt->samples_played - 1u : 0u;
    int n = rt->config.joint_count;
    copy_positions(rec.reference, rt->reference, n);
    copy_positions(rec.compensated, u, n);
    copy_positions(rec.feedback, rt->feedback.position, n);
    for (int j = 0; j < n; j++) {
        rec.command[j] = cmd->mode == RIG_OUTPUT_POSITION ? cmd->position[j]
                                                          : (double)cmd->volts[j];
    }
    (void)rig_telemetry_push(&rt->telemetry, &rec);
}

void rig_runtime_tick(rig_runtime *rt)
{
    double u[RIG_MAX_JOINTS] = {0};
    rig_hal_command cmd;

    read_feedback(rt);
    supervise_feedback(rt);
    copy_positions(rt->previous_reference, rt->reference, rt->config.joint_count);
    advance_reference(rt);
    supervise_following(rt);
    compensate(rt, u);
    if (tracking(rt->state)) { /* outside tracking the command is the measured position */
        check_position_limits(rt, u);
    }
    uint16_t saturated = build_command(rt, u, &cmd);
    if (rt->have_feedback || rt->config.mode == RIG_OUTPUT_VELOCITY) {
        send_command(rt, &cmd);
    }
    finish_plan_if_played(rt);
    record(rt, u, &cmd, saturated);
    rt->tick++;
}
