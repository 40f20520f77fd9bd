#ifndef RIG_DEVICE_CONFIG_H
#define RIG_DEVICE_CONFIG_H

/* What the runtime knows of the machine: the servo model, the limits it guards, and how it
 * supervises. Filled by the port (the Linux port from a device file, docs/device-file.md). */

#include <stdint.h>

#include "rig_compensator.h"
#include "rig_hal.h"
#include "rig_joints.h"
#include "rig_taught_data.h"

#define RIG_MODEL_NAME_SIZE RIG_TD_NAME_SIZE

/* What the discrete compensator can realise (docs/device-file.md): servo gains Kp, Kv and
 * compensator poles |mu| within these, 1/s. Below 0.1 1/s a loop takes minutes to settle and
 * eq. (15)'s gain grows past float32; above 1e5 1/s no servo has such a bandwidth. */
#define RIG_GAIN_MIN 0.1
#define RIG_GAIN_MAX 1e5
#define RIG_POLE_MIN 0.1
#define RIG_POLE_MAX 1e5
/* The longest the runtime may go without fresh feedback before it faults: the arm moves
 * blind meanwhile (0.1 s at 1 m/s is 10 cm). One tick is always allowed (a period may be
 * longer). */
#define RIG_FEEDBACK_STALE_MAX_NS 100000000u

typedef struct rig_joint_config {
    double kp, kv;          /* the servo's gains, eq. (4), 1/s */
    double mu1, mu2;        /* compensator poles, eq. (15), 1/s, < 0 */
    rig_compensator_mode compensator;
    double accel_limit;     /* rad/s^2: a plan may not claim more; controlled stops use it */
    double position_min, position_max; /* rad */
    double following_error_limit;      /* rad */
    double start_tolerance; /* rad: |theta - r[0]| allowed when arming */
    double encoder_frozen_motion; /* rad: reference travel with unchanged feedback that
                                     counts as a frozen encoder */
    double volts_per_rad_s; /* velocity mode: volts = w * this */
    double volts_limit;     /* velocity mode: the DAC bound, e.g. 5 V */
} rig_joint_config;

typedef struct rig_device_config {
    uint16_t joint_count;
    uint32_t period_ns;
    rig_output_mode mode;
    char robot_model[RIG_MODEL_NAME_SIZE + 1]; /* "" accepts any plan */
    uint32_t feedback_stale_ticks;   /* fault after this many ticks without fresh feedback */
    uint32_t encoder_frozen_ticks;   /* ... or with fresh but unchanged feedback while driven */
    uint32_t saturation_fault_ticks; /* fault after this many clamped ticks in a row */
    rig_joint_config joint[RIG_MAX_JOINTS];
} rig_device_config;

/* What this device accepts of a plan's header (rig_td_check_device). */
rig_td_device_expectation rig_device_config_expectation(const rig_device_config *config);

/* Checks a device as the host reads it (a device file, rig-image): every value in its range,
 * and what eq. (15) needs at the period: in velocity mode the position loop the runtime closes
 * must be stable, and the compensator's float32 filter must exist and be stable
 * (rig_device_config_design). Returns 0, or -1 with *joint (or -1 for the device) and *field
 * naming what is wrong, and *allowed what the field must be ("a gain from 0.1 to 1e5 1/s"). */
int rig_device_config_explain(const rig_device_config *config, int *joint, const char **field,
                              const char **allowed);

/* The same without *allowed. */
int rig_device_config_check(const rig_device_config *config, int *joint, const char **field);

/* rig_device_config_explain, and the tick's compensator coefficients it designed for each joint
 * (in double, with libm: the host's; a generator gets them in its device record). */
int rig_device_config_design(const rig_device_config *config,
                             rig_compensator_coefficients out[RIG_MAX_JOINTS], int *joint,
                             const char **field, const char **allowed);

/* What a generator checks of its device record, without designing: every value in its range,
 * and coefficients[j] usable by joint j's compensator (finite, a stable filter:
 * rig_compensator_coefficients_usable), field "compensator_coefficients" if not. Whether they
 * are the design of the record's own gains is the host's check (rig_device_record_read). */
int rig_device_config_explain_designed(const rig_device_config *config,
                                       const rig_compensator_coefficients *coefficients,
                                       int *joint, const char **field, const char **allowed);

#endif
