/* Plain C11: the clock and the wait are the frame transport's (rig_socketcan.h), so this
 * adapter builds for the Cortex-M too, on another transport (stm32f4_can_socketcan.c). */
#include "rig_can_hal.h"

#include <errno.h>
#include <string.h>

#include "rig_canopen.h"

unsigned rig_can_hal_master_filters(const rig_can_master_config *config,
                                    rig_socketcan_filter *filters, unsigned capacity)
{
    static const uint32_t cobs[] = {RIG_CO_COB_SDO_TX, RIG_CO_COB_HEARTBEAT, RIG_CO_COB_EMCY};
    unsigned n = 0;
    /* Every TPDO1 identifier, not only the axes': a node the master did not map sending
     * there is a collision it must see (rig_can_master.h). */
    if (n < capacity) {
        filters[n].id = RIG_CO_COB_TPDO1;
        filters[n].mask = 0x780u;
        n++;
    }
    for (uint16_t a = 0; a < config->axis_count; a++) {
        for (unsigned c = 0; c < sizeof cobs / sizeof cobs[0] && n < capacity; c++) {
            filters[n].id = cobs[c] + config->axis[a].node_id;
            filters[n].mask = 0x7FFu;
            n++;
        }
    }
    return n;
}

int rig_can_hal_open(rig_can_hal *hal, const rig_can_hal_config *config)
{
    memset(hal, 0, sizeof *hal);
    hal->config = *config;
    hal->config.ifname[RIG_SOCKETCAN_IFNAME_SIZE - 1] = '\0';
    if (rig_can_master_init(&hal->master, &config->master) != RIG_CAN_OK) {
        return RIG_HAL_ERR_ARGUMENT;
    }
    rig_socketcan_filter filters[RIG_SOCKETCAN_MAX_FILTERS];
    unsigned n = rig_can_hal_master_filters(&config->master, filters, RIG_SOCKETCAN_MAX_FILTERS);
    int rc = rig_socketcan_open(&hal->can, hal->config.ifname, filters, n, true);
    if (rc != 0) {
        hal->last_io_error = rc;
        return RIG_HAL_ERR_IO;
    }
    return RIG_HAL_OK;
}

void rig_can_hal_close(rig_can_hal *hal)
{
    rig_socketcan_close(&hal->can);
}

/* Takes in every frame that is there; in lockstep, waits for the answers first. */
static int take_in(rig_can_hal *hal)
{
    rig_can_frame f;
    uint64_t now = rig_socketcan_now_us();
    uint64_t deadline = now + (uint64_t)hal->config.lockstep_timeout_ms * 1000u;
    bool timed_out = false;
    for (;;) {
        uint64_t wait = 0;
        if (hal->config.lockstep && !timed_out && rig_can_master_waiting(&hal->master)) {
            now = rig_socketcan_now_us();
            if (now >= deadline) {
                timed_out = true;
                hal->stats.lockstep_timeouts++;
            } else {
                wait = deadline - now;
            }
        }
        int rc = rig_socketcan_receive(&hal->can, &f, wait);
        if (rc < 0) {
            hal->last_io_error = rc;
            hal->stats.io_errors++;
            return RIG_HAL_ERR_IO;
        }
        if (rc == 0) {
            if (wait == 0) {
                return RIG_HAL_OK;
            }
            continue; /* the wait ran out or was cut short: the deadline decides */
        }
        rig_can_master_receive(&hal->master, &f, rig_socketcan_now_us());
    }
}

static int read_feedback(void *context, rig_hal_feedback *feedback)
{
    rig_can_hal *hal = context;
    int rc = take_in(hal);
    rig_can_master_begin_cycle(&hal->master, rig_socketcan_now_us());
    int frc = rig_can_master_feedback(&hal->master, feedback);
    if (rc != RIG_HAL_OK) {
        return rc;
    }
    /* A drive fault is reported through drive_fault_mask; only the bus itself is an error,
     * or a drive fault of no axis (a collision with a node the master did not map). */
    if (frc == RIG_HAL_ERR_DRIVE && feedback->drive_fault_mask == 0) {
        return RIG_HAL_ERR_DRIVE;
    }
    return frc == RIG_HAL_ERR_IO ? RIG_HAL_ERR_IO : RIG_HAL_OK;
}

static bool is_cyclic(const rig_can_frame *f)
{
    return f->id == RIG_CO_COB_SYNC || (f->id > RIG_CO_COB_RPDO1 && f->id <= RIG_CO_COB_RPDO1 + 127u);
}

static int send_one(rig_can_hal *hal, const rig_can_frame *f)
{
    int rc = rig_socketcan_send(&hal->can, f);
    if (rc == 0 && hal->on_send) {
        hal->on_send(hal->on_send_user, f);
    }
    return rc;
}

static void keep_for_retry(rig_can_hal *hal, const rig_can_frame *f)
{
    if (hal->retry_count < RIG_CAN_HAL_RETRY_CAPACITY) {
        hal->retry[hal->retry_count++] = *f;
    } else {
        hal->stats.tx_dropped++;
    }
}

/* Sends the retries and then the outbox in order. On a full queue it stops: cyclic frames are
 * dropped (the next tick has fresh ones), requests are kept. */
static int transmit(rig_can_hal *hal)
{
    rig_can_frame pending[RIG_CAN_HAL_RETRY_CAPACITY];
    uint32_t npending = hal->retry_count;
    memcpy(pending, hal->retry, npending * sizeof pending[0]);
    hal->retry_count = 0;
    bool busy = false;
    for (uint32_t i = 0; i < npending + hal->outbox.count; i++) {
        const rig_can_frame *f = i < npending ? &pending[i] : &hal->outbox.frame[i - npending];
        if (!busy) {
            int rc = send_one(hal, f);
            if (rc == 0) {
                continue;
            }
            if (rc != -ENOBUFS && rc != -EAGAIN) {
                hal->last_io_error = rc;
                hal->stats.io_errors++;
                return RIG_HAL_ERR_IO;
            }
            busy = true;
            hal->stats.tx_busy_ticks++;
        }
        if (is_cyclic(f)) {
            hal->stats.tx_dropped++;
        } else {
            keep_for_retry(hal, f);
        }
    }
    return RIG_HAL_OK;
}

static int write_command(void *context, const rig_hal_command *command)
{
    rig_can_hal *hal = context;
    if (command != NULL && command->mode != RIG_OUTPUT_POSITION) {
        return RIG_HAL_ERR_ARGUMENT; /* CiA 402 CSP takes positions only */
    }
    /* The master scales the fixed-point positions to each drive's counts in integers, so this
     * tick has no software double on a Cortex-M4F (rig_can_pos_to_counts). */
    rig_can_master_set_command(&hal->master, command ? command->position : NULL);
    if (command != NULL && command->halt) {
        rig_can_master_halt(&hal->master);
    }
    hal->outbox.count = 0;
    rig_can_master_end_cycle(&hal->master, &hal->outbox);
    hal->stats.outbox_overflow += hal->outbox.overflow;
    hal->outbox.overflow = 0;
    hal->stats.ticks++;
    int rc = transmit(hal);
    rig_can_master_sync_sent(&hal->master, rig_socketcan_now_us());
    return rc;
}

static const rig_hal_ops ops = {
    .read_feedback = read_feedback,
    .write_command = write_command,
};

rig_hal rig_can_hal_as_hal(rig_can_hal *hal)
{
    rig_hal h = {.ops = &ops, .context = hal};
    return h;
}

int rig_can_hal_bring_up(rig_can_hal *hal, uint32_t max_ticks, uint32_t period_us)
{
    uint64_t next = rig_socketcan_now_us();
    for (uint32_t t = 0; t < max_ticks; t++) {
        if (hal->should_stop != NULL && hal->should_stop(hal->should_stop_user)) {
            return RIG_CAN_HAL_STOPPED;
        }
        rig_hal_feedback fb;
        if (read_feedback(hal, &fb) != RIG_HAL_OK) {
            return RIG_HAL_ERR_IO;
        }
        if (hal->master.fault != RIG_CAN_FAULT_NONE) {
            return RIG_HAL_ERR_DRIVE;
        }
        bool ready = rig_can_master_ready(&hal->master);
        /* The tick is completed even when ready, so that the SYNC the runtime's first
         * read_feedback waits on is out. */
        if (write_command(hal, NULL) != RIG_HAL_OK) {
            return RIG_HAL_ERR_IO;
        }
        if (ready) {
            return RIG_HAL_OK;
        }
        if (period_us > 0) {
            next += period_us;
            rig_socketcan_sleep_until_us(next);
        }
    }
    return RIG_HAL_ERR_DRIVE;
}

int rig_can_hal_shut_down(rig_can_hal *hal, uint32_t period_us)
{
    rig_can_master_shut_down(&hal->master);
    uint64_t next = rig_socketcan_now_us();
    for (;;) {
        /* Not read_feedback: a bus-off the controller has recovered from is still the
         * master's fault, but the drives can be reached again. */
        if (take_in(hal) != RIG_HAL_OK || hal->master.bus_off) {
            return RIG_HAL_ERR_IO;
        }
        rig_can_master_begin_cycle(&hal->master, rig_socketcan_now_us());
        if (write_command(hal, NULL) != RIG_HAL_OK) {
            return RIG_HAL_ERR_IO;
        }
        if (rig_can_master_shut_down_done(&hal->master)) {
            return RIG_HAL_OK;
        }
        if (period_us > 0) {
            next += period_us;
            rig_socketcan_sleep_until_us(next);
        }
    }
}

int rig_can_hal_reset(rig_can_hal *hal)
{
    return rig_can_master_reset(&hal->master) == RIG_CAN_OK ? RIG_HAL_OK : RIG_HAL_ERR_IO;
}
