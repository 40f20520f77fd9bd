/* The Linux fatal path of the CAN HAL (docs/can-bus.md, "The fatal path"): the frames that
 * make every started drive quick-stop at once, written from a signal handler. Not in
 * rig_can_hal.c, which also builds for the Cortex-M on the STM32 transport; that image has its
 * own way of sending them (stm32f4_can_socketcan_stop_now), from the same two functions of the
 * master. poll() is POSIX and Linux, not C11. */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE
#endif

#include "rig_can_hal.h"

#include <errno.h>
#include <poll.h>
#include <stddef.h>

int rig_can_hal_stop_now(const rig_can_hal *hal)
{
    if (hal->can.fd < 0) {
        return -ENETDOWN; /* never opened, or closed: nothing to send on */
    }
    int saved = errno;
    int rc = 0;
    uint32_t waits = 0;
    rig_can_frame f;
    unsigned stops = 0;
    /* Every started axis' RPDO, then (a == RIG_MAX_JOINTS) the SYNC, last: the RPDOs are
     * synchronous, a drive takes them at the SYNC. A raw socket keeps its frames in order.
     * No started axis, no SYNC either: it would only make the drives act on what they hold. */
    for (int a = 0; a <= (int)RIG_MAX_JOINTS && rc == 0; a++) {
        if (a == (int)RIG_MAX_JOINTS) {
            if (stops == 0) break;
            rig_can_master_next_sync(&hal->master, &f);
        } else if (!rig_can_master_stop_rpdo(&hal->master, a, &f)) {
            continue;
        } else {
            stops++;
        }
        /* A full transmit queue (this cycle's frames still in it, a short txqueuelen):
         * 1 ms waits, RIG_CAN_HAL_STOP_WAIT_MS in all. poll() without descriptors is the
         * async-signal-safe sleep (nanosleep is not on POSIX's list). */
        while (((rc = rig_socketcan_write(&hal->can, &f)) == -ENOBUFS || rc == -EAGAIN) &&
               waits < RIG_CAN_HAL_STOP_WAIT_MS) {
            waits++;
            (void)poll(NULL, 0, 1);
        }
    }
    errno = saved;
    return rc;
}
