#ifndef RIG_SUPERVISOR_H
#define RIG_SUPERVISOR_H

/* The supervisor: the runtime's checks on what the HAL reports and on what the runtime is
 * about to send, each a pure function of its counters, the device configuration and this
 * tick's values. It finds events; the runtime decides what they do (rig_fault_category).
 *
 * Work per tick: O(joints). Called from the tick only. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_device_config.h"
#include "rig_hal.h"
#include "rig_joints.h"

typedef enum rig_fault_reason {
    RIG_FAULT_NONE = 0,
    RIG_FAULT_FOLLOWING_ERROR = 1, /* |r - theta| above the joint's limit */
    RIG_FAULT_FEEDBACK_STALE = 2,  /* no fresh feedback for too many ticks */
    RIG_FAULT_SATURATION = 3,      /* the voltage bound held for too many ticks in a row */
    RIG_FAULT_PLAN_MISMATCH = 4,   /* plan and device disagree (see fault.detail) */
    RIG_FAULT_PLAN_UNDERRUN = 5,   /* fewer samples queued than a stop needs */
    RIG_FAULT_POSITION_LIMIT = 6,  /* a command outside the joint's range */
    RIG_FAULT_DRIVE = 7,           /* the HAL reports a drive fault */
    RIG_FAULT_HAL = 8,             /* a HAL call failed */
    RIG_FAULT_ENCODER_FROZEN = 9,  /* feedback "fresh" but unchanged while the joint is driven */
    RIG_FAULT_BAD_SAMPLE = 10,     /* a pushed sample failed rig_sample_check (detail: verdict) */
    RIG_FAULT_STOP_OVERRUN = 11,   /* a controlled stop ran out of queued samples */
    RIG_FAULT_DRIVE_ERROR = 12     /* the HAL asks for a controlled stop (rig_hal_stop): a drive
                                      reports an error while it still follows (detail: the
                                      HAL's code) */
} rig_fault_reason;

/* IEC 60204-1 stop categories, as the runtime realises them (docs/runtime.md). */
typedef enum rig_stop_category {
    /* The servo or the link cannot be trusted: the safe command at once (0 V, or hold the
     * measured position). */
    RIG_STOP_CATEGORY_0 = 0,
    /* A controlled stop along the path within the limits, then the safe command. */
    RIG_STOP_CATEGORY_1 = 1,
    /* A controlled stop along the path within the limits; the position loop stays closed. */
    RIG_STOP_CATEGORY_2 = 2
} rig_stop_category;

rig_stop_category rig_fault_category(rig_fault_reason reason);

typedef struct rig_fault {
    rig_fault_reason reason;
    int joint;       /* -1 when not joint-specific */
    uint32_t tick;
    float value;     /* what was measured (rad, V, ticks, ...): float32, set in the tick */
    float limit;     /* what it was held against */
    uint32_t detail; /* rig_mismatch, HAL error, drive fault code or rig_sample_verdict */
} rig_fault;

/* One joint's limits, float32 from the configuration at init, and its counters, together so
 * that the tick reaches all of a joint's through one pointer (on the M4 a loop over several
 * arrays keeps a pointer each, more than the registers hold). */
typedef struct rig_supervisor_joint {
    float kp_period;       /* Kp t_s: the velocity command's travel per tick, per rad of u - theta */
    float frozen_motion;   /* encoder_frozen_motion, rad */
    float following_limit; /* following_error_limit, rad */
    /* The counters (rig_supervisor_reset clears them). */
    uint32_t stale_ticks;
    uint32_t unchanged_ticks;
    float expected_motion; /* rad the servo was told to move it since its feedback last changed */
    rig_pos reference_at_change; /* r when its feedback last changed */
    uint32_t saturated_ticks;
} rig_supervisor_joint;

typedef struct rig_supervisor {
    rig_supervisor_joint joint[RIG_MAX_JOINTS];
    rig_hal_feedback feedback; /* the last measured position of every joint, fresh or not */
    bool have_feedback;        /* every joint has reported at least once */
    bool driven; /* the last tick drove the joints along a reference */
    uint32_t saturated_last; /* the last tick's clamped joints: those whose saturated_ticks > 0 */
    uint32_t busy_reads, busy_writes; /* HAL calls answered BUSY (retried next tick) */
    uint32_t busy_write_debt; /* BUSY writes not yet paid back by sent ones */
} rig_supervisor;

/* Everything cleared, the limits taken from the configuration (between ticks: init). */
void rig_supervisor_init(rig_supervisor *sup, const rig_device_config *config);
/* Counters cleared; the last feedback and the limits kept. */
void rig_supervisor_reset(rig_supervisor *sup);

/* Takes this tick's feedback (status is read_feedback's return value) and checks it: a HAL
 * failure, a drive fault, a stale joint, (when the joints are driven along a reference) a
 * frozen one, then a controlled stop the HAL asks for (fb->stop): category 0 first. reference and commanded are the last tick's r and u. Returns true and fills
 * *event for the first problem found. */
bool rig_supervise_feedback(rig_supervisor *sup, const rig_device_config *config,
                            int status, const rig_hal_feedback *fb, const rig_pos *reference,
                            const rig_pos *commanded, bool driven, rig_fault *event);

/* |r - theta| within limit x scale for every joint. */
bool rig_supervise_following(const rig_supervisor *sup, const rig_device_config *config,
                             const rig_pos *reference, float scale, rig_fault *event);

/* The command u inside every joint's range [minimum, maximum] (fixed point, from the
 * configuration at init). */
bool rig_supervise_position(const rig_device_config *config, const rig_pos *u,
                            const rig_pos *minimum, const rig_pos *maximum, rig_fault *event);

/* Counts each joint's clamped ticks in a row (bit j of saturated: joint j's command was
 * clamped to the bound, volts[j] what was sent); an event for the first joint whose count
 * reaches the limit, the bound its limit. All joints at once: the runtime takes only the
 * first event of a tick's (raise_event keeps the first cause). The only writer of the
 * counts: it skips the joints when none was clamped this tick or the last, since every count
 * is then 0, so a count must never be set anywhere else. */
bool rig_supervise_saturation(rig_supervisor *sup, const rig_device_config *config,
                              uint32_t saturated, const float *volts, rig_fault *event);

/* A write_command status: BUSY is counted and retried (an event once BUSY writes outnumber
 * sent ones by feedback_stale_ticks), anything else is an event. */
bool rig_supervise_write(rig_supervisor *sup, const rig_device_config *config, int status,
                         rig_fault *event);

#endif
