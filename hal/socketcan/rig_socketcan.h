#ifndef RIG_SOCKETCAN_H
#define RIG_SOCKETCAN_H

/* The SocketCAN layer (Linux only): one CAN_RAW socket, non-blocking, with receive filters
 * and error frames enabled, converting struct can_frame to and from rig_can_frame. Nothing
 * here knows CANopen. Every function returns 0 (or a count) or a negative errno. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_can_frame.h"

#define RIG_SOCKETCAN_IFNAME_SIZE 16 /* IFNAMSIZ */
#define RIG_SOCKETCAN_MAX_FILTERS 64

typedef struct rig_socketcan_filter {
    uint32_t id;   /* 11-bit identifier */
    uint32_t mask; /* bits of id that must match (0x7FF: exactly this id) */
} rig_socketcan_filter;

typedef struct rig_socketcan {
    int fd;
    char ifname[RIG_SOCKETCAN_IFNAME_SIZE];
    uint32_t tx_frames;
    uint32_t rx_frames;
    uint32_t tx_busy;  /* ENOBUFS or EAGAIN: the queue was full; the caller retries */
    uint32_t rx_error_frames;
} rig_socketcan;

/* Opens ifname with the given filters (standard identifiers, data and remote frames; none
 * means every frame) and, if error_frames, the controller's bus-off, error-passive/warning,
 * no-ACK, restart and bus-error reports as error frames. */
int rig_socketcan_open(rig_socketcan *can, const char *ifname, const rig_socketcan_filter *filters,
                       unsigned filter_count, bool error_frames);

/* Sends one frame without blocking: 0, -ENOBUFS / -EAGAIN when the queue is full (counted in
 * tx_busy), or another negative errno. */
int rig_socketcan_send(rig_socketcan *can, const rig_can_frame *frame);

/* rig_socketcan_send without the counters, for a signal handler (rig_can_hal_stop_now): it
 * only reads *can, converts on the stack (memset and memcpy) and calls write(), all three
 * async-signal-safe (POSIX.1-2017, 2.4.3), and leaves errno as it found it. */
int rig_socketcan_write(const rig_socketcan *can, const rig_can_frame *frame);

/* Receives one frame, waiting up to timeout_us (0: do not wait). Returns 1 with *frame
 * filled, 0 if none came, or a negative errno. */
int rig_socketcan_receive(rig_socketcan *can, rig_can_frame *frame, uint64_t timeout_us);

void rig_socketcan_close(rig_socketcan *can);

/* CLOCK_MONOTONIC in microseconds. */
uint64_t rig_socketcan_now_us(void);

/* Waits until rig_socketcan_now_us() reaches t_us (paces rig_can_hal_bring_up). */
void rig_socketcan_sleep_until_us(uint64_t t_us);

#endif
