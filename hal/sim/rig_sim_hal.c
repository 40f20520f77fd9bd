#include "rig_sim_hal.h"

#include <math.h>
#include <string.h>

#define TWO_PI 6.283185307179586

static double quantise(double value, double step)
{
    return step > 0.0 ? round(value / step) * step : value;
}

double rig_sim_dac_output(const rig_sim_joint_config *joint, double volts)
{
    double range = joint->dac_range_volts;
    /* 2^dac_bits levels by a shift (rig_sim_init allows 24 bits at most): exact, and no
     * ldexp in a generator's tick */
    bool quantised = joint->dac_bits > 0 && joint->dac_bits < 32;
    double step = quantised ? 2.0 * range / (double)((uint32_t)1 << joint->dac_bits) : 0.0;
    double out = quantise(volts, step);
    if (out > range) out = range;
    if (out < -range) out = -range;
    return out;
}

static double encoder_reading(const rig_sim_joint_config *joint, double position)
{
    double step = joint->encoder_counts_per_rev > 0
                      ? TWO_PI / (double)joint->encoder_counts_per_rev
                      : 0.0;
    return quantise(position, step);
}

static int joint_usable(const rig_sim_config *config, int j)
{
    const rig_sim_joint_config *c = &config->joint[j];
    if (!isfinite(c->initial_position)) return 0;
    if (!(c->drive_velocity_limit >= 0.0) || !isfinite(c->drive_velocity_limit)) return 0;
    if (!(c->accel_saturation >= 0.0) || !isfinite(c->accel_saturation)) return 0;
    if (config->mode == RIG_OUTPUT_VELOCITY) {
        if (!(c->velocity_per_volt > 0.0) || !isfinite(c->velocity_per_volt)) return 0;
        if (!(c->dac_range_volts > 0.0) || !isfinite(c->dac_range_volts)) return 0;
        if (c->dac_bits > 24) return 0;
    }
    return 1;
}

int rig_sim_init(rig_sim *sim, const rig_sim_config *config, int *bad_joint)
{
    int ignored;
    int *bad = bad_joint ? bad_joint : &ignored;
    *bad = -1;
    if (config->joint_count < 1 || config->joint_count > RIG_MAX_JOINTS) {
        return -1;
    }
    memset(sim, 0, sizeof *sim);
    sim->config = *config;
    for (int j = 0; j < config->joint_count; j++) {
        const rig_sim_joint_config *c = &config->joint[j];
        if (!joint_usable(config, j) ||
            rig_plant_init(&sim->plant[j], c->kp, c->kv, config->period_s,
                           c->initial_position) != 0 ||
            rig_plant_init(&sim->substep_plant[j], c->kp, c->kv,
                           config->period_s / RIG_SIM_SUBSTEPS, c->initial_position) != 0) {
            *bad = j;
            return -1;
        }
    }
    return 0;
}

static double clamp(double x, double limit)
{
    return x > limit ? limit : (x < -limit ? -limit : x);
}

/* One substep of the velocity loop with w held: exact while the loop asks for no more than
 * the torque limit allows, at the saturated acceleration otherwise. */
static void velocity_substep(rig_plant *fine, double w, double accel_saturation, double h)
{
    double demand = fine->kv * (w - fine->velocity);
    if (accel_saturation > 0.0 && fabs(demand) > accel_saturation) {
        double a = clamp(demand, accel_saturation);
        fine->position += fine->velocity * h + 0.5 * a * h * h;
        fine->velocity += a * h;
    } else {
        rig_plant_step_velocity(fine, w);
    }
}

/* The nonlinear cases (a drive that limits its velocity command, a torque limit): the period
 * is split into substeps over which the drive's w is held (a drive's own loop runs faster than
 * the setpoint rate); in velocity mode w is the runtime's command, held all period. */
static void step_nonlinear(rig_sim *sim, int j, double setpoint, double w_commanded)
{
    const rig_sim_joint_config *c = &sim->config.joint[j];
    rig_plant *fine = &sim->substep_plant[j];
    double h = sim->config.period_s / RIG_SIM_SUBSTEPS;
    fine->position = sim->plant[j].position;
    fine->velocity = sim->plant[j].velocity;
    for (int s = 0; s < RIG_SIM_SUBSTEPS; s++) {
        double w = w_commanded;
        if (sim->config.mode == RIG_OUTPUT_POSITION) {
            w = fine->kp * (setpoint - fine->position);
            if (c->drive_velocity_limit > 0.0) w = clamp(w, c->drive_velocity_limit);
        }
        velocity_substep(fine, w, c->accel_saturation, h);
    }
    sim->plant[j].position = fine->position;
    sim->plant[j].velocity = fine->velocity;
}

static void advance_one_period(rig_sim *sim)
{
    const rig_hal_command *cmd = &sim->command;
    for (int j = 0; j < sim->config.joint_count; j++) {
        const rig_sim_joint_config *c = &sim->config.joint[j];
        bool linear = c->drive_velocity_limit == 0.0 && c->accel_saturation == 0.0;
        if (sim->config.mode == RIG_OUTPUT_POSITION) {
            if (linear) {
                rig_plant_step_position(&sim->plant[j], rig_pos_to_rad(cmd->position[j]));
            } else {
                step_nonlinear(sim, j, rig_pos_to_rad(cmd->position[j]), 0.0);
            }
        } else {
            double volts = rig_sim_dac_output(c, (double)cmd->volts[j]);
            double w = volts * c->velocity_per_volt;
            if (linear) {
                rig_plant_step_velocity(&sim->plant[j], w);
            } else {
                step_nonlinear(sim, j, 0.0, w);
            }
        }
    }
    sim->steps++;
}

static int sim_read_feedback(void *context, rig_hal_feedback *feedback)
{
    rig_sim *sim = context;
    if (sim->command_pending) {
        advance_one_period(sim);
        sim->command_pending = false;
    }
    memset(feedback, 0, sizeof *feedback);
    for (int j = 0; j < sim->config.joint_count; j++) {
        uint32_t bit = 1u << j;
        if (sim->silent_mask & bit) {
            continue;
        }
        if (!(sim->frozen_mask & bit)) {
            sim->reported[j] = encoder_reading(&sim->config.joint[j], sim->plant[j].position);
        }
        /* The plant is the physics, in double; the runtime takes fixed point. */
        feedback->position[j] = rig_pos_from_rad(sim->reported[j]);
        if (isfinite(sim->reported[j])) {
            feedback->fresh_mask |= bit; /* a position that is not a number is no position */
        }
        if (sim->drive_fault_mask & bit) {
            feedback->drive_fault_mask |= bit;
            feedback->drive_fault_code[j] = sim->drive_fault_code;
        }
    }
    return feedback->drive_fault_mask ? RIG_HAL_ERR_DRIVE : RIG_HAL_OK;
}

static int sim_write_command(void *context, const rig_hal_command *command)
{
    rig_sim *sim = context;
    if (command->mode != sim->config.mode) {
        return RIG_HAL_ERR_ARGUMENT;
    }
    sim->command = *command;
    sim->command_pending = true;
    return RIG_HAL_OK;
}

static const rig_hal_ops sim_ops = {
    .read_feedback = sim_read_feedback,
    .write_command = sim_write_command,
};

rig_hal rig_sim_hal(rig_sim *sim)
{
    rig_hal hal = {.ops = &sim_ops, .context = sim};
    return hal;
}

double rig_sim_position(const rig_sim *sim, int joint)
{
    return sim->plant[joint].position;
}

double rig_sim_velocity(const rig_sim *sim, int joint)
{
    return sim->plant[joint].velocity;
}
