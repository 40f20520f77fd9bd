/* A stand-in for rig_socketcan.c, linked into test_can_hal in its place: frames "sent" are
 * recorded, sends can be made to fail with a chosen errno, and frames to "receive" are
 * queued by the test. The clock is virtual. */
#include <errno.h>
#include <string.h>

#include "fake_socketcan.h"

fake_can fake;

uint64_t rig_socketcan_now_us(void)
{
    return fake.now_us;
}

void rig_socketcan_sleep_until_us(uint64_t t_us)
{
    (void)t_us; /* virtual time: the tests move the clock themselves */
}

int rig_socketcan_open(rig_socketcan *can, const char *ifname, const rig_socketcan_filter *filters,
                       unsigned filter_count, bool error_frames)
{
    memset(can, 0, sizeof *can);
    can->fd = fake.open_error == 0 ? 3 : -1; /* as rig_socketcan_open: no socket on failure */
    strncpy(can->ifname, ifname, sizeof can->ifname - 1);
    fake.filters = filter_count;
    fake.error_frames = error_frames;
    (void)filters;
    return fake.open_error;
}

/* Both ways of sending go through here: the failures are injected by call number. */
static int fake_send(const rig_can_frame *frame)
{
    fake.send_calls++;
    if (fake.fail_from != 0 && fake.send_calls >= fake.fail_from &&
        fake.send_calls < fake.fail_from + fake.fail_count) {
        return -fake.fail_errno;
    }
    if (fake.sent_count < FAKE_MAX) {
        fake.sent[fake.sent_count++] = *frame;
    }
    return 0;
}

int rig_socketcan_send(rig_socketcan *can, const rig_can_frame *frame)
{
    int rc = fake_send(frame);
    if (rc == 0) {
        can->tx_frames++;
    } else if (rc == -ENOBUFS || rc == -EAGAIN) {
        can->tx_busy++;
    }
    return rc;
}

int rig_socketcan_write(const rig_socketcan *can, const rig_can_frame *frame)
{
    (void)can;
    fake.write_calls++;
    return fake_send(frame);
}

int rig_socketcan_receive(rig_socketcan *can, rig_can_frame *frame, uint64_t timeout_us)
{
    if (fake.rx_head < fake.rx_count) {
        *frame = fake.rx[fake.rx_head++];
        can->rx_frames++;
        return 1;
    }
    fake.now_us += timeout_us; /* nothing comes: the whole wait passes */
    fake.waited_us += timeout_us;
    return fake.rx_error;
}

void rig_socketcan_close(rig_socketcan *can)
{
    can->fd = -1;
}
