#ifndef STM32F4_CAN_SOCKETCAN_H
#define STM32F4_CAN_SOCKETCAN_H

/* The bxCAN controllers behind the CANopen master's frame transport, hal/socketcan/
 * rig_socketcan.h: stm32f4_can_socketcan.c defines rig_socketcan_open, _send, _receive and
 * _close on stm32f4_bxcan, so the image links rig_can_hal.c with it in place of the Linux
 * socket layer, as tests/can links fake_socketcan.c. Interface names are bound to controllers
 * first ("can1" -> CAN1's registers and configuration).
 *
 *   open:    the filters (exact identifiers) become list-mode banks on FIFO0, one FIFO so
 *            that frames come out in the order they arrived; a filter with another mask
 *            becomes a mask-mode bank. Errors as stm32f4_bxcan_open, e.g. -ENODEV under QEMU.
 *   send:    0, -ENOBUFS when the mailboxes are full (counted in tx_busy), else as the driver.
 *   receive: as stm32f4_bxcan_receive; with timeout_us > 0 it polls until a frame comes or
 *            rig_socketcan_now_us has passed the deadline (lockstep tests only: in real time
 *            rig_can_hal never waits). error_frames = false drops the error reports.
 *
 *   sleep_until_us: polls rig_socketcan_now_us (bring-up only).
 *
 * rig_socketcan_now_us is the port's: its microsecond clock (the tick count on the device, a
 * virtual clock in the tests). The library rig_stm32f4_can_hal is this file with
 * rig_can_hal.c: the whole CANopen back-end on bxCAN. */

#include "rig_can_master.h"
#include "rig_socketcan.h"
#include "stm32f4_bxcan.h"

#define STM32F4_CAN_SOCKETCAN_PORTS 2u

/* Binds ifname (at most RIG_SOCKETCAN_IFNAME_SIZE - 1 characters) to a controller and the
 * configuration rig_socketcan_open will open it with. 0, -EINVAL, or -ENOSPC when both
 * bindings are taken by other names. Binding a name again replaces it. */
int stm32f4_can_socketcan_bind(const char *ifname, stm32f4_bxcan *dev,
                               const stm32f4_bxcan_config *config);

/* The fatal path's end of the CANopen master on a controller (the image's rig_backend_safe),
 * instead of leaving the bus with the drives' last targets held until their consumer of the
 * master's heartbeat times out: if dev is open, what is pending is aborted, then each axis'
 * quick-stop RPDO (rig_can_master_stop_rpdo: the drive ramps at its 0x6085) and after them
 * the SYNC that makes the drives take them (rig_can_master_next_sync) go straight into the
 * mailboxes (stm32f4_bxcan_send_direct), and their transmission is waited for; then, open or
 * not, stm32f4_bxcan_close. Reads the master only; no ring, no interrupt, no allocation; at
 * most `polls` polls of TSR in all, plus close's bounded wait. Returns 0 when every frame went
 * out, -ETIMEDOUT when the budget ran out first (a bus that never acknowledges, bus-off, an
 * absent controller: what was not sent is aborted), -ENETDOWN if dev was not open. */
int stm32f4_can_socketcan_stop_now(stm32f4_bxcan *dev, const rig_can_master *master,
                                   uint32_t polls);

/* The controller behind an open rig_socketcan (its stats and error state), or NULL. */
stm32f4_bxcan *stm32f4_can_socketcan_device(const rig_socketcan *can);

#endif
