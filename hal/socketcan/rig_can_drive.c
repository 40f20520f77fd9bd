#include "rig_can_drive.h"

#include <math.h>
#include <string.h>

#include "rig_can_master.h"
#include "rig_canopen.h"

#define DEFAULT_FAULT_CODE 0x5000u /* device hardware */
#define EMCY_PDO_LENGTH 0x8210u    /* PDO not processed due to length error */
#define OBJ_VELOCITY_ACTUAL 0x606Cu
#define OBJ_SYNC_ECHO 0x2001u /* manufacturer: the counter of the SYNC this TPDO answers */
#define OBJ_FOLLOWING_WINDOW 0x6065u /* counts */
#define OBJ_FOLLOWING_TIME 0x6066u   /* ms */
#define EMCY_FOLLOWING_ERROR 0x8611u
#define DEFAULT_QUICK_STOP_DECEL 20.0 /* rad/s^2 */
#define FOLLOWING_OFF 0xFFFFFFFFu
#define STANDSTILL 1e-3 /* rad/s: the joint at rest, for the end of a quick stop */

void rig_can_drive_default_pdo(rig_can_drive_pdo *rpdo, rig_can_drive_pdo *tpdo, uint8_t node)
{
    *rpdo = (rig_can_drive_pdo){
        .cob_id = RIG_CO_COB_RPDO1 + node,
        .transmission = RIG_CO_PDO_SYNC_EVERY,
        .count = 2,
        .entry = {RIG_CO_MAP_ENTRY(RIG_CO_OBJ_CONTROLWORD, 0, 16),
                  RIG_CO_MAP_ENTRY(RIG_CO_OBJ_TARGET_POSITION, 0, 32)}};
    *tpdo = (rig_can_drive_pdo){
        .cob_id = RIG_CO_COB_TPDO1 + node,
        .transmission = RIG_CO_PDO_SYNC_EVERY,
        .count = 2,
        .entry = {RIG_CO_MAP_ENTRY(RIG_CO_OBJ_STATUSWORD, 0, 16),
                  RIG_CO_MAP_ENTRY(RIG_CO_OBJ_POSITION_ACTUAL, 0, 32)}};
}

/* The objects a PDO of this drive can carry, with their length in bits. */
static bool mappable(uint32_t entry, bool receive)
{
    uint16_t index = (uint16_t)(entry >> 16);
    uint32_t sub_bits = entry & 0xFFFFu;
    if (receive) {
        return (index == RIG_CO_OBJ_CONTROLWORD && sub_bits == 16u) ||
               (index == RIG_CO_OBJ_TARGET_POSITION && sub_bits == 32u);
    }
    return (index == RIG_CO_OBJ_STATUSWORD && sub_bits == 16u) ||
           (index == RIG_CO_OBJ_POSITION_ACTUAL && sub_bits == 32u) ||
           (index == OBJ_VELOCITY_ACTUAL && sub_bits == 32u) ||
           (index == OBJ_SYNC_ECHO && sub_bits == 8u);
}

/* 0, or the SDO abort code that says why the drive cannot serve this mapping. */
static uint32_t mapping_problem(const rig_can_drive_pdo *pdo, uint8_t count, bool receive)
{
    uint32_t bits = 0;
    for (uint8_t k = 0; k < count; k++) {
        if (!mappable(pdo->entry[k], receive)) {
            return RIG_CO_SDO_ABORT_NOT_MAPPABLE;
        }
        bits += pdo->entry[k] & 0xFFu;
    }
    return bits > 64u ? RIG_CO_SDO_ABORT_PDO_LENGTH : 0u;
}

static void push(rig_can_outbox *out, const rig_can_frame *frame)
{
    if (out->count >= RIG_CAN_OUTBOX_CAPACITY) {
        out->overflow++;
        return;
    }
    out->frame[out->count++] = *frame;
}

double rig_can_drive_period_s(const rig_can_drive *d)
{
    double scale;
    switch (d->ip_index) {
    case -3:
        scale = 1e-3;
        break;
    case -4:
        scale = 1e-4;
        break;
    case -5:
        scale = 1e-5;
        break;
    case -6:
        scale = 1e-6;
        break;
    default:
        return 0.0;
    }
    return (double)d->ip_value * scale;
}

/* Re-discretises the plant for the configured period, keeping its state. */
static int plant_set_period(rig_can_drive *d)
{
    double period = rig_can_drive_period_s(d);
    if (period <= 0.0) {
        return -1;
    }
    double velocity = d->plant.velocity;
    if (rig_plant_init(&d->plant, d->config.kp, d->config.kv, period, d->plant.position) != 0) {
        return -1;
    }
    d->plant.velocity = velocity;
    return 0;
}

int rig_can_drive_init(rig_can_drive *d, const rig_can_drive_config *config,
                       const rig_can_drive_faults *faults)
{
    if (config->node_id < RIG_CO_NODE_MIN || config->node_id > RIG_CO_NODE_MAX ||
        !isfinite(config->counts_per_rad) || config->counts_per_rad == 0.0) {
        return -1;
    }
    memset(d, 0, sizeof *d);
    d->config = *config;
    if (faults) {
        d->faults = *faults;
    }
    if (d->faults.fault_code == 0) {
        d->faults.fault_code = DEFAULT_FAULT_CODE;
    }
    rig_can_drive_pdo rpdo, tpdo;
    rig_can_drive_default_pdo(&rpdo, &tpdo, config->node_id);
    if (d->config.rpdo.count == 0) {
        d->config.rpdo = rpdo;
    }
    if (d->config.tpdo.count == 0) {
        d->config.tpdo = tpdo;
    }
    if (d->config.rpdo.cob_id == 0) {
        d->config.rpdo.cob_id = rpdo.cob_id;
    }
    if (d->config.tpdo.cob_id == 0) {
        d->config.tpdo.cob_id = tpdo.cob_id;
    }
    if (d->config.rpdo.count > RIG_CO_PDO_MAP_MAX || d->config.tpdo.count > RIG_CO_PDO_MAP_MAX ||
        mapping_problem(&d->config.rpdo, d->config.rpdo.count, true) != 0 ||
        mapping_problem(&d->config.tpdo, d->config.tpdo.count, false) != 0) {
        return -1;
    }
    d->ip_value = 1;
    d->ip_index = -3;
    if (rig_plant_init(&d->plant, config->kp, config->kv, 1e-3, config->initial_position) != 0) {
        return -1;
    }
    d->hold = config->initial_position;
    d->setpoint = config->initial_position;
    double decel = config->quick_stop_decel > 0.0 ? config->quick_stop_decel
                                                  : DEFAULT_QUICK_STOP_DECEL;
    d->quick_stop_decel = (uint32_t)fmin(fabs(decel * config->counts_per_rad), 4294967295.0);
    d->following_window = config->following_error_window > 0.0
                              ? (uint32_t)fmin(config->following_error_window *
                                                   fabs(config->counts_per_rad), 4294967294.0)
                              : FOLLOWING_OFF;
    d->following_time_ms = (uint16_t)fmin(config->following_error_time * 1000.0, 65535.0);
    d->quick_stop_option = 2; /* CiA 402's default: quick stop ramp, then switch on disabled */
    d->nmt = RIG_CO_NMT_STATE_BOOTUP;
    d->state = RIG_CIA402_NOT_READY;
    return 0;
}

int32_t rig_can_drive_actual_counts(const rig_can_drive *d)
{
    return rig_can_rad_to_counts(d->plant.position, d->config.counts_per_rad, 0);
}

uint16_t rig_can_drive_statusword(const rig_can_drive *d)
{
    uint16_t sw = rig_cia402_statusword_of(d->state);
    sw |= RIG_CIA402_SW_REMOTE;
    if (d->state == RIG_CIA402_SWITCHED_ON || d->state == RIG_CIA402_OPERATION_ENABLED ||
        d->state == RIG_CIA402_QUICK_STOP_ACTIVE) {
        sw |= RIG_CIA402_SW_VOLTAGE_ENABLED;
    }
    if (d->state == RIG_CIA402_OPERATION_ENABLED && d->mode == RIG_CO_MODE_CSP) {
        sw |= RIG_CIA402_SW_CSP_TARGET_FOLLOWED;
    }
    if (d->following_error) {
        sw |= RIG_CIA402_SW_CSP_FOLLOWING_ERROR;
    }
    return sw;
}

static void send(rig_can_drive *d, const rig_can_frame *f, rig_can_outbox *out)
{
    if (!d->silent) {
        push(out, f);
    }
}

static void send_emcy(rig_can_drive *d, uint16_t code, rig_can_outbox *out)
{
    rig_can_frame f;
    /* Error register 0x1001: bit 0 generic error, set while any error is present. */
    if (rig_co_encode_emcy(&f, d->config.node_id, code, code ? 0x01u : 0x00u) == RIG_CO_OK) {
        d->stats.emcys++;
        send(d, &f, out);
    }
}

static void raise_fault(rig_can_drive *d, uint16_t code, rig_can_outbox *out)
{
    if (d->state == RIG_CIA402_FAULT) {
        return;
    }
    /* The fault reaction (transition 13) is instantaneous here: FAULT at once. */
    d->state = RIG_CIA402_FAULT;
    d->error_code = code;
    d->hold = d->plant.position;
    send_emcy(d, code, out);
}

static void boot(rig_can_drive *d, uint64_t now_us, bool application, rig_can_outbox *out)
{
    /* Reset communication puts the communication objects (0x1000..0x1FFF, the PDO
     * parameters among them) back to their power-on values. */
    d->heartbeat_ms = 0;
    d->sync_overflow = 0;
    d->sync_counter = 0;
    d->consumer = 0;
    d->consumer_armed = false;
    d->consumer_lost = false;
    d->rpdo = d->config.rpdo;
    d->tpdo = d->config.tpdo;
    d->late_count = 0;
    d->stats.syncs = 0;
    d->stats.answers = 0;
    d->rpdo_pending = false;
    d->silent = false;
    d->heartbeat_muted = false;
    if (application) {
        /* Reset node resets the application too; reset communication keeps the CiA 402
         * state, the mode and the setpoint (CiA 301: only 0x1000..0x1FFF are reset). */
        d->mode = 0;
        if (d->state != RIG_CIA402_FAULT) {
            d->state = RIG_CIA402_SWITCH_ON_DISABLED;
        }
        d->hold = d->plant.position;
        d->setpoint = d->plant.position;
        d->setpoint_velocity = 0.0;
        d->ramping = false;
        d->following_error = false;
    }
    rig_can_frame f;
    (void)rig_co_encode_heartbeat(&f, d->config.node_id, RIG_CO_NMT_STATE_BOOTUP);
    push(out, &f);
    d->nmt = RIG_CO_NMT_STATE_PRE_OPERATIONAL;
    d->next_heartbeat_us = now_us;
}

void rig_can_drive_power_on(rig_can_drive *d, uint64_t now_us, rig_can_outbox *out)
{
    boot(d, now_us, true, out);
    if (d->config.boot_in_fault) {
        raise_fault(d, d->faults.fault_code, out);
    }
}

/* ---- SDO server ---- */

typedef enum access { RO, RW } access;

typedef struct object {
    uint16_t index;
    uint8_t subindex;
    uint8_t size;
    access rw;
} object;

static const object objects[] = {
    {0x1000, 0, 4, RO}, /* device type */
    {RIG_CO_OBJ_DEVICE_NAME, 0, 0, RO}, /* a visible string: its upload is segmented */
    {0x1001, 0, 1, RO}, /* error register */
    {RIG_CO_OBJ_HEARTBEAT_CONSUMER, 0, 1, RO}, {RIG_CO_OBJ_HEARTBEAT_CONSUMER, 1, 4, RW},
    {RIG_CO_OBJ_HEARTBEAT_PRODUCER, 0, 2, RW},
    {RIG_CO_OBJ_ABORT_CONNECTION, 0, 2, RW},
    {RIG_CO_OBJ_QUICK_STOP_OPTION, 0, 2, RW},
    {0x1018, 0, 1, RO}, /* identity: number of entries */
    {0x1018, 1, 4, RO}, /* vendor id */
    {RIG_CO_OBJ_SYNC_OVERFLOW, 0, 1, RW},
    {OBJ_SYNC_ECHO, 0, 1, RO},
    /* RPDO1 and TPDO1: communication (count, COB-ID, type) and mapping (count, 8 entries). */
    {0x1400, 0, 1, RO}, {0x1400, 1, 4, RW}, {0x1400, 2, 1, RW},
    {0x1600, 0, 1, RW}, {0x1600, 1, 4, RW}, {0x1600, 2, 4, RW}, {0x1600, 3, 4, RW},
    {0x1600, 4, 4, RW}, {0x1600, 5, 4, RW}, {0x1600, 6, 4, RW}, {0x1600, 7, 4, RW},
    {0x1600, 8, 4, RW},
    {0x1800, 0, 1, RO}, {0x1800, 1, 4, RW}, {0x1800, 2, 1, RW},
    {0x1A00, 0, 1, RW}, {0x1A00, 1, 4, RW}, {0x1A00, 2, 4, RW}, {0x1A00, 3, 4, RW},
    {0x1A00, 4, 4, RW}, {0x1A00, 5, 4, RW}, {0x1A00, 6, 4, RW}, {0x1A00, 7, 4, RW},
    {0x1A00, 8, 4, RW},
    {RIG_CO_OBJ_ERROR_CODE, 0, 2, RO},
    {RIG_CO_OBJ_CONTROLWORD, 0, 2, RW},
    {RIG_CO_OBJ_STATUSWORD, 0, 2, RO},
    {RIG_CO_OBJ_MODES_OF_OPERATION, 0, 1, RW},
    {RIG_CO_OBJ_MODES_DISPLAY, 0, 1, RO},
    {RIG_CO_OBJ_POSITION_ACTUAL, 0, 4, RO},
    {OBJ_VELOCITY_ACTUAL, 0, 4, RO}, /* counts/s */
    {RIG_CO_OBJ_TARGET_POSITION, 0, 4, RW},
    {OBJ_FOLLOWING_WINDOW, 0, 4, RW},
    {OBJ_FOLLOWING_TIME, 0, 2, RW},
    {RIG_CO_OBJ_QUICK_STOP_DECEL, 0, 4, RW},
    {RIG_CO_OBJ_INTERPOLATION_PERIOD, 0, 1, RO},
    {RIG_CO_OBJ_INTERPOLATION_PERIOD, 1, 1, RW},
    {RIG_CO_OBJ_INTERPOLATION_PERIOD, 2, 1, RW},
    {0x6502, 0, 4, RO}, /* supported drive modes: bit 7 = CSP */
};

static const object *find_object(uint16_t index, uint8_t subindex, bool *index_known)
{
    *index_known = false;
    for (size_t i = 0; i < sizeof objects / sizeof objects[0]; i++) {
        if (objects[i].index == index) {
            *index_known = true;
            if (objects[i].subindex == subindex) {
                return &objects[i];
            }
        }
    }
    return NULL;
}

static uint32_t i32_bits(int32_t v)
{
    return v < 0 ? (uint32_t)(-(v + 1)) ^ 0xFFFFFFFFu : (uint32_t)v;
}

/* Whether `index` is a PDO communication or mapping object; *receive: of RPDO1. */
static bool is_pdo_object(uint16_t index, bool *receive)
{
    *receive = index == RIG_CO_OBJ_RPDO1_COMM || index == RIG_CO_OBJ_RPDO1_MAP;
    return *receive || index == RIG_CO_OBJ_TPDO1_COMM || index == RIG_CO_OBJ_TPDO1_MAP;
}

static uint32_t read_pdo_object(const rig_can_drive_pdo *pdo, const object *o)
{
    bool comm = o->index == RIG_CO_OBJ_RPDO1_COMM || o->index == RIG_CO_OBJ_TPDO1_COMM;
    if (comm) {
        return o->subindex == 0 ? 2u : o->subindex == 1 ? pdo->cob_id : pdo->transmission;
    }
    return o->subindex == 0 ? pdo->count : pdo->entry[o->subindex - 1];
}

/* CiA 301's rules for changing a PDO: its mapping only while it is disabled (COB-ID bit 31)
 * and its count is 0; a count only of entries the drive can carry; the COB-ID enabled only
 * with a mapping it can serve. Returns 0 or an SDO abort code. */
static uint32_t write_pdo_object(rig_can_drive_pdo *pdo, bool receive, const object *o,
                                 uint32_t v)
{
    bool comm = o->index == RIG_CO_OBJ_RPDO1_COMM || o->index == RIG_CO_OBJ_TPDO1_COMM;
    bool disabled = (pdo->cob_id & RIG_CO_PDO_COB_INVALID) != 0;
    if (comm && o->subindex == 1) {
        if (!disabled && !(v & RIG_CO_PDO_COB_INVALID) && (v & 0x7FFu) != (pdo->cob_id & 0x7FFu)) {
            return RIG_CO_SDO_ABORT_RANGE; /* a valid COB-ID changes only while disabled */
        }
        if ((v & 0x1FFFF800u) != 0) {
            return RIG_CO_SDO_ABORT_RANGE; /* 29-bit identifiers: not simulated */
        }
        pdo->cob_id = v;
        return 0;
    }
    if (comm) {
        if (v > 240u && v != 254u && v != 255u) {
            return RIG_CO_SDO_ABORT_RANGE;
        }
        pdo->transmission = (uint8_t)v;
        return 0;
    }
    if (!disabled) {
        return RIG_CO_SDO_ABORT_UNSUPPORTED;
    }
    if (o->subindex == 0) {
        if (v > RIG_CO_PDO_MAP_MAX) {
            return RIG_CO_SDO_ABORT_RANGE;
        }
        uint32_t problem = mapping_problem(pdo, (uint8_t)v, receive);
        if (problem != 0) {
            return problem;
        }
        pdo->count = (uint8_t)v;
        return 0;
    }
    if (pdo->count != 0) {
        return RIG_CO_SDO_ABORT_UNSUPPORTED;
    }
    if (!mappable(v, receive)) {
        return RIG_CO_SDO_ABORT_NOT_MAPPABLE;
    }
    pdo->entry[o->subindex - 1] = v;
    return 0;
}

static uint32_t read_object(const rig_can_drive *d, const object *o)
{
    bool receive;
    if (is_pdo_object(o->index, &receive)) {
        return read_pdo_object(receive ? &d->rpdo : &d->tpdo, o);
    }
    switch (o->index) {
    case 0x1000:
        return RIG_CO_DEVICE_TYPE_CIA402;
    case 0x1001:
        return d->state == RIG_CIA402_FAULT || d->error_code != 0 ? 0x01u : 0x00u;
    case RIG_CO_OBJ_HEARTBEAT_PRODUCER:
        return d->heartbeat_ms;
    case RIG_CO_OBJ_HEARTBEAT_CONSUMER:
        return o->subindex == 0 ? 1u : d->consumer;
    case RIG_CO_OBJ_ABORT_CONNECTION:
        return (uint16_t)d->abort_connection;
    case RIG_CO_OBJ_QUICK_STOP_OPTION:
        return (uint16_t)d->quick_stop_option;
    case 0x1018:
        return o->subindex == 0 ? 1u : 0u;
    case RIG_CO_OBJ_SYNC_OVERFLOW:
        return d->sync_overflow;
    case OBJ_SYNC_ECHO:
        return d->sync_counter;
    case RIG_CO_OBJ_ERROR_CODE:
        return d->error_code;
    case RIG_CO_OBJ_CONTROLWORD:
        return d->controlword;
    case RIG_CO_OBJ_STATUSWORD:
        return rig_can_drive_statusword(d);
    case RIG_CO_OBJ_MODES_OF_OPERATION:
    case RIG_CO_OBJ_MODES_DISPLAY:
        return (uint8_t)d->mode;
    case RIG_CO_OBJ_POSITION_ACTUAL:
        return i32_bits(rig_can_drive_actual_counts(d));
    case OBJ_VELOCITY_ACTUAL:
        return i32_bits(rig_can_rad_to_counts(d->plant.velocity, d->config.counts_per_rad, 0));
    case RIG_CO_OBJ_TARGET_POSITION:
        return i32_bits(d->target);
    case OBJ_FOLLOWING_WINDOW:
        return d->following_window;
    case OBJ_FOLLOWING_TIME:
        return d->following_time_ms;
    case RIG_CO_OBJ_QUICK_STOP_DECEL:
        return d->quick_stop_decel;
    case RIG_CO_OBJ_INTERPOLATION_PERIOD:
        return o->subindex == 0 ? 2u : o->subindex == 1 ? d->ip_value : (uint8_t)d->ip_index;
    case 0x6502:
        return 0x00000080u;
    default:
        return 0;
    }
}

static int32_t bits_i32(uint32_t v)
{
    return v > 0x7FFFFFFFu ? -(int32_t)(~v) - 1 : (int32_t)v;
}

/* Returns 0 or an SDO abort code. */
static uint32_t write_object(rig_can_drive *d, const object *o, uint32_t v)
{
    bool receive;
    if (is_pdo_object(o->index, &receive)) {
        return write_pdo_object(receive ? &d->rpdo : &d->tpdo, receive, o, v);
    }
    switch (o->index) {
    case RIG_CO_OBJ_HEARTBEAT_PRODUCER:
        d->heartbeat_ms = (uint16_t)v;
        return 0;
    case OBJ_FOLLOWING_WINDOW:
        d->following_window = v;
        return 0;
    case OBJ_FOLLOWING_TIME:
        d->following_time_ms = (uint16_t)v;
        return 0;
    case RIG_CO_OBJ_QUICK_STOP_DECEL:
        if (v == 0) {
            return RIG_CO_SDO_ABORT_RANGE; /* no ramp would never stop */
        }
        d->quick_stop_decel = v;
        return 0;
    case RIG_CO_OBJ_SYNC_OVERFLOW:
        if (v == 1u || v > RIG_CO_SYNC_COUNTER_MAX) {
            return RIG_CO_SDO_ABORT_RANGE;
        }
        d->sync_overflow = (uint8_t)v;
        return 0;
    case RIG_CO_OBJ_HEARTBEAT_CONSUMER:
        d->consumer = v;
        d->consumer_armed = false; /* from the next heartbeat of the node it names */
        d->consumer_lost = false;
        return 0;
    case RIG_CO_OBJ_ABORT_CONNECTION:
    case RIG_CO_OBJ_QUICK_STOP_OPTION: {
        int16_t option = (int16_t)(v > 32767u ? (int32_t)v - 65536 : (int32_t)v);
        if (option < 0 || option > 6) {
            return RIG_CO_SDO_ABORT_RANGE;
        }
        if (o->index == RIG_CO_OBJ_ABORT_CONNECTION) {
            d->abort_connection = option;
        } else {
            d->quick_stop_option = option;
        }
        return 0;
    }
    case RIG_CO_OBJ_CONTROLWORD:
        /* Through SDO the controlword acts at once (no SYNC to wait for). */
        d->state = rig_cia402_drive_transition(d->state, (uint16_t)v, d->controlword);
        d->controlword = (uint16_t)v;
        return 0;
    case RIG_CO_OBJ_MODES_OF_OPERATION: {
        int8_t mode = (int8_t)(v > 127u ? (int)v - 256 : (int)v);
        if (mode != 0 && mode != RIG_CO_MODE_CSP) {
            return RIG_CO_SDO_ABORT_RANGE; /* the simulator knows CSP only */
        }
        d->mode = mode;
        return 0;
    }
    case RIG_CO_OBJ_TARGET_POSITION:
        d->target = bits_i32(v);
        return 0;
    case RIG_CO_OBJ_INTERPOLATION_PERIOD: {
        uint8_t value = d->ip_value;
        int8_t index = d->ip_index;
        if (o->subindex == 1) {
            value = (uint8_t)v;
        } else {
            index = (int8_t)(v > 127u ? (int)v - 256 : (int)v);
        }
        uint8_t old_value = d->ip_value;
        int8_t old_index = d->ip_index;
        d->ip_value = value;
        d->ip_index = index;
        /* Between the writes of value and index the pair may be odd: accept it, use it
         * only when it makes a period. */
        if (rig_can_drive_period_s(d) > 0.0 && plant_set_period(d) != 0) {
            d->ip_value = old_value;
            d->ip_index = old_index;
            return RIG_CO_SDO_ABORT_RANGE;
        }
        return 0;
    }
    default:
        return RIG_CO_SDO_ABORT_READ_ONLY;
    }
}

static void sdo_answer(rig_can_drive *d, const rig_co_sdo *answer, rig_can_outbox *out)
{
    rig_can_frame f;
    if (answer->kind == RIG_CO_SDO_ABORT) {
        d->stats.sdo_aborts++;
    }
    if (rig_co_encode_sdo(&f, d->config.node_id, answer, false) == RIG_CO_OK) {
        send(d, &f, out);
    }
}

static void sdo_abort(rig_can_drive *d, uint16_t index, uint8_t subindex, uint32_t code,
                      rig_can_outbox *out)
{
    rig_co_sdo a = {.kind = RIG_CO_SDO_ABORT, .index = index, .subindex = subindex, .value = code};
    sdo_answer(d, &a, out);
}

#define SDO_ABORT_TOGGLE 0x05030000u

/* The next segment of the device name, if the client asks with the right toggle. */
static void serve_segment(rig_can_drive *d, const rig_co_sdo *req, bool segmenting,
                          rig_can_outbox *out)
{
    if (!segmenting) {
        sdo_abort(d, RIG_CO_OBJ_DEVICE_NAME, 0, RIG_CO_SDO_ABORT_COMMAND, out);
        return;
    }
    if (req->toggle != d->segment_toggle) {
        sdo_abort(d, RIG_CO_OBJ_DEVICE_NAME, 0, SDO_ABORT_TOGGLE, out);
        return;
    }
    const char *name = RIG_CAN_DRIVE_NAME;
    size_t left = strlen(name) - d->segment_offset;
    rig_co_sdo seg = {.kind = RIG_CO_SDO_SEGMENT, .toggle = d->segment_toggle,
                      .size = (uint8_t)(left < 7 ? left : 7)};
    memcpy(seg.bytes, name + d->segment_offset, seg.size);
    d->segment_offset = (uint8_t)(d->segment_offset + seg.size);
    seg.last = d->segment_offset >= strlen(name);
    d->segment_toggle = !d->segment_toggle;
    d->segment_active = !seg.last;
    sdo_answer(d, &seg, out);
}

static void serve_sdo(rig_can_drive *d, const rig_can_frame *frame, rig_can_outbox *out)
{
    uint8_t node;
    bool to_server;
    rig_co_sdo req;
    int rc = rig_co_decode_sdo(frame, &node, &to_server, &req);
    if (rc == RIG_CO_ERR_MALFORMED && frame->len == 8) {
        d->stats.malformed++;
        sdo_abort(d, rig_co_get_u16(&frame->data[1]), frame->data[3], RIG_CO_SDO_ABORT_COMMAND,
                  out);
        return;
    }
    if (rc != RIG_CO_OK) {
        d->stats.malformed++;
        return;
    }
    d->stats.sdo_requests++;
    bool segmenting = d->segment_active;
    d->segment_active = false; /* anything but the next segment request ends the transfer */
    if (req.kind == RIG_CO_SDO_ABORT) {
        return; /* the client gave up */
    }
    if (d->nmt == RIG_CO_NMT_STATE_STOPPED) {
        return; /* no SDO in STOPPED */
    }
    if (req.kind == RIG_CO_SDO_SEGMENT_REQUEST) {
        serve_segment(d, &req, segmenting, out);
        return;
    }
    bool index_known;
    const object *o = find_object(req.index, req.subindex, &index_known);
    if (o == NULL) {
        sdo_abort(d, req.index, req.subindex,
                  index_known ? RIG_CO_SDO_ABORT_NO_SUBINDEX : RIG_CO_SDO_ABORT_NO_OBJECT, out);
        return;
    }
    rig_co_sdo answer = {.index = req.index, .subindex = req.subindex};
    if (req.kind == RIG_CO_SDO_UPLOAD_REQUEST && o->size == 0) {
        /* The device name, longer than 4 bytes: initiate, then segments on request. */
        answer.kind = RIG_CO_SDO_UPLOAD_SEGMENTED;
        answer.value = (uint32_t)strlen(RIG_CAN_DRIVE_NAME);
        d->segment_active = true;
        d->segment_toggle = false;
        d->segment_offset = 0;
        sdo_answer(d, &answer, out);
        return;
    }
    if (req.kind == RIG_CO_SDO_UPLOAD_REQUEST) {
        answer.kind = RIG_CO_SDO_UPLOAD_RESPONSE;
        answer.size = o->size;
        answer.value = read_object(d, o);
        sdo_answer(d, &answer, out);
        return;
    }
    if (o->rw == RO) {
        sdo_abort(d, req.index, req.subindex, RIG_CO_SDO_ABORT_READ_ONLY, out);
        return;
    }
    /* An unsized expedited download (CiA 301 allows it) carries 4 bytes: the object's own
     * length of them counts. */
    if (req.size_indicated && req.size != o->size) {
        sdo_abort(d, req.index, req.subindex, RIG_CO_SDO_ABORT_LENGTH, out);
        return;
    }
    uint32_t value = o->size < 4 ? req.value & ((1u << (8u * o->size)) - 1u) : req.value;
    uint32_t abort_code = write_object(d, o, value);
    if (abort_code != 0) {
        sdo_abort(d, req.index, req.subindex, abort_code, out);
        return;
    }
    answer.kind = RIG_CO_SDO_DOWNLOAD_RESPONSE;
    sdo_answer(d, &answer, out);
}

/* ---- NMT, PDO, SYNC ---- */

static void handle_nmt(rig_can_drive *d, const rig_can_frame *f, uint64_t now_us,
                       rig_can_outbox *out)
{
    if (f->len != 2) {
        d->stats.malformed++;
        return;
    }
    if (f->data[1] != 0 && f->data[1] != d->config.node_id) {
        return;
    }
    switch (f->data[0]) {
    case RIG_CO_NMT_START:
        d->nmt = RIG_CO_NMT_STATE_OPERATIONAL;
        break;
    case RIG_CO_NMT_STOP:
        d->nmt = RIG_CO_NMT_STATE_STOPPED;
        break;
    case RIG_CO_NMT_PRE_OPERATIONAL:
        d->nmt = RIG_CO_NMT_STATE_PRE_OPERATIONAL;
        break;
    case RIG_CO_NMT_RESET_NODE:
        boot(d, now_us, true, out);
        break;
    case RIG_CO_NMT_RESET_COMMUNICATION:
        boot(d, now_us, false, out);
        break;
    default:
        d->stats.malformed++;
        break;
    }
}

/* One malformed frame of a rotating kind: what a buggy or hostile node might send. */
static void send_garbage(rig_can_drive *d, rig_can_outbox *out)
{
    rig_can_frame f;
    uint8_t node = d->config.node_id;
    memset(&f, 0, sizeof f);
    switch (d->garbage_kind++ % 8u) {
    case 0: /* a TPDO that is too short */
        f.id = RIG_CO_COB_TPDO1 + node;
        f.len = 3;
        break;
    case 1: /* an EMCY that is too short: must not be taken for a fault */
        f.id = RIG_CO_COB_EMCY + node;
        f.len = 2;
        f.data[0] = 0x10;
        break;
    case 2: /* a heartbeat with an undefined state */
        f.id = RIG_CO_COB_HEARTBEAT + node;
        f.len = 1;
        f.data[0] = 0x42;
        break;
    case 3: /* an SDO response nobody asked for */
        f.id = RIG_CO_COB_SDO_TX + node;
        f.len = 8;
        f.data[0] = 0x60;
        f.data[1] = 0x00;
        f.data[2] = 0x20;
        break;
    case 4: /* an SDO response with a segmented command byte */
        f.id = RIG_CO_COB_SDO_TX + node;
        f.len = 8;
        f.data[0] = 0x00;
        break;
    case 5: /* a remote request on the TPDO identifier */
        f.id = RIG_CO_COB_TPDO1 + node;
        f.flags = RIG_CAN_FLAG_RTR;
        f.len = 6;
        break;
    case 6: /* an extended identifier */
        f.id = 0x1ABCDE00u + node;
        f.flags = RIG_CAN_FLAG_EFF;
        f.len = 8;
        break;
    default: /* an identifier outside the pre-defined set, too long a heartbeat */
        f.id = RIG_CO_COB_HEARTBEAT + node;
        f.len = 4;
        break;
    }
    d->stats.garbage++;
    send(d, &f, out);
}

static bool after(uint32_t syncs, uint32_t threshold)
{
    return threshold != 0 && syncs >= threshold;
}

static void flush_late(rig_can_drive *d, rig_can_outbox *out)
{
    uint32_t kept = 0;
    for (uint32_t i = 0; i < d->late_count; i++) {
        if (d->late_due[i] <= d->stats.syncs) {
            send(d, &d->late[i], out);
        } else {
            d->late[kept] = d->late[i];
            d->late_due[kept] = d->late_due[i];
            kept++;
        }
    }
    d->late_count = kept;
}

/* TPDO1 as mapped now, or false if it is disabled or not due on this SYNC. */
static bool encode_tpdo(const rig_can_drive *d, rig_can_frame *f)
{
    const rig_can_drive_pdo *p = &d->tpdo;
    uint8_t type = p->transmission;
    if ((p->cob_id & RIG_CO_PDO_COB_INVALID) || type > 240u ||
        (type > 1u && d->stats.syncs % type != 0)) {
        return false;
    }
    memset(f, 0, sizeof *f);
    f->id = p->cob_id & 0x7FFu;
    for (uint8_t k = 0; k < p->count; k++) {
        bool known;
        const object *o = find_object((uint16_t)(p->entry[k] >> 16), 0, &known);
        uint32_t v = o != NULL ? read_object(d, o) : 0u;
        uint8_t bytes = (uint8_t)((p->entry[k] & 0xFFu) / 8u);
        for (uint8_t b = 0; b < bytes && f->len < RIG_CAN_MAX_DLEN; b++) {
            f->data[f->len++] = (uint8_t)(v >> (8u * b));
        }
    }
    return true;
}

static void answer_sync(rig_can_drive *d, rig_can_outbox *out)
{
    rig_can_frame f;
    if (!encode_tpdo(d, &f)) {
        return;
    }
    d->stats.answers++;
    const rig_can_drive_faults *inj = &d->faults;
    if (inj->drop_every != 0 && d->stats.answers % inj->drop_every == 0) {
        d->stats.dropped++;
        return;
    }
    if (after(d->stats.syncs, inj->late_after) && inj->late_cycles > 0) {
        if (d->late_count < RIG_CAN_DRIVE_LATE_MAX) {
            d->late[d->late_count] = f;
            d->late_due[d->late_count] = d->stats.syncs + inj->late_cycles;
            d->late_count++;
            d->stats.delayed++;
        } else {
            d->stats.dropped++;
        }
        return;
    }
    send(d, &f, out);
}

/* Quick stop: the setpoint decelerates from its speed along 0x6085 to rest; once the joint
 * is at a standstill too, 0x605A says whether the drive stays in quick stop active (5..8) or
 * disables (1..4). */
static void quick_stop_ramp(rig_can_drive *d, double period)
{
    double dv = (double)d->quick_stop_decel / fabs(d->config.counts_per_rad) * period;
    double v = d->setpoint_velocity;
    v = fabs(v) <= dv ? 0.0 : v - copysign(dv, v);
    d->setpoint += 0.5 * (v + d->setpoint_velocity) * period;
    d->setpoint_velocity = v;
    rig_plant_step_position(&d->plant, d->setpoint);
    d->hold = d->setpoint;
    if (v == 0.0 && fabs(d->plant.velocity) < STANDSTILL) {
        d->ramping = false;
        if (d->quick_stop_option <= 4) {
            d->state = RIG_CIA402_SWITCH_ON_DISABLED;
        }
    }
}

/* Returns true when the following error has been over the window 0x6065 for longer than
 * 0x6066: the drive faults. */
static bool advance_plant(rig_can_drive *d)
{
    double cpr = d->config.counts_per_rad;
    double period = rig_can_drive_period_s(d);
    if (d->state == RIG_CIA402_OPERATION_ENABLED && d->mode == RIG_CO_MODE_CSP) {
        double u = rig_can_counts_to_rad(d->target, cpr);
        d->setpoint_velocity = period > 0.0 ? (u - d->setpoint) / period : 0.0;
        d->setpoint = u;
        rig_plant_step_position(&d->plant, u);
        d->hold = u;
        double error = fabs(u - d->plant.position) * fabs(cpr);
        if (d->following_window != FOLLOWING_OFF && error > (double)d->following_window) {
            d->following_over_us += (uint32_t)(period * 1e6 + 0.5);
        } else {
            d->following_over_us = 0;
        }
        d->following_error = d->following_over_us > 0 &&
                             d->following_over_us > (uint32_t)d->following_time_ms * 1000u;
        return d->following_error;
    }
    if (d->state == RIG_CIA402_QUICK_STOP_ACTIVE && d->ramping) {
        quick_stop_ramp(d, period);
    } else if (d->state == RIG_CIA402_OPERATION_ENABLED ||
               d->state == RIG_CIA402_QUICK_STOP_ACTIVE) {
        rig_plant_step_position(&d->plant, d->hold); /* hold where it was told last */
    } else {
        rig_plant_step_velocity(&d->plant, 0.0); /* no torque: the velocity loop brakes */
    }
    return false;
}

static void handle_sync(rig_can_drive *d, const rig_can_frame *f, rig_can_outbox *out)
{
    if (f->len > 1) {
        d->stats.malformed++;
        return;
    }
    if (d->nmt != RIG_CO_NMT_STATE_OPERATIONAL) {
        return; /* PDOs only in OPERATIONAL */
    }
    d->stats.syncs++;
    d->sync_counter = f->len == 1 ? f->data[0] : 0u; /* echoed by 0x2001 in this SYNC's TPDO */
    const rig_can_drive_faults *inj = &d->faults;
    uint32_t n = d->stats.syncs;
    if (inj->silent_after != 0 && n == inj->silent_after) {
        d->silent = true;
    }
    if (inj->mute_heartbeat_after != 0 && n == inj->mute_heartbeat_after) {
        d->heartbeat_muted = true;
    }

    /* The RPDO received since the last SYNC takes effect now. */
    d->switched_on_syncs = d->state == RIG_CIA402_SWITCHED_ON ? d->switched_on_syncs + 1 : 0;
    if (d->rpdo_pending) {
        rig_cia402_state before = d->state;
        d->state = rig_cia402_drive_transition(d->state, d->rpdo_controlword, d->controlword);
        if (before == RIG_CIA402_SWITCHED_ON && d->state == RIG_CIA402_OPERATION_ENABLED &&
            d->switched_on_syncs <= inj->enable_delay) {
            d->state = RIG_CIA402_SWITCHED_ON; /* the brake is not released yet */
        }
        d->controlword = d->rpdo_controlword;
        if (d->state == RIG_CIA402_OPERATION_ENABLED) {
            d->target = d->rpdo_target;
        }
        if (before == RIG_CIA402_FAULT && d->state != RIG_CIA402_FAULT) {
            d->error_code = 0;
            send_emcy(d, 0, out); /* "error reset": the fault has cleared */
        }
        if (before == RIG_CIA402_OPERATION_ENABLED && d->state == RIG_CIA402_QUICK_STOP_ACTIVE) {
            /* From the setpoint's speed along the ramp (option 0: no ramp, disabled now). */
            d->ramping = d->quick_stop_option != 0;
            if (!d->ramping) {
                d->state = RIG_CIA402_SWITCH_ON_DISABLED;
            }
        }
        d->rpdo_pending = false;
    }
    if (d->state == RIG_CIA402_NOT_READY || d->state == RIG_CIA402_FAULT_REACTION_ACTIVE) {
        d->state = rig_cia402_drive_transition(d->state, 0, 0);
    }

    if (inj->fault_after != 0 && n == inj->fault_after) {
        raise_fault(d, inj->fault_code, out);
    }
    if (inj->warning_after != 0 && n == inj->warning_after) {
        rig_can_frame w;
        if (rig_co_encode_emcy(&w, d->config.node_id, inj->warning_code, 0x00u) == RIG_CO_OK) {
            d->stats.emcys++;
            send(d, &w, out);
        }
    }
    if (inj->error_after != 0 && n == inj->error_after) {
        d->error_code = inj->error_code;
        send_emcy(d, inj->error_code, out); /* error register bit 0 set; still enabled */
    }
    if (advance_plant(d)) {
        raise_fault(d, EMCY_FOLLOWING_ERROR, out); /* 0x6065/0x6066: the fault reaction */
    }
    if (inj->following_error_after != 0 && n >= inj->following_error_after &&
        d->state == RIG_CIA402_OPERATION_ENABLED) {
        d->following_error = true;
    }
    flush_late(d, out);
    answer_sync(d, out);
    if (inj->garbage_every != 0 && n % inj->garbage_every == 0) {
        send_garbage(d, out);
    }
}

/* RPDO1 as mapped now: its controlword and target, latched for the next SYNC. */
static void handle_rpdo(rig_can_drive *d, const rig_can_frame *f, rig_can_outbox *out)
{
    if (d->nmt != RIG_CO_NMT_STATE_OPERATIONAL) {
        d->stats.unexpected++;
        return;
    }
    const rig_can_drive_pdo *p = &d->rpdo;
    uint32_t bits = 0;
    for (uint8_t k = 0; k < p->count; k++) {
        bits += p->entry[k] & 0xFFu;
    }
    if (f->len < bits / 8u) {
        d->stats.short_rpdos++;
        send_emcy(d, EMCY_PDO_LENGTH, out); /* CiA 301: not processed, length error */
        return;
    }
    uint16_t cw = d->rpdo_pending ? d->rpdo_controlword : d->controlword;
    int32_t target = d->rpdo_pending ? d->rpdo_target : d->target;
    uint8_t at = 0;
    for (uint8_t k = 0; k < p->count; k++) {
        uint16_t index = (uint16_t)(p->entry[k] >> 16);
        uint8_t bytes = (uint8_t)((p->entry[k] & 0xFFu) / 8u);
        if (index == RIG_CO_OBJ_CONTROLWORD) {
            cw = rig_co_get_u16(&f->data[at]);
        } else if (index == RIG_CO_OBJ_TARGET_POSITION) {
            target = bits_i32(rig_co_get_u32(&f->data[at]));
        }
        at = (uint8_t)(at + bytes);
    }
    d->rpdo_pending = true;
    d->rpdo_controlword = cw;
    d->rpdo_target = target;
}

void rig_can_drive_receive(rig_can_drive *d, const rig_can_frame *f, uint64_t now_us,
                           rig_can_outbox *out)
{
    if (!rig_co_is_base_data_frame(f)) {
        return; /* error frames, RTR and extended frames: none is for a CiA 402 slave */
    }
    uint8_t node = d->config.node_id;
    if (f->id == RIG_CO_COB_NMT) {
        d->stats.rx_frames++;
        handle_nmt(d, f, now_us, out);
    } else if (f->id == RIG_CO_COB_SYNC) {
        d->stats.rx_frames++;
        handle_sync(d, f, out);
    } else if (!(d->rpdo.cob_id & RIG_CO_PDO_COB_INVALID) && f->id == (d->rpdo.cob_id & 0x7FFu)) {
        d->stats.rx_frames++;
        handle_rpdo(d, f, out);
    } else if (f->id == RIG_CO_COB_SDO_RX + node) {
        d->stats.rx_frames++;
        serve_sdo(d, f, out);
    } else if (d->consumer != 0 && f->id == RIG_CO_COB_HEARTBEAT + ((d->consumer >> 16) & 0x7Fu)) {
        d->consumer_armed = true;
        d->consumer_lost = false;
        d->consumer_last_us = now_us;
    }
}

static uint64_t consumer_deadline_us(const rig_can_drive *d)
{
    return d->consumer_last_us + (uint64_t)(d->consumer & 0xFFFFu) * 1000u;
}

/* The master's heartbeat is lost: EMCY, and in operation enabled the abort connection
 * option. Without the master there are no SYNCs, so a quick-stop ramp ends at once. */
static void heartbeat_event(rig_can_drive *d, rig_can_outbox *out)
{
    d->consumer_lost = true;
    d->stats.heartbeat_events++;
    if (d->state == RIG_CIA402_OPERATION_ENABLED && d->abort_connection == 1) {
        raise_fault(d, RIG_CO_EMCY_HEARTBEAT, out); /* its EMCY says why */
        return;
    }
    send_emcy(d, RIG_CO_EMCY_HEARTBEAT, out);
    if (d->state != RIG_CIA402_OPERATION_ENABLED) {
        return;
    }
    d->hold = d->plant.position;
    if (d->abort_connection == 2) {
        d->state = RIG_CIA402_SWITCH_ON_DISABLED;
    } else if (d->abort_connection == 3) {
        d->state = d->quick_stop_option >= 5 ? RIG_CIA402_QUICK_STOP_ACTIVE
                                             : RIG_CIA402_SWITCH_ON_DISABLED;
    }
}

void rig_can_drive_poll(rig_can_drive *d, uint64_t now_us, rig_can_outbox *out)
{
    if (d->consumer_armed && !d->consumer_lost && (d->consumer & 0xFFFFu) != 0 &&
        now_us > consumer_deadline_us(d)) {
        heartbeat_event(d, out);
    }
    if (d->heartbeat_ms == 0 || d->nmt == RIG_CO_NMT_STATE_BOOTUP) {
        return;
    }
    if (now_us >= d->next_heartbeat_us) {
        if (!d->heartbeat_muted) {
            rig_can_frame f;
            (void)rig_co_encode_heartbeat(&f, d->config.node_id, d->nmt);
            send(d, &f, out);
        }
        /* Keep the cadence, but never try to catch up a backlog after a stall. */
        d->next_heartbeat_us += (uint64_t)d->heartbeat_ms * 1000u;
        if (d->next_heartbeat_us <= now_us) {
            d->next_heartbeat_us = now_us + (uint64_t)d->heartbeat_ms * 1000u;
        }
    }
}

uint64_t rig_can_drive_next_event_us(const rig_can_drive *d, uint64_t now_us)
{
    uint64_t wait = UINT64_MAX;
    if (d->heartbeat_ms != 0) {
        wait = d->next_heartbeat_us > now_us ? d->next_heartbeat_us - now_us : 0;
    }
    if (d->consumer_armed && !d->consumer_lost && (d->consumer & 0xFFFFu) != 0) {
        uint64_t due = consumer_deadline_us(d) + 1u;
        uint64_t w = due > now_us ? due - now_us : 0;
        wait = w < wait ? w : wait;
    }
    return wait;
}
