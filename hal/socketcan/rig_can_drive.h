#ifndef RIG_CAN_DRIVE_H
#define RIG_CAN_DRIVE_H

/* One simulated CiA 402 drive (a CANopen slave) in cyclic synchronous position mode, around
 * the simulated joint of hal/sim (rig_plant) in position-setpoint mode.
 *
 * Like the master, it does no I/O and reads no clock: the program (drive_sim/) or a test feeds
 * it frames and the time and sends what it puts in the outbox. It implements:
 *   - boot-up, NMT (start, stop, pre-operational, reset node, reset communication);
 *   - heartbeat producer (0x1017), and consumer of the master's (0x1016:01): once its first
 *     heartbeat came, none for the time there is a heartbeat event: EMCY 0x8130 and, in
 *     operation enabled, the abort connection option 0x6007 (1 fault, 2 disable voltage,
 *     3 quick stop, then 0x605A: 1 or 2 switch on disabled, 5 or 6 stay in quick stop);
 *   - an SDO server for the objects in docs/rig-drive-sim.eds: expedited, and the segmented
 *     upload of the device name 0x1008 ("rig-drive-sim");
 *   - the SYNC counter (0x1019; SYNC of DLC 1) and its echo, 0x2001 (u8, mappable into
 *     TPDO1): the counter of the SYNC the TPDO answers, so a late answer says so;
 *   - the CiA 402 state machine, with fault (EMCY on entry) and fault reset; quick stop
 *     decelerates the setpoint along a ramp (0x6085) from its speed, then follows 0x605A
 *     (0: switch on disabled at once; 1..4: after the ramp; 5..8: stay in quick stop
 *     active); a following error over the window 0x6065 for longer than 0x6066 sets
 *     statusword bit 13 and faults (EMCY 0x8611). NMT reset communication resets the
 *     communication objects only: the CiA 402 state, mode and setpoint are kept;
 *   - RPDO1 (controlword, target) latched on SYNC; on SYNC the plant advances one
 *     interpolation period (0x60C2) with the latched target held, and TPDO1 (statusword,
 *     position actual) reports the position at the end of that period. So the position read
 *     at tick k+1 is the plant after u[k] was held for one period, exactly as the in-process
 *     simulated HAL does it. (A real drive samples at the SYNC: one period older.)
 *   - fault injection (rig_can_drive_faults), all counted in SYNCs since the last boot-up.
 *   - RPDO1 and TPDO1 re-mappable by SDO as CiA 301 says (a mapping changes only while the
 *     PDO is disabled by COB-ID bit 31 and its count is 0); power-on and reset-communication
 *     mapping from the configuration (default: the one rig uses). A TPDO with transmission
 *     type n in 1..240 answers every n-th SYNC (0: every SYNC); 254/255 (event-driven) are not
 *     simulated and send nothing. An RPDO shorter than its mapping is refused with EMCY 0x8210.
 * Not implemented: segmented SDO, node guarding. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_can_frame.h"
#include "rig_canopen.h"
#include "rig_cia402.h"
#include "rig_plant.h"

#define RIG_CAN_DRIVE_LATE_MAX 32u /* answers held back at most */

/* One PDO's communication and mapping parameters (0x1400/0x1600, 0x1800/0x1A00). */
typedef struct rig_can_drive_pdo {
    uint32_t cob_id;       /* sub 1 of the communication object; bit 31: disabled */
    uint8_t transmission;  /* sub 2 */
    uint8_t count;         /* mapping sub 0 */
    uint32_t entry[RIG_CO_PDO_MAP_MAX];
} rig_can_drive_pdo;

typedef struct rig_can_drive_config {
    uint8_t node_id;            /* 1..127 */
    double counts_per_rad;      /* nonzero */
    double kp, kv;              /* the plant's gains, 1/s */
    double initial_position;    /* rad */
    double following_error_window; /* rad: the power-on 0x6065 (0: off) */
    double following_error_time;   /* s: the power-on 0x6066 */
    double quick_stop_decel;       /* rad/s^2: the power-on 0x6085 (0: 20 rad/s^2) */
    bool boot_in_fault;         /* power on in FAULT (with EMCY), to exercise fault reset */
    /* Power-on PDO parameters: a count of 0 means rig's mapping (rig_can_drive_default_pdo);
     * a COB-ID of 0 the pre-defined one. */
    rig_can_drive_pdo rpdo, tpdo;
} rig_can_drive_config;

typedef struct rig_can_drive_faults {
    uint32_t silent_after;      /* SYNCs: then send nothing at all (0: never) */
    uint32_t mute_heartbeat_after; /* SYNCs: then send no heartbeat (0: never) */
    uint32_t fault_after;       /* SYNCs: then raise a fault, EMCY fault_code (0: never) */
    uint16_t fault_code;        /* EMCY error code of that fault (0: 0x5000 "device hardware") */
    uint32_t drop_every;        /* drop every n-th TPDO (0: never) */
    uint32_t late_after;        /* SYNCs: then answer late (0: never) ... */
    uint32_t late_cycles;       /* ... by this many SYNCs */
    uint32_t garbage_every;     /* after every n-th SYNC send one malformed frame (0: never) */
    uint32_t following_error_after; /* SYNCs: then report bit 13 (0: never) */
    uint32_t enable_delay;      /* SYNCs in switched on before enable operation takes (a
                                 * brake to release; 0: none) */
    uint32_t warning_after;     /* SYNCs: then one EMCY warning_code, error register 0 (a
                                 * warning: the drive stays enabled; 0: never) */
    uint16_t warning_code;
    uint32_t error_after;       /* SYNCs: then one EMCY error_code with error register 0x01
                                 * (generic error) while the drive stays enabled: an error it
                                 * rides out, e.g. a current limit (0: never) */
    uint16_t error_code;
} rig_can_drive_faults;

typedef struct rig_can_drive_stats {
    uint32_t rx_frames;
    uint32_t malformed;
    uint32_t unexpected;
    uint32_t syncs;          /* SYNCs since the last boot-up */
    uint32_t answers;        /* TPDOs due */
    uint32_t dropped;        /* TPDOs dropped by injection */
    uint32_t delayed;        /* TPDOs sent late by injection */
    uint32_t garbage;        /* malformed frames sent by injection */
    uint32_t sdo_requests;
    uint32_t sdo_aborts;
    uint32_t emcys;
    uint32_t short_rpdos;    /* RPDOs shorter than their mapping (EMCY 0x8210) */
    uint32_t heartbeat_events; /* the master's heartbeat lost (0x1016) */
} rig_can_drive_stats;

typedef struct rig_can_drive {
    rig_can_drive_config config;
    rig_can_drive_faults faults;
    rig_plant plant;
    uint8_t nmt;                 /* RIG_CO_NMT_STATE_* */
    rig_can_drive_pdo rpdo, tpdo; /* as configured now */
    rig_cia402_state state;
    uint16_t controlword;        /* applied at the last SYNC */
    uint32_t switched_on_syncs;  /* SYNCs spent in switched on (enable_delay) */
    bool rpdo_pending;           /* an RPDO arrived since the last SYNC */
    uint16_t rpdo_controlword;
    int32_t rpdo_target;
    int32_t target;              /* counts, latched */
    double hold;                 /* rad: the setpoint held outside operation enabled */
    double setpoint, setpoint_velocity; /* rad, rad/s: CSP's, and the quick-stop ramp's */
    bool ramping;                /* quick stop active, decelerating along 0x6085 */
    uint32_t quick_stop_decel;   /* 0x6085, counts/s^2 */
    uint32_t following_window;   /* 0x6065, counts (0xFFFFFFFF: off) */
    uint16_t following_time_ms;  /* 0x6066 */
    uint32_t following_over_us;  /* how long the error has been over the window */
    bool segment_active;         /* a segmented upload (0x1008) is under way */
    bool segment_toggle;         /* the toggle the next segment request must carry */
    uint8_t segment_offset;      /* bytes of it sent */
    int8_t mode;                 /* 0x6060 */
    uint8_t ip_value;            /* 0x60C2:01 */
    int8_t ip_index;             /* 0x60C2:02 */
    uint16_t heartbeat_ms;       /* 0x1017 */
    uint8_t sync_overflow;       /* 0x1019 */
    uint8_t sync_counter;        /* of the last SYNC (0: it had none), 0x2001 */
    uint64_t next_heartbeat_us;
    uint32_t consumer;           /* 0x1016:01: the master's node << 16 | time in ms */
    bool consumer_armed;         /* the master's first heartbeat came */
    bool consumer_lost;          /* the event happened (once per loss) */
    uint64_t consumer_last_us;
    int16_t abort_connection;    /* 0x6007 */
    int16_t quick_stop_option;   /* 0x605A */
    uint16_t error_code;         /* 0x603F */
    bool following_error;
    bool silent;
    bool heartbeat_muted;
    uint32_t garbage_kind;
    rig_can_frame late[RIG_CAN_DRIVE_LATE_MAX];
    uint32_t late_due[RIG_CAN_DRIVE_LATE_MAX]; /* the SYNC count at which to send */
    uint32_t late_count;
    rig_can_drive_stats stats;
} rig_can_drive;

#define RIG_CAN_DRIVE_NAME "rig-drive-sim" /* 0x1008 */

/* The mapping rig uses (docs/can-bus.md) on node's pre-defined COB-IDs, transmission type 1. */
void rig_can_drive_default_pdo(rig_can_drive_pdo *rpdo, rig_can_drive_pdo *tpdo, uint8_t node);

/* Returns 0, or -1 if the configuration is not usable (node id, scale, gains, a power-on
 * mapping the drive cannot serve). */
int rig_can_drive_init(rig_can_drive *drive, const rig_can_drive_config *config,
                       const rig_can_drive_faults *faults);

/* Power on: the boot-up message, then pre-operational. */
void rig_can_drive_power_on(rig_can_drive *drive, uint64_t now_us, rig_can_outbox *out);

/* One received frame. Frames for other nodes are ignored without counting. */
void rig_can_drive_receive(rig_can_drive *drive, const rig_can_frame *frame, uint64_t now_us,
                           rig_can_outbox *out);

/* Time-driven output (the heartbeat). Call at least every millisecond or so. */
void rig_can_drive_poll(rig_can_drive *drive, uint64_t now_us, rig_can_outbox *out);

/* The microseconds until the next heartbeat is due or the master's is missed (UINT64_MAX
 * if neither), for a program's poll timeout. */
uint64_t rig_can_drive_next_event_us(const rig_can_drive *drive, uint64_t now_us);

/* The interpolation period in seconds as configured (0x60C2), or 0 if unusable. */
double rig_can_drive_period_s(const rig_can_drive *drive);

uint16_t rig_can_drive_statusword(const rig_can_drive *drive);
int32_t rig_can_drive_actual_counts(const rig_can_drive *drive);

#endif
