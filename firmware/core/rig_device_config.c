#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <string.h>

#include "rig_device_config.h"

static int positive(double x)
{
    return isfinite(x) && x > 0.0;
}

/* The first unusable field of joint j, or NULL. */
static const char *joint_problem(const rig_device_config *config, int j)
{
    const rig_joint_config *c = &config->joint[j];
    if (!positive(c->kp)) return "kp";
    if (!positive(c->kv)) return "kv";
    if (c->compensator != RIG_COMPENSATOR_OFF && c->compensator != RIG_COMPENSATOR_POLE_ZERO &&
        c->compensator != RIG_COMPENSATOR_PREVIEW_INVERSE) {
        return "compensator";
    }
    bool poles = c->compensator == RIG_COMPENSATOR_POLE_ZERO;
    if (poles && !positive(-c->mu1)) return "mu1";
    if (poles && !positive(-c->mu2)) return "mu2";
    if (!positive(c->accel_limit)) return "accel_limit";
    if (!isfinite(c->position_min) || !isfinite(c->position_max) ||
        !(c->position_min < c->position_max)) {
        return "position_min/position_max";
    }
    if (!positive(c->following_error_limit)) return "following_error_limit";
    if (!positive(c->start_tolerance)) return "start_tolerance";
    /* Otherwise a start the arm check accepts would fault as following error at once. */
    if (c->start_tolerance > c->following_error_limit) return "start_tolerance";
    if (!positive(c->encoder_frozen_motion)) return "encoder_frozen_motion";
    if (config->mode == RIG_OUTPUT_VELOCITY) {
        if (!positive(c->volts_per_rad_s)) return "volts_per_rad_s";
        if (!positive(c->volts_limit)) return "volts_limit";
    }
    return NULL;
}

static const char *device_problem(const rig_device_config *config)
{
    if (config->joint_count < 1 || config->joint_count > RIG_MAX_JOINTS) return "joint_count";
    if (config->period_ns < RIG_TD_MIN_PERIOD_NS || config->period_ns > RIG_TD_MAX_PERIOD_NS) {
        return "period";
    }
    if (config->mode != RIG_OUTPUT_POSITION && config->mode != RIG_OUTPUT_VELOCITY) {
        return "mode";
    }
    if (config->feedback_stale_ticks < 1) return "feedback_stale_ticks";
    if (config->saturation_fault_ticks < 1) return "saturation_fault_ticks";
    if (config->encoder_frozen_ticks < 1) return "encoder_frozen_ticks";
    return NULL;
}

int rig_device_config_check(const rig_device_config *config, int *joint, const char **field)
{
    *joint = -1;
    *field = device_problem(config);
    if (*field != NULL) {
        return -1;
    }
    for (int j = 0; j < config->joint_count; j++) {
        *field = joint_problem(config, j);
        if (*field != NULL) {
            *joint = j;
            return -1;
        }
    }
    return 0;
}

rig_td_device_expectation rig_device_config_expectation(const rig_device_config *config)
{
    rig_td_device_expectation e;
    memset(&e, 0, sizeof e);
    e.joint_count = config->joint_count;
    e.period_ns = config->period_ns;
    for (int j = 0; j < config->joint_count; j++) e.accel_limit[j] = config->joint[j].accel_limit;
    e.robot_model = config->robot_model;
    return e;
}
