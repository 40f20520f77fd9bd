/* rig-drive-sim: N simulated CiA 402 drives on a CAN interface (docs/can-bus.md). The
 * command line is read in rig_drive_sim_main.cpp (CLI11, as every rig tool); this is the run.
 *
 * Each drive is a rig_can_drive (the protocol logic, no I/O) around the joint plant of
 * hal/sim; this program only moves frames between them and a CAN_RAW socket, and keeps the
 * heartbeat clock. Fault injection is from the command line; every count is in SYNCs since
 * the drive's last boot-up (the master resets communication at start-up). */

/* sigaction and poll are POSIX, not C11. */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE
#endif

#include <errno.h>
#include <inttypes.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rig_drive_sim.h"
#include "rig_socketcan.h"

#define MAX_DRIVES RIG_DRIVE_SIM_MAX_DRIVES

typedef rig_drive_sim_options options;

static volatile sig_atomic_t stop;

static void on_signal(int sig)
{
    (void)sig;
    stop = 1;
}

/* --mapping rpdo1=E,E[@T] or tpdo1=E,E[@T]. */
int rig_drive_sim_parse_mapping(const char *v, rig_drive_sim_options *o)
{
    rig_can_drive_pdo *p = strncmp(v, "rpdo1=", 6) == 0   ? &o->rpdo
                           : strncmp(v, "tpdo1=", 6) == 0 ? &o->tpdo
                                                          : NULL;
    if (p == NULL) {
        return -1;
    }
    const char *c = v + 6;
    char *end;
    p->count = 0;
    p->transmission = RIG_CO_PDO_SYNC_EVERY;
    while (*c && *c != '@') {
        if (p->count >= RIG_CO_PDO_MAP_MAX) {
            return -1;
        }
        /* strtoull, then the range: strtoul alone reads "-1" as its largest value. */
        unsigned long long entry = strtoull(c, &end, 0);
        if (end == c || *c == '-' || entry > 0xFFFFFFFFull ||
            (*end && *end != ',' && *end != '@')) {
            return -1;
        }
        p->entry[p->count++] = (uint32_t)entry;
        c = *end == ',' ? end + 1 : end;
    }
    if (*c == '@') {
        unsigned long long type = strtoull(c + 1, &end, 0);
        if (end == c + 1 || c[1] == '-' || *end || type > 0xFFu) { /* a byte (CiA 301) */
            return -1;
        }
        p->transmission = (uint8_t)type;
    }
    return p->count > 0 ? 0 : -1;
}

typedef struct sim {
    options opt;
    rig_can_drive drive[MAX_DRIVES];
    rig_cia402_state shown_state[MAX_DRIVES]; /* as last printed */
    uint8_t shown_nmt[MAX_DRIVES];
    rig_socketcan can;
    FILE *log;
    uint32_t tx_dropped;
    uint32_t tx_retried;
} sim;

static sim s;

/* Each change of a drive's CiA 402 or NMT state on its own line at once: a test waits for
 * one (a stage of the enable walk, the reaction to a lost master). */
static void print_changes(int d)
{
    const rig_can_drive *dr = &s.drive[d];
    if (dr->state != s.shown_state[d] || dr->nmt != s.shown_nmt[d]) {
        s.shown_state[d] = dr->state;
        s.shown_nmt[d] = dr->nmt;
        printf("node %u: %s, nmt 0x%02x\n", s.opt.node[d], rig_cia402_state_name(dr->state),
               dr->nmt);
        fflush(stdout);
    }
}

/* Sends with one short wait on a full queue: a drive answers late rather than not at all. */
static void send_all(const rig_can_outbox *out)
{
    for (uint32_t i = 0; i < out->count; i++) {
        int rc = rig_socketcan_send(&s.can, &out->frame[i]);
        if (rc == -ENOBUFS || rc == -EAGAIN) {
            s.tx_retried++;
            struct pollfd p = {.fd = s.can.fd, .events = POLLOUT};
            (void)poll(&p, 1, 5);
            rc = rig_socketcan_send(&s.can, &out->frame[i]);
        }
        if (rc != 0) {
            s.tx_dropped++;
        }
    }
}

static void log_sync(void)
{
    for (int d = 0; d < s.opt.count; d++) {
        const rig_can_drive *dr = &s.drive[d];
        if (dr->nmt == 0x05) {
            fprintf(s.log, "%" PRIu32 " %u %.9f 0x%04x\n", dr->stats.syncs, dr->config.node_id,
                    dr->plant.position, rig_can_drive_statusword(dr));
        }
    }
}

static void print_stats(void)
{
    for (int d = 0; d < s.opt.count; d++) {
        const rig_can_drive_stats *st = &s.drive[d].stats;
        fprintf(stderr,
                "rig-drive-sim: node %u: syncs %" PRIu32 " answers %" PRIu32 " dropped %" PRIu32
                " delayed %" PRIu32 " garbage %" PRIu32 " sdo %" PRIu32 " aborts %" PRIu32
                " emcy %" PRIu32 " malformed %" PRIu32 " position %.6f state %s\n",
                s.drive[d].config.node_id, st->syncs, st->answers, st->dropped, st->delayed,
                st->garbage, st->sdo_requests, st->sdo_aborts, st->emcys, st->malformed,
                s.drive[d].plant.position, rig_cia402_state_name(s.drive[d].state));
    }
    fprintf(stderr, "rig-drive-sim: tx %" PRIu32 " rx %" PRIu32 " tx retried %" PRIu32
            " tx dropped %" PRIu32 "\n", s.can.tx_frames, s.can.rx_frames, s.tx_retried,
            s.tx_dropped);
}

int rig_drive_sim_run(const rig_drive_sim_options *options_in)
{
    s.opt = *options_in;
    const options *o = &s.opt;
    for (int d = 0; d < o->count; d++) {
        bool faulty = o->fault_node == 0 || o->fault_node == o->node[d];
        rig_can_drive_config dc = {.node_id = o->node[d], .counts_per_rad = o->counts_per_rad,
                                   .kp = o->kp, .kv = o->kv, .initial_position = o->initial[d],
                                   .following_error_window = o->following_error_window,
                                   .following_error_time = o->following_error_time,
                                   .quick_stop_decel = o->quick_stop_decel,
                                   .boot_in_fault = o->boot_in_fault};
        if (faulty) {
            dc.rpdo = o->rpdo;
            dc.tpdo = o->tpdo;
        }
        if (rig_can_drive_init(&s.drive[d], &dc, faulty ? &o->faults : NULL) != 0) {
            fprintf(stderr, "rig-drive-sim: node %u: unusable configuration (scale, gains, a --mapping it cannot serve)\n",
                    o->node[d]);
            return 2;
        }
    }
    /* Only what a slave listens to: NMT, SYNC, heartbeats (the master's, for 0x1016), and
     * each node's RPDO1 and SDO requests. */
    rig_socketcan_filter filters[3 + 2 * MAX_DRIVES] = {
        {0x000, 0x7FF}, {0x080, 0x7FF}, {0x700, 0x780}};
    unsigned nf = 3;
    for (int d = 0; d < o->count; d++) {
        filters[nf++] = (rig_socketcan_filter){0x200u + o->node[d], 0x7FF};
        filters[nf++] = (rig_socketcan_filter){0x600u + o->node[d], 0x7FF};
    }
    int rc = rig_socketcan_open(&s.can, o->ifname, filters, nf, false);
    if (rc != 0) {
        fprintf(stderr, "rig-drive-sim: cannot open CAN interface %s: %s\n", o->ifname,
                strerror(-rc));
        return 1;
    }
    if (o->log_path && (s.log = fopen(o->log_path, "w")) == NULL) {
        fprintf(stderr, "rig-drive-sim: cannot write %s: %s\n", o->log_path, strerror(errno));
        return 1;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    uint64_t now = rig_socketcan_now_us();
    for (int d = 0; d < o->count; d++) {
        rig_can_outbox out = {0};
        rig_can_drive_power_on(&s.drive[d], now, &out);
        send_all(&out);
    }
    if (o->ready_path) {
        /* A harness waits for this file: without it, say so rather than leave it waiting. */
        FILE *f = fopen(o->ready_path, "w");
        if (f == NULL || fclose(f) != 0) {
            fprintf(stderr, "rig-drive-sim: cannot write %s: %s\n", o->ready_path,
                    strerror(errno));
            rig_socketcan_close(&s.can);
            return 1;
        }
    }
    uint64_t last_rx = now;
    while (!stop) {
        uint64_t wait = 100000; /* wake at least every 100 ms */
        for (int d = 0; d < o->count; d++) {
            uint64_t w = rig_can_drive_next_event_us(&s.drive[d], now);
            wait = w < wait ? w : wait;
        }
        rig_can_frame f;
        rc = rig_socketcan_receive(&s.can, &f, wait);
        now = rig_socketcan_now_us();
        if (rc < 0) {
            fprintf(stderr, "rig-drive-sim: receive: %s\n", strerror(-rc));
            break;
        }
        if (rc == 1) {
            last_rx = now;
            for (int d = 0; d < o->count; d++) {
                rig_can_outbox out = {0};
                rig_can_drive_receive(&s.drive[d], &f, now, &out);
                send_all(&out);
                print_changes(d);
            }
            if (s.log && f.id == 0x080 && f.flags == 0) {
                log_sync();
            }
        }
        for (int d = 0; d < o->count; d++) {
            rig_can_outbox out = {0};
            rig_can_drive_poll(&s.drive[d], now, &out);
            send_all(&out);
            print_changes(d);
        }
        if (o->idle_exit_ms && now - last_rx > (uint64_t)o->idle_exit_ms * 1000u) {
            break;
        }
    }
    print_stats();
    int status = 0;
    if (s.log) {
        /* fprintf's errors stay in the stream: the log is whole only if none happened. */
        bool failed = ferror(s.log) != 0;
        if (fclose(s.log) != 0 || failed) {
            fprintf(stderr, "rig-drive-sim: %s: writing failed; the log is incomplete\n",
                    o->log_path);
            status = 1;
        }
    }
    rig_socketcan_close(&s.can);
    return status;
}
