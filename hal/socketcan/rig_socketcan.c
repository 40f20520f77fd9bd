/* CLOCK_MONOTONIC, clock_nanosleep, poll and the SocketCAN headers are POSIX and Linux, not C11. */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE
#endif

#include "rig_socketcan.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

uint64_t rig_socketcan_now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
}

void rig_socketcan_sleep_until_us(uint64_t t_us)
{
    struct timespec ts = {.tv_sec = (time_t)(t_us / 1000000u),
                          .tv_nsec = (long)((t_us % 1000000u) * 1000u)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
    }
}

static int set_filters(int fd, const rig_socketcan_filter *filters, unsigned count)
{
    if (count == 0) {
        return 0; /* the default: everything */
    }
    struct can_filter f[RIG_SOCKETCAN_MAX_FILTERS];
    if (count > RIG_SOCKETCAN_MAX_FILTERS) {
        return -EINVAL;
    }
    for (unsigned i = 0; i < count; i++) {
        f[i].can_id = filters[i].id & CAN_SFF_MASK;
        /* Matching on CAN_EFF_FLAG keeps extended frames out; RTR frames pass and are
         * counted (and ignored) by the protocol logic. */
        f[i].can_mask = (filters[i].mask & CAN_SFF_MASK) | CAN_EFF_FLAG;
    }
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, f, (socklen_t)(count * sizeof f[0])) < 0) {
        return -errno;
    }
    return 0;
}

static int enable_error_frames(int fd)
{
    can_err_mask_t mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_PROT | CAN_ERR_ACK |
                          CAN_ERR_BUSOFF | CAN_ERR_BUSERROR | CAN_ERR_RESTARTED;
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) < 0) {
        return -errno;
    }
    return 0;
}

int rig_socketcan_open(rig_socketcan *can, const char *ifname, const rig_socketcan_filter *filters,
                       unsigned filter_count, bool error_frames)
{
    memset(can, 0, sizeof *can);
    can->fd = -1;
    size_t len = strlen(ifname);
    if (len == 0 || len >= RIG_SOCKETCAN_IFNAME_SIZE) {
        return -EINVAL;
    }
    memcpy(can->ifname, ifname, len + 1);

    int rc;
    int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
        return -errno;
    }
    unsigned index = if_nametoindex(ifname);
    if (index == 0) {
        rc = -errno;
        goto out_close_socket;
    }
    if ((rc = set_filters(fd, filters, filter_count)) != 0) {
        goto out_close_socket;
    }
    if (error_frames && (rc = enable_error_frames(fd)) != 0) {
        goto out_close_socket;
    }
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = (int)index;
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
        rc = -errno;
        goto out_close_socket;
    }
    can->fd = fd;
    return 0;

out_close_socket:
    close(fd);
    return rc;
}

int rig_socketcan_write(const rig_socketcan *can, const rig_can_frame *frame)
{
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    if (frame->len > CAN_MAX_DLEN || (frame->flags & RIG_CAN_FLAG_ERR)) {
        return -EINVAL;
    }
    cf.can_id = frame->id & ((frame->flags & RIG_CAN_FLAG_EFF) ? CAN_EFF_MASK : CAN_SFF_MASK);
    if (frame->flags & RIG_CAN_FLAG_EFF) {
        cf.can_id |= CAN_EFF_FLAG;
    }
    if (frame->flags & RIG_CAN_FLAG_RTR) {
        cf.can_id |= CAN_RTR_FLAG;
    }
    cf.len = frame->len;
    memcpy(cf.data, frame->data, frame->len);
    int saved = errno; /* a signal handler's caller must find errno as it was */
    ssize_t n = write(can->fd, &cf, sizeof cf);
    int rc = n == (ssize_t)sizeof cf ? 0 : n >= 0 ? -EIO : -errno;
    errno = saved;
    return rc;
}

int rig_socketcan_send(rig_socketcan *can, const rig_can_frame *frame)
{
    int rc = rig_socketcan_write(can, frame);
    if (rc == 0) {
        can->tx_frames++;
    } else if (rc == -ENOBUFS || rc == -EAGAIN) {
        can->tx_busy++;
    }
    return rc;
}

/* The controller's error report in rig's error bits. */
static uint32_t error_bits(const struct can_frame *cf)
{
    uint32_t bits = 0;
    canid_t id = cf->can_id;
    if (id & CAN_ERR_BUSOFF) {
        bits |= RIG_CAN_ERR_BUS_OFF;
    }
    if (id & CAN_ERR_CRTL) {
        uint8_t c = cf->len > 1 ? cf->data[1] : 0;
        if (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
            bits |= RIG_CAN_ERR_PASSIVE;
        }
        if (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) {
            bits |= RIG_CAN_ERR_WARNING;
        }
        if (c & ~(CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE | CAN_ERR_CRTL_RX_WARNING |
                  CAN_ERR_CRTL_TX_WARNING)) {
            bits |= RIG_CAN_ERR_OTHER; /* overflows, back to error active */
        }
    }
    if (id & CAN_ERR_ACK) {
        bits |= RIG_CAN_ERR_NO_ACK;
    }
    if (id & CAN_ERR_RESTARTED) {
        bits |= RIG_CAN_ERR_RESTARTED;
    }
    if (id & (CAN_ERR_TX_TIMEOUT | CAN_ERR_PROT | CAN_ERR_BUSERROR | CAN_ERR_LOSTARB)) {
        bits |= RIG_CAN_ERR_OTHER;
    }
    return bits;
}

int rig_socketcan_receive(rig_socketcan *can, rig_can_frame *frame, uint64_t timeout_us)
{
    struct can_frame cf;
    for (;;) {
        ssize_t n = read(can->fd, &cf, sizeof cf);
        if (n == (ssize_t)sizeof cf) {
            break;
        }
        if (n >= 0) {
            return -EIO; /* a CAN FD frame or a short read: not on a classic CAN socket */
        }
        if (errno == EINTR) {
            continue;
        }
        if (errno != EAGAIN && errno != EWOULDBLOCK) {
            return -errno;
        }
        if (timeout_us == 0) {
            return 0;
        }
        struct pollfd p = {.fd = can->fd, .events = POLLIN};
        int ms = (int)((timeout_us + 999u) / 1000u);
        int rc = poll(&p, 1, ms);
        if (rc < 0 && errno != EINTR) {
            return -errno;
        }
        if (rc == 0) {
            return 0;
        }
        timeout_us = 0; /* one wait per call: the caller loops with its own deadline */
    }
    memset(frame, 0, sizeof *frame);
    if (cf.can_id & CAN_ERR_FLAG) {
        can->rx_error_frames++;
        frame->flags = RIG_CAN_FLAG_ERR;
        frame->id = error_bits(&cf);
        return 1;
    }
    can->rx_frames++;
    if (cf.can_id & CAN_EFF_FLAG) {
        frame->flags |= RIG_CAN_FLAG_EFF;
        frame->id = cf.can_id & CAN_EFF_MASK;
    } else {
        frame->id = cf.can_id & CAN_SFF_MASK;
    }
    if (cf.can_id & CAN_RTR_FLAG) {
        frame->flags |= RIG_CAN_FLAG_RTR;
    }
    frame->len = cf.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : cf.len;
    memcpy(frame->data, cf.data, frame->len);
    return 1;
}

void rig_socketcan_close(rig_socketcan *can)
{
    if (can->fd >= 0) {
        close(can->fd);
        can->fd = -1;
    }
}
