#ifndef RIG_RUNTIME_H
#define RIG_RUNTIME_H

/* The runtime of the reference input generator: a fixed-step executive the port calls once
 * per period (timer interrupt, clock_nanosleep loop, or a simulation's virtual clock). It
 * never reads a clock and never blocks, so every run is a pure function of its inputs.
 *
 * Per tick and joint: feedback from the HAL -> supervisor; the reference r[k], played along
 * the plan at a time scale (rig_playback.h) -> compensator -> u[k] -> command (u itself, or
 * w = Kp (u - theta) as a voltage) -> HAL.
 *
 * States:
 *   IDLE --arm--> ARMED --start--> RUNNING --last sample--> DONE
 *                   '--disarm--> IDLE      |--hold--> HOLDING --resume--> RUNNING
 *                                          '--stop, or a category 1 event--> STOPPING
 *   STOPPING --at rest--> STOPPED (operator stop, category 2) or FAULT (category 1)
 *   any --category 0 event--> FAULT (the safe command at once)
 *   FAULT, DONE, STOPPED --reset--> IDLE
 * Every way a motion ends other than FAULT by a category 0 event keeps every joint within its
 * acceleration limit and every reference on the plan's polyline (docs/runtime.md).
 *
 * Contexts. The Cortex-M port calls rig_runtime_tick from its timer interrupt and everything
 * else from its main loop; the Linux port calls everything from one thread.
 *   - rig_runtime_tick: the tick context only.
 *   - rig_runtime_push_sample, rig_runtime_fifo_space: the main loop, any time, concurrently
 *     with the tick: the FIFO is single-producer (push) single-consumer (tick), each index
 *     written by one side only, with fences between a sample's bytes and its index. Never
 *     from within a tick (a HAL callback): the tick takes its window of samples once and uses
 *     it for the playback and the compensator's look-ahead alike.
 *   - rig_runtime_request_stop/hold/resume, rig_runtime_set_feed_override: the main loop,
 *     any time. They only post a request (a counter or a 32-bit word that only the caller
 *     writes); the next tick acts on it, so they never race with the tick's state.
 *   - rig_runtime_arm, _start, _disarm, _reset: the main loop, between ticks only (the
 *     Cortex-M port masks the tick interrupt around them): they change the state itself.
 *   - the read accessors: anywhere; from the main loop they may see a tick half done, so
 *     use them for reports, not decisions, unless the tick is masked.
 *
 * Budget per tick: O(joint count), no loops over the plan, no heap, no recursion. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_compensator.h"
#include "rig_device_config.h"
#include "rig_events.h"
#include "rig_hal.h"
#include "rig_joints.h"
#include "rig_playback.h"
#include "rig_sample_check.h"
#include "rig_supervisor.h"
#include "rig_taught_data.h"
#include "rig_telemetry.h"

/* The samples the port can queue ahead. A plan whose controlled stop needs more is refused
 * at arm (RIG_MISMATCH_STOP_RESERVE). A power of two; a build may choose it. */
#ifndef RIG_SAMPLE_FIFO_CAPACITY
#define RIG_SAMPLE_FIFO_CAPACITY 2048u
#endif

typedef enum rig_state {
    RIG_STATE_IDLE = 0,
    RIG_STATE_ARMED = 1,
    RIG_STATE_RUNNING = 2,
    RIG_STATE_STOPPING = 3,
    RIG_STATE_STOPPED = 4,
    RIG_STATE_DONE = 5,
    RIG_STATE_FAULT = 6,
    RIG_STATE_HOLDING = 7 /* feed hold: decelerating along the path, or held there */
} rig_state;

/* For RIG_FAULT_PLAN_MISMATCH: which check refused the plan. */
typedef enum rig_mismatch {
    RIG_MISMATCH_NONE = 0,
    RIG_MISMATCH_JOINT_COUNT = 1,
    RIG_MISMATCH_PERIOD = 2,
    RIG_MISMATCH_ACCEL_LIMIT = 3,
    RIG_MISMATCH_ROBOT_MODEL = 4,
    RIG_MISMATCH_START_POSITION = 5,
    RIG_MISMATCH_NO_FEEDBACK = 6,
    RIG_MISMATCH_STOP_RESERVE = 7 /* the plan names no stop reserve, or more than the FIFO holds */
} rig_mismatch;

typedef enum rig_result {
    RIG_OK = 0,
    RIG_ERR_STATE = -1,    /* not allowed in this state; nothing changed */
    RIG_ERR_MISMATCH = -2, /* the plan does not fit the device: now in FAULT */
    RIG_ERR_FULL = -3,     /* the sample FIFO is full */
    RIG_ERR_CONFIG = -4,   /* the device configuration is not usable */
    RIG_ERR_ARGUMENT = -5,
    RIG_ERR_SAMPLE = -6    /* the sample failed rig_sample_check: not queued, and the feed is
                              closed until reset; a running plan stops before it */
} rig_result;

/* A request the port posts and the tick takes: each counter is written by one side only. */
typedef struct rig_requests {
    volatile uint32_t stop, hold, resume; /* incremented by the port */
    volatile float feed_override;         /* 0..1, written by the port */
} rig_requests;

typedef struct rig_requests_taken {
    uint32_t stop, hold, resume; /* by the tick */
} rig_requests_taken;

typedef struct rig_runtime {
    rig_device_config config;
    double period_s;               /* t_s, from config.period_ns at init (not for the tick) */
    float rate_hz;                 /* 1/t_s: the tick multiplies, it never divides */
    /* What the tick compares and multiplies by, per joint, in its own numbers (init). */
    struct rig_tick_joint {
        float kp;              /* Kp, 1/s */
        float volts_per_rad;   /* velocity mode: volts per rad of u - theta, Kp volts_per_rad_s */
        float volts_limit;     /* the DAC bound, V */
        float settled;         /* a category 1 stop's 0 V: |w| and |speed| below this, rad/s */
    } joint[RIG_MAX_JOINTS];
    /* Each joint's range, fixed point, as rig_supervise_position takes it (init). */
    rig_pos position_min[RIG_MAX_JOINTS], position_max[RIG_MAX_JOINTS];
    uint32_t settle_timeout_ticks; /* a category 1 stop's longest wait at rest, in ticks */
    rig_hal hal;
    volatile rig_state state; /* written by the tick (and between ticks); read anywhere */
    rig_fault fault;   /* the cause of a FAULT, or of the category 1 stop under way */
    uint32_t tick;

    rig_compensator compensator[RIG_MAX_JOINTS];
    rig_supervisor supervisor;

    /* The plan being played: announced by arm, fed sample by sample by the port. */
    uint32_t plan_samples;
    uint32_t stop_reserve; /* samples a controlled stop needs ahead (the plan's stop_samples) */
    rig_pos sample_fifo[RIG_SAMPLE_FIFO_CAPACITY][RIG_MAX_JOINTS]; /* fixed point (push_sample) */
    volatile uint32_t fifo_head; /* the port writes here */
    volatile uint32_t fifo_tail; /* the tick reads here: the sample at playback.index */
    uint32_t samples_pushed;     /* by the port */
    rig_sample_check sample_check; /* by the port, on every pushed sample */
    rig_sample_problem bad_sample; /* the first refused one, written before bad_samples */
    rig_fault bad_sample_event;    /* the same as the tick raises it (float32, by the port) */
    volatile uint32_t bad_samples; /* by the port */
    uint32_t bad_samples_taken;    /* by the tick */

    rig_requests requests;
    rig_requests_taken taken;

    /* The reference. */
    rig_playback playback;
    uint32_t approach_ticks, approach_tick; /* the start ramp from the measured position */
    uint64_t approach_reciprocal;           /* 2^62 / approach_ticks, set at arm */
    /* Positions in fixed point (rig_position.h). */
    rig_pos reference[RIG_MAX_JOINTS];          /* r of this tick */
    rig_pos previous_reference[RIG_MAX_JOINTS]; /* r of the tick before */
    rig_pos hold[RIG_MAX_JOINTS];               /* the position held in IDLE, ARMED (where the
                                                   start ramp begins) and FAULT */
    rig_pos commanded[RIG_MAX_JOINTS];          /* u of the last tick (the tick computes its
                                                   own in place, from compensate() on) */
    rig_pos previous_measured[RIG_MAX_JOINTS];  /* theta of the tick before */
    uint32_t previous_fresh_mask;              /* and which joints were fresh then */
    rig_stop_category stopping_category;       /* of the stop under way (STOPPING) */
    uint32_t settle_ticks;                     /* category 1: ticks at rest before the safe command */
    uint32_t ended_at_tick;                    /* the tick DONE or STOPPED began (reset's timeout) */

    rig_telemetry telemetry;

    rig_events events;     /* the plan's events, fired along the path (rig_events.h) */
    uint32_t events_fired; /* this tick */
} rig_runtime;

/* Checks the configuration, designs each joint's compensator (rig_device_config_design) and
 * starts in IDLE. RIG_ERR_CONFIG names no joint: use rig_device_config_check for the reason. */
rig_result rig_runtime_init(rig_runtime *rt, const rig_device_config *config, rig_hal hal);

/* The same on compensator coefficients designed elsewhere (coefficients[j] for joint j): a
 * generator's, from its device record, so that its image carries no design (and no libm).
 * Checked by rig_device_config_explain_designed. */
rig_result rig_runtime_init_designed(rig_runtime *rt, const rig_device_config *config,
                                     const rig_compensator_coefficients *coefficients,
                                     rig_hal hal);

/* IDLE -> ARMED. The plan's header must match the device and name a stop reserve the FIFO
 * can hold; the reserve (or the whole plan, if shorter) must already be queued, else
 * RIG_ERR_ARGUMENT and nothing changes; no queued sample may have been refused; and
 * the last feedback must be within start_tolerance of the first sample. ARMED holds the
 * measured position (or r[0] itself when the offset is one a step will do: its step response
 * within 10 % of the limit). A mismatch puts the runtime in FAULT(PLAN_MISMATCH or BAD_SAMPLE) and
 * returns RIG_ERR_MISMATCH. */
rig_result rig_runtime_arm(rig_runtime *rt, const rig_td_header *plan);
/* ARMED -> RUNNING: the reference ramps from the measured position to r[0] (minimum jerk,
 * within half of each joint's limit), then plays the plan. */
rig_result rig_runtime_start(rig_runtime *rt);
/* ARMED -> IDLE. */
rig_result rig_runtime_disarm(rig_runtime *rt);
/* RUNNING or HOLDING: a controlled stop along the path (category 2), ending in STOPPED. */
rig_result rig_runtime_request_stop(rig_runtime *rt);
/* RUNNING: feed hold, a controlled stop along the path that can be resumed. */
rig_result rig_runtime_request_hold(rig_runtime *rt);
/* HOLDING: back to RUNNING, speeding up along the path within the limits. */
rig_result rig_runtime_resume(rig_runtime *rt);
/* Feed override, 0..1 of the planned speed, any time; the playback changes its rate toward
 * it within the limits. RIG_ERR_ARGUMENT outside [0, 1] or not a number. */
rig_result rig_runtime_set_feed_override(rig_runtime *rt, double fraction);
/* FAULT, DONE, STOPPED -> IDLE; from DONE and STOPPED only once the servo has settled on its
 * command, or 1 s after they began (RIG_ERR_STATE until then: IDLE's command, 0 V or the
 * measured position, would step while the joint still moves; ask again a tick later). */
rig_result rig_runtime_reset(rig_runtime *rt);

/* Queues the next plan sample (joint_count radians) after rig_sample_check against the
 * device's limits and range, converted to the tick's fixed point (rig_position.h). RIG_ERR_FULL if there is no room, RIG_ERR_SAMPLE if it fails the
 * check (see rig_runtime_bad_sample), RIG_ERR_STATE once the plan has ended. */
rig_result rig_runtime_push_sample(rig_runtime *rt, const double *positions);
uint32_t rig_runtime_fifo_space(const rig_runtime *rt);

/* Queues one of the plan's events (taught data version 3), in order of sample, in IDLE
 * (between ticks, before arm): RIG_ERR_STATE in another state, RIG_ERR_FULL beyond
 * RIG_EVENT_CAPACITY, RIG_ERR_ARGUMENT out of order or for an output it has not. Events
 * fire as playback passes their samples; when the plan ends (DONE, STOPPED, FAULT) those not
 * fired are dropped and every output is switched off (rig_events.h). */
rig_result rig_runtime_push_event(rig_runtime *rt, const rig_td_event *event);

/* The tick: call once per period. */
void rig_runtime_tick(rig_runtime *rt);

/* Read accessors. */
rig_state rig_runtime_state(const rig_runtime *rt);
const rig_fault *rig_runtime_fault(const rig_runtime *rt);
const rig_device_config *rig_runtime_config(const rig_runtime *rt);
bool rig_runtime_has_feedback(const rig_runtime *rt);
/* Positions in fixed point: rig_pos_to_rad for radians. */
const rig_pos *rig_runtime_measured(const rig_runtime *rt); /* last measured theta */
const rig_pos *rig_runtime_reference(const rig_runtime *rt); /* r of the last tick */
double rig_runtime_plan_position(const rig_runtime *rt); /* tau, in samples */
double rig_runtime_rate(const rig_runtime *rt);          /* lambda, samples per tick */
uint32_t rig_runtime_samples_played(const rig_runtime *rt);
const rig_sample_problem *rig_runtime_bad_sample(const rig_runtime *rt);
/* Pops the oldest telemetry record: 1, or 0 if there is none. */
int rig_runtime_pop_telemetry(rig_runtime *rt, rig_telemetry_record *record);

const char *rig_state_name(rig_state state);
const char *rig_fault_name(rig_fault_reason reason);
const char *rig_mismatch_name(rig_mismatch mismatch);
const char *rig_stop_category_name(rig_stop_category category);

#endif
