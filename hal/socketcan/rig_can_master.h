#ifndef RIG_CAN_MASTER_H
#define RIG_CAN_MASTER_H

/* A CANopen master driving N CiA 402 drives in cyclic synchronous position (CSP).
 *
 * The protocol logic only: it does no I/O and reads no clock. The port feeds it every
 * received frame (rig_can_master_receive) and, once per tick, the time; it hands back the
 * frames to send in a rig_can_outbox. So a CMocka test drives it without a socket, and the
 * same code runs on a Cortex-M with its own CAN controller.
 *
 * One tick (cycle) is, in order:
 *   rig_can_master_begin_cycle(now)   closes the cycle before: which axes answered the last
 *                                     SYNC, timeouts, state machine steps, faults;
 *   rig_can_master_feedback(...)      the joint positions as of this tick (rig_hal_feedback);
 *   rig_can_master_set_command(...)   the target positions to stream (rad);
 *   rig_can_master_end_cycle(outbox)  NMT/SDO requests, one RPDO per started axis, then SYNC.
 * The TPDOs that answer the SYNC are fed with rig_can_master_receive before the next tick.
 *
 * Start-up of each axis:
 *   NMT reset communication -> boot-up (0x700+id, 0x00) -> SDO, one request at a time (the
 *   axis' `plan`, built by rig_can_master_init): the device name 0x1008 read (a segmented
 *   upload; kept in the axis' name, none if the drive has none); 0x1000 and 0x1018 checked where
 *   the configuration names them; RPDO1 and TPDO1 configured the CiA 301 way (COB-ID bit 31
 *   set, mapping count 0, the entries, the count, transmission type 1, COB-ID valid) or, in
 *   RIG_CAN_PDO_VERIFY, read back and compared; 0x6060 = 8, 0x6061 read back == 8,
 *   0x60C2:01/02 = the cycle, 0x1017 = heartbeat period; with the master's own heartbeat,
 *   0x6007 = quick stop, 0x605A = 2 and 0x1016:01 = its consumer on the drive; 0x6085 = the
 *   quick stop's ramp, from the joint's acceleration limit (rig_can_axis_config) ->
 *   NMT start -> CiA 402 walk through the controlword (a fault-reset edge if the drive is in
 *   FAULT, then shutdown, switch on, enable operation) with the target set to the actual
 *   position -> OPERATIONAL once the statusword says operation enabled and "target followed"
 *   (bit 12). The RPDO target follows the command only in OPERATIONAL.
 *
 * Faults latch per axis with a reason (rig_can_fault_reason) and a detail; the first one is
 * also the master's. Once the master has a fault (or the runtime halts, rig_can_master_halt)
 * every started axis is sent a quick stop with its target where it was sent last, and stays
 * so until rig_can_master_reset. An EMCY error (error register bit 0) from an operational
 * drive is a fault only if its statusword says FAULT; while the drive still follows it is a
 * request for a controlled stop (rig_hal_feedback.stop), which the master does not act on
 * itself: it goes on streaming the runtime's stop. Malformed
 * or unexpected frames are counted and never acted on.
 *
 * The orderly end (rig_can_master_shut_down): from then on each started axis is walked down
 * from its last statusword (operation enabled -> disable operation 0x0007, switched on ->
 * shutdown 0x0006) until it reports ready to switch on, switch on disabled or fault, and is
 * then sent NMT pre-operational (0x80) and no more PDOs; an axis that never started gets NMT
 * pre-operational at once, one that does not get there within enable_timeout_ms (by the
 * clock, and of cycles sent) gets it anyway (counted in stats.shut_down_timeouts). An axis in
 * quick stop active is sent the quick stop (0x0002) until it leaves it by itself (0x605A = 2:
 * switch on disabled at a standstill); one still in it after enable_timeout_ms is sent
 * disable voltage 0x0000 (counted in stats.quick_stop_timeouts) and walked down within
 * another enable_timeout_ms.
 * The target stays where the axis was told last (at rest after the runtime's controlled
 * stop).
 *
 * Budget per call: O(axis count); no heap, no recursion. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_can_frame.h"
#include "rig_cia402.h"
#include "rig_hal.h"
#include "rig_joints.h"

typedef enum rig_can_fault_reason {
    RIG_CAN_FAULT_NONE = 0,
    RIG_CAN_FAULT_SILENT = 1,          /* no TPDO for silent_cycles cycles in a row */
    RIG_CAN_FAULT_HEARTBEAT_LOST = 2,  /* no heartbeat within heartbeat_timeout_ms */
    RIG_CAN_FAULT_EMCY = 3,            /* an EMCY in operation; detail: its error code */
    RIG_CAN_FAULT_DRIVE_FAULT = 4,     /* statusword fault bit; detail: the statusword */
    RIG_CAN_FAULT_FOLLOWING_ERROR = 5, /* statusword bit 13; detail: the statusword */
    RIG_CAN_FAULT_NOT_ENABLED = 6,     /* left operation enabled or stopped following */
    RIG_CAN_FAULT_NMT_STATE = 7,       /* not operational any more, or an unexpected boot-up */
    RIG_CAN_FAULT_BUS_OFF = 8,         /* the controller went bus-off (axis -1) */
    RIG_CAN_FAULT_BOOT_TIMEOUT = 9,    /* no boot-up after the NMT reset */
    RIG_CAN_FAULT_SDO_ABORT = 10,      /* detail: the abort code */
    RIG_CAN_FAULT_SDO_TIMEOUT = 11,    /* detail: index << 8 | subindex */
    RIG_CAN_FAULT_CONFIG_MISMATCH = 12, /* an object read back is not what it must be
                                         * (0x6061, the PDO mapping, 0x1000, 0x1018); detail:
                                         * index << 8 | subindex; rig_can_master_failed_step */
    RIG_CAN_FAULT_ENABLE_TIMEOUT = 13, /* not operation enabled in time; detail: statusword */
    RIG_CAN_FAULT_COB_COLLISION = 14,  /* two TPDOs answered one SYNC on an axis' COB-ID, or
                                        * a TPDO from a node the master did not map (axis
                                        * -1); detail: the COB-ID */
    RIG_CAN_FAULT_LATE = 15,           /* late_limit replies in a row echoed an earlier SYNC;
                                        * detail: how many */
    RIG_CAN_FAULT_COUNT = 16
} rig_can_fault_reason;

typedef enum rig_can_master_error {
    RIG_CAN_OK = 0,
    RIG_CAN_ERR_CONFIG = -1,
    RIG_CAN_ERR_FAULT = -2, /* the master holds a fault */
    RIG_CAN_ERR_BUS = -3    /* bus-off */
} rig_can_master_error;

typedef enum rig_can_axis_phase {
    RIG_CAN_AXIS_RESET = 0,       /* about to send NMT reset communication */
    RIG_CAN_AXIS_WAIT_BOOT = 1,   /* waiting for the boot-up message */
    RIG_CAN_AXIS_CONFIGURE = 2,   /* expedited SDO configuration steps */
    RIG_CAN_AXIS_START = 3,       /* about to send NMT start */
    RIG_CAN_AXIS_ENABLE = 4,      /* walking the CiA 402 state machine */
    RIG_CAN_AXIS_OPERATIONAL = 5, /* streaming targets */
    RIG_CAN_AXIS_FAULT = 6
} rig_can_axis_phase;

/* What the master does with the drives' PDO mapping at start-up. */
typedef enum rig_can_pdo_setup {
    RIG_CAN_PDO_CONFIGURE = 0, /* write it (CiA 301: disable, count 0, entries, count, enable) */
    RIG_CAN_PDO_VERIFY = 1     /* read it back; a difference fails start-up */
} rig_can_pdo_setup;

typedef struct rig_can_axis_config {
    uint8_t node_id;           /* 1..127 */
    /* 0x6085, counts/s^2, nonzero: the ramp of every stop the master leaves to the drive (its
     * quick stop on a fault or halt, the fatal path's, the consumer's 0x6007), from the
     * joint's acceleration limit: rig_can_quick_stop_decel(accel_limit, counts_per_rad). */
    uint32_t quick_stop_decel;
    double counts_per_rad;     /* encoder counts per radian at the joint, nonzero */
} rig_can_axis_config;         /* 16 bytes: the fields in this order */

typedef struct rig_can_master_config {
    uint16_t axis_count; /* 1..RIG_MAX_JOINTS */
    rig_can_axis_config axis[RIG_MAX_JOINTS];
    uint32_t period_us;             /* the cycle, written to 0x60C2; 1..255 us or n ms */
    uint16_t heartbeat_producer_ms; /* written to 0x1017 of each drive (0: none) */
    uint32_t heartbeat_timeout_ms;  /* consumer: 0 disables the check */
    /* Supervision the other way: the master's own heartbeat (0x700 + master_node_id, state
     * operational, every master_heartbeat_ms), and each drive's consumer of it written to its
     * 0x1016:01 with drive_consumer_timeout_ms, with 0x6007 = quick stop and 0x605A = quick
     * stop ramp then switch on disabled: a drive whose master dies stops on its own. 0 for
     * master_heartbeat_ms: none of this. */
    uint8_t master_node_id;         /* 1..127, no drive's */
    uint16_t master_heartbeat_ms;
    uint16_t drive_consumer_timeout_ms; /* > master_heartbeat_ms */
    uint32_t silent_cycles;         /* fault after this many cycles without a TPDO (>= 1) */
    uint32_t boot_timeout_ms;
    uint32_t sdo_timeout_ms;
    uint32_t enable_timeout_ms;
    uint8_t fault_reset_attempts;   /* fault-reset edges tried during start-up */
    rig_can_pdo_setup pdo_setup;
    uint32_t device_type;           /* 0x1000 must read this (0: not checked) */
    uint32_t identity[4];           /* 0x1018:01..04: vendor, product, revision, serial */
    uint8_t identity_check;         /* bit k set: 0x1018:(k+1) must read identity[k] */
    /* Timing (docs/can-bus.md): with sync_counter (2..240, written to each drive's 0x1019)
     * every SYNC carries a counter 1..sync_counter; with cycle_echo (a mapping entry of an
     * 8-bit object in which the drive echoes the counter of the SYNC its TPDO answers, e.g.
     * 0x20010008) TPDO1 maps it third, and a TPDO that echoes another SYNC is a late reply:
     * not used, counted; late_limit cycles in a row without a timely reply, the last of them
     * with a late one, fault the axis. */
    uint8_t sync_counter;           /* 0: SYNC without counter (DLC 0) */
    uint32_t cycle_echo;            /* 0: none; needs sync_counter */
    uint16_t late_limit;            /* >= 1 */
} rig_can_master_config;

/* Defaults for everything but axis_count, axis[] and period_us. */
void rig_can_master_config_defaults(rig_can_master_config *config);

/* One SDO request of the start-up: a write, a read whose (value & mask) must be `value`, or
 * the read of a text (the device name 0x1008: segmented when longer than 4 bytes), kept in
 * the axis' name; a drive without the object (an abort) has no name, and that is no fault. */
/* The words first: 16 bytes, not 20. */
typedef struct rig_can_sdo_step {
    uint32_t value;
    uint32_t mask;
    uint16_t index;
    uint8_t subindex;
    uint8_t size;  /* bytes of a write */
    bool check;    /* a read (upload) checked against value */
    bool text;     /* a read of a text into rig_can_axis.name */
} rig_can_sdo_step;

#define RIG_CAN_NAME_MAX 32u /* bytes of a device name kept (longer ones are cut) */

#define RIG_CAN_SDO_STEPS_MAX 32u

typedef struct rig_can_axis {
    rig_can_axis_phase phase;
    uint64_t phase_since_us;
    uint8_t plan_length;     /* the start-up's SDO requests (rig_can_master_plan_step) */
    uint8_t step;            /* CONFIGURE: the request under way, */
    rig_can_sdo_step current; /* and what it is */
    bool sdo_pending;        /* a request is out, its answer not in */
    bool sdo_abort_due;      /* a request timed out: abort it (0x05040000) at the next tick */
    uint64_t sdo_sent_us;
    bool segmenting;         /* a segmented upload is under way: segments are requested */
    bool toggle;             /* the toggle of the next segment */
    char name[RIG_CAN_NAME_MAX + 1]; /* 0x1008, as read at start-up ("" if none) */
    uint8_t name_length;
    uint32_t found;          /* CONFIG_MISMATCH: the value read */
    bool ended;              /* shut down: NMT pre-operational sent, no more PDOs */
    bool quick_stop_cut;     /* shut down: still in quick stop after enable_timeout_ms */
    bool started;            /* NMT start sent: PDOs flow */
    uint32_t start_cycle;    /* the cycle in which NMT start was sent */
    bool expect_answer;      /* a SYNC went out since start: a TPDO is due */
    bool answered;           /* a TPDO arrived in this cycle */
    bool fresh;              /* the last closed cycle had a TPDO */
    bool have_actual;
    uint16_t statusword;
    int32_t actual;          /* counts */
    int32_t target;          /* counts, last sent */
    uint16_t controlword;    /* last sent */
    uint32_t missed_in_row;
    uint8_t fault_resets;    /* fault-reset edges sent in this start-up */
    bool heartbeat_watch;    /* heartbeat consumer armed */
    uint64_t last_heartbeat_us;
    uint8_t nmt_state;       /* from the last heartbeat */
    uint16_t last_emcy;      /* last EMCY error code (0 after an error reset) */
    rig_can_fault_reason fault;
    uint32_t fault_detail;
    /* Counters. */
    uint32_t tpdos;
    uint32_t missed;         /* cycles without an answer, in total */
    uint32_t extra_answers;  /* more than one TPDO in a cycle: a late one came in */
    uint32_t long_tpdos;     /* TPDOs longer than mapped (their mapped bytes used) */
    uint32_t emcys;
    uint32_t emcy_warnings;  /* EMCYs without the generic-error bit: not faults */
    uint16_t last_warning;   /* the last one's error code */
    uint32_t emcy_errors;    /* EMCYs with it */
    uint32_t late_replies;   /* TPDOs that echoed an earlier SYNC (cycle_echo) */
    uint32_t late_in_row;    /* cycles in a row without a timely reply, ending in a late one */
    bool late_this_cycle;
    /* Round trip: from the SYNC's send to its answer's receive, by the transport's clock. */
    uint32_t rtt_count;
    uint32_t rtt_min_us, rtt_max_us;
    uint64_t rtt_sum_us;
    uint16_t emcy_error;     /* the error present (0: none, or reset by EMCY 0x0000) */
} rig_can_axis;

typedef struct rig_can_master_stats {
    uint32_t rx_frames;
    uint32_t malformed;      /* a frame whose identifier promises something it is not */
    uint32_t unexpected;     /* a valid frame nobody asked for: counted, ignored */
    uint32_t error_frames;
    uint32_t error_passive;
    uint32_t error_warning;
    uint32_t no_ack;
    uint32_t restarted;
    uint32_t bus_errors_other;
    uint32_t syncs;
    uint32_t shut_down_timeouts; /* axes sent NMT pre-operational without reaching disabled */
    uint32_t quick_stop_timeouts; /* axes disabled in quick stop active (their ramp cut) */
} rig_can_master_stats;

/* A scale factor as an integer: |factor| = mantissa * 2^-shift, mantissa in [2^63, 2^64) (0 for
 * a factor of 0), so that the per-tick conversions between counts and rig_pos are integer
 * multiplies (rig_can_scale_apply) and no software double (the Cortex-M4F's FPU is single
 * precision; rig_position.h). */
typedef struct rig_can_scale {
    uint64_t mantissa;
    int32_t shift;
    bool negative;
} rig_can_scale;

typedef struct rig_can_master {
    rig_can_master_config config;
    rig_can_axis axis[RIG_MAX_JOINTS];
    /* Per axis, from counts_per_rad at init: rig_pos -> counts (counts_per_rad / 2^32,
     * exact) and counts -> rig_pos (2^32 / counts_per_rad, relative error <= 2^-64). */
    rig_can_scale to_counts[RIG_MAX_JOINTS];
    rig_can_scale to_pos[RIG_MAX_JOINTS];
    uint64_t now_us;
    uint32_t cycle;
    bool command_valid;
    rig_pos command[RIG_MAX_JOINTS]; /* rig_position.h's fixed point */
    rig_can_fault_reason fault;     /* the first fault */
    int fault_axis;                 /* -1: the bus */
    uint32_t fault_detail;
    uint32_t fault_cycle;
    bool bus_off;                   /* until the controller reports a restart */
    bool shutting_down;             /* rig_can_master_shut_down was called */
    bool halted;                    /* rig_can_master_halt: the runtime's category 0 stop */
    bool heartbeat_started;
    uint64_t next_heartbeat_us;     /* the master's own heartbeat */
    uint8_t sync_count;             /* the counter of the last SYNC (sync_counter) */
    uint64_t sync_sent_us;          /* when it went out (rig_can_master_sync_sent) */
    uint64_t shut_down_since_us;
    uint32_t shut_down_cycle;
    rig_can_master_stats stats;
} rig_can_master;

/* Returns 0 or RIG_CAN_ERR_CONFIG (a node id out of range or repeated, a zero scale, a zero
 * quick stop deceleration, an unusable period). The master starts every axis from RESET at the
 * first end_cycle. */
int rig_can_master_init(rig_can_master *master, const rig_can_master_config *config);

/* rig_can_master_init's checks of a configuration alone (a device record's reader runs them
 * without a master): RIG_CAN_OK or RIG_CAN_ERR_CONFIG. */
int rig_can_master_config_check(const rig_can_master_config *config);

/* Feeds one received frame (data or error frame) at time now_us. */
void rig_can_master_receive(rig_can_master *master, const rig_can_frame *frame, uint64_t now_us);

/* Closes the cycle: see the file comment. */
void rig_can_master_begin_cycle(rig_can_master *master, uint64_t now_us);

/* Fills feedback for the axes (positions as rig_pos, rig_can_counts_to_pos, fresh bits from the closed cycle, drive
 * faults with code (reason << 16) | (detail & 0xFFFF)). Returns 0, RIG_HAL_ERR_IO on bus-off,
 * RIG_HAL_ERR_DRIVE if an axis has a fault. */
int rig_can_master_feedback(const rig_can_master *master, rig_hal_feedback *feedback);

/* The target positions (rig_pos, rig_position.h) to stream to the OPERATIONAL axes from the
 * next end_cycle on, converted by rig_can_pos_to_counts. NULL stops streaming: each axis then
 * holds its last target. */
void rig_can_master_set_command(rig_can_master *master, const rig_pos *position);

/* The runtime's category 0 stop (rig_hal_command.halt): from the next end_cycle every
 * started axis gets quick stop with its target where it was sent last, as after a master
 * fault, until rig_can_master_reset. */
void rig_can_master_halt(rig_can_master *master);

/* For a fatal path that will run no more cycles (the STM32F4 image's rig_backend_safe,
 * stm32f4_can_socketcan_stop_now): the frames that make every drive quick-stop at once.
 *   rig_can_master_stop_rpdo: axis' RPDO as end_cycle sends it once the master holds a fault,
 *     quick stop with the target where it was sent last; false for an axis that takes no RPDO
 *     (not started, ended, or none sent yet: its actual position was never known).
 *   rig_can_master_next_sync: the SYNC the next end_cycle would send (its counter too), which
 *     makes the RPDOs take effect (transmission type 1, latched on SYNC).
 * Both only read the master, so they may run after a cycle was cut short anywhere: each field
 * they read is written by a single store (the M4's STR), and the target read is the last one
 * end_cycle encoded for the axis, either the one the drive latched at the last SYNC or, if the
 * cut fell between end_cycle and the frame's transmission, the next cycle's, one period's
 * motion further along the same path (docs/can-bus.md, "The fatal path"). */
bool rig_can_master_stop_rpdo(const rig_can_master *master, int axis, rig_can_frame *frame);
void rig_can_master_next_sync(const rig_can_master *master, rig_can_frame *frame);

/* Appends this tick's frames to outbox (which the caller empties before). */
void rig_can_master_end_cycle(rig_can_master *master, rig_can_outbox *outbox);

/* The transport's time at which this cycle's SYNC was sent (after end_cycle), for the
 * round-trip statistics; without the call, the end_cycle time counts. */
void rig_can_master_sync_sent(rig_can_master *master, uint64_t now_us);

/* All axes OPERATIONAL and no fault. */
bool rig_can_master_ready(const rig_can_master *master);

/* Lockstep: true while an answer due in this cycle (a TPDO after the SYNC, an SDO response,
 * a boot-up) has not arrived from some axis without a fault. */
bool rig_can_master_waiting(const rig_can_master *master);

/* Starts the orderly end (see the file comment); the next end_cycle acts on it. */
void rig_can_master_shut_down(rig_can_master *master);

/* True once every axis has been sent NMT pre-operational after rig_can_master_shut_down. */
bool rig_can_master_shut_down_done(const rig_can_master *master);

/* Clears the faults. Axes whose drive is still reachable go back to the CiA 402 walk (a
 * fault-reset edge, then enable); those that lost their heartbeat or NMT state, or never
 * finished start-up, start again from the NMT reset. Returns RIG_CAN_ERR_BUS while bus-off
 * has not been followed by a controller restart. */
int rig_can_master_reset(rig_can_master *master);

/* The start-up SDO request an axis failed on (SDO abort or timeout, a mismatch: its object,
 * and for a mismatch the expected value and mask, with the found one in axis.found), or NULL. */
const rig_can_sdo_step *rig_can_master_failed_step(const rig_can_master *master, int axis);

/* Request k of an axis' start-up, in order (built from the configuration, not stored): 0, or
 * -1 past the last or for no such axis (*out is then zeros). */
int rig_can_master_plan_step(const rig_can_master *master, int axis, uint8_t k,
                             rig_can_sdo_step *out);

const char *rig_can_fault_name(rig_can_fault_reason reason);
const char *rig_can_axis_phase_name(rig_can_axis_phase phase);

/* The quick stop deceleration 0x6085 of a joint, counts/s^2: its acceleration limit (rad/s^2)
 * times |counts_per_rad|, rounded down (a ramp no steeper than the limit the planner holds the
 * motion to), saturated at UINT32_MAX, at least 1 (0 is no ramp); 0 for a limit that is not
 * positive and finite. The product is the double one (within 2^-53 of the exact). The host's:
 * rig-play's configuration, the device record's writer and its host-side reader; a generator
 * reads the value from its record. */
uint32_t rig_can_quick_stop_decel(double accel_limit, double counts_per_rad);

/* rad <-> counts with the axis' scale, in double (the simulated drive, host tools; not the
 * master's tick): rounding to nearest, saturating at the int32 range; a non-finite position
 * gives `fallback`. */
int32_t rig_can_rad_to_counts(double rad, double counts_per_rad, int32_t fallback);
double rig_can_counts_to_rad(int32_t counts, double counts_per_rad);

/* The master's own conversions, per tick, integer only (64 x 64 -> 128-bit products made of
 * 32-bit multiplies, which the M4's UMULL does in one instruction each):
 *   rig_can_scale_init:    factor as a scale, exactly (a double's 53 bits fit the mantissa);
 *                          init only (double). -1 for 0, NaN or infinity.
 *   rig_can_scale_invert:  1 / scale, its mantissa rounded to nearest (relative error at most
 *                          2^-64); init only.
 *   rig_can_scale_apply:   round(x * scale): the exact product of x and the stored scale,
 *                          rounded to nearest, halves away from zero (as lround), saturated
 *                          at -low_limit and high_limit.
 *   rig_can_pos_to_counts: counts = round(position * counts_per_rad / 2^32), saturated at the
 *                          int32 range; the scale is counts_per_rad exactly, so this is the
 *                          correctly rounded count (the double path, rig_can_rad_to_counts of
 *                          rig_pos_to_rad, rounds twice on the way).
 *   rig_can_counts_to_pos: position = round(counts * 2^32 / counts_per_rad), saturated at
 *                          +/-RIG_POS_MAX; the scale's relative error is at most 2^-64, so
 *                          the result is the correctly rounded one unless the exact value is
 *                          within |position| 2^-64 steps of a half step (2^-33 rad): 2.3e-8
 *                          of a step at 100 rad, 1/16 at the range's end (2^28 rad). */
int rig_can_scale_init(rig_can_scale *scale, double factor);
void rig_can_scale_invert(rig_can_scale *inverse, const rig_can_scale *scale);
int64_t rig_can_scale_apply(const rig_can_scale *scale, int64_t x, uint64_t low_limit,
                            uint64_t high_limit);
int32_t rig_can_pos_to_counts(const rig_can_scale *to_counts, rig_pos position);
rig_pos rig_can_counts_to_pos(const rig_can_scale *to_pos, int32_t counts);

/* The CiA 402 interpolation period 0x60C2 encoding of period_us: value and power of ten.
 * Returns 0, or -1 if period_us is neither 1..255 us nor a whole 1..255 ms. */
int rig_can_interpolation_period(uint32_t period_us, uint8_t *value, int8_t *index);

#endif
