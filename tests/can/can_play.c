/* can_play: the vcan integration tests' master side. Plays a fixture plan (a minimum-jerk
 * move per joint, the same as test_can_loop's) through the runtime on the SocketCAN HAL,
 * then through the in-process simulated HAL, and prints what happened as key=value lines for
 * tests/can/vcan_test.py to check: the bring-up, the runtime's end state and fault, the
 * master's fault and counters, the last command sent to each axis, and the worst difference
 * between the positions realized over CAN and in process.
 *
 * It stands in for host/apps/rig_play (--hal socketcan) until that exists. */
#define _GNU_SOURCE
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rig_can_describe.h"
#include "rig_can_hal.h"
#include "rig_canopen.h"
#include "rig_runtime.h"
#include "rig_sim_hal.h"

#define MAX_TICKS 20000
#define ACCEL_LIMIT 11.8 /* rad/s^2: each joint's, the plan's and the drives' 0x6085 */

typedef struct options {
    const char *ifname;
    int axes;
    uint8_t node[RIG_MAX_JOINTS];
    double counts_per_rad;
    uint32_t period_us;
    bool lockstep;
    uint32_t lockstep_timeout_ms;
    uint32_t samples;
    uint32_t after_ticks;    /* ticks played after the plan ends or a fault */
    uint32_t stale_ticks;
    uint32_t silent_cycles;
    uint32_t heartbeat_timeout_ms;
    uint16_t heartbeat_ms;
    bool compare;
    bool no_plant;           /* the peer reports position = target (a scripted drive) */
    uint32_t startup_timeout_ms; /* boot-up, SDO and enable timeouts (0: defaults) */
    uint32_t pace_us;        /* lockstep: at least this long per tick (0: none) */
    rig_can_pdo_setup pdo_setup;
    uint32_t device_type;    /* 0x1000 to check (0: none) */
    uint8_t sync_counter;    /* 0x1019 (0: SYNC without counter) */
    uint32_t cycle_echo;     /* TPDO1's third entry, the echo of the SYNC counter */
    uint16_t late_limit;
} options;

static rig_can_hal can;
static rig_runtime rt;
static rig_sim sim;
static uint32_t stopping_tick = UINT32_MAX; /* the first tick in STOPPING (a category 1 stop) */
static double realized[2][MAX_TICKS][RIG_MAX_JOINTS];

typedef struct last_sent {
    uint16_t controlword[RIG_MAX_JOINTS];
    int32_t target[RIG_MAX_JOINTS];
    uint32_t rpdos;
    uint32_t syncs;
} last_sent;

static last_sent sent;

static void on_send(void *user, const rig_can_frame *f)
{
    (void)user;
    uint8_t node;
    uint16_t cw;
    int32_t t;
    if (f->id == RIG_CO_COB_SYNC && f->len <= 1) {
        sent.syncs++;
    } else if (rig_co_decode_rpdo(f, &node, &cw, &t) == RIG_CO_OK) {
        for (int a = 0; a < can.config.master.axis_count; a++) {
            if (can.config.master.axis[a].node_id == node) {
                sent.controlword[a] = cw;
                sent.target[a] = t;
                sent.rpdos++;
            }
        }
    }
}

/* A name as one key=value token: spaces become underscores (a few rotating buffers, so
 * that one printf may use several). */
static const char *word(const char *name)
{
    static char buf[6][48];
    static int next;
    char *b = buf[next++ % 6];
    snprintf(b, sizeof buf[0], "%s", name);
    for (char *p = b; *p; p++) {
        if (*p == ' ') {
            *p = '_';
        }
    }
    return b;
}

/* A minimum-jerk move over min(1200, samples - 100) samples, then rest: a plan the runtime's
 * checks accept (it ends at rest, and the amplitude shrinks with the square of a shorter
 * move so the peak acceleration stays under ACCEL_LIMIT). vcan_test.py predicts the same. */
static double plan_position(uint32_t k, int j, uint32_t samples)
{
    const double amplitude[RIG_MAX_JOINTS] = {0.6, -0.4, 0.8, 0.5, -0.5, 0.3, -0.3, 0.2};
    double move = fmin(1200.0, (double)samples - 100.0);
    double scale = (move / 1200.0) * (move / 1200.0);
    double s = fmin(1.0, (double)k / move);
    return 0.1 * j + scale * amplitude[j] * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

static void runtime_config(const options *o, rig_device_config *d)
{
    memset(d, 0, sizeof *d);
    d->joint_count = (uint16_t)o->axes;
    d->period_ns = o->period_us * 1000u;
    d->mode = RIG_OUTPUT_POSITION;
    d->feedback_stale_ticks = o->stale_ticks;
    d->saturation_fault_ticks = 20;
    d->encoder_frozen_ticks = 20;
    for (int j = 0; j < o->axes; j++) {
        d->joint[j] = (rig_joint_config){
            .kp = 23.0, .kv = 150.0, .mu1 = -60.0, .mu2 = -60.0, .compensator = o->no_plant ? RIG_COMPENSATOR_OFF : RIG_COMPENSATOR_POLE_ZERO,
            .accel_limit = ACCEL_LIMIT, .position_min = -3.0, .position_max = 3.0,
            .following_error_limit = 0.5, .start_tolerance = 1e-3,
            .encoder_frozen_motion = 1e-3};
    }
}

/* Plays the plan; returns the ticks played (including after_ticks past the end or fault). */
static uint32_t play(const options *o, double out[][RIG_MAX_JOINTS], uint32_t *fault_tick)
{
    rig_td_header plan = {.format_version = 1, .joint_count = (uint16_t)o->axes,
                          .period_ns = o->period_us * 1000u, .sample_count = o->samples,
                          .stop_samples = 200};
    for (int j = 0; j < o->axes; j++) {
        plan.accel_limit[j] = ACCEL_LIMIT;
    }
    uint32_t pushed = 0;
    uint32_t after = 0;
    *fault_tick = UINT32_MAX;
    rig_runtime_tick(&rt); /* first feedback */
    uint32_t t;
    struct timespec next;
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (t = 0; t < MAX_TICKS; t++) {
        if (o->pace_us) {
            /* A floor on the tick's length, so that wall-clock timeouts (heartbeat) span a
             * predictable number of ticks even where lockstep would run flat out. */
            next.tv_nsec += (long)o->pace_us * 1000L;
            while (next.tv_nsec >= 1000000000L) {
                next.tv_nsec -= 1000000000L;
                next.tv_sec++;
            }
            while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL) == EINTR) {
            }
        }
        while (pushed < o->samples && rig_runtime_fifo_space(&rt) > 0) {
            double q[RIG_MAX_JOINTS];
            for (int j = 0; j < o->axes; j++) {
                q[j] = plan_position(pushed, j, o->samples);
            }
            rig_runtime_push_sample(&rt, q);
            pushed++;
        }
        if (t == 0) {
            if (rig_runtime_arm(&rt, &plan) != RIG_OK || rig_runtime_start(&rt) != RIG_OK) {
                break; /* the fault says why */
            }
        }
        rig_runtime_tick(&rt);
        rig_telemetry_record rec;
        while (rig_runtime_pop_telemetry(&rt, &rec)) {
        }
        for (int j = 0; j < o->axes; j++) {
            out[t][j] = rig_pos_to_rad(rig_runtime_measured(&rt)[j]);
        }
        if (rig_runtime_state(&rt) == RIG_STATE_STOPPING && stopping_tick == UINT32_MAX) {
            stopping_tick = t;
        }
        if (rig_runtime_state(&rt) == RIG_STATE_FAULT && *fault_tick == UINT32_MAX) {
            *fault_tick = t;
        }
        if (rig_runtime_state(&rt) == RIG_STATE_FAULT || rig_runtime_state(&rt) == RIG_STATE_DONE) {
            if (++after > o->after_ticks) {
                break;
            }
        }
    }
    return t;
}

static int parse(int argc, char **argv, options *o)
{
    memset(o, 0, sizeof *o);
    o->ifname = "vcan0";
    o->axes = 3;
    for (int i = 0; i < 3; i++) {
        o->node[i] = (uint8_t)(i + 1);
    }
    o->counts_per_rad = 10000.0;
    o->period_us = 1000;
    o->lockstep_timeout_ms = 200;
    o->samples = 1500;
    o->after_ticks = 5;
    o->stale_ticks = 3;
    o->silent_cycles = 10;
    o->heartbeat_timeout_ms = 350;
    o->heartbeat_ms = 100;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : "";
        if (strcmp(a, "--lockstep") == 0) {
            o->lockstep = true;
            continue;
        }
        if (strcmp(a, "--compare") == 0) {
            o->compare = true;
            continue;
        }
        if (strcmp(a, "--no-plant") == 0) {
            o->no_plant = true;
            continue;
        }
        i++;
        if (strcmp(a, "--interface") == 0) {
            o->ifname = v;
        } else if (strcmp(a, "--nodes") == 0) {
            o->axes = 0;
            for (char *p = (char *)v; *p && o->axes < RIG_MAX_JOINTS;) {
                o->node[o->axes++] = (uint8_t)strtoul(p, &p, 0);
                if (*p == ',') {
                    p++;
                }
            }
        } else if (strcmp(a, "--counts-per-rad") == 0) {
            o->counts_per_rad = strtod(v, NULL);
        } else if (strcmp(a, "--period-us") == 0) {
            o->period_us = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--lockstep-timeout-ms") == 0) {
            o->lockstep_timeout_ms = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--samples") == 0) {
            o->samples = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--stale-ticks") == 0) {
            o->stale_ticks = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--silent-cycles") == 0) {
            o->silent_cycles = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--heartbeat-timeout-ms") == 0) {
            o->heartbeat_timeout_ms = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--startup-timeout-ms") == 0) {
            o->startup_timeout_ms = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--pace-us") == 0) {
            o->pace_us = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--pdo-mapping") == 0) {
            if (strcmp(v, "configure") != 0 && strcmp(v, "verify") != 0) {
                fprintf(stderr, "can_play: --pdo-mapping configure or verify\n");
                return -1;
            }
            o->pdo_setup = strcmp(v, "verify") == 0 ? RIG_CAN_PDO_VERIFY : RIG_CAN_PDO_CONFIGURE;
        } else if (strcmp(a, "--device-type") == 0) {
            o->device_type = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--after-ticks") == 0) {
            o->after_ticks = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--sync-counter") == 0) {
            o->sync_counter = (uint8_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--cycle-echo") == 0) {
            o->cycle_echo = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--late-limit") == 0) {
            o->late_limit = (uint16_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--heartbeat-ms") == 0) {
            o->heartbeat_ms = (uint16_t)strtoul(v, NULL, 0);
        } else {
            fprintf(stderr, "can_play: unknown option %s\n", a);
            return -1;
        }
    }
    if (o->samples + 400 > MAX_TICKS || o->samples < 2) {
        fprintf(stderr, "can_play: --samples out of range\n");
        return -1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    options o;
    if (parse(argc, argv, &o) != 0) {
        return 2;
    }
    rig_can_hal_config hc;
    memset(&hc, 0, sizeof hc);
    rig_can_master_config_defaults(&hc.master);
    hc.master.axis_count = (uint16_t)o.axes;
    hc.master.period_us = o.period_us;
    hc.master.silent_cycles = o.silent_cycles;
    hc.master.heartbeat_timeout_ms = o.heartbeat_timeout_ms;
    hc.master.heartbeat_producer_ms = o.heartbeat_ms;
    /* The drives' consumer of the master's heartbeat as generous as the master's own check:
     * the guest under TCG stalls for a second now and then. */
    hc.master.drive_consumer_timeout_ms = (uint16_t)(o.heartbeat_timeout_ms > 65535u ? 65535u
                                                     : o.heartbeat_timeout_ms);
    hc.master.pdo_setup = o.pdo_setup;
    hc.master.device_type = o.device_type;
    hc.master.sync_counter = o.sync_counter;
    hc.master.cycle_echo = o.cycle_echo;
    if (o.late_limit) {
        hc.master.late_limit = o.late_limit;
    }
    if (o.startup_timeout_ms) {
        hc.master.boot_timeout_ms = o.startup_timeout_ms;
        hc.master.sdo_timeout_ms = o.startup_timeout_ms;
        hc.master.enable_timeout_ms = o.startup_timeout_ms;
    }
    for (int a = 0; a < o.axes; a++) {
        hc.master.axis[a] = (rig_can_axis_config){
            .node_id = o.node[a], .counts_per_rad = o.counts_per_rad,
            .quick_stop_decel = rig_can_quick_stop_decel(ACCEL_LIMIT, o.counts_per_rad)};
    }
    snprintf(hc.ifname, sizeof hc.ifname, "%s", o.ifname);
    hc.lockstep = o.lockstep;
    hc.lockstep_timeout_ms = o.lockstep_timeout_ms;
    int rc = rig_can_hal_open(&can, &hc);
    if (rc != RIG_HAL_OK) {
        fprintf(stderr, "can_play: cannot open %s: %s\n", o.ifname,
                rc == RIG_HAL_ERR_IO ? strerror(-can.last_io_error) : "bad configuration");
        return 1;
    }
    can.on_send = on_send;

    rc = rig_can_hal_bring_up(&can, 20000, o.lockstep ? 0 : o.period_us);
    printf("bringup=%s bringup_ticks=%" PRIu32 " master_fault=%s master_node=%u "
           "drive_consumer_timeout_ms=%u\n", rc == 0 ? "ok" : "failed",
           can.master.cycle, word(rig_can_fault_name(can.master.fault)),
           hc.master.master_node_id, hc.master.drive_consumer_timeout_ms);
    fflush(stdout);
    if (rc != 0) {
        char why[160];
        rig_can_describe_fault(&can.master, why, sizeof why);
        printf("can_play: start-up failed: %s\n", why);
    }

    uint32_t fault_tick = UINT32_MAX;
    uint32_t n = 0;
    if (rc == 0) {
        rig_device_config dc;
        runtime_config(&o, &dc);
        if (rig_runtime_init(&rt, &dc, rig_can_hal_as_hal(&can)) != RIG_OK) {
            fprintf(stderr, "can_play: runtime configuration refused\n");
            return 2;
        }
        n = play(&o, realized[1], &fault_tick);
    }
    const rig_can_master *m = &can.master;
    printf("state=%s fault=%s joint=%d detail=0x%06" PRIx32 " fault_tick=%d ticks=%" PRIu32
           " stopping_tick=%d\n",
           word(rig_state_name(rig_runtime_state(&rt))), word(rig_fault_name(rig_runtime_fault(&rt)->reason)), rig_runtime_fault(&rt)->joint,
           rig_runtime_fault(&rt)->detail, fault_tick == UINT32_MAX ? -1 : (int)fault_tick, n,
           stopping_tick == UINT32_MAX ? -1 : (int)stopping_tick);
    printf("master_fault=%s master_fault_axis=%d master_fault_detail=0x%" PRIx32
           " master_fault_cycle=%" PRIu32 " cycles=%" PRIu32 "\n",
           word(rig_can_fault_name(m->fault)), m->fault_axis, m->fault_detail, m->fault_cycle,
           m->cycle);
    if (m->fault != RIG_CAN_FAULT_NONE) {
        char why[200];
        rig_can_describe_fault(m, why, sizeof why);
        printf("can_play: CAN: %s\n", why);
    }
    printf("syncs_sent=%" PRIu32 " master_syncs=%" PRIu32 " rx=%" PRIu32 " malformed=%" PRIu32
           " unexpected=%" PRIu32 " error_frames=%" PRIu32 " lockstep_timeouts=%" PRIu32
           " tx_busy_ticks=%" PRIu32 " tx_dropped=%" PRIu32 "\n",
           sent.syncs, m->stats.syncs, m->stats.rx_frames, m->stats.malformed,
           m->stats.unexpected, m->stats.error_frames, can.stats.lockstep_timeouts,
           can.stats.tx_busy_ticks, can.stats.tx_dropped);
    for (int a = 0; a < o.axes; a++) {
        const rig_can_axis *ax = &m->axis[a];
        printf("axis=%d node=%u phase=%s missed=%" PRIu32 " extra=%" PRIu32 " emcys=%" PRIu32
               " last_cw=0x%04x last_target=%" PRId32 " actual=%" PRId32 " hold=%" PRId32
               " start_cycle=%" PRIu32 " warnings=%" PRIu32 " last_warning=0x%04x"
               " emcy_errors=%" PRIu32 " late=%" PRIu32 " rtt_us=%" PRIu32 "/%.0f/%" PRIu32
               " rtt_count=%" PRIu32 " name=%s\n",
               a, o.node[a], word(rig_can_axis_phase_name(ax->phase)), ax->missed, ax->extra_answers,
               ax->emcys, sent.controlword[a], sent.target[a], ax->actual,
               rig_can_rad_to_counts(rig_pos_to_rad(rt.hold[a]), o.counts_per_rad, 0), ax->start_cycle,
               ax->emcy_warnings, ax->last_warning, ax->emcy_errors, ax->late_replies,
               ax->rtt_min_us, ax->rtt_count ? (double)ax->rtt_sum_us / ax->rtt_count : 0.0,
               ax->rtt_max_us, ax->rtt_count, ax->name[0] ? word(ax->name) : "-");
    }
    /* The orderly end on every path (docs/can-bus.md): the drives disabled, then NMT
     * pre-operational. Its frames come after the syncs_sent-th SYNC. */
    uint32_t syncs_before = sent.syncs;
    int src = rig_can_hal_shut_down(&can, o.lockstep ? 0 : o.period_us);
    printf("shutdown=%s shutdown_syncs=%" PRIu32 " shut_down_timeouts=%" PRIu32
           " quick_stop_timeouts=%" PRIu32 "\n",
           src == RIG_HAL_OK ? "ok" : "failed", sent.syncs - syncs_before,
           m->stats.shut_down_timeouts, m->stats.quick_stop_timeouts);
    rig_can_hal_close(&can);

    if (o.compare && rc == 0) {
        rig_sim_config sc = {.joint_count = (uint16_t)o.axes, .period_s = o.period_us * 1e-6,
                             .mode = RIG_OUTPUT_POSITION};
        for (int j = 0; j < o.axes; j++) {
            sc.joint[j] = (rig_sim_joint_config){.kp = 23.0, .kv = 150.0,
                                                 .initial_position = plan_position(0, j, o.samples)};
        }
        rig_device_config dc;
        runtime_config(&o, &dc);
        if (rig_sim_init(&sim, &sc, NULL) != 0 ||
            rig_runtime_init(&rt, &dc, rig_sim_hal(&sim)) != RIG_OK) {
            return 2;
        }
        uint32_t sim_fault;
        uint32_t ns = play(&o, realized[0], &sim_fault);
        uint32_t common = ns < n ? ns : n;
        double worst = 0.0;
        uint32_t worst_tick = 0;
        for (uint32_t t = 0; t < common; t++) {
            for (int j = 0; j < o.axes; j++) {
                double d = fabs(realized[0][t][j] - realized[1][t][j]);
                if (d > worst) {
                    worst = d;
                    worst_tick = t;
                }
            }
        }
        printf("compare sim_state=%s sim_ticks=%" PRIu32 " common_ticks=%" PRIu32
               " worst_rad=%.3e worst_tick=%" PRIu32 " bound_rad=%.3e\n",
               word(rig_state_name(rig_runtime_state(&rt))), ns, common, worst, worst_tick, 1.5 / o.counts_per_rad);
    }
    return 0;
}
