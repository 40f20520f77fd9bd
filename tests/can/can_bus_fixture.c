#include "can_bus_fixture.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "rig_canopen.h"

static void init_drives(can_bus *bus, int axes, int faulty, const rig_can_drive_faults *faults,
                        const rig_can_master_config *timing, const rig_can_axis_config *scale)
{
    memset(bus, 0, sizeof *bus);
    bus->axes = axes;
    bus->period_us = 1000;
    rig_can_master_config mc;
    memset(&mc, 0, sizeof mc);
    rig_can_master_config_defaults(&mc);
    if (timing != NULL) {
        mc.sync_counter = timing->sync_counter;
        mc.cycle_echo = timing->cycle_echo;
        mc.late_limit = timing->late_limit;
    }
    mc.axis_count = (uint16_t)axes;
    mc.period_us = bus->period_us;
    for (int a = 0; a < axes; a++) {
        mc.axis[a] = scale != NULL ? scale[a]
                                   : (rig_can_axis_config){.counts_per_rad = BUS_COUNTS_PER_RAD};
        mc.axis[a].node_id = (uint8_t)(a + 1);
        if (scale == NULL) {
            mc.axis[a].quick_stop_decel =
                rig_can_quick_stop_decel(BUS_ACCEL_LIMIT, BUS_COUNTS_PER_RAD);
        }
        rig_can_drive_config dc = {.node_id = (uint8_t)(a + 1),
                                   .counts_per_rad = mc.axis[a].counts_per_rad,
                                   .kp = 23.0, .kv = 150.0, .initial_position = 0.1 * a};
        const rig_can_drive_faults *f = (faulty < 0 || faulty == a) ? faults : NULL;
        assert_int_equal(rig_can_drive_init(&bus->drive[a], &dc, f), 0);
    }
    assert_int_equal(rig_can_master_init(&bus->master, &mc), 0);
}

void bus_init(can_bus *bus, int axes, const rig_can_drive_faults *faults)
{
    init_drives(bus, axes, -1, faults, NULL, NULL);
}

void bus_init_one_faulty(can_bus *bus, int axes, int faulty, const rig_can_drive_faults *faults)
{
    init_drives(bus, axes, faulty, faults, NULL, NULL);
}

void bus_init_timed(can_bus *bus, int axes, int faulty, const rig_can_drive_faults *faults,
                    uint8_t sync_counter, uint32_t cycle_echo, uint16_t late_limit)
{
    rig_can_master_config timing = {.sync_counter = sync_counter, .cycle_echo = cycle_echo,
                                    .late_limit = late_limit};
    init_drives(bus, axes, faulty, faults, &timing, NULL);
}

void bus_init_scaled(can_bus *bus, int axes, const rig_can_axis_config *scale)
{
    init_drives(bus, axes, -1, NULL, NULL, scale);
}

static void drive_output_to_master(can_bus *bus, int a, const rig_can_outbox *out)
{
    for (uint32_t i = 0; i < out->count; i++) {
        const rig_can_frame *f = &out->frame[i];
        if (bus->cut[a]) {
            continue;
        }
        if (bus->drop_emcy[a] && f->id == RIG_CO_COB_EMCY + (uint32_t)(a + 1)) {
            continue;
        }
        bus->drive_frames_to_master++;
        rig_can_master_receive(&bus->master, f, bus->now_us);
    }
}

static void power_on(can_bus *bus)
{
    for (int a = 0; a < bus->axes; a++) {
        rig_can_outbox out = {0};
        rig_can_drive_power_on(&bus->drive[a], bus->now_us, &out);
        drive_output_to_master(bus, a, &out);
    }
}

void bus_to_master(can_bus *bus, const rig_can_frame *frame)
{
    rig_can_master_receive(&bus->master, frame, bus->now_us);
}

int bus_read(can_bus *bus, rig_hal_feedback *feedback)
{
    bus->now_us += bus->period_us;
    rig_can_master_begin_cycle(&bus->master, bus->now_us);
    return rig_can_master_feedback(&bus->master, feedback);
}

void bus_write(can_bus *bus, const double *command)
{
    if (command) {
        rig_pos position[RIG_MAX_JOINTS];
        for (int a = 0; a < bus->axes; a++) {
            position[a] = rig_pos_from_rad(command[a]);
        }
        rig_can_master_set_command(&bus->master, position);
    }
    for (int a = 0; a < bus->axes; a++) {
        bus->actual_at_write[a] = bus->master.axis[a].actual;
        bus->target_before_write[a] = bus->master.axis[a].target;
    }
    bus->master_out.count = 0;
    rig_can_master_end_cycle(&bus->master, &bus->master_out);
    /* Every drive sees every master frame in order (a bus is a broadcast medium); a drive's
     * answers go out right after the frame that caused them. */
    for (uint32_t i = 0; i < bus->master_out.count; i++) {
        for (int a = 0; a < bus->axes; a++) {
            rig_can_outbox out = {0};
            rig_can_drive_receive(&bus->drive[a], &bus->master_out.frame[i], bus->now_us, &out);
            drive_output_to_master(bus, a, &out);
        }
    }
    for (int a = 0; a < bus->axes; a++) {
        rig_can_outbox out = {0};
        rig_can_drive_poll(&bus->drive[a], bus->now_us, &out);
        drive_output_to_master(bus, a, &out);
    }
}

int bus_cycle(can_bus *bus, const double *command, rig_hal_feedback *feedback)
{
    rig_hal_feedback fb_local;
    int rc = bus_read(bus, feedback ? feedback : &fb_local);
    bus_write(bus, command);
    return rc;
}

static int hal_read(void *context, rig_hal_feedback *feedback)
{
    int rc = bus_read(context, feedback);
    return rc == RIG_HAL_ERR_IO ? rc : RIG_HAL_OK;
}

static int hal_write(void *context, const rig_hal_command *command)
{
    if (command->mode != RIG_OUTPUT_POSITION) {
        return RIG_HAL_ERR_ARGUMENT;
    }
    if (command->halt) {
        rig_can_master_halt(&((can_bus *)context)->master); /* as rig_can_hal does */
    }
    double position[RIG_MAX_JOINTS];
    for (int j = 0; j < RIG_MAX_JOINTS; j++) position[j] = rig_pos_to_rad(command->position[j]);
    bus_write(context, position); /* radians, as rig_can_hal converts them */
    return RIG_HAL_OK;
}

static const rig_hal_ops bus_ops = {.read_feedback = hal_read, .write_command = hal_write};

rig_hal bus_hal(can_bus *bus)
{
    rig_hal h = {.ops = &bus_ops, .context = bus};
    return h;
}

uint32_t bus_bring_up(can_bus *bus, uint32_t max_cycles)
{
    power_on(bus);
    for (uint32_t c = 1; c <= max_cycles; c++) {
        bus_cycle(bus, NULL, NULL);
        if (rig_can_master_ready(&bus->master)) {
            return c;
        }
    }
    fail_msg("not ready after %u cycles (fault %s)", max_cycles,
             rig_can_fault_name(bus->master.fault));
    return 0;
}

bool bus_last_rpdo(const can_bus *bus, int a, uint16_t *controlword, int32_t *target)
{
    bool found = false;
    for (uint32_t i = 0; i < bus->master_out.count; i++) {
        uint8_t node;
        uint16_t cw;
        int32_t t;
        if (rig_co_decode_rpdo(&bus->master_out.frame[i], &node, &cw, &t) == RIG_CO_OK &&
            node == a + 1) {
            *controlword = cw;
            *target = t;
            found = true;
        }
    }
    return found;
}
