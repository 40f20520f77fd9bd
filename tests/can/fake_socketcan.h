#ifndef FAKE_SOCKETCAN_H
#define FAKE_SOCKETCAN_H

#include "rig_socketcan.h"

#define FAKE_MAX 256

typedef struct fake_can {
    uint64_t now_us;
    int open_error;
    unsigned filters;
    bool error_frames;
    uint32_t send_calls; /* rig_socketcan_send's and rig_socketcan_write's */
    uint32_t write_calls; /* rig_socketcan_write's alone (the fatal path's) */
    uint32_t fail_from;  /* the send call (1-based) from which sends fail; 0: never */
    uint32_t fail_count; /* how many in a row */
    int fail_errno;
    rig_can_frame sent[FAKE_MAX];
    uint32_t sent_count;
    rig_can_frame rx[FAKE_MAX];
    uint32_t rx_count, rx_head;
    int rx_error;
    uint64_t waited_us;
} fake_can;

extern fake_can fake;

#endif
