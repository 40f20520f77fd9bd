#ifndef RIG_SIM_HAL_H
#define RIG_SIM_HAL_H

/* The simulated HAL: one rig_plant per joint behind the rig_hal interface, for tests, the
 * demo and host-side simulation. It implements both output modes:
 *   position mode: the command is the setpoint u; the simulated drive closes both loops;
 *   velocity mode: the command is a voltage; it is quantised by the DAC, scaled to a velocity
 *                  command w and fed to the velocity loop alone.
 * Feedback is the plant's position, quantised by the encoder. Time advances one period
 * between a write_command and the next read_feedback. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_hal.h"
#include "rig_plant.h"

typedef struct rig_sim_joint_config {
    double kp;                /* 1/s, the plant's own gains (may differ from the model's) */
    double kv;                /* 1/s */
    double initial_position;  /* rad */
    double velocity_per_volt; /* rad/s per V: the amplifier's scaling of w */
    double dac_range_volts;   /* the DAC spans +/- this (its output saturates there) */
    uint32_t dac_bits;        /* 0: ideal DAC */
    uint32_t encoder_counts_per_rev; /* 0: ideal encoder */
    /* Position mode only: the drive limits its internal velocity command to +/- this
     * (rad/s, 0: no limit). With a limit the period is split into substeps, each exact. */
    double drive_velocity_limit;
    /* The motor's torque limit as an acceleration bound, rad/s^2 (0: none). Beyond it the
     * servo is no longer the linear plant of eq. (4): the joint lags and overshoots, which is
     * what a plan that ignores the acceleration limit runs into. Substepped like the above. */
    double accel_saturation;
} rig_sim_joint_config;

typedef struct rig_sim_config {
    uint16_t joint_count;
    double period_s;
    rig_output_mode mode;
    rig_sim_joint_config joint[RIG_MAX_JOINTS];
} rig_sim_config;

typedef struct rig_sim {
    rig_sim_config config;
    rig_plant plant[RIG_MAX_JOINTS];
    rig_plant substep_plant[RIG_MAX_JOINTS]; /* the same joint over period/substeps */
    bool command_pending;
    rig_hal_command command;
    /* Test hooks: a silent joint reports no fresh feedback; a frozen one reports its last
     * reading again, as fresh, whatever the joint does; a faulted one reports a drive fault
     * with this code. */
    uint32_t silent_mask;
    uint32_t frozen_mask;
    double reported[RIG_MAX_JOINTS];
    uint32_t drive_fault_mask;
    uint32_t drive_fault_code;
    uint64_t steps;
} rig_sim;

/* Number of substeps per period used when a drive velocity limit is set. */
#define RIG_SIM_SUBSTEPS 16

/* Returns 0, or -1 with the offending joint in *bad_joint (may be NULL) if a joint's
 * configuration is not usable. */
int rig_sim_init(rig_sim *sim, const rig_sim_config *config, int *bad_joint);

/* The HAL view of a sim. */
rig_hal rig_sim_hal(rig_sim *sim);

/* The true (unquantised) joint position and speed, for measuring what the plant did. */
double rig_sim_position(const rig_sim *sim, int joint);
double rig_sim_velocity(const rig_sim *sim, int joint);

/* The voltage the DAC really produced for a requested one (quantised and clamped). */
double rig_sim_dac_output(const rig_sim_joint_config *joint, double volts);

#endif
