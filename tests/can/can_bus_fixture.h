#ifndef CAN_BUS_FIXTURE_H
#define CAN_BUS_FIXTURE_H

/* An in-memory CAN bus for the tests: one rig_can_master and N rig_can_drive exchange frames
 * in the order a bus would carry them, on a virtual clock of one period per cycle. No socket,
 * no clock: every run is the same. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_can_drive.h"
#include "rig_can_master.h"
#include "rig_hal.h"

#define BUS_AXES_MAX 4
#define BUS_LOG_MAX 64

typedef struct can_bus {
    rig_can_master master;
    rig_can_drive drive[BUS_AXES_MAX];
    int axes;
    uint64_t now_us;
    uint32_t period_us;
    /* Frames the master sent in the last cycle. */
    rig_can_outbox master_out;
    /* Test hooks: drop every frame of a drive to the master; drop only its EMCYs. */
    bool cut[BUS_AXES_MAX];
    bool drop_emcy[BUS_AXES_MAX];
    uint32_t drive_frames_to_master;
    /* Each axis' actual position (counts) as the master knew it when it built the last
     * cycle's frames. */
    int32_t actual_at_write[BUS_AXES_MAX];
    /* And the target it had sent before them. */
    int32_t target_before_write[BUS_AXES_MAX];
} can_bus;

#define BUS_COUNTS_PER_RAD 10000.0
#define BUS_ACCEL_LIMIT 11.8 /* rad/s^2: each joint's limit, and so its 0x6085 */

/* Three axes (nodes 1..axes), 1 ms, BUS_COUNTS_PER_RAD, BUS_ACCEL_LIMIT, kp 23, kv 150, start
 * at 0.1 j rad. */
void bus_init(can_bus *bus, int axes, const rig_can_drive_faults *faults);
/* Like bus_init with one drive's own faults (others none). */
void bus_init_one_faulty(can_bus *bus, int axes, int faulty, const rig_can_drive_faults *faults);
/* Like bus_init_one_faulty, with the master's SYNC counter, cycle echo and late limit. */
void bus_init_timed(can_bus *bus, int axes, int faulty, const rig_can_drive_faults *faults,
                    uint8_t sync_counter, uint32_t cycle_echo, uint16_t late_limit);
/* Like bus_init without faults, each axis with scale[a]'s counts_per_rad and quick_stop_decel
 * (the drive's scale too; its node id is a + 1 still). */
void bus_init_scaled(can_bus *bus, int axes, const rig_can_axis_config *scale);
/* Powers the drives on and runs cycles until the master is ready (asserts it happens within
 * max_cycles); returns the cycles it took. */
uint32_t bus_bring_up(can_bus *bus, uint32_t max_cycles);
/* One cycle: begin_cycle, feedback, the command (NULL: none), end_cycle, delivery. */
int bus_cycle(can_bus *bus, const double *command, rig_hal_feedback *feedback);
/* The two halves of a cycle, as the HAL adapter splits them. */
int bus_read(can_bus *bus, rig_hal_feedback *feedback);
void bus_write(can_bus *bus, const double *command);
/* The bus behind the rig_hal interface, as rig_can_hal does it on a socket. */
rig_hal bus_hal(can_bus *bus);
/* Feeds a frame to the master now. */
void bus_to_master(can_bus *bus, const rig_can_frame *frame);
/* The last RPDO the master sent to axis a in the last cycle; false if none. */
bool bus_last_rpdo(const can_bus *bus, int a, uint16_t *controlword, int32_t *target);

#endif
