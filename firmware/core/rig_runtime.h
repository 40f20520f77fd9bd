#ifndef RIG_RUNTIME_H
#define RIG_RUNTIME_H

/* The runtime of the reference input generator: a fixed-step executive the port calls once
 * per period (timer interrupt, clock_nanosleep loop, or a simulation's virtual clock). It
 * never reads a clock and never blocks, so every run is a pure function of its inputs.
 *
 * Per tick and joint: feedback from the HAL -> supervisor; next plan sample r[k] ->
 * compensator -> u[k] -> command (u itself, or w = Kp (u - theta) as a voltage) -> HAL.
 *
 * States:  IDLE --arm--> ARMED --start--> RUNNING --last sample--> DONE
 *                          |                 |--stop--> STOPPING --at rest--> STOPPED
 *                          '--disarm--> IDLE
 *          any --fault--> FAULT (holds a safe command) --reset--> IDLE
 *          DONE, STOPPED --reset--> IDLE
 *
 * Budget per tick: O(joint count), no loops over the plan, no heap, no recursion. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_compensator.h"
#include "rig_hal.h"
#include "rig_joints.h"
#include "rig_taught_data.h"
#include "rig_telemetry.h"

#define RIG_SAMPLE_FIFO_CAPACITY 64u /* a power of two */
#define RIG_MODEL_NAME_SIZE RIG_TD_NAME_SIZE

typedef enum rig_state {
    RIG_STATE_IDLE = 0,
    RIG_STATE_ARMED = 1,
    RIG_STATE_RUNNING = 2,
    RIG_STATE_STOPPING = 3,
    RIG_STATE_STOPPED = 4,
    RIG_STATE_DONE = 5,
    RIG_STATE_FAULT = 6
} rig_state;

typedef enum rig_fault_reason {
    RIG_FAULT_NONE = 0,
    RIG_FAULT_FOLLOWING_ERROR = 1, /* |r - theta| above the joint's limit */
    RIG_FAULT_FEEDBACK_STALE = 2,  /* no fresh feedback for too many ticks */
    RIG_FAULT_SATURATION = 3,      /* the voltage bound held for too many ticks in a row */
    RIG_FAULT_PLAN_MISMATCH = 4,   /* plan and device disagree (see fault.detail) */
    RIG_FAULT_PLAN_UNDERRUN = 5,   /* the port did not supply the next sample in time */
    RIG_FAULT_POSITION_LIMIT = 6,  /* a command outside the joint's range */
    RIG_FAULT_DRIVE = 7,           /* the HAL reports a drive fault */
    RIG_FAULT_HAL = 8              /* a HAL call failed */
} rig_fault_reason;

/* For RIG_FAULT_PLAN_MISMATCH: which check refused the plan. */
typedef enum rig_mismatch {
    RIG_MISMATCH_NONE = 0,
    RIG_MISMATCH_JOINT_COUNT = 1,
    RIG_MISMATCH_PERIOD = 2,
    RIG_MISMATCH_ACCEL_LIMIT = 3,
    RIG_MISMATCH_ROBOT_MODEL = 4,
    RIG_MISMATCH_START_POSITION = 5,
    RIG_MISMATCH_NO_FEEDBACK = 6
} rig_mismatch;

typedef struct rig_fault {
    rig_fault_reason reason;
    int joint;       /* -1 when not joint-specific */
    uint32_t tick;
    double value;    /* what was measured */
    double limit;    /* what it was held against */
    uint32_t detail; /* rig_mismatch, HAL error or drive fault code */
} rig_fault;

typedef enum rig_result {
    RIG_OK = 0,
    RIG_ERR_STATE = -1,    /* not allowed in this state; nothing changed */
    RIG_ERR_MISMATCH = -2, /* the plan does not fit the device: now in FAULT */
    RIG_ERR_FULL = -3,     /* the sample FIFO is full */
    RIG_ERR_CONFIG = -4,   /* the device configuration is not usable */
    RIG_ERR_ARGUMENT = -5
} rig_result;

typedef struct rig_joint_config {
    double kp, kv;          /* the servo's gains, eq. (4), 1/s */
    double mu1, mu2;        /* compensator poles, eq. (15), 1/s, < 0 */
    rig_compensator_mode compensator;
    double accel_limit;     /* rad/s^2: a plan may not claim more */
    double position_min, position_max; /* rad */
    double following_error_limit;      /* rad */
    double start_tolerance; /* rad: |theta - r[0]| allowed when arming */
    double volts_per_rad_s; /* velocity mode: volts = w * this */
    double volts_limit;     /* velocity mode: the DAC bound, e.g. 5 V */
} rig_joint_config;

typedef struct rig_device_config {
    uint16_t joint_count;
    uint32_t period_ns;
    rig_output_mode mode;
    char robot_model[RIG_MODEL_NAME_SIZE + 1]; /* "" accepts any plan */
    uint32_t feedback_stale_ticks;   /* fault after this many ticks without fresh feedback */
    uint32_t saturation_fault_ticks; /* fault after this many clamped ticks in a row */
    rig_joint_config joint[RIG_MAX_JOINTS];
} rig_device_config;

typedef struct rig_runtime {
    rig_device_config config;
    rig_hal hal;
    rig_state state;
    rig_fault fault;
    uint32_t tick;
    bool stop_requested;

    rig_compensator compensator[RIG_MAX_JOINTS];
    rig_hal_feedback feedback;
    bool have_feedback;
    uint32_t stale_ticks[RIG_MAX_JOINTS];
    uint32_t saturated_ticks[RIG_MAX_JOINTS];

    /* The plan being played: announced by arm, fed sample by sample by the port. */
    uint32_t plan_samples;
    uint32_t samples_played;
    double sample_fifo[RIG_SAMPLE_FIFO_CAPACITY][RIG_MAX_JOINTS];
    volatile uint32_t fifo_head; /* the port writes here */
    volatile uint32_t fifo_tail; /* the tick reads here */

    double reference[RIG_MAX_JOINTS];     /* r of the last tick */
    double previous_reference[RIG_MAX_JOINTS]; /* r of the tick before */
    double reference_rate[RIG_MAX_JOINTS]; /* rad/s, from the last two samples */
    double hold[RIG_MAX_JOINTS];          /* the position held outside RUNNING */
    double stop_decel[RIG_MAX_JOINTS];    /* rad/s^2 used by STOPPING */

    rig_telemetry telemetry;
} rig_runtime;

/* Checks the configuration and starts in IDLE. RIG_ERR_CONFIG names no joint: use
 * rig_device_config_check for the reason. */
rig_result rig_runtime_init(rig_runtime *rt, const rig_device_config *config, rig_hal hal);

/* Returns 0, or -1 with *joint (or -1 for the device) and *field naming what is wrong. */
int rig_device_config_check(const rig_device_config *config, int *joint, const char **field);

/* IDLE -> ARMED. The plan's header must match the device, at least one sample must already
 * be queued, and the last feedback must be within start_tolerance of it. A mismatch puts the
 * runtime in FAULT(PLAN_MISMATCH) and returns RIG_ERR_MISMATCH. */
rig_result rig_runtime_arm(rig_runtime *rt, const rig_td_header *plan);
/* ARMED -> RUNNING: the next tick plays the first sample. */
rig_result rig_runtime_start(rig_runtime *rt);
/* ARMED -> IDLE. */
rig_result rig_runtime_disarm(rig_runtime *rt);
/* RUNNING -> STOPPING: the reference decelerates to rest along its current direction, each
 * joint within its acceleration limit, all reaching rest together. */
rig_result rig_runtime_request_stop(rig_runtime *rt);
/* FAULT, DONE, STOPPED -> IDLE. */
rig_result rig_runtime_reset(rig_runtime *rt);

/* Queues the next plan sample (joint_count radians). RIG_ERR_FULL if there is no room. The
 * preview-inverse compensator looks two samples ahead: keep at least three queued. */
rig_result rig_runtime_push_sample(rig_runtime *rt, const double *positions);
uint32_t rig_runtime_fifo_space(const rig_runtime *rt);

/* The tick: call once per period. */
void rig_runtime_tick(rig_runtime *rt);

const char *rig_state_name(rig_state state);
const char *rig_fault_name(rig_fault_reason reason);
const char *rig_mismatch_name(rig_mismatch mismatch);

#endif
