/* rig-drive-sim: N simulated CiA 402 drives on a CAN interface (docs/can-bus.md).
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

#include "rig_can_drive.h"
#include "rig_socketcan.h"

#define MAX_DRIVES 8

typedef struct options {
    const char *ifname;
    int count;
    uint8_t node[MAX_DRIVES];
    double initial[MAX_DRIVES];
    double counts_per_rad;
    double kp, kv;
    double following_error_window;
    double following_error_time;
    double quick_stop_decel;
    int fault_node; /* 0: injections apply to every drive */
    rig_can_drive_faults faults;
    bool boot_in_fault;
    rig_can_drive_pdo rpdo, tpdo; /* power-on mapping; count 0: rig's */
    const char *log_path;
    const char *ready_path;
    uint32_t idle_exit_ms; /* 0: run until SIGINT/SIGTERM */
} options;

static volatile sig_atomic_t stop;

static void on_signal(int sig)
{
    (void)sig;
    stop = 1;
}

static void usage(void)
{
    fprintf(stderr,
            "usage: rig-drive-sim [options]\n"
            "  --interface IF          CAN interface (default vcan0)\n"
            "  --nodes 1,2,3           node ids, one drive each (default 1,2,3)\n"
            "  --initial a,b,c         initial joint positions, rad (default 0)\n"
            "  --counts-per-rad X      encoder scale (default 10000)\n"
            "  --kp X --kv X           the plant's gains, 1/s (default 23, 150)\n"
            "  --following-window X    0x6065: |target - actual| above X rad for longer than\n"
            "  --following-time S      0x6066 (S seconds, default 0): bit 13 and FAULT 0x8611\n"
            "  --quick-stop-decel A    0x6085: the quick stop ramp, rad/s^2 (default 20)\n"
            "fault injection (counts are SYNCs since the drive's boot-up):\n"
            "  --fault-node ID         apply the injections below (and --mapping) to this node only\n"
            "  --silent-after N        send nothing at all from the N-th SYNC on\n"
            "  --mute-heartbeat-after N  stop the heartbeat from the N-th SYNC on\n"
            "  --fault-after N         raise a fault (EMCY) at the N-th SYNC\n"
            "  --fault-code C          its EMCY error code (default 0x5000)\n"
            "  --drop-every N          drop every N-th TPDO\n"
            "  --late-after N --late-cycles L  from the N-th SYNC on, answer L SYNCs late\n"
            "  --garbage-every N       send a malformed frame after every N-th SYNC\n"
            "  --following-error-after N  report a following error from the N-th SYNC on\n"
            "  --enable-delay N        stay switched on N SYNCs before enabling (a brake)\n"
            "  --warning-after N --warning-code C  one EMCY C without the error bit (a warning)\n"
            "  --error-after N --error-code C  one EMCY C with the error bit, staying enabled\n"
            "  --boot-in-fault         power on in FAULT (exercises the master's fault reset)\n"
            "  --mapping PDO=E,E[@T]   power-on mapping of rpdo1 or tpdo1: entries like\n"
            "                          0x60410010, transmission type T (default 1); e.g. the\n"
            "                          common factory default tpdo1=0x60410010@255\n"
            "other:\n"
            "  --log FILE              per SYNC and drive: sync node position(rad) statusword\n"
            "  --ready-file FILE       created once the socket is open\n"
            "  --idle-exit-ms MS       exit after MS ms without a frame (default: never)\n");
}

static int parse_list(const char *s, double *out, int max)
{
    int n = 0;
    char *end;
    while (*s && n < max) {
        out[n++] = strtod(s, &end);
        if (end == s) {
            return -1;
        }
        s = *end == ',' ? end + 1 : end;
        if (*end && *end != ',') {
            return -1;
        }
    }
    return n;
}

static uint32_t parse_u32(const char *s)
{
    return (uint32_t)strtoul(s, NULL, 0);
}

/* --mapping rpdo1=E,E[@T] or tpdo1=E,E[@T]. */
static int parse_mapping(const char *v, options *o)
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
        p->entry[p->count++] = (uint32_t)strtoul(c, &end, 0);
        if (end == c || (*end && *end != ',' && *end != '@')) {
            return -1;
        }
        c = *end == ',' ? end + 1 : end;
    }
    if (*c == '@') {
        p->transmission = (uint8_t)strtoul(c + 1, &end, 0);
        if (*end) {
            return -1;
        }
    }
    return p->count > 0 ? 0 : -1;
}

static int parse(int argc, char **argv, options *o)
{
    memset(o, 0, sizeof *o);
    o->ifname = "vcan0";
    o->count = 3;
    for (int i = 0; i < 3; i++) {
        o->node[i] = (uint8_t)(i + 1);
    }
    o->counts_per_rad = 10000.0;
    o->kp = 23.0;
    o->kv = 150.0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        bool takes = true;
        if (strcmp(a, "--boot-in-fault") == 0) {
            o->boot_in_fault = true;
            takes = false;
        } else if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            usage();
            exit(0);
        } else if (v == NULL) {
            fprintf(stderr, "rig-drive-sim: %s wants a value\n", a);
            return -1;
        } else if (strcmp(a, "--interface") == 0) {
            o->ifname = v;
        } else if (strcmp(a, "--nodes") == 0) {
            double ids[MAX_DRIVES];
            int n = parse_list(v, ids, MAX_DRIVES);
            if (n < 1) {
                fprintf(stderr, "rig-drive-sim: --nodes %s: want ids like 1,2,3\n", v);
                return -1;
            }
            o->count = n;
            for (int k = 0; k < n; k++) {
                if (ids[k] < 1 || ids[k] > 127) {
                    fprintf(stderr, "rig-drive-sim: node id %g out of 1..127\n", ids[k]);
                    return -1;
                }
                o->node[k] = (uint8_t)ids[k];
            }
        } else if (strcmp(a, "--initial") == 0) {
            if (parse_list(v, o->initial, MAX_DRIVES) < 1) {
                fprintf(stderr, "rig-drive-sim: --initial %s: want radians like 0,0.1\n", v);
                return -1;
            }
        } else if (strcmp(a, "--counts-per-rad") == 0) {
            o->counts_per_rad = strtod(v, NULL);
        } else if (strcmp(a, "--kp") == 0) {
            o->kp = strtod(v, NULL);
        } else if (strcmp(a, "--kv") == 0) {
            o->kv = strtod(v, NULL);
        } else if (strcmp(a, "--following-window") == 0) {
            o->following_error_window = strtod(v, NULL);
        } else if (strcmp(a, "--following-time") == 0) {
            o->following_error_time = strtod(v, NULL);
        } else if (strcmp(a, "--quick-stop-decel") == 0) {
            o->quick_stop_decel = strtod(v, NULL);
        } else if (strcmp(a, "--fault-node") == 0) {
            o->fault_node = (int)parse_u32(v);
        } else if (strcmp(a, "--silent-after") == 0) {
            o->faults.silent_after = parse_u32(v);
        } else if (strcmp(a, "--mute-heartbeat-after") == 0) {
            o->faults.mute_heartbeat_after = parse_u32(v);
        } else if (strcmp(a, "--fault-after") == 0) {
            o->faults.fault_after = parse_u32(v);
        } else if (strcmp(a, "--fault-code") == 0) {
            o->faults.fault_code = (uint16_t)parse_u32(v);
        } else if (strcmp(a, "--drop-every") == 0) {
            o->faults.drop_every = parse_u32(v);
        } else if (strcmp(a, "--late-after") == 0) {
            o->faults.late_after = parse_u32(v);
        } else if (strcmp(a, "--late-cycles") == 0) {
            o->faults.late_cycles = parse_u32(v);
        } else if (strcmp(a, "--garbage-every") == 0) {
            o->faults.garbage_every = parse_u32(v);
        } else if (strcmp(a, "--warning-after") == 0) {
            o->faults.warning_after = parse_u32(v);
        } else if (strcmp(a, "--warning-code") == 0) {
            o->faults.warning_code = (uint16_t)parse_u32(v);
        } else if (strcmp(a, "--error-after") == 0) {
            o->faults.error_after = parse_u32(v);
        } else if (strcmp(a, "--error-code") == 0) {
            o->faults.error_code = (uint16_t)parse_u32(v);
        } else if (strcmp(a, "--enable-delay") == 0) {
            o->faults.enable_delay = parse_u32(v);
        } else if (strcmp(a, "--following-error-after") == 0) {
            o->faults.following_error_after = parse_u32(v);
        } else if (strcmp(a, "--mapping") == 0) {
            if (parse_mapping(v, o) != 0) {
                fprintf(stderr, "rig-drive-sim: --mapping %s: want rpdo1= or tpdo1= and entries "
                                "like 0x60410010,0x60640020, optionally @TYPE\n", v);
                return -1;
            }
        } else if (strcmp(a, "--log") == 0) {
            o->log_path = v;
        } else if (strcmp(a, "--ready-file") == 0) {
            o->ready_path = v;
        } else if (strcmp(a, "--idle-exit-ms") == 0) {
            o->idle_exit_ms = parse_u32(v);
        } else {
            fprintf(stderr, "rig-drive-sim: unknown option %s (see --help)\n", a);
            return -1;
        }
        if (takes) {
            i++;
        }
    }
    return 0;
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

int main(int argc, char **argv)
{
    if (parse(argc, argv, &s.opt) != 0) {
        usage();
        return 2;
    }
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
        FILE *f = fopen(o->ready_path, "w");
        if (f) {
            fclose(f);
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
    if (s.log) {
        fclose(s.log);
    }
    rig_socketcan_close(&s.can);
    return 0;
}
