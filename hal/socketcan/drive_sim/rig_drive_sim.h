#ifndef RIG_DRIVE_SIM_H
#define RIG_DRIVE_SIM_H

/* rig-drive-sim's run (rig_drive_sim.c) and what its command line sets
 * (rig_drive_sim_main.cpp reads it with CLI11). */

#include <stdbool.h>
#include <stdint.h>

#include "rig_can_drive.h"

#define RIG_DRIVE_SIM_MAX_DRIVES 8

typedef struct rig_drive_sim_options {
    const char *ifname;
    int count;
    uint8_t node[RIG_DRIVE_SIM_MAX_DRIVES];
    double initial[RIG_DRIVE_SIM_MAX_DRIVES];
    double counts_per_rad;
    double kp, kv;
    double following_error_window;
    double following_error_time;
    double quick_stop_decel;
    int fault_node; /* 0: injections apply to every drive */
    rig_can_drive_faults faults;
    bool boot_in_fault;
    rig_can_drive_pdo rpdo, tpdo; /* power-on mapping; count 0: rig's */
    const char *log_path;
    const char *ready_path;
    uint32_t idle_exit_ms; /* 0: run until SIGINT/SIGTERM */
} rig_drive_sim_options;

/* --mapping rpdo1=E,E[@T] or tpdo1=E,E[@T] into o->rpdo or o->tpdo: 0, or -1 if malformed. */
int rig_drive_sim_parse_mapping(const char *v, rig_drive_sim_options *o);

/* Runs the drives on o->ifname until SIGINT/SIGTERM (or o->idle_exit_ms without a frame).
 * Returns the exit status: 0, 1 the interface or log cannot be opened, 2 an unusable
 * configuration. */
int rig_drive_sim_run(const rig_drive_sim_options *o);

#endif
