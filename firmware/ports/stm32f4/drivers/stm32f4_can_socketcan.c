#include "stm32f4_can_socketcan.h"

#include <errno.h>
#include <string.h>

typedef struct binding {
    char ifname[RIG_SOCKETCAN_IFNAME_SIZE];
    stm32f4_bxcan *dev;
    stm32f4_bxcan_config config;
    bool error_frames;
} binding;

static binding bindings[STM32F4_CAN_SOCKETCAN_PORTS];

/* strcmp over at most the name's size: newlib's strcmp is 0.7 KB of flash, unrolled for long
 * strings, for a compare of a few characters at open. */
static bool same_name(const char *a, const char *b)
{
    for (unsigned i = 0; i < RIG_SOCKETCAN_IFNAME_SIZE; i++) {
        if (a[i] != b[i]) return false;
        if (a[i] == '\0') return true;
    }
    return true;
}

static int find(const char *ifname)
{
    for (unsigned i = 0; i < STM32F4_CAN_SOCKETCAN_PORTS; i++) {
        if (bindings[i].dev != NULL && same_name(bindings[i].ifname, ifname)) {
            return (int)i;
        }
    }
    return -1;
}

int stm32f4_can_socketcan_bind(const char *ifname, stm32f4_bxcan *dev,
                               const stm32f4_bxcan_config *config)
{
    size_t len = strlen(ifname);
    if (len == 0 || len >= RIG_SOCKETCAN_IFNAME_SIZE || dev == NULL || config == NULL) {
        return -EINVAL;
    }
    int slot = find(ifname);
    for (unsigned i = 0; slot < 0 && i < STM32F4_CAN_SOCKETCAN_PORTS; i++) {
        if (bindings[i].dev == NULL) {
            slot = (int)i;
        }
    }
    if (slot < 0) {
        return -ENOSPC;
    }
    binding *b = &bindings[slot];
    memcpy(b->ifname, ifname, len + 1);
    b->dev = dev;
    b->config = *config;
    return 0;
}

static binding *bound(const rig_socketcan *can)
{
    if (can->fd < 0 || can->fd >= (int)STM32F4_CAN_SOCKETCAN_PORTS) {
        return NULL;
    }
    return bindings[can->fd].dev != NULL ? &bindings[can->fd] : NULL;
}

stm32f4_bxcan *stm32f4_can_socketcan_device(const rig_socketcan *can)
{
    binding *b = bound(can);
    return b != NULL ? b->dev : NULL;
}

int rig_socketcan_open(rig_socketcan *can, const char *ifname, const rig_socketcan_filter *filters,
                       unsigned filter_count, bool error_frames)
{
    memset(can, 0, sizeof *can);
    can->fd = -1;
    int slot = find(ifname);
    if (slot < 0) {
        return -ENODEV;
    }
    if (filter_count > STM32F4_BXCAN_MAX_FILTERS) {
        return -EINVAL;
    }
    stm32f4_bxcan_filter f[STM32F4_BXCAN_MAX_FILTERS];
    for (unsigned i = 0; i < filter_count; i++) {
        f[i].id = (uint16_t)(filters[i].id & 0x7FFu);
        f[i].mask = (uint16_t)(filters[i].mask & 0x7FFu);
        f[i].fifo = 0;
    }
    binding *b = &bindings[slot];
    int rc = stm32f4_bxcan_open(b->dev, &b->config, f, filter_count);
    if (rc != 0) {
        return rc;
    }
    b->error_frames = error_frames;
    memcpy(can->ifname, b->ifname, sizeof can->ifname);
    can->fd = slot;
    return 0;
}

int rig_socketcan_send(rig_socketcan *can, const rig_can_frame *frame)
{
    binding *b = bound(can);
    if (b == NULL) {
        return -EBADF;
    }
    int rc = stm32f4_bxcan_send(b->dev, frame);
    if (rc == 0) {
        can->tx_frames++;
    } else if (rc == -ENOBUFS) {
        can->tx_busy++;
    }
    return rc;
}

int rig_socketcan_receive(rig_socketcan *can, rig_can_frame *frame, uint64_t timeout_us)
{
    binding *b = bound(can);
    if (b == NULL) {
        return -EBADF;
    }
    uint64_t deadline = timeout_us > 0 ? rig_socketcan_now_us() + timeout_us : 0;
    for (;;) {
        int rc = stm32f4_bxcan_receive(b->dev, frame);
        if (rc < 0) {
            return rc;
        }
        if (rc > 0) {
            if (frame->flags & RIG_CAN_FLAG_ERR) {
                if (!b->error_frames) {
                    continue;
                }
                can->rx_error_frames++;
            } else {
                can->rx_frames++;
            }
            return 1;
        }
        if (timeout_us == 0 || rig_socketcan_now_us() >= deadline) {
            return 0;
        }
    }
}

void rig_socketcan_sleep_until_us(uint64_t t_us)
{
    /* Bring-up only, before the tick runs: nothing else to do meanwhile. */
    while (rig_socketcan_now_us() < t_us) {
    }
}

void rig_socketcan_close(rig_socketcan *can)
{
    binding *b = bound(can);
    if (b != NULL) {
        stm32f4_bxcan_close(b->dev);
    }
    can->fd = -1;
}

int stm32f4_can_socketcan_stop_now(stm32f4_bxcan *dev, const rig_can_master *master,
                                   uint32_t polls)
{
    int rc = -ENETDOWN;
    if (dev->open) {
        stm32f4_bxcan_abort_pending(dev); /* this cycle's frames, if any: superseded */
        rc = 0;
        rig_can_frame f;
        unsigned stops = 0;
        /* Every started axis' RPDO, then (a == RIG_MAX_JOINTS) the SYNC: last, with TXFP.
         * No started axis, no SYNC either (rig_can_hal_stop_now's reason). */
        for (int a = 0; a <= (int)RIG_MAX_JOINTS && rc == 0; a++) {
            if (a == (int)RIG_MAX_JOINTS) {
                if (stops == 0) break;
                rig_can_master_next_sync(master, &f);
            } else if (!rig_can_master_stop_rpdo(master, a, &f)) {
                continue;
            } else {
                stops++;
            }
            rc = stm32f4_bxcan_send_direct(dev, &f, &polls);
        }
        if (rc == 0 && !stm32f4_bxcan_wait_sent(dev, &polls)) {
            rc = -ETIMEDOUT; /* close aborts what is still pending */
        }
    }
    stm32f4_bxcan_close(dev);
    return rc;
}
