#include "rig_runtime.h"

#include "rig_divide.h"

#include <math.h>
#include <stdatomic.h>
#include <string.h>

/* A category 1 stop in velocity mode ends in 0 V once the velocity command it would cut is
 * below this share of what the joint's limit allows in one step (a_max / Kv), or after this
 * long at rest whatever the command. */
#define SETTLED_COMMAND_SHARE 0.5
#define SETTLE_TIMEOUT_NS 1000000000u
/* During a category 1 stop the following error may grow to this many times its limit before
 * the servo is taken as lost (category 0). */
#define STOPPING_FOLLOWING_SCALE 2.0f
/* The start ramp uses this share of each joint's acceleration limit, leaving the rest to the
 * servo's own transient. An offset so small that the servo's answer to it as a step, about
 * Kp Kv times the step, is within STEP_START_SHARE of the limit (an encoder count, a drive's
 * position quantum) is taken in one step: no ramp. */
#define APPROACH_ACCEL_SHARE 0.5
#define STEP_START_SHARE 0.1

static double period_s(const rig_runtime *rt)
{
    return rt->period_s;
}

static int joints(const rig_runtime *rt)
{
    return rt->config.joint_count;
}

/* A loop of int64 moves, not memcpy: the tick copies a few positions at a time, eight times
 * a tick, where newlib-nano's memcpy costs some 40 instructions a call (bench_firmware_tick).
 * Tested at the bottom (GCC at -Os keeps a for loop's test at the top, a branch more a joint). */
static void copy_positions(rig_pos *to, const rig_pos *from, int count)
{
    if (count <= 0) return;
    const rig_pos *end = from + count;
    do {
        *to++ = *from++;
    } while (from != end);
}

/* GCC turns a loop that zeroes fields back into a call of memset (-ftree-loop-distribute-
 * patterns), which newlib-nano runs as a general loop: some 60 instructions for the 88 B of
 * the feedback (6 joints), where the stores themselves are a dozen STRDs. Only the clears
 * below opt out, and only with GCC (clang, the fuzz build's compiler, has no such attribute
 * and does not matter here). */
#if defined(__GNUC__) && !defined(__clang__)
#define RIG_STORES_NOT_MEMSET __attribute__((optimize("no-tree-loop-distribute-patterns")))
#else
#define RIG_STORES_NOT_MEMSET
#endif

/* Every field of the feedback at 0 before read_feedback, so that a back-end that does not set
 * one (a drive fault it has no way to see, the stop it never asks for) reports nothing. */
RIG_STORES_NOT_MEMSET static void clear_feedback(rig_hal_feedback *fb)
{
#pragma GCC unroll 16
    for (int j = 0; j < RIG_MAX_JOINTS; j++) {
        fb->position[j] = 0;
        fb->drive_fault_code[j] = 0;
    }
    fb->fresh_mask = 0;
    fb->drive_fault_mask = 0;
    fb->stop = RIG_HAL_STOP_NONE;
    fb->stop_joint = 0;
    fb->stop_code = 0;
}

/* Every joint's entries of the command, those past joint_count too, at 0 (0 V), since a
 * back-end may drive more channels than the device has joints (build_command sets the rest).
 * A loop: unrolled it is 28 B more flash for 15 instructions a tick. */
RIG_STORES_NOT_MEMSET static void clear_command(rig_hal_command *cmd)
{
    for (int j = 0; j < RIG_MAX_JOINTS; j++) {
        cmd->position[j] = 0;
        cmd->volts[j] = 0.0f;
    }
    cmd->halt = false;
}

/* ---- the sample FIFO ----
 * The port fills it and the tick empties it, possibly from a timer interrupt: the fences keep
 * a sample's bytes ahead of the index that publishes it. The tail is the sample the playback's
 * current segment starts at. Clearing it (arm, disarm, reset) is only ever done between ticks. */

static uint32_t fifo_count(const rig_runtime *rt)
{
    uint32_t count = rt->fifo_head - rt->fifo_tail;
    atomic_signal_fence(memory_order_acquire);
    return count;
}

static const rig_pos *fifo_at(const rig_runtime *rt, uint32_t ahead)
{
    return rt->sample_fifo[(rt->fifo_tail + ahead) % RIG_SAMPLE_FIFO_CAPACITY];
}

/* Empties the FIFO and opens the feed for a new plan, whose first sample is checked as a
 * plan's first (held at rest before it). */
static void fifo_clear(rig_runtime *rt)
{
    rt->fifo_tail = rt->fifo_head;
    rt->samples_pushed = 0;
    rt->plan_samples = 0;
    rt->bad_samples = 0;
    rt->bad_samples_taken = 0;
    double accel[RIG_MAX_JOINTS], lo[RIG_MAX_JOINTS], hi[RIG_MAX_JOINTS];
    for (int j = 0; j < joints(rt); j++) {
        accel[j] = rt->config.joint[j].accel_limit;
        lo[j] = rt->config.joint[j].position_min;
        hi[j] = rt->config.joint[j].position_max;
    }
    rig_sample_check_init(&rt->sample_check, rt->config.joint_count, period_s(rt), accel, lo, hi);
}

/* The samples a step reads: the step itself reads the first three; the fourth is only the
 * preview compensator's look-ahead at the current rate. */
#define STEP_SAMPLES 3u

/* The window play() takes and the two samples beyond it: the step moves the segment start on
 * by at most 2, and compensate() then reads the window from there (tick_window). */
#define TICK_WINDOW (RIG_PLAYBACK_WINDOW + 2)

/* q[playback.index + i] for i < count; past the plan's end its last sample (the plan is held
 * there). Returns false if a sample the step reads is not queued yet; a missing one repeats
 * the last queued one. */
static bool fill_window(const rig_runtime *rt, const rig_pos **window, uint32_t count)
{
    uint32_t queued = fifo_count(rt);
    uint32_t last = rt->plan_samples - 1u;
    uint32_t last_in_plan = rt->playback.index < last ? last - rt->playback.index : 0u;
    bool complete = true;
    for (uint32_t i = 0; i < count; i++) {
        uint32_t at = i < last_in_plan ? i : last_in_plan;
        if (at >= queued) {
            complete = complete && i >= STEP_SAMPLES;
            /* With the FIFO empty this is a stale slot (queued - 1 wraps; fifo_at keeps the
             * pointer inside the array): harmless, since then i = 0 already made the window
             * incomplete, and the tick's only caller faults without reading it. */
            at = queued - 1u;
        }
        window[i] = fifo_at(rt, at);
    }
    return complete;
}

/* ---- entering states ---- */

/* Category 0: the safe command at once, holding where each joint was last measured (a stale
 * joint where it last reported, not where its reference had gone). */
static void enter_fault_now(rig_runtime *rt, const rig_fault *event)
{
    if (rt->state == RIG_STATE_FAULT) {
        return; /* keep the first cause */
    }
    rt->fault = *event;
    rt->fault.tick = rt->tick;
    rt->state = RIG_STATE_FAULT;
    copy_positions(rt->hold, rt->supervisor.feedback.position, joints(rt));
}

static bool moving(rig_state state)
{
    return state == RIG_STATE_RUNNING || state == RIG_STATE_HOLDING ||
           state == RIG_STATE_STOPPING;
}

/* FAULT's hold after a category 1 stop, from what was commanded last: the reference in
 * velocity mode (the command is 0 V then, the hold only a record), the compensated command
 * u in position mode, so that the position the servo is sent does not step from u to r;
 * but r for a joint whose u is outside its range (the event may be the position-limit check,
 * which runs before u is clamped, or a compensator gone NaN: u at RIG_POS_MIN). */
static void hold_last_command(rig_runtime *rt)
{
    copy_positions(rt->hold, rt->reference, joints(rt));
    for (int j = 0; j < joints(rt) && rt->config.mode == RIG_OUTPUT_POSITION; j++) {
        rig_pos u = rt->commanded[j];
        if (u >= rt->position_min[j] && u <= rt->position_max[j]) {
            rt->hold[j] = u;
        }
    }
}

/* An event the supervisor found, handled by its stop category. */
static void raise_event(rig_runtime *rt, const rig_fault *event)
{
    if (rt->state == RIG_STATE_FAULT) {
        return;
    }
    if (rig_fault_category(event->reason) == RIG_STOP_CATEGORY_0) {
        enter_fault_now(rt, event);
        return;
    }
    if (!moving(rt->state)) {
        /* Category 1 with nothing moving: the reference is still valid, so FAULT holds it
         * rather than step to where the joints were measured; in position mode the last
         * command itself, which the compensator may still be settling onto the reference. */
        enter_fault_now(rt, event);
        hold_last_command(rt);
        return;
    }
    if (rt->state == RIG_STATE_STOPPING && rt->stopping_category == RIG_STOP_CATEGORY_1) {
        return; /* already stopping for a fault: keep the first cause */
    }
    rt->fault = *event;
    rt->fault.tick = rt->tick;
    rt->state = RIG_STATE_STOPPING;
    rt->stopping_category = RIG_STOP_CATEGORY_1;
    rt->settle_ticks = 0;
}

static void restart_compensators(rig_runtime *rt, const rig_pos *at)
{
    for (int j = 0; j < joints(rt); j++) {
        rig_compensator_reset_q(&rt->compensator[j], at[j]);
    }
}

rig_result rig_runtime_init(rig_runtime *rt, const rig_device_config *config, rig_hal hal)
{
    int joint;
    const char *field, *allowed;
    rig_compensator_coefficients designed[RIG_MAX_JOINTS];
    if (rig_device_config_design(config, designed, &joint, &field, &allowed) != 0) {
        return RIG_ERR_CONFIG;
    }
    return rig_runtime_init_designed(rt, config, designed, hal);
}

rig_result rig_runtime_init_designed(rig_runtime *rt, const rig_device_config *config,
                                     const rig_compensator_coefficients *coefficients,
                                     rig_hal hal)
{
    int joint;
    const char *field, *allowed;
    if (hal.ops == NULL || hal.ops->read_feedback == NULL || hal.ops->write_command == NULL) {
        return RIG_ERR_ARGUMENT;
    }
    if (rig_device_config_explain_designed(config, coefficients, &joint, &field, &allowed) != 0) {
        return RIG_ERR_CONFIG;
    }
    memset(rt, 0, sizeof *rt);
    rt->config = *config;
    rt->hal = hal;
    rt->state = RIG_STATE_IDLE;
    rt->fault.joint = -1;
    /* Computed once: the tick multiplies by these, it never divides by the period, and it
     * computes in float32 and fixed point only (docs/runtime.md, "Numbers"). */
    rt->period_s = (double)config->period_ns * 1e-9;
    rt->rate_hz = (float)(1.0 / rt->period_s);
    rt->settle_timeout_ticks = (SETTLE_TIMEOUT_NS + config->period_ns - 1u) / config->period_ns;
    rig_supervisor_init(&rt->supervisor, config);
    double accel[RIG_MAX_JOINTS];
    for (int j = 0; j < config->joint_count; j++) {
        const rig_joint_config *c = &config->joint[j];
        if (rig_compensator_init_coefficients(&rt->compensator[j], c->compensator,
                                              &coefficients[j]) != 0) {
            return RIG_ERR_CONFIG;
        }
        accel[j] = c->accel_limit;
        struct rig_tick_joint *t = &rt->joint[j];
        t->kp = (float)c->kp;
        t->volts_per_rad = (float)(c->kp * c->volts_per_rad_s);
        t->volts_limit = (float)c->volts_limit;
        t->settled = (float)(SETTLED_COMMAND_SHARE * c->accel_limit / c->kv);
        rt->position_min[j] = rig_pos_from_rad(c->position_min);
        rt->position_max[j] = rig_pos_from_rad(c->position_max);
    }
    rig_playback_init(&rt->playback, config->joint_count, period_s(rt), accel);
    rt->requests.feed_override = 1.0f;
    fifo_clear(rt);
    rig_telemetry_init(&rt->telemetry);
    return RIG_OK;
}

/* ---- transitions requested by the port (between ticks) ---- */

static rig_mismatch header_mismatch(const rig_runtime *rt, const rig_td_header *plan, int *joint)
{
    rig_td_device_expectation device = rig_device_config_expectation(&rt->config);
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

static rig_result refuse(rig_runtime *rt, rig_fault_reason reason, uint32_t detail, int joint,
                         double value, double limit)
{
    rig_fault event = {.reason = reason, .joint = joint, .value = (float)value,
                       .limit = (float)limit, .detail = detail};
    enter_fault_now(rt, &event);
    fifo_clear(rt);
    return RIG_ERR_MISMATCH;
}

static rig_result refuse_plan(rig_runtime *rt, rig_mismatch why, int joint, double value,
                              double limit)
{
    return refuse(rt, RIG_FAULT_PLAN_MISMATCH, (uint32_t)why, joint, value, limit);
}

static rig_result refuse_bad_sample(rig_runtime *rt)
{
    const rig_sample_problem *p = &rt->bad_sample;
    return refuse(rt, RIG_FAULT_BAD_SAMPLE, (uint32_t)p->verdict, p->joint, p->value, p->limit);
}

/* Minimum jerk: s(x) = 10 x^3 - 15 x^4 + 6 x^5, peak |s''| = 10 / sqrt(3) at x = 1/2 -/+ ... */
#define MINIMUM_JERK_PEAK_ACCEL 5.773502691896258

/* s(x) in unsigned Q60, x in Q60 (0 <= x <= 2^60), in integers. In float32 the polynomial
 * cancels near x = 1 to a relative error of ~1e-6 of the ramp's whole distance, and in Q30 each
 * truncation to 2^-30 of it, times a distance of 2^33 position units, is already a few units:
 * in a second difference, over T^2 at 50 us, more than the acceleration limit (a long ramp at
 * a short period). In Q60 the ramp is exact to the position's own resolution. s = x^3 q with
 * q = 10 - 15 x + 6 x^2 in [1, 10]: every term below 16 x 2^60 = 2^64, the products below
 * 2^124 (q's sum wraps below zero and back, modulo 2^64, exactly). */
#define Q60_ONE ((uint64_t)1 << 60)

/* a b / 2^60, truncated, for a b < 2^124: the 128-bit product from 32-bit halves (the M4 has
 * UMULL, C on a 32-bit part no 128-bit integer). */
static uint64_t mul_q60(uint64_t a, uint64_t b)
{
    uint64_t a_hi = a >> 32, a_lo = a & 0xffffffffu, b_hi = b >> 32, b_lo = b & 0xffffffffu;
    uint64_t low = a_lo * b_lo, cross1 = a_hi * b_lo, cross2 = a_lo * b_hi;
    uint64_t cross = cross1 + cross2;
    uint64_t cross_carry = cross < cross1 ? (uint64_t)1 << 32 : 0u; /* 2^64 at 2^32: 2^96 */
    uint64_t low_sum = low + (cross << 32);
    uint64_t high = a_hi * b_hi + (cross >> 32) + cross_carry + (low_sum < low ? 1u : 0u);
    return (high << 4) | (low_sum >> 60);
}

static uint64_t minimum_jerk_q60(uint64_t x)
{
    uint64_t x2 = mul_q60(x, x), x3 = mul_q60(x2, x);
    uint64_t q = 10u * Q60_ONE - 15u * x + 6u * x2;
    return mul_q60(x3, q);
}

/* d * s for s in Q60 (s <= 2^60) and any difference of rig_pos d (|d| < 2^62), truncated
 * toward zero. */
static rig_pos scale_q60(rig_pos d, uint64_t s)
{
    uint64_t magnitude = d < 0 ? (uint64_t)0 - (uint64_t)d : (uint64_t)d;
    uint64_t scaled = mul_q60(magnitude, s);
    return d < 0 ? -(rig_pos)scaled : (rig_pos)scaled;
}

/* The longest start ramp, in ticks: 30 hours at the shortest period. Beyond it arm refuses. */
#define APPROACH_TICKS_MAX 0x7FFFFFFFu

/* The least n with n^2 >= k, for 0 <= k, or APPROACH_TICKS_MAX if that is more. In integers,
 * bit by bit: exact, where sqrt and ceil in double can land one tick short, and with no libm
 * in a generator's image. */
static uint32_t ceil_sqrt(double k)
{
    if (!(k < 4611686018427387904.0)) return APPROACH_TICKS_MAX; /* 2^62, and NaN */
    uint64_t m = (uint64_t)k;
    if ((double)m < k) m++; /* ceil(k): n^2 >= k iff n^2 >= ceil(k) */
    uint64_t root = 0, rest = m;
    for (uint64_t bit = (uint64_t)1 << 62; bit != 0; bit >>= 2) {
        if (rest >= root + bit) {
            rest -= root + bit;
            root = (root >> 1) + bit;
        } else {
            root >>= 1;
        }
    }
    /* root = floor(sqrt(m)) */
    if (root * root < m) root++;
    return root < APPROACH_TICKS_MAX ? (uint32_t)root : APPROACH_TICKS_MAX;
}

/* Ticks for the start ramp from the measured position to r[0]; 0 if a step will do. Sets
 * *longest_joint to the joint that sets its length. */
static uint32_t approach_ticks(const rig_runtime *rt, const rig_pos *first, int *longest_joint)
{
    /* The ramp takes n periods T with n^2 T^2 >= MINIMUM_JERK_PEAK_ACCEL d / (share a) for
     * every joint: its peak acceleration is then within the share. */
    double longest = 0.0;
    bool step_will_do = true;
    double period = period_s(rt);
    *longest_joint = 0;
    for (int j = 0; j < joints(rt); j++) {
        const rig_joint_config *c = &rt->config.joint[j];
        double distance = fabs(rig_pos_to_rad(first[j] - rt->supervisor.feedback.position[j]));
        double squared = MINIMUM_JERK_PEAK_ACCEL * distance /
                         (APPROACH_ACCEL_SHARE * c->accel_limit * period * period);
        if (squared > longest) {
            longest = squared;
            *longest_joint = j;
        }
        step_will_do = step_will_do &&
                       distance <= STEP_START_SHARE * c->accel_limit / (c->kp * c->kv);
    }
    return step_will_do ? 0u : ceil_sqrt(longest);
}

rig_result rig_runtime_arm(rig_runtime *rt, const rig_td_header *plan)
{
    if (rt->state != RIG_STATE_IDLE) {
        return RIG_ERR_STATE;
    }
    if (fifo_count(rt) == 0 || rt->samples_pushed > plan->sample_count) {
        return RIG_ERR_ARGUMENT;
    }
    int joint;
    rig_mismatch why = header_mismatch(rt, plan, &joint);
    if (why == RIG_MISMATCH_PERIOD) {
        return refuse_plan(rt, why, -1, (double)plan->period_ns, (double)rt->config.period_ns);
    }
    if (why == RIG_MISMATCH_JOINT_COUNT) {
        return refuse_plan(rt, why, -1, plan->joint_count, rt->config.joint_count);
    }
    if (why == RIG_MISMATCH_ACCEL_LIMIT) {
        return refuse_plan(rt, why, joint, plan->accel_limit[joint],
                           rt->config.joint[joint].accel_limit);
    }
    if (why != RIG_MISMATCH_NONE) {
        return refuse_plan(rt, why, -1, 0.0, 0.0);
    }
    /* The FIFO must hold what the worst stop reads beyond the current sample. */
    if (plan->stop_samples == 0 || plan->stop_samples >= RIG_SAMPLE_FIFO_CAPACITY) {
        return refuse_plan(rt, RIG_MISMATCH_STOP_RESERVE, -1, plan->stop_samples,
                           RIG_SAMPLE_FIFO_CAPACITY - 1u);
    }
    /* A port's mistake, not the plan's: a stop from the first tick on needs its reserve. */
    uint32_t needed = plan->stop_samples + 1u < plan->sample_count ? plan->stop_samples + 1u
                                                                   : plan->sample_count;
    if (fifo_count(rt) < needed && rt->bad_samples == 0) {
        return RIG_ERR_ARGUMENT;
    }
    if (!rt->supervisor.have_feedback) {
        return refuse_plan(rt, RIG_MISMATCH_NO_FEEDBACK, -1, 0.0, 0.0);
    }
    rig_sample_problem end;
    if (rt->bad_samples == 0 && rt->samples_pushed == plan->sample_count &&
        rig_sample_check_finish(&rt->sample_check, &end) != RIG_SAMPLE_OK) {
        rt->bad_sample = end;
        rt->bad_samples = 1;
    }
    if (rt->bad_samples != 0) {
        return refuse_bad_sample(rt);
    }
    const rig_pos *first = fifo_at(rt, 0);
    const rig_pos *measured = rt->supervisor.feedback.position;
    for (int j = 0; j < joints(rt); j++) {
        double distance = fabs(rig_pos_to_rad(measured[j] - first[j]));
        if (!(distance <= rt->config.joint[j].start_tolerance)) {
            return refuse_plan(rt, RIG_MISMATCH_START_POSITION, j, distance,
                               rt->config.joint[j].start_tolerance);
        }
    }
    rt->plan_samples = plan->sample_count;
    rt->stop_reserve = plan->stop_samples;
    /* ARMED holds where the joints are and start ramps from there to r[0]; or, for an offset
     * a step will do, ARMED holds r[0] itself. */
    int longest_joint;
    uint32_t ramp = approach_ticks(rt, first, &longest_joint);
    if (ramp == APPROACH_TICKS_MAX) {
        /* A ramp that long could not keep to the share: the offset it could take instead. */
        const rig_joint_config *c = &rt->config.joint[longest_joint];
        double most = (double)APPROACH_TICKS_MAX * (double)APPROACH_TICKS_MAX *
                      APPROACH_ACCEL_SHARE * c->accel_limit * period_s(rt) * period_s(rt) /
                      MINIMUM_JERK_PEAK_ACCEL;
        return refuse_plan(rt, RIG_MISMATCH_START_POSITION, longest_joint,
                           fabs(rig_pos_to_rad(measured[longest_joint] - first[longest_joint])),
                           most);
    }
    rt->approach_ticks = ramp;
    rt->approach_tick = 0;
    /* 2^62 / n rounded: x = i / n in Q60 is then one multiply a tick (and a shift), its
     * relative error 2^-62 n, the same at every tick: a ramp a little longer or shorter,
     * still smooth, and it ends on r[0] itself (approach_at) */
    uint32_t n = rt->approach_ticks > 0 ? rt->approach_ticks : 1u;
    rt->approach_reciprocal = rig_divide_u64(((uint64_t)1 << 62) + n / 2u, n, NULL);
    const rig_pos *held = rt->approach_ticks > 0 ? measured : first;
    copy_positions(rt->hold, held, joints(rt));
    copy_positions(rt->reference, held, joints(rt));
    copy_positions(rt->previous_reference, held, joints(rt));
    rig_playback_place(&rt->playback, 0, first, first, 0.0f);
    restart_compensators(rt, held);
    rt->taken.stop = rt->requests.stop;
    rt->taken.hold = rt->requests.hold;
    rt->taken.resume = rt->requests.resume;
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
    if (rt->state != RIG_STATE_RUNNING && rt->state != RIG_STATE_HOLDING) {
        return RIG_ERR_STATE;
    }
    rt->requests.stop = rt->requests.stop + 1u;
    return RIG_OK;
}

rig_result rig_runtime_request_hold(rig_runtime *rt)
{
    if (rt->state != RIG_STATE_RUNNING) {
        return RIG_ERR_STATE;
    }
    rt->requests.hold = rt->requests.hold + 1u;
    return RIG_OK;
}

rig_result rig_runtime_resume(rig_runtime *rt)
{
    if (rt->state != RIG_STATE_HOLDING) {
        return RIG_ERR_STATE;
    }
    rt->requests.resume = rt->requests.resume + 1u;
    return RIG_OK;
}

rig_result rig_runtime_set_feed_override(rig_runtime *rt, double fraction)
{
    if (!(fraction >= 0.0 && fraction <= 1.0)) {
        return RIG_ERR_ARGUMENT;
    }
    rt->requests.feed_override = (float)fraction;
    return RIG_OK;
}

static bool servo_settled(const rig_runtime *rt); /* with the tick, below */

rig_result rig_runtime_reset(rig_runtime *rt)
{
    /* FAULT already commands the safe state; DONE and STOPPED still close the loop on the
     * plan's end, which IDLE leaves (0 V, or the measured position): only once settled. */
    bool closed = rt->state == RIG_STATE_DONE || rt->state == RIG_STATE_STOPPED;
    /* or after the settle timeout there, whatever the feedback says (an encoder flickering by
     * a count, a standing error under gravity never read as settled): as a stop's end */
    bool waited = rt->tick - rt->ended_at_tick >= rt->settle_timeout_ticks;
    if (!(rt->state == RIG_STATE_FAULT || (closed && (servo_settled(rt) || waited)))) {
        return RIG_ERR_STATE;
    }
    fifo_clear(rt);
    memset(&rt->fault, 0, sizeof rt->fault);
    rt->fault.joint = -1;
    rig_supervisor_reset(&rt->supervisor);
    copy_positions(rt->hold, rt->supervisor.feedback.position, joints(rt));
    rig_events_init(&rt->events);
    rt->state = RIG_STATE_IDLE;
    return RIG_OK;
}

rig_result rig_runtime_push_event(rig_runtime *rt, const rig_td_event *event)
{
    if (rt->state != RIG_STATE_IDLE) {
        return RIG_ERR_STATE;
    }
    if (rt->events.count >= RIG_EVENT_CAPACITY) {
        return RIG_ERR_FULL;
    }
    return rig_events_push(&rt->events, event) == 0 ? RIG_OK : RIG_ERR_ARGUMENT;
}

static bool plan_ended(rig_state state)
{
    return state == RIG_STATE_DONE || state == RIG_STATE_STOPPED || state == RIG_STATE_FAULT;
}

rig_result rig_runtime_push_sample(rig_runtime *rt, const double *positions)
{
    if (plan_ended(rt->state)) {
        return RIG_ERR_STATE;
    }
    if (rt->bad_samples != 0) {
        return RIG_ERR_SAMPLE; /* the feed is closed: what follows a bad sample is unchecked */
    }
    if (fifo_count(rt) >= RIG_SAMPLE_FIFO_CAPACITY) {
        return RIG_ERR_FULL;
    }
    if (rt->plan_samples != 0 && rt->samples_pushed >= rt->plan_samples) {
        return RIG_ERR_ARGUMENT;
    }
    rig_sample_problem problem;
    rig_sample_verdict verdict = rig_sample_check_push(&rt->sample_check, positions, &problem);
    if (verdict == RIG_SAMPLE_OK && rt->samples_pushed + 1u == rt->plan_samples) {
        verdict = rig_sample_check_finish(&rt->sample_check, &problem); /* ends at rest? */
    }
    if (verdict != RIG_SAMPLE_OK) {
        rt->bad_sample = problem;
        rig_fault event = {.reason = RIG_FAULT_BAD_SAMPLE, .joint = problem.joint,
                           .value = (float)problem.value, .limit = (float)problem.limit,
                           .detail = (uint32_t)problem.verdict};
        rt->bad_sample_event = event;
        atomic_signal_fence(memory_order_release);
        rt->bad_samples = 1;
        return RIG_ERR_SAMPLE;
    }
    rig_pos *slot = rt->sample_fifo[rt->fifo_head % RIG_SAMPLE_FIFO_CAPACITY];
    for (int j = 0; j < joints(rt); j++) {
        slot[j] = rig_pos_from_rad(positions[j]); /* the main loop's work, not the tick's */
    }
    atomic_signal_fence(memory_order_release);
    rt->fifo_head = rt->fifo_head + 1u;
    rt->samples_pushed++;
    return RIG_OK;
}

uint32_t rig_runtime_fifo_space(const rig_runtime *rt)
{
    return RIG_SAMPLE_FIFO_CAPACITY - fifo_count(rt);
}

/* ---- the tick ---- */

static void read_feedback(rig_runtime *rt)
{
    copy_positions(rt->previous_measured, rt->supervisor.feedback.position, joints(rt));
    rt->previous_fresh_mask = rt->supervisor.feedback.fresh_mask;
    rig_hal_feedback fb;
    clear_feedback(&fb);
    int status = rt->hal.ops->read_feedback(rt->hal.context, &fb);
    rig_fault event;
    if (rig_supervise_feedback(&rt->supervisor, &rt->config, status, &fb, rt->reference,
                               rt->commanded, moving(rt->state), &event)) {
        raise_event(rt, &event);
    }
    if (rt->state == RIG_STATE_IDLE && rt->supervisor.have_feedback) {
        copy_positions(rt->hold, rt->supervisor.feedback.position, joints(rt));
    }
}

/* Requests the port posted since the last tick, and a bad sample it was refused. */
static void take_requests(rig_runtime *rt)
{
    if (rt->bad_samples != rt->bad_samples_taken && rt->state != RIG_STATE_IDLE) {
        rt->bad_samples_taken = rt->bad_samples;
        atomic_signal_fence(memory_order_acquire);
        rig_fault event = rt->bad_sample_event;
        raise_event(rt, &event);
    }
    uint32_t stop = rt->requests.stop, hold = rt->requests.hold, resume = rt->requests.resume;
    if (stop != rt->taken.stop && (rt->state == RIG_STATE_RUNNING ||
                                   rt->state == RIG_STATE_HOLDING)) {
        rt->state = RIG_STATE_STOPPING;
        rt->stopping_category = RIG_STOP_CATEGORY_2;
    }
    if (hold != rt->taken.hold && rt->state == RIG_STATE_RUNNING) {
        rt->state = RIG_STATE_HOLDING;
    }
    if (resume != rt->taken.resume && rt->state == RIG_STATE_HOLDING) {
        rt->state = RIG_STATE_RUNNING;
    }
    rt->taken.stop = stop;
    rt->taken.hold = hold;
    rt->taken.resume = resume;
}

/* The ramp's ticks, and one more at r[0]: the plan then starts from rest there, with the
 * reference's last two values what the playback takes them to be. */
static bool approaching(const rig_runtime *rt)
{
    return rt->approach_ticks > 0 && rt->approach_tick <= rt->approach_ticks;
}

/* The start ramp's reference at tick i of n. */
static rig_pos approach_at(const rig_runtime *rt, int j, uint32_t i)
{
    if (i >= rt->approach_ticks) {
        return fifo_at(rt, 0)[j];
    }
    rig_pos from = rt->hold[j], to = fifo_at(rt, 0)[j]; /* the ramp starts where ARMED held */
    /* i / n in Q60, i < n: i 2^62 / n is below 2^62 (1 + 2^-31), no overflow */
    uint64_t x = ((uint64_t)i * rt->approach_reciprocal) >> 2;
    return from + scale_q60(to - from, minimum_jerk_q60(x < Q60_ONE ? x : Q60_ONE));
}

static void approach(rig_runtime *rt)
{
    rt->approach_tick++;
    for (int j = 0; j < joints(rt); j++) {
        rt->reference[j] = approach_at(rt, j, rt->approach_tick);
    }
}

/* Whether the servo has settled on its command, so that the loop may be cut (velocity mode:
 * 0 V) or the command moved to where the joint is (IDLE in position mode): either steps the
 * velocity loop's acceleration by Kv w, w = Kp (u - theta), and leaves it at Kv times the
 * joint's speed, so both must be small. Only fresh positions, this tick and the last, say how
 * fast a joint goes. */
static bool servo_settled(const rig_runtime *rt)
{
    uint32_t all = (1u << joints(rt)) - 1u;
    bool settled = (rt->supervisor.feedback.fresh_mask & all) == all &&
                   (rt->previous_fresh_mask & all) == all;
    const rig_pos *measured = rt->supervisor.feedback.position;
    for (int j = 0; j < joints(rt); j++) {
        const struct rig_tick_joint *c = &rt->joint[j];
        float w = c->kp * rig_pos_delta_f(rt->commanded[j] - measured[j]);
        float speed = rig_pos_delta_f(measured[j] - rt->previous_measured[j]) * rt->rate_hz;
        settled = settled && fabsf(w) <= c->settled && fabsf(speed) <= c->settled;
    }
    return settled;
}

/* Ends a stop that has come to rest: STOPPED keeps the loop closed; a category 1 stop gets
 * the safe command once the servo has settled: in velocity mode cutting the command while
 * the joint still moves would be a step of its own; in position mode the compensator goes on
 * meanwhile, so that the command FAULT holds (hold_last_command) is the reference reached,
 * not u part-way through its transient. */
static void end_stop_at_rest(rig_runtime *rt)
{
    if (rt->stopping_category == RIG_STOP_CATEGORY_2) {
        rt->state = RIG_STATE_STOPPED;
        rt->ended_at_tick = rt->tick;
        return;
    }
    bool settled = servo_settled(rt);
    for (int j = 0; j < joints(rt) && rt->config.mode == RIG_OUTPUT_POSITION; j++) {
        /* and u on r: within half a tick's second difference, so that u no longer moves by
         * more than that either when FAULT freezes it */
        float off = rig_pos_delta_f(rt->commanded[j] - rt->reference[j]);
        settled = settled && fabsf(off) <= 0.5f * rt->playback.step_limit[j];
    }
    rt->settle_ticks++;
    if (!settled && rt->settle_ticks < rt->settle_timeout_ticks) {
        return;
    }
    rt->state = RIG_STATE_FAULT; /* the cause is recorded since the stop began */
    hold_last_command(rt);
}

/* The samples play() took, for compensate() in the same tick. They are the samples it would
 * find itself: the FIFO's slots from the tail to the head hold what the port pushed, which it
 * never writes again (push_sample writes only the slot at the head, and only while the FIFO
 * is not full), and the head does not move within a tick, since the port pushes from its main
 * loop, which the tick interrupt (or, on Linux, the one thread) does not interleave with. So
 * with the tail and the index both `moved` on, compensate()'s q[index + i] is sample[moved +
 * i], the same clamps at the plan's end and the queue's giving the same slot. (A port that
 * pushed from another core meanwhile would see what it sees when its push comes just after
 * the tick.) */
typedef struct tick_window {
    const rig_pos *sample[TICK_WINDOW];
    uint32_t moved; /* the segment start's step this tick: compensate()'s window starts there */
    bool filled;    /* play() filled it (not on the start ramp, nor when it faulted) */
} tick_window;

/* One tick of the playback along the plan. */
static void play(rig_runtime *rt, tick_window *taken)
{
    if (approaching(rt)) {
        approach(rt); /* short, from rest to rest: a stop or hold takes effect after it */
        return;
    }
    const rig_pos **window = taken->sample;
    if (!fill_window(rt, window, TICK_WINDOW)) {
        rig_fault event = {.reason = RIG_FAULT_STOP_OVERRUN, .joint = -1,
                           .value = (float)fifo_count(rt), .limit = RIG_PLAYBACK_WINDOW};
        enter_fault_now(rt, &event);
        return;
    }
    float target = rt->state == RIG_STATE_RUNNING ? rt->requests.feed_override : 0.0f;
    bool servo_behind = rt->state == RIG_STATE_STOPPING &&
                        rt->stopping_category == RIG_STOP_CATEGORY_1 &&
                        rt->fault.reason == RIG_FAULT_FOLLOWING_ERROR;
    float share = servo_behind ? RIG_PLAYBACK_GENTLE_STOP : 1.0f;
    uint32_t moved = rig_playback_step(&rt->playback, window, target, share);
    uint32_t last = rt->plan_samples - 1u;
    if (rt->playback.index > last) {
        /* Past the last sample the plan is held there: keep that sample queued. */
        moved -= rt->playback.index - last;
        rt->playback.index = last;
        rt->playback.phase = 0.0f;
    }
    rt->fifo_tail = rt->fifo_tail + moved;
    taken->moved = moved;
    taken->filled = true;
    copy_positions(rt->reference, rt->playback.position, joints(rt));

    if (rt->state == RIG_STATE_RUNNING && rt->playback.index >= last) {
        rt->state = RIG_STATE_DONE;
        rt->ended_at_tick = rt->tick;
        return;
    }
    if (rt->state == RIG_STATE_RUNNING) {
        /* Underrun is predicted, not met: fewer samples queued than the worst stop reads. */
        uint32_t ahead = fifo_count(rt) - 1u, due = last - rt->playback.index;
        uint32_t needed = rt->stop_reserve < due ? rt->stop_reserve : due;
        if (ahead < needed) {
            rig_fault event = {.reason = RIG_FAULT_PLAN_UNDERRUN, .joint = -1,
                               .value = (float)ahead, .limit = (float)needed};
            raise_event(rt, &event);
        }
    } else if (rt->state == RIG_STATE_STOPPING && rt->playback.rate == 0.0f) {
        end_stop_at_rest(rt);
    }
}

/* r[k] for this tick, by state. */
static void advance_reference(rig_runtime *rt, tick_window *taken)
{
    copy_positions(rt->previous_reference, rt->reference, joints(rt));
    switch (rt->state) {
    case RIG_STATE_RUNNING:
    case RIG_STATE_HOLDING:
    case RIG_STATE_STOPPING:
        play(rt, taken);
        break;
    case RIG_STATE_IDLE:
    case RIG_STATE_FAULT:
        copy_positions(rt->reference, rt->hold, joints(rt));
        break;
    case RIG_STATE_ARMED:
    case RIG_STATE_DONE:
    case RIG_STATE_STOPPED:
        break; /* the reference stays where it is */
    }
}

static bool tracking(rig_state state)
{
    return state != RIG_STATE_IDLE && state != RIG_STATE_FAULT;
}

static void supervise_following(rig_runtime *rt)
{
    if (!tracking(rt->state)) {
        return;
    }
    bool stopping_for_fault = rt->state == RIG_STATE_STOPPING &&
                              rt->stopping_category == RIG_STOP_CATEGORY_1;
    float scale = stopping_for_fault ? STOPPING_FOLLOWING_SCALE : 1.0f;
    rig_fault event;
    if (rig_supervise_following(&rt->supervisor, &rt->config, rt->reference, scale, &event)) {
        if (stopping_for_fault) {
            enter_fault_now(rt, &event); /* the servo is lost even at rest: category 0 */
        } else {
            raise_event(rt, &event);
        }
    }
}

/* Where the compensators' look-ahead comes from this tick, the same for every joint: the
 * reference held outside a motion, the start ramp, or the plan ahead at the current rate
 * (the window and the points one and two ticks on). When the value at a point is a row of
 * positions as it is, the reference held or a sample itself (rig_playback_at's case without
 * a call, the plan at rate 1), `row` is that row, found once for all joints. */
typedef struct look_ahead_source {
    bool ramp;
    const rig_pos *row[2];
    const rig_pos *const *window;
    rig_path_point next[2];
} look_ahead_source;

/* r[k+1+i] of joint j, i = 0 or 1 (pole-zero in velocity mode needs r[k+1], preview-inverse
 * r[k+2] too). */
static rig_pos look_ahead(const rig_runtime *rt, const look_ahead_source *from, int j, int i)
{
    if (from->row[i] != NULL) {
        return from->row[i][j];
    }
    if (from->ramp) {
        return approach_at(rt, j, rt->approach_tick + (uint32_t)i + 1u);
    }
    return rig_playback_between(from->window, j, from->next[i]);
}

static void compensate(rig_runtime *rt, tick_window *taken, rig_pos *u)
{
    if (!tracking(rt->state)) {
        copy_positions(u, rt->reference, joints(rt));
        return;
    }
    look_ahead_source from;
    bool held = !moving(rt->state);
    from.ramp = !held && approaching(rt);
    from.row[0] = from.row[1] = held ? rt->reference : NULL;
    if (!held && !from.ramp) {
        /* Short near the queue's end: repeats its last one. play() took it unless this is the
         * tick the start ramp ended. */
        if (!taken->filled) {
            (void)fill_window(rt, taken->sample, RIG_PLAYBACK_WINDOW);
            taken->moved = 0;
        }
        from.window = taken->sample + taken->moved;
        for (int i = 0; i < 2; i++) {
            from.next[i] = rig_playback_ahead(&rt->playback, i + 1);
            if (from.next[i].along == 0.0f) {
                from.row[i] = from.window[from.next[i].segment];
            }
        }
    }
    for (int j = 0; j < joints(rt); j++) {
        rig_compensator *comp = &rt->compensator[j];
        rig_pos r = rt->reference[j];
        if (comp->mode == RIG_COMPENSATOR_OFF) {
            u[j] = r;
        } else {
            if (comp->mode == RIG_COMPENSATOR_PREVIEW_INVERSE) {
                rig_pos w[4] = {rt->previous_reference[j], r, look_ahead(rt, &from, j, 0),
                                look_ahead(rt, &from, j, 1)};
                u[j] = rig_compensator_preview(comp, w);
            } else if (rt->config.mode == RIG_OUTPUT_VELOCITY) {
                /* The sampled loop's poles are cancelled exactly, so the hold's half-period
                 * delay shows in full: feed F(z) the reference half a period on. */
                rig_pos ahead = look_ahead(rt, &from, j, 0);
                u[j] = rig_compensator_step_q(comp, r + (ahead - r) / 2);
            } else {
                u[j] = rig_compensator_step_q(comp, r);
            }
        }
    }
}

/* A command outside a joint's range is not sent: it is clamped to the range while the
 * controlled stop it starts brings the reference (inside, as every checked sample is) to
 * rest. */
static void check_position_limits(rig_runtime *rt, rig_pos *u)
{
    rig_fault event;
    const rig_pos *minimum = rt->position_min, *maximum = rt->position_max;
    if (!tracking(rt->state) ||
        !rig_supervise_position(&rt->config, u, minimum, maximum, &event)) {
        return;
    }
    raise_event(rt, &event);
    for (int j = 0; j < joints(rt); j++) {
        if (u[j] <= RIG_POS_MIN || u[j] >= RIG_POS_MAX) {
            u[j] = rt->reference[j]; /* a non-number (a compensator's): no command at all */
        } else {
            u[j] = u[j] < minimum[j] ? minimum[j] : (u[j] > maximum[j] ? maximum[j] : u[j]);
        }
    }
}

/* Velocity mode: w = Kp (u - theta) as a voltage, clamped to the DAC bound (the paper's
 * +/-5 V). A bound held for saturation_fault_ticks ticks in a row starts a controlled stop. */
static uint16_t velocity_command(rig_runtime *rt, const rig_pos *u, rig_hal_command *cmd)
{
    uint16_t saturated = 0;
    for (int j = 0; j < joints(rt); j++) {
        const struct rig_tick_joint *c = &rt->joint[j];
        float volts = 0.0f;
        if (rt->state != RIG_STATE_IDLE) {
            volts = c->volts_per_rad * rig_pos_delta_f(u[j] - rt->supervisor.feedback.position[j]);
        }
        if (fabsf(volts) > c->volts_limit) {
            volts = volts < 0.0f ? -c->volts_limit : c->volts_limit;
            saturated = (uint16_t)(saturated | (1u << j));
        }
        cmd->volts[j] = volts;
    }
    /* After the loop: an event changes the state, which no joint's command depends on. */
    rig_fault event;
    if (rig_supervise_saturation(&rt->supervisor, &rt->config, saturated, cmd->volts, &event)) {
        raise_event(rt, &event);
    }
    return saturated;
}

/* The safe command: 0 V (the amplifier holds zero speed), or the held position; after a
 * category 0 event also `halt`, so that drives with a stop of their own ramp down by it
 * rather than step to the held position (rig_hal.h). */
static void safe_command(rig_runtime *rt, rig_hal_command *cmd)
{
    for (int j = 0; j < joints(rt); j++) {
        cmd->volts[j] = 0.0f;
        cmd->position[j] = rt->hold[j];
    }
    cmd->halt = rig_fault_category(rt->fault.reason) == RIG_STOP_CATEGORY_0;
}

static uint16_t build_command(rig_runtime *rt, const rig_pos *u, rig_hal_command *cmd)
{
    cmd->mode = rt->config.mode;
    clear_command(cmd);
    uint16_t saturated = 0;
    if (rt->state != RIG_STATE_FAULT) {
        if (rt->config.mode == RIG_OUTPUT_POSITION) {
            copy_positions(cmd->position, u, joints(rt));
            return 0;
        }
        saturated = velocity_command(rt, u, cmd);
    }
    /* In FAULT, or in it now by velocity_command's saturation check */
    if (rt->state == RIG_STATE_FAULT) {
        safe_command(rt, cmd);
    }
    return saturated;
}

static void send_command(rig_runtime *rt, const rig_hal_command *cmd)
{
    if (!rt->supervisor.have_feedback && rt->config.mode == RIG_OUTPUT_POSITION) {
        return; /* no position to hold yet */
    }
    int status = rt->hal.ops->write_command(rt->hal.context, cmd);
    rig_fault event;
    if (rig_supervise_write(&rt->supervisor, &rt->config, status, &event)) {
        raise_event(rt, &event);
    }
}

static void record(rig_runtime *rt, const rig_pos *u, const rig_hal_command *cmd,
                   uint16_t saturated)
{
    rig_telemetry_record *rec = rig_telemetry_claim(&rt->telemetry);
    if (rec == NULL) {
        return; /* the ring is full: dropped, counted */
    }
    rec->tick = rt->tick;
    rec->state = (uint8_t)rt->state;
    rec->fault = (uint8_t)rt->fault.reason;
    rec->saturated_mask = saturated;
    rec->sample_index = rt->playback.index;
    rec->rate = rt->playback.rate;
    rec->phase = rt->playback.phase;
    rec->mode = (uint8_t)cmd->mode;
    rec->outputs = rt->events.outputs;
    rec->events_fired = (uint16_t)rt->events_fired;
    for (int j = 0; j < joints(rt); j++) {
        rec->reference[j] = rt->reference[j];
        rec->compensated[j] = u[j];
        rec->feedback[j] = rt->supervisor.feedback.position[j];
        rec->command_position[j] = cmd->position[j];
        rec->command_volts[j] = cmd->volts[j];
    }
    rig_telemetry_publish(&rt->telemetry);
}

/* The plan's events fire as the playback position (time-scaled: override, hold, stop) passes
 * their samples, once the start ramp is over and while the plan plays (not in FAULT); when it
 * ends, those not fired are dropped and every output is switched off (rig_events.h). */
static void fire_events(rig_runtime *rt)
{
    rig_state s = rt->state;
    bool playing = s == RIG_STATE_RUNNING || s == RIG_STATE_HOLDING || s == RIG_STATE_STOPPING ||
                   s == RIG_STATE_DONE || s == RIG_STATE_STOPPED;
    rt->events_fired = playing && !approaching(rt)
                           ? rig_events_advance(&rt->events, rt->playback.index, &rt->hal)
                           : 0u;
    if (plan_ended(s)) {
        (void)rig_events_end(&rt->events, &rt->hal);
    }
}

void rig_runtime_tick(rig_runtime *rt)
{
    /* u in place: compensate() sets every joint's, and from there to the tick's end nothing
     * reads the last tick's u (supervise_feedback and a stop's end at rest, which do, come
     * before), so this tick's needs no copy of its own. */
    rig_pos *u = rt->commanded;
    rig_hal_command cmd;

    read_feedback(rt);
    take_requests(rt);
    tick_window taken;
    taken.filled = false;
    advance_reference(rt, &taken);
    fire_events(rt);
    supervise_following(rt);
    compensate(rt, &taken, u);
    check_position_limits(rt, u);
    uint16_t saturated = build_command(rt, u, &cmd);
    send_command(rt, &cmd);
    record(rt, u, &cmd, saturated);
    rt->tick++;
}

/* ---- read accessors ---- */

rig_state rig_runtime_state(const rig_runtime *rt) { return rt->state; }
const rig_fault *rig_runtime_fault(const rig_runtime *rt) { return &rt->fault; }
const rig_device_config *rig_runtime_config(const rig_runtime *rt) { return &rt->config; }
bool rig_runtime_has_feedback(const rig_runtime *rt) { return rt->supervisor.have_feedback; }
const rig_pos *rig_runtime_measured(const rig_runtime *rt) { return rt->supervisor.feedback.position; }
const rig_pos *rig_runtime_reference(const rig_runtime *rt) { return rt->reference; }
double rig_runtime_rate(const rig_runtime *rt) { return (double)rt->playback.rate; }
const rig_sample_problem *rig_runtime_bad_sample(const rig_runtime *rt) { return &rt->bad_sample; }

double rig_runtime_plan_position(const rig_runtime *rt)
{
    return (double)rt->playback.index + (double)rt->playback.phase;
}

uint32_t rig_runtime_samples_played(const rig_runtime *rt)
{
    bool started = rt->state != RIG_STATE_IDLE && rt->state != RIG_STATE_ARMED &&
                   !approaching(rt) && rt->plan_samples > 0;
    return started ? rt->playback.index + 1u : 0u;
}

int rig_runtime_pop_telemetry(rig_runtime *rt, rig_telemetry_record *record)
{
    return rig_telemetry_pop(&rt->telemetry, record);
}
