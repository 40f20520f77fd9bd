#ifndef RIG_CAN_HAL_H
#define RIG_CAN_HAL_H

/* The SocketCAN back-end behind the rig_hal interface (Linux): the CANopen master
 * (rig_can_master) on a CAN_RAW socket (rig_socketcan).
 *
 *   read_feedback:  takes in what arrived since the last tick (real time: what is there, at
 *                   once; lockstep: waiting until every axis has answered the last SYNC, or
 *                   lockstep_timeout_ms), closes the cycle and reports the positions. A drive
 *                   fault is a drive_fault_mask bit with code (rig_can_fault_reason << 16) |
 *                   (detail & 0xFFFF) and RIG_HAL_OK; bus-off or a socket error is
 *                   RIG_HAL_ERR_IO. A silent axis clears its fresh bit.
 *   write_command:  one RPDO per axis, then SYNC. When the transmit queue is full (ENOBUFS)
 *                   the rest of this tick's cyclic frames are dropped, NMT/SDO requests are
 *                   kept for the next tick, the event is counted, and it returns RIG_HAL_OK:
 *                   the next tick sends fresh targets.
 *
 * Pacing: in real time the port calls the tick every period and a missing answer is a late
 * answer. Lockstep (a test mode for slow or emulated machines, where timing means nothing):
 * every tick waits for all answers; the port may call ticks back to back. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_can_master.h"
#include "rig_hal.h"
#include "rig_socketcan.h"

#define RIG_CAN_HAL_RETRY_CAPACITY 16u

typedef struct rig_can_hal_config {
    rig_can_master_config master;
    char ifname[RIG_SOCKETCAN_IFNAME_SIZE];
    bool lockstep;
    uint32_t lockstep_timeout_ms;
} rig_can_hal_config;

typedef struct rig_can_hal_stats {
    uint32_t ticks;
    uint32_t tx_busy_ticks;       /* ticks on which the transmit queue was full */
    uint32_t tx_dropped;          /* cyclic frames not sent because of it */
    uint32_t lockstep_timeouts;   /* lockstep waits that ran out */
    uint32_t io_errors;
    uint32_t outbox_overflow;
} rig_can_hal_stats;

typedef struct rig_can_hal {
    rig_can_hal_config config;
    rig_can_master master;
    rig_socketcan can;
    rig_can_outbox outbox;
    rig_can_frame retry[RIG_CAN_HAL_RETRY_CAPACITY];
    uint32_t retry_count;
    int last_io_error; /* negative errno, 0 if none */
    rig_can_hal_stats stats;
    /* Test hook: if set, called with every frame sent (after it was accepted). */
    void (*on_send)(void *user, const rig_can_frame *frame);
    void *on_send_user;
    /* If set, asked every tick of rig_can_hal_bring_up: true stops it (a signal, so that
     * Ctrl-C during the enable walk ends in rig_can_hal_shut_down, not mid-walk). */
    bool (*should_stop)(void *user);
    void *should_stop_user;
} rig_can_hal;

/* rig_can_hal_bring_up stopped because should_stop said so. */
#define RIG_CAN_HAL_STOPPED 1

/* Opens the interface with filters for the configured nodes. Returns 0, RIG_HAL_ERR_ARGUMENT
 * for an unusable configuration, or RIG_HAL_ERR_IO (see last_io_error). */
int rig_can_hal_open(rig_can_hal *hal, const rig_can_hal_config *config);
void rig_can_hal_close(rig_can_hal *hal);

rig_hal rig_can_hal_as_hal(rig_can_hal *hal);

/* Runs ticks of its own (holding every axis) until all axes are operational, a fault, or
 * max_ticks. period_us paces them in real time (0: back to back, for lockstep). Returns 0 when
 * ready, RIG_HAL_ERR_DRIVE with the master's fault set (or max_ticks), RIG_HAL_ERR_IO, or
 * RIG_CAN_HAL_STOPPED. */
int rig_can_hal_bring_up(rig_can_hal *hal, uint32_t max_ticks, uint32_t period_us);

/* The orderly end (rig_can_master_shut_down): runs ticks of its own, paced like bring-up,
 * until every axis has been disabled and sent NMT pre-operational; the master's own limit
 * (enable_timeout_ms, by the clock and in cycles sent) bounds it, however fast lockstep
 * ticks run. Call it on every way out once the interface is open: after the runtime's last
 * tick (DONE, STOPPED, FAULT), after a failed or stopped bring-up. Returns 0 (see
 * master.stats.shut_down_timeouts for drives given up on), or RIG_HAL_ERR_IO (bus-off or
 * the socket: nothing can be sent). */
int rig_can_hal_shut_down(rig_can_hal *hal, uint32_t period_us);

/* The fatal path on Linux (rig_can_hal_stop.c; docs/can-bus.md, "The fatal path"), for a
 * crash handler of a program whose cycle was cut short anywhere (rig-play's SIGSEGV, SIGBUS,
 * SIGFPE, SIGILL, SIGABRT): writes every started axis' quick stop with the target it was sent
 * last (rig_can_master_stop_rpdo), then the SYNC that makes them take effect
 * (rig_can_master_next_sync), straight to the socket. Async-signal-safe: it reads the HAL
 * (the master's fields it reads are each one aligned store of at most 32 bits), allocates
 * nothing, takes no lock, and calls only write() (rig_socketcan_write) and, while the
 * transmit queue is full, poll() with no descriptor for 1 ms, RIG_CAN_HAL_STOP_WAIT_MS times
 * at most in all. errno is left as it was. Returns 0, -ENETDOWN if the HAL is not open (after
 * a failed rig_can_hal_open or rig_can_hal_close; nothing written), or the write's negative
 * errno (the frames from there on not sent). SIGKILL runs no handler: there, the drives'
 * consumer of the master's heartbeat is what stops them. */
#define RIG_CAN_HAL_STOP_WAIT_MS 10u
int rig_can_hal_stop_now(const rig_can_hal *hal);

/* Clears faults (rig_can_master_reset) after the runtime's own reset. */
int rig_can_hal_reset(rig_can_hal *hal);

/* The socket filters for a master of these nodes: every TPDO1 identifier (0x180..0x1FF), and
 * the SDO response, heartbeat and EMCY of each. Returns the number written (1 + 3 per axis). */
unsigned rig_can_hal_master_filters(const rig_can_master_config *config,
                                    rig_socketcan_filter *filters, unsigned capacity);

#endif
