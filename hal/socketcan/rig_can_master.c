#include "rig_can_master.h"

#include <float.h>
#include <math.h>
#include <string.h>

#include "rig_canopen.h"

void rig_can_master_config_defaults(rig_can_master_config *config)
{
    config->heartbeat_producer_ms = 100;
    config->heartbeat_timeout_ms = 350; /* three and a half periods of the producer */
    config->master_node_id = 127;
    config->master_heartbeat_ms = 100;
    config->drive_consumer_timeout_ms = 350;
    config->silent_cycles = 10;
    config->boot_timeout_ms = 2000;
    config->sdo_timeout_ms = 500;
    config->enable_timeout_ms = 2000;
    config->fault_reset_attempts = 2;
    config->late_limit = 3;
}

int rig_can_interpolation_period(uint32_t period_us, uint8_t *value, int8_t *index)
{
    if (period_us >= 1 && period_us <= 255) {
        *value = (uint8_t)period_us;
        *index = -6;
        return 0;
    }
    if (period_us % 1000u == 0 && period_us / 1000u >= 1 && period_us / 1000u <= 255) {
        *value = (uint8_t)(period_us / 1000u);
        *index = -3;
        return 0;
    }
    return -1;
}

uint32_t rig_can_quick_stop_decel(double accel_limit, double counts_per_rad)
{
    if (!(accel_limit > 0.0 && accel_limit <= DBL_MAX)) {
        return 0u; /* none, a negative one, NaN, infinity: no ramp */
    }
    double v = accel_limit * fabs(counts_per_rad);
    if (!(v < 4294967296.0)) {
        return UINT32_MAX; /* and NaN: a scale the master refuses anyway */
    }
    uint32_t q = (uint32_t)v; /* rounded down: v is positive */
    return q > 0u ? q : 1u;
}

int32_t rig_can_rad_to_counts(double rad, double counts_per_rad, int32_t fallback)
{
    double c = rad * counts_per_rad;
    if (!isfinite(c)) {
        return fallback;
    }
    if (c >= 2147483647.0) {
        return INT32_MAX;
    }
    if (c <= -2147483648.0) {
        return INT32_MIN;
    }
    return (int32_t)lround(c);
}

double rig_can_counts_to_rad(int32_t counts, double counts_per_rad)
{
    return (double)counts / counts_per_rad;
}

int rig_can_scale_init(rig_can_scale *scale, double factor)
{
    if (!isfinite(factor) || factor == 0.0) {
        return -1;
    }
    /* |factor| = f 2^e, f in [0.5, 1), by halving and doubling (exact: powers of two; at most
     * 1100 steps, at init), rather than frexp and ldexp, which would bring scalbn. */
    double f = fabs(factor);
    int e = 0;
    while (f >= 1.0) {
        f *= 0.5;
        e++;
    }
    while (f < 0.5) {
        f *= 2.0;
        e--;
    }
    scale->mantissa = (uint64_t)(f * 18446744073709551616.0); /* exact: in [2^63, 2^64) */
    scale->shift = 64 - e;
    scale->negative = factor < 0.0;
    return 0;
}

void rig_can_scale_invert(rig_can_scale *inverse, const rig_can_scale *scale)
{
    /* 1 / (M 2^-shift) = (2^127 / M) 2^(shift - 127), with M in [2^63, 2^64): the quotient is
     * in (2^63, 2^64], by restoring long division, 64 steps (init only). The dividend's top 64
     * bits are 2^63, below M unless M = 2^63 (a power of two: the inverse is one too). */
    uint64_t m = scale->mantissa, r = (uint64_t)1 << 63, q = 0;
    inverse->negative = scale->negative;
    if (m == r) {
        inverse->mantissa = r;
        inverse->shift = 126 - scale->shift;
        return;
    }
    for (int i = 0; i < 64; i++) {
        uint64_t carry = r >> 63;
        r <<= 1;
        q <<= 1;
        if (carry != 0u || r >= m) {
            r -= m; /* the true remainder is below 2m: modulo 2^64 it is exact */
            q |= 1u;
        }
    }
    inverse->shift = 127 - scale->shift;
    if (r >= m - r) { /* to nearest */
        q++;
        if (q == 0u) { /* 2^64: one bit more */
            q = (uint64_t)1 << 63;
            inverse->shift--;
        }
    }
    inverse->mantissa = q;
}

/* a * b as 128 bits (hi, lo), from four 32 x 32 -> 64-bit products. */
static void mul_64x64(uint64_t a, uint64_t b, uint64_t *hi, uint64_t *lo)
{
    uint64_t a0 = (uint32_t)a, a1 = a >> 32, b0 = (uint32_t)b, b1 = b >> 32;
    uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
    uint64_t mid = (p00 >> 32) + (uint32_t)p01 + (uint32_t)p10; /* < 3 * 2^32: no carry out */
    *lo = (mid << 32) | (uint32_t)p00;
    *hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
}

int64_t rig_can_scale_apply(const rig_can_scale *s, int64_t x, uint64_t low_limit,
                            uint64_t high_limit)
{
    bool negative = (x < 0) != s->negative;
    uint64_t limit = negative ? low_limit : high_limit;
    uint64_t magnitude = x < 0 ? 0u - (uint64_t)x : (uint64_t)x;
    uint64_t q;
    if (magnitude == 0u || s->mantissa == 0u) {
        q = 0u;
    } else if (s->shift <= 0) {
        q = UINT64_MAX; /* at least 2^63: saturates */
    } else if (s->shift >= 128) {
        q = 0u; /* the product is below 2^128 * 2^-1: rounds to 0 */
    } else {
        uint64_t hi, lo;
        mul_64x64(magnitude, s->mantissa, &hi, &lo);
        /* + half of the last place kept, then the shift: rounding to nearest, halves away from
         * zero (as lround); the product is below 2^128 - 2^127, so the add cannot wrap. */
        int half = s->shift - 1;
        if (half < 64) {
            uint64_t add = (uint64_t)1 << half;
            lo += add;
            hi += lo < add;
        } else {
            hi += (uint64_t)1 << (half - 64);
        }
        if (s->shift >= 64) {
            q = hi >> (s->shift - 64);
        } else {
            q = (hi >> s->shift) != 0u ? UINT64_MAX : (lo >> s->shift) | (hi << (64 - s->shift));
        }
    }
    if (q > limit) {
        q = limit;
    }
    return negative ? -(int64_t)q : (int64_t)q; /* limits below 2^63: no overflow */
}

int32_t rig_can_pos_to_counts(const rig_can_scale *to_counts, rig_pos position)
{
    return (int32_t)rig_can_scale_apply(to_counts, position, (uint64_t)INT32_MAX + 1u,
                                        (uint64_t)INT32_MAX);
}

rig_pos rig_can_counts_to_pos(const rig_can_scale *to_pos, int32_t counts)
{
    return rig_can_scale_apply(to_pos, counts, (uint64_t)RIG_POS_MAX, (uint64_t)RIG_POS_MAX);
}

/* The start-up plan is not stored: 6 axes of 32 requests would be 3 KB of a generator's RAM.
 * plan_start_up builds it again, from the configuration, each time one request is wanted (at
 * each step of an axis' start-up, one at most per axis and cycle: in the tick's context on a
 * generator, during the bring-up or a reset's replay of it, never while the axis is
 * operational), and the sink keeps only that one. */
typedef struct plan_sink {
    uint8_t wanted; /* the request kept */
    uint8_t length; /* the requests so far */
    rig_can_sdo_step step;
} plan_sink;

static void plan_put(plan_sink *s, rig_can_sdo_step step)
{
    if (s->length < RIG_CAN_SDO_STEPS_MAX) {
        if (s->length == s->wanted) {
            s->step = step;
        }
        s->length++;
    }
}

static void plan_write(plan_sink *s, uint16_t index, uint8_t subindex, uint8_t size,
                       uint32_t value)
{
    plan_put(s, (rig_can_sdo_step){value, 0, index, subindex, size, false, false});
}

static void plan_text(plan_sink *s, uint16_t index, uint8_t subindex)
{
    plan_put(s, (rig_can_sdo_step){.index = index, .subindex = subindex, .text = true});
}

static void plan_check(plan_sink *s, uint16_t index, uint8_t subindex, uint32_t value,
                       uint32_t mask)
{
    plan_put(s, (rig_can_sdo_step){value & mask, mask, index, subindex, 0, true, false});
}

/* One PDO (its communication and mapping objects), configured as CiA 301 says a mapping is
 * changed, or read back. Bit 30 of a COB-ID (no remote request) is the drive's own choice. */
static void plan_pdo(plan_sink *s, rig_can_pdo_setup setup, uint16_t comm, uint16_t map,
                     uint32_t cob, const uint32_t *entry, uint8_t count)
{
    if (setup == RIG_CAN_PDO_VERIFY) {
        plan_check(s, comm, 1, cob, ~RIG_CO_PDO_COB_NO_RTR);
        plan_check(s, comm, 2, RIG_CO_PDO_SYNC_EVERY, 0xFFu);
        plan_check(s, map, 0, count, 0xFFu);
        for (uint8_t k = 0; k < count; k++) {
            plan_check(s, map, (uint8_t)(k + 1), entry[k], 0xFFFFFFFFu);
        }
        return;
    }
    plan_write(s, comm, 1, 4, RIG_CO_PDO_COB_INVALID | cob);
    plan_write(s, map, 0, 1, 0);
    for (uint8_t k = 0; k < count; k++) {
        plan_write(s, map, (uint8_t)(k + 1), 4, entry[k]);
    }
    plan_write(s, map, 0, 1, count);
    plan_write(s, comm, 2, 1, RIG_CO_PDO_SYNC_EVERY);
    plan_write(s, comm, 1, 4, cob);
}

/* The SDO requests of one axis' start-up, in order (see the header). */
static void plan_start_up(const rig_can_master_config *c, const rig_can_axis_config *ac,
                          plan_sink *s)
{
    uint8_t node = ac->node_id;
    static const uint32_t rpdo[] = {RIG_CO_MAP_ENTRY(RIG_CO_OBJ_CONTROLWORD, 0, 16),
                                    RIG_CO_MAP_ENTRY(RIG_CO_OBJ_TARGET_POSITION, 0, 32)};
    const uint32_t tpdo[] = {RIG_CO_MAP_ENTRY(RIG_CO_OBJ_STATUSWORD, 0, 16),
                             RIG_CO_MAP_ENTRY(RIG_CO_OBJ_POSITION_ACTUAL, 0, 32), c->cycle_echo};
    uint8_t pv = 0;
    int8_t pi = 0;
    (void)rig_can_interpolation_period(c->period_us, &pv, &pi);
    plan_text(s, RIG_CO_OBJ_DEVICE_NAME, 0); /* for the log: which drive this is */
    if (c->device_type != 0) {
        plan_check(s, RIG_CO_OBJ_DEVICE_TYPE, 0, c->device_type, 0xFFFFFFFFu);
    }
    for (uint8_t k = 0; k < 4; k++) {
        if (c->identity_check & (1u << k)) {
            plan_check(s, RIG_CO_OBJ_IDENTITY, (uint8_t)(k + 1), c->identity[k], 0xFFFFFFFFu);
        }
    }
    if (c->sync_counter != 0) {
        plan_write(s, RIG_CO_OBJ_SYNC_OVERFLOW, 0, 1, c->sync_counter);
    }
    plan_pdo(s, c->pdo_setup, RIG_CO_OBJ_RPDO1_COMM, RIG_CO_OBJ_RPDO1_MAP,
             RIG_CO_COB_RPDO1 + node, rpdo, 2);
    plan_pdo(s, c->pdo_setup, RIG_CO_OBJ_TPDO1_COMM, RIG_CO_OBJ_TPDO1_MAP,
             RIG_CO_COB_TPDO1 + node, tpdo, c->cycle_echo != 0 ? 3 : 2);
    plan_write(s, RIG_CO_OBJ_MODES_OF_OPERATION, 0, 1, (uint32_t)RIG_CO_MODE_CSP);
    plan_check(s, RIG_CO_OBJ_MODES_DISPLAY, 0, (uint32_t)RIG_CO_MODE_CSP, 0xFFu);
    plan_write(s, RIG_CO_OBJ_INTERPOLATION_PERIOD, 1, 1, pv);
    plan_write(s, RIG_CO_OBJ_INTERPOLATION_PERIOD, 2, 1, (uint8_t)pi); /* the i8 as its byte */
    plan_write(s, RIG_CO_OBJ_HEARTBEAT_PRODUCER, 0, 2, c->heartbeat_producer_ms);
    if (c->master_heartbeat_ms > 0) {
        plan_write(s, RIG_CO_OBJ_ABORT_CONNECTION, 0, 2,
                   (uint32_t)RIG_CO_ABORT_CONNECTION_QUICK_STOP);
        plan_write(s, RIG_CO_OBJ_QUICK_STOP_OPTION, 0, 2,
                   (uint32_t)RIG_CO_QUICK_STOP_TO_DISABLED);
        plan_write(s, RIG_CO_OBJ_HEARTBEAT_CONSUMER, 1, 4,
                   (uint32_t)c->master_node_id << 16 | c->drive_consumer_timeout_ms);
    }
    /* The ramp of every stop the master leaves to the drive: the fault's and the halt's quick
     * stop, the fatal path's, the consumer's 0x6007 (which acts only in operation enabled, so
     * after the consumer is armed is soon enough). Last, so one call: between 0x605A and
     * 0x1016:01 the compiler makes it two, 12 B more on the M4. Then read back: a drive that
     * took the write but keeps another ramp (clamped to its own range, or in other units)
     * would stop faster than the joint's limit, or longer than the plan's stop reserve. */
    plan_write(s, RIG_CO_OBJ_QUICK_STOP_DECEL, 0, 4, ac->quick_stop_decel);
    plan_check(s, RIG_CO_OBJ_QUICK_STOP_DECEL, 0, ac->quick_stop_decel, 0xFFFFFFFFu);
}

/* Request k of axis a's start-up in *out; -1 past its end. */
int rig_can_master_plan_step(const rig_can_master *m, int a, uint8_t k, rig_can_sdo_step *out)
{
    plan_sink s = {.wanted = k, .length = 0, .step = {0}};
    if (a < 0 || a >= (int)m->config.axis_count) {
        *out = s.step;
        return -1;
    }
    plan_start_up(&m->config, &m->config.axis[a], &s);
    *out = s.step;
    return k < s.length ? 0 : -1;
}

static uint8_t plan_length(const rig_can_master *m, int a)
{
    plan_sink s = {.wanted = UINT8_MAX, .length = 0, .step = {0}};
    plan_start_up(&m->config, &m->config.axis[a], &s);
    return s.length;
}

int rig_can_master_config_check(const rig_can_master_config *config)
{
    uint8_t v;
    int8_t i;
    if (config->axis_count < 1 || config->axis_count > RIG_MAX_JOINTS ||
        config->silent_cycles < 1 || rig_can_interpolation_period(config->period_us, &v, &i)) {
        return RIG_CAN_ERR_CONFIG;
    }
    if (config->sync_counter == 1 || config->sync_counter > RIG_CO_SYNC_COUNTER_MAX ||
        config->late_limit < 1 ||
        (config->cycle_echo != 0 && (config->sync_counter == 0 ||
                                     (config->cycle_echo & 0xFFu) != 8u))) {
        return RIG_CAN_ERR_CONFIG;
    }
    if (config->master_heartbeat_ms > 0 &&
        (config->master_node_id < RIG_CO_NODE_MIN || config->master_node_id > RIG_CO_NODE_MAX ||
         config->drive_consumer_timeout_ms <= config->master_heartbeat_ms)) {
        return RIG_CAN_ERR_CONFIG;
    }
    for (uint16_t a = 0; a < config->axis_count; a++) {
        const rig_can_axis_config *ax = &config->axis[a];
        rig_can_scale scale;
        if (ax->node_id < RIG_CO_NODE_MIN || ax->node_id > RIG_CO_NODE_MAX ||
            rig_can_scale_init(&scale, ax->counts_per_rad) != 0 || ax->quick_stop_decel == 0u) {
            return RIG_CAN_ERR_CONFIG;
        }
        for (uint16_t b = 0; b < a; b++) {
            if (config->axis[b].node_id == ax->node_id) {
                return RIG_CAN_ERR_CONFIG;
            }
        }
        if (config->master_heartbeat_ms > 0 && ax->node_id == config->master_node_id) {
            return RIG_CAN_ERR_CONFIG;
        }
    }
    return RIG_CAN_OK;
}

int rig_can_master_init(rig_can_master *master, const rig_can_master_config *config)
{
    if (rig_can_master_config_check(config) != RIG_CAN_OK) {
        return RIG_CAN_ERR_CONFIG;
    }
    memset(master, 0, sizeof *master);
    master->config = *config;
    master->fault_axis = -1;
    for (uint16_t a = 0; a < config->axis_count; a++) {
        /* counts per rig_pos step: counts_per_rad 2^-32 (the exact scale, shifted), and its
         * inverse */
        rig_can_scale scale;
        (void)rig_can_scale_init(&scale, config->axis[a].counts_per_rad);
        rig_can_scale_invert(&master->to_pos[a], &scale);
        master->to_pos[a].shift -= 32;
        master->to_counts[a] = scale;
        master->to_counts[a].shift += 32;
        master->axis[a].plan_length = plan_length(master, a);
    }
    return RIG_CAN_OK;
}

static void enter_phase(rig_can_master *m, rig_can_axis *ax, rig_can_axis_phase phase)
{
    ax->phase = phase;
    ax->phase_since_us = m->now_us;
}

static void axis_fault(rig_can_master *m, int a, rig_can_fault_reason reason, uint32_t detail)
{
    rig_can_axis *ax = &m->axis[a];
    if (ax->fault == RIG_CAN_FAULT_NONE) {
        ax->fault = reason;
        ax->fault_detail = detail;
        enter_phase(m, ax, RIG_CAN_AXIS_FAULT);
    }
    if (m->fault == RIG_CAN_FAULT_NONE) {
        m->fault = reason;
        m->fault_axis = a;
        m->fault_detail = detail;
        m->fault_cycle = m->cycle;
    }
}

static void bus_fault(rig_can_master *m, rig_can_fault_reason reason)
{
    if (m->fault == RIG_CAN_FAULT_NONE) {
        m->fault = reason;
        m->fault_axis = -1;
        m->fault_detail = 0;
        m->fault_cycle = m->cycle;
    }
}

static int axis_of_node(const rig_can_master *m, uint8_t node)
{
    for (int a = 0; a < (int)m->config.axis_count; a++) {
        if (m->config.axis[a].node_id == node) {
            return a;
        }
    }
    return -1;
}

/* The axis a decoded frame came from, or -1 once it is counted as malformed (rc is not
 * RIG_CO_OK) or unexpected (a node that is not one of ours). */
static int sender_axis(rig_can_master *m, int rc, uint8_t node)
{
    if (rc != RIG_CO_OK) {
        m->stats.malformed++;
        return -1;
    }
    int a = axis_of_node(m, node);
    if (a < 0) {
        m->stats.unexpected++;
    }
    return a;
}

static void receive_error(rig_can_master *m, uint32_t bits)
{
    m->stats.error_frames++;
    if (bits & RIG_CAN_ERR_BUS_OFF) {
        m->bus_off = true;
        bus_fault(m, RIG_CAN_FAULT_BUS_OFF);
    }
    if (bits & RIG_CAN_ERR_PASSIVE) {
        m->stats.error_passive++;
    }
    if (bits & RIG_CAN_ERR_WARNING) {
        m->stats.error_warning++;
    }
    if (bits & RIG_CAN_ERR_NO_ACK) {
        m->stats.no_ack++;
    }
    if (bits & RIG_CAN_ERR_RESTARTED) {
        m->stats.restarted++;
        m->bus_off = false; /* the fault stays latched until reset */
    }
    if (bits & RIG_CAN_ERR_OTHER) {
        m->stats.bus_errors_other++;
    }
}

/* A TPDO of axis a. With the cycle echo, `echo` is the counter of the SYNC it answers
 * (has_echo); cob is its identifier, for a collision's message. */
static void receive_tpdo(rig_can_master *m, int a, uint16_t sw, int32_t actual, bool has_echo,
                         uint8_t echo, uint32_t cob)
{
    rig_can_axis *ax = &m->axis[a];
    if (!ax->started) {
        m->stats.unexpected++; /* PDOs before NMT start: not ours to trust */
        return;
    }
    if (has_echo && echo != m->sync_count) {
        ax->late_replies++; /* it answers an earlier SYNC: its values are old */
        ax->late_this_cycle = true;
        /* Its position is not this cycle's, but its statusword is still the newest word on
         * the drive's state there is: the orderly end walks a drive that is always late down
         * by it (a cycle behind), instead of sending the same step until its timeout. */
        if (!ax->answered) {
            ax->statusword = sw;
        }
        return;
    }
    if (ax->answered) {
        /* Two answers to one SYNC (the echo says so), or two in a cycle that follows an
         * answered one: a late answer comes with a fresh one only after a cycle it missed.
         * Another node sends on this COB-ID. */
        if (has_echo || ax->fresh) {
            axis_fault(m, a, RIG_CAN_FAULT_COB_COLLISION, cob);
        }
        ax->extra_answers++; /* the newest wins */
    } else if (ax->expect_answer) {
        uint64_t rtt = m->now_us > m->sync_sent_us ? m->now_us - m->sync_sent_us : 0u;
        uint32_t us = rtt > UINT32_MAX ? UINT32_MAX : (uint32_t)rtt;
        ax->rtt_min_us = ax->rtt_count == 0 || us < ax->rtt_min_us ? us : ax->rtt_min_us;
        ax->rtt_max_us = us > ax->rtt_max_us ? us : ax->rtt_max_us;
        ax->rtt_sum_us += us;
        ax->rtt_count++;
    }
    ax->answered = true;
    ax->tpdos++;
    ax->statusword = sw;
    ax->actual = actual;
    ax->have_actual = true;
}

static void receive_heartbeat(rig_can_master *m, int a, uint8_t state)
{
    rig_can_axis *ax = &m->axis[a];
    if (state == RIG_CO_NMT_STATE_BOOTUP) {
        /* A boot-up before NMT start: the one awaited, or a drive that reset while being
         * configured (a brown-out, its watchdog), whose objects are back at their defaults:
         * its configuration starts again from the first request, never goes on from where it
         * was (the mapping, the consumer heartbeat and 0x6085 would stay unwritten). */
        bool configuring = (ax->phase == RIG_CAN_AXIS_CONFIGURE ||
                            ax->phase == RIG_CAN_AXIS_START) &&
                           !ax->started && ax->fault == RIG_CAN_FAULT_NONE;
        if (ax->phase == RIG_CAN_AXIS_WAIT_BOOT || configuring) {
            ax->step = 0;
            (void)rig_can_master_plan_step(m, a, 0, &ax->current);
            ax->segmenting = false;
            ax->sdo_pending = false;
            ax->sdo_abort_due = false;
            enter_phase(m, ax, RIG_CAN_AXIS_CONFIGURE);
        } else if (ax->started && ax->fault == RIG_CAN_FAULT_NONE) {
            axis_fault(m, a, RIG_CAN_FAULT_NMT_STATE, state); /* the drive restarted */
        } else {
            m->stats.unexpected++;
        }
        return;
    }
    ax->last_heartbeat_us = m->now_us;
    ax->nmt_state = state;
    if (ax->phase == RIG_CAN_AXIS_OPERATIONAL && state != RIG_CO_NMT_STATE_OPERATIONAL &&
        !m->shutting_down) {
        axis_fault(m, a, RIG_CAN_FAULT_NMT_STATE, state);
    }
}

/* An EMCY: error reset, a warning, or an error (CiA 301: the error register's bit 0,
 * "generic error", is set while any error is present; an EMCY without it is a warning). */
static void receive_emcy(rig_can_master *m, int a, uint16_t code, uint8_t reg)
{
    rig_can_axis *ax = &m->axis[a];
    ax->emcys++;
    ax->last_emcy = code;
    if (code == 0) {
        ax->emcy_error = 0;
        return; /* "error reset or no error": the drive says a fault has cleared */
    }
    if ((reg & 0x01u) == 0) {
        ax->emcy_warnings++; /* logged and counted; the statusword says if it stops */
        ax->last_warning = code;
        return;
    }
    ax->emcy_errors++;
    ax->emcy_error = code; /* until an error reset (EMCY 0x0000) or rig_can_master_reset */
    if (ax->phase == RIG_CAN_AXIS_OPERATIONAL) {
        /* Not a fault yet: the statusword of this cycle says whether the drive went to FAULT
         * (category 0, check_operational) or still follows (a controlled stop, asked of the
         * runtime through rig_can_master_feedback). */
    } else if (ax->fault == RIG_CAN_FAULT_DRIVE_FAULT) {
        /* The statusword said fault first: the EMCY says which. */
        ax->fault = RIG_CAN_FAULT_EMCY;
        ax->fault_detail = code;
        if (m->fault_axis == a && m->fault == RIG_CAN_FAULT_DRIVE_FAULT) {
            m->fault = RIG_CAN_FAULT_EMCY;
            m->fault_detail = code;
        }
    }
    /* During start-up an EMCY is expected from a drive that boots in FAULT: the walk resets it. */
}

static void next_step(rig_can_master *m, rig_can_axis *ax)
{
    ax->step++;
    if (ax->step < ax->plan_length) {
        (void)rig_can_master_plan_step(m, (int)(ax - m->axis), ax->step, &ax->current);
    } else {
        enter_phase(m, ax, RIG_CAN_AXIS_START);
    }
}

static void name_append(rig_can_axis *ax, const uint8_t *bytes, uint8_t n)
{
    for (uint8_t k = 0; k < n && ax->name_length < RIG_CAN_NAME_MAX; k++) {
        uint8_t b = bytes[k];
        if (b == 0) {
            break; /* a NUL-padded string ends at its first NUL */
        }
        ax->name[ax->name_length++] = b >= 0x20 && b < 0x7F ? (char)b : '?';
    }
    ax->name[ax->name_length] = '\0';
}

/* The answer to a text read: at once (expedited, up to 4 bytes), or segment by segment. */
static void receive_text(rig_can_master *m, rig_can_axis *ax, const rig_co_sdo *sdo)
{
    if (sdo->kind == RIG_CO_SDO_UPLOAD_RESPONSE) {
        uint8_t bytes[4];
        rig_co_put_u32(bytes, sdo->value);
        ax->name_length = 0;
        name_append(ax, bytes, sdo->size);
    } else if (sdo->kind == RIG_CO_SDO_UPLOAD_SEGMENTED) {
        ax->segmenting = true;
        ax->toggle = false;
        ax->name_length = 0;
        ax->name[0] = '\0';
        ax->sdo_pending = false; /* the next cycle asks for the first segment */
        return;
    } else if (sdo->kind == RIG_CO_SDO_SEGMENT && sdo->toggle == ax->toggle) {
        name_append(ax, sdo->bytes, sdo->size);
        ax->toggle = !ax->toggle;
        ax->sdo_pending = false;
        if (!sdo->last) {
            return;
        }
        ax->segmenting = false;
    } else {
        m->stats.unexpected++; /* a toggle out of turn: the timeout ends the transfer */
        return;
    }
    ax->sdo_pending = false;
    next_step(m, ax);
}

static void receive_sdo(rig_can_master *m, int a, const rig_co_sdo *sdo)
{
    rig_can_axis *ax = &m->axis[a];
    if (ax->phase != RIG_CAN_AXIS_CONFIGURE || !ax->sdo_pending) {
        m->stats.unexpected++;
        return;
    }
    const rig_can_sdo_step *st = &ax->current;
    bool segment = sdo->kind == RIG_CO_SDO_SEGMENT;
    bool named = sdo->index == st->index && sdo->subindex == st->subindex;
    if ((segment && !ax->segmenting) || (!segment && !named)) {
        m->stats.unexpected++;
        return;
    }
    if (sdo->kind == RIG_CO_SDO_ABORT) {
        ax->sdo_pending = false;
        if (st->text) {
            ax->segmenting = false; /* no name: an optional object */
            ax->name_length = 0;
            ax->name[0] = '\0';
            next_step(m, ax);
            return;
        }
        axis_fault(m, a, RIG_CAN_FAULT_SDO_ABORT, sdo->value);
        return;
    }
    if (st->text) {
        receive_text(m, ax, sdo);
        return;
    }
    rig_co_sdo_kind want = st->check ? RIG_CO_SDO_UPLOAD_RESPONSE : RIG_CO_SDO_DOWNLOAD_RESPONSE;
    if (sdo->kind != want) {
        m->stats.unexpected++;
        return;
    }
    ax->sdo_pending = false;
    if (st->check && (sdo->value & st->mask) != st->value) {
        ax->found = sdo->value;
        axis_fault(m, a, RIG_CAN_FAULT_CONFIG_MISMATCH, (uint32_t)st->index << 8 | st->subindex);
        return;
    }
    next_step(m, ax);
}

void rig_can_master_receive(rig_can_master *m, const rig_can_frame *frame, uint64_t now_us)
{
    m->stats.rx_frames++;
    if (now_us > m->now_us) {
        m->now_us = now_us;
    }
    if (frame->flags & RIG_CAN_FLAG_ERR) {
        receive_error(m, frame->id);
        return;
    }
    if (!rig_co_is_base_data_frame(frame)) {
        m->stats.unexpected++; /* RTR or extended: nothing rig talks */
        return;
    }
    uint8_t node = 0;
    int rc;
    uint16_t word;
    int32_t value;
    uint8_t extra;
    uint8_t state;
    uint8_t reg;
    bool to_server;
    rig_co_sdo sdo;
    int a;

    if ((rc = rig_co_decode_tpdo(frame, &node, &word, &value, &extra)) != RIG_CO_ERR_NOT_MINE) {
        /* With the cycle echo TPDO1 is 7 bytes: the echoed SYNC counter follows. */
        bool echo = m->config.cycle_echo != 0;
        if (rc == RIG_CO_OK && echo && extra < 1) {
            rc = RIG_CO_ERR_MALFORMED;
        }
        if ((a = sender_axis(m, rc, node)) >= 0) {
            m->axis[a].long_tpdos += extra > (echo ? 1u : 0u) ? 1u : 0u;
            receive_tpdo(m, a, word, value, echo, echo ? frame->data[RIG_CO_PDO_LEN] : 0u,
                         frame->id);
        } else if (rc == RIG_CO_OK && m->fault == RIG_CAN_FAULT_NONE) {
            /* A TPDO from a node the master did not map: a second producer in the cell's
             * identifiers, which no PDO of ours may share. */
            bus_fault(m, RIG_CAN_FAULT_COB_COLLISION);
            m->fault_detail = frame->id;
        }
    } else if ((rc = rig_co_decode_heartbeat(frame, &node, &state)) != RIG_CO_ERR_NOT_MINE) {
        if ((a = sender_axis(m, rc, node)) >= 0) {
            receive_heartbeat(m, a, state);
        }
    } else if ((rc = rig_co_decode_emcy(frame, &node, &word, &reg)) != RIG_CO_ERR_NOT_MINE) {
        if ((a = sender_axis(m, rc, node)) >= 0) {
            receive_emcy(m, a, word, reg);
        }
    } else if ((rc = rig_co_decode_sdo(frame, &node, &to_server, &sdo)) != RIG_CO_ERR_NOT_MINE) {
        if ((a = sender_axis(m, rc, node)) >= 0 && to_server) {
            m->stats.unexpected++; /* another client's request */
        } else if (a >= 0) {
            receive_sdo(m, a, &sdo);
        }
    } else {
        m->stats.unexpected++; /* SYNC, NMT, RPDO of another master, unknown identifiers */
    }
}

static bool elapsed_ms(const rig_can_master *m, uint64_t since_us, uint32_t ms)
{
    return m->now_us - since_us > (uint64_t)ms * 1000u;
}

/* The statusword of an OPERATIONAL axis, checked every cycle it answers. */
static void check_operational(rig_can_master *m, int a)
{
    rig_can_axis *ax = &m->axis[a];
    uint16_t sw = ax->statusword;
    rig_cia402_state st = rig_cia402_decode(sw);
    if (sw & RIG_CIA402_SW_FAULT) {
        /* The EMCY that came with it says which fault. */
        if (ax->emcy_error != 0) {
            axis_fault(m, a, RIG_CAN_FAULT_EMCY, ax->emcy_error);
        } else {
            axis_fault(m, a, RIG_CAN_FAULT_DRIVE_FAULT, sw);
        }
    } else if (sw & RIG_CIA402_SW_CSP_FOLLOWING_ERROR) {
        axis_fault(m, a, RIG_CAN_FAULT_FOLLOWING_ERROR, sw);
    } else if (st != RIG_CIA402_OPERATION_ENABLED || !(sw & RIG_CIA402_SW_CSP_TARGET_FOLLOWED)) {
        axis_fault(m, a, RIG_CAN_FAULT_NOT_ENABLED, sw);
    }
}

static void close_axis_cycle(rig_can_master *m, int a)
{
    rig_can_axis *ax = &m->axis[a];
    const rig_can_master_config *c = &m->config;

    ax->fresh = ax->answered;
    if (ax->expect_answer) {
        if (ax->answered) {
            ax->missed_in_row = 0;
        } else {
            ax->missed++;
            ax->missed_in_row++;
        }
    }
    /* A late reply says what the cycles without a timely one were: the drive answers, late
     * (the first of them, the one whose answer is held back, has no reply at all). */
    if (ax->late_this_cycle && !ax->answered) {
        ax->late_in_row = ax->missed_in_row > ax->late_in_row ? ax->missed_in_row
                                                               : ax->late_in_row + 1u;
        if (ax->late_in_row >= c->late_limit && ax->fault == RIG_CAN_FAULT_NONE) {
            axis_fault(m, a, RIG_CAN_FAULT_LATE, ax->late_in_row);
        }
    } else if (ax->answered || !ax->expect_answer) {
        ax->late_in_row = 0;
    }
    ax->late_this_cycle = false;
    if (ax->expect_answer && ax->missed_in_row >= c->silent_cycles &&
        ax->fault == RIG_CAN_FAULT_NONE) {
        axis_fault(m, a, RIG_CAN_FAULT_SILENT, ax->missed_in_row);
    }
    ax->answered = false;

    if (ax->heartbeat_watch && c->heartbeat_timeout_ms > 0 && ax->fault == RIG_CAN_FAULT_NONE &&
        elapsed_ms(m, ax->last_heartbeat_us, c->heartbeat_timeout_ms)) {
        axis_fault(m, a, RIG_CAN_FAULT_HEARTBEAT_LOST, 0);
    }

    switch (ax->phase) {
    case RIG_CAN_AXIS_WAIT_BOOT:
        if (elapsed_ms(m, ax->phase_since_us, c->boot_timeout_ms)) {
            axis_fault(m, a, RIG_CAN_FAULT_BOOT_TIMEOUT, 0);
        }
        break;
    case RIG_CAN_AXIS_CONFIGURE:
        if (ax->sdo_pending && elapsed_ms(m, ax->sdo_sent_us, c->sdo_timeout_ms)) {
            const rig_can_sdo_step *st = &ax->current;
            ax->sdo_pending = false;
            ax->sdo_abort_due = true; /* CiA 301: the client aborts a transfer it gives up */
            axis_fault(m, a, RIG_CAN_FAULT_SDO_TIMEOUT,
                       (uint32_t)st->index << 8 | st->subindex);
        }
        break;
    case RIG_CAN_AXIS_ENABLE:
        if (ax->fresh) {
            uint16_t sw = ax->statusword;
            if (rig_cia402_decode(sw) == RIG_CIA402_OPERATION_ENABLED &&
                (sw & RIG_CIA402_SW_CSP_TARGET_FOLLOWED) &&
                !(sw & RIG_CIA402_SW_CSP_FOLLOWING_ERROR)) {
                enter_phase(m, ax, RIG_CAN_AXIS_OPERATIONAL);
                break;
            }
        }
        if (elapsed_ms(m, ax->phase_since_us, c->enable_timeout_ms)) {
            axis_fault(m, a, RIG_CAN_FAULT_ENABLE_TIMEOUT, ax->statusword);
        }
        break;
    case RIG_CAN_AXIS_OPERATIONAL:
        /* Once the master has a fault, or the runtime halts, it quick-stops every axis
         * itself, and once it shuts down it disables them: none of it is news. */
        if (ax->fresh && m->fault == RIG_CAN_FAULT_NONE && !m->halted && !m->shutting_down) {
            check_operational(m, a);
        }
        break;
    case RIG_CAN_AXIS_RESET:
    case RIG_CAN_AXIS_START:
    case RIG_CAN_AXIS_FAULT:
    default:
        break;
    }
}

void rig_can_master_begin_cycle(rig_can_master *m, uint64_t now_us)
{
    if (now_us > m->now_us) {
        m->now_us = now_us;
    }
    for (int a = 0; a < (int)m->config.axis_count; a++) {
        close_axis_cycle(m, a);
    }
}

int rig_can_master_feedback(const rig_can_master *m, rig_hal_feedback *feedback)
{
    memset(feedback, 0, sizeof *feedback);
    int rc = 0;
    for (int a = 0; a < (int)m->config.axis_count; a++) {
        const rig_can_axis *ax = &m->axis[a];
        if (ax->have_actual) {
            feedback->position[a] = rig_can_counts_to_pos(&m->to_pos[a], ax->actual);
        }
        if (ax->fresh && ax->have_actual) {
            feedback->fresh_mask |= 1u << a;
        }
        if (ax->fault != RIG_CAN_FAULT_NONE) {
            feedback->drive_fault_mask |= 1u << a;
            feedback->drive_fault_code[a] = (uint32_t)ax->fault << 16 | (ax->fault_detail & 0xFFFFu);
            rc = RIG_HAL_ERR_DRIVE;
        } else if (ax->emcy_error != 0 && ax->phase == RIG_CAN_AXIS_OPERATIONAL &&
                   feedback->stop == RIG_HAL_STOP_NONE) {
            /* An EMCY error while the drive stays enabled: a controlled stop. */
            feedback->stop = RIG_HAL_STOP_CONTROLLED;
            feedback->stop_joint = (int8_t)a;
            feedback->stop_code = (uint32_t)RIG_CAN_FAULT_EMCY << 16 | ax->emcy_error;
        }
    }
    if (m->fault == RIG_CAN_FAULT_BUS_OFF) {
        rc = RIG_HAL_ERR_IO;
    } else if (m->fault != RIG_CAN_FAULT_NONE && m->fault_axis < 0) {
        rc = RIG_HAL_ERR_DRIVE; /* a fault of the bus, no axis': a collision */
    }
    return rc;
}

void rig_can_master_set_command(rig_can_master *m, const rig_pos *position)
{
    if (position == NULL) {
        m->command_valid = false;
        return;
    }
    for (int a = 0; a < (int)m->config.axis_count; a++) {
        m->command[a] = position[a];
    }
    m->command_valid = true;
}

void rig_can_master_halt(rig_can_master *m)
{
    m->halted = true;
}

static void push(rig_can_outbox *out, const rig_can_frame *frame)
{
    if (out->count >= RIG_CAN_OUTBOX_CAPACITY) {
        out->overflow++;
        return;
    }
    out->frame[out->count++] = *frame;
}

static void send_sdo(rig_can_master *m, int a, const rig_co_sdo *sdo, rig_can_outbox *out)
{
    rig_can_frame f;
    if (rig_co_encode_sdo(&f, m->config.axis[a].node_id, sdo, true) == RIG_CO_OK) {
        push(out, &f);
    }
}

static void send_sdo_step(rig_can_master *m, int a, rig_can_outbox *out)
{
    rig_can_axis *ax = &m->axis[a];
    const rig_can_sdo_step *st = &ax->current;
    rig_co_sdo sdo = {.index = st->index, .subindex = st->subindex};
    if (st->text && ax->segmenting) {
        sdo.kind = RIG_CO_SDO_SEGMENT_REQUEST;
        sdo.toggle = ax->toggle;
    } else if (st->check || st->text) {
        sdo.kind = RIG_CO_SDO_UPLOAD_REQUEST;
    } else {
        sdo.kind = RIG_CO_SDO_DOWNLOAD_REQUEST;
        sdo.size = st->size;
        sdo.value = st->value;
    }
    send_sdo(m, a, &sdo, out);
    ax->sdo_pending = true;
    ax->sdo_sent_us = m->now_us;
}

static void send_sdo_abort(rig_can_master *m, int a, rig_can_outbox *out)
{
    rig_can_axis *ax = &m->axis[a];
    const rig_can_sdo_step *st = &ax->current;
    rig_co_sdo sdo = {.kind = RIG_CO_SDO_ABORT, .index = st->index, .subindex = st->subindex,
                      .value = RIG_CO_SDO_ABORT_TIMEOUT};
    send_sdo(m, a, &sdo, out);
    ax->sdo_abort_due = false;
}

static void send_nmt(rig_can_outbox *out, uint8_t command, uint8_t node)
{
    rig_can_frame f;
    if (rig_co_encode_nmt(&f, command, node) == RIG_CO_OK) {
        push(out, &f);
    }
}

bool rig_can_master_stop_rpdo(const rig_can_master *m, int a, rig_can_frame *frame)
{
    if (a < 0 || a >= (int)m->config.axis_count || a >= (int)RIG_MAX_JOINTS) {
        return false;
    }
    const rig_can_axis *ax = &m->axis[a];
    if (!ax->started || ax->ended || !ax->have_actual) {
        return false; /* no RPDO of it is processed, or none was ever sent */
    }
    /* The drive's own quick stop (its ramp 0x6085, its option 0x605A); the target stays where
     * it was sent last, so that it never steps. */
    return rig_co_encode_rpdo(frame, m->config.axis[a].node_id, RIG_CIA402_CW_QUICK_STOP,
                              ax->target) == RIG_CO_OK;
}

void rig_can_master_next_sync(const rig_can_master *m, rig_can_frame *frame)
{
    if (m->config.sync_counter != 0) {
        rig_co_encode_sync_counter(frame,
                                   (uint8_t)(m->sync_count % m->config.sync_counter + 1u));
    } else {
        rig_co_encode_sync(frame);
    }
}

/* The RPDO of a started axis: what to command, and where. */
static void send_rpdo(rig_can_master *m, int a, rig_can_outbox *out)
{
    rig_can_axis *ax = &m->axis[a];
    const rig_can_axis_config *ac = &m->config.axis[a];
    if (!ax->have_actual) {
        return; /* no target is safe before the actual position is known */
    }
    uint16_t cw;
    int32_t target;
    rig_can_frame f;
    if (m->fault != RIG_CAN_FAULT_NONE || m->halted) {
        if (rig_can_master_stop_rpdo(m, a, &f)) {
            push(out, &f);
            ax->controlword = RIG_CIA402_CW_QUICK_STOP;
        }
        return;
    }
    if (ax->phase == RIG_CAN_AXIS_OPERATIONAL) {
        cw = RIG_CIA402_CW_ENABLE_OPERATION;
        target = m->command_valid ? rig_can_pos_to_counts(&m->to_counts[a], m->command[a])
                                  : ax->target;
    } else {
        /* The walk: the target sits on the actual position until the drive follows it. */
        rig_cia402_state st = rig_cia402_decode(ax->statusword);
        cw = rig_cia402_next_controlword(st, ax->controlword);
        if (cw == RIG_CIA402_CW_FAULT_RESET) {
            if (ax->fault_resets >= m->config.fault_reset_attempts) {
                axis_fault(m, a, RIG_CAN_FAULT_DRIVE_FAULT, ax->statusword);
                cw = RIG_CIA402_CW_QUICK_STOP;
            } else {
                ax->fault_resets++;
            }
        }
        target = ax->actual;
    }
    if (rig_co_encode_rpdo(&f, ac->node_id, cw, target) == RIG_CO_OK) {
        push(out, &f);
        ax->controlword = cw;
        ax->target = target;
    }
}

/* The controlword that takes a drive in `state` one step toward disabled (no torque), or
 * -1 once it is there. */
static int disabling_controlword(rig_cia402_state state)
{
    switch (state) {
    case RIG_CIA402_OPERATION_ENABLED:
        return RIG_CIA402_CW_SWITCH_ON; /* disable operation: to switched on */
    case RIG_CIA402_SWITCHED_ON:
        return RIG_CIA402_CW_SHUTDOWN; /* to ready to switch on */
    case RIG_CIA402_QUICK_STOP_ACTIVE:
    case RIG_CIA402_FAULT_REACTION_ACTIVE:
    case RIG_CIA402_UNKNOWN:
        return RIG_CIA402_CW_DISABLE_VOLTAGE; /* to switch on disabled (or let it finish) */
    case RIG_CIA402_READY_TO_SWITCH_ON:
    case RIG_CIA402_SWITCH_ON_DISABLED:
    case RIG_CIA402_NOT_READY:
    case RIG_CIA402_FAULT:
    default:
        return -1;
    }
}

/* One axis' part of the orderly end: the next step down, or NMT pre-operational. */
static void shut_down_axis(rig_can_master *m, int a, rig_can_outbox *out)
{
    rig_can_axis *ax = &m->axis[a];
    if (ax->ended) {
        return;
    }
    rig_cia402_state st = rig_cia402_decode(ax->statusword);
    int cw = ax->started && ax->have_actual ? disabling_controlword(st) : -1;
    /* Late by the clock and by the cycles sent since: a stalled process (or a guest under
     * emulation, where lockstep ticks wait) is not taken for a drive that does not answer.
     * An axis that waited out its quick stop has a second enable_timeout_ms for the walk. */
    uint32_t limit_ms = m->config.enable_timeout_ms * (ax->quick_stop_cut ? 2u : 1u);
    uint64_t sent_us = (uint64_t)(m->cycle - m->shut_down_cycle) * m->config.period_us;
    bool late = elapsed_ms(m, m->shut_down_since_us, limit_ms) &&
                sent_us > (uint64_t)limit_ms * 1000u;
    if (cw >= 0 && st == RIG_CIA402_QUICK_STOP_ACTIVE && !ax->quick_stop_cut) {
        /* Disable voltage in quick stop active (CiA 402 transition 12) turns the power stage
         * off at once, the ramp 0x6085 abandoned: the joint coasts or its brake drops at
         * speed. So the quick stop goes on until the drive leaves it by itself (0x605A = 2:
         * switch on disabled at a standstill), for at most enable_timeout_ms. */
        if (!late) {
            cw = RIG_CIA402_CW_QUICK_STOP;
        } else {
            ax->quick_stop_cut = true; /* still in it (0x605A 5..8, or not answering) */
            m->stats.quick_stop_timeouts++;
            late = false; /* disable voltage now, then the walk's own enable_timeout_ms */
        }
    }
    if (cw < 0 || late) {
        m->stats.shut_down_timeouts += cw >= 0 ? 1u : 0u;
        send_nmt(out, RIG_CO_NMT_PRE_OPERATIONAL, m->config.axis[a].node_id);
        ax->ended = true;
        return;
    }
    int32_t target = ax->target; /* where it was told last: no step on the way down */
    rig_can_frame f;
    if (rig_co_encode_rpdo(&f, m->config.axis[a].node_id, (uint16_t)cw, target) == RIG_CO_OK) {
        push(out, &f);
        ax->controlword = (uint16_t)cw;
        ax->target = target;
    }
}

void rig_can_master_shut_down(rig_can_master *m)
{
    if (!m->shutting_down) {
        m->shutting_down = true;
        m->shut_down_since_us = m->now_us;
        m->shut_down_cycle = m->cycle;
    }
}

bool rig_can_master_shut_down_done(const rig_can_master *m)
{
    if (!m->shutting_down) {
        return false;
    }
    for (int a = 0; a < (int)m->config.axis_count; a++) {
        if (!m->axis[a].ended) {
            return false;
        }
    }
    return true;
}

/* The master's heartbeat, from the first cycle on, every master_heartbeat_ms: what each
 * drive's 0x1016 consumer watches. */
static void send_own_heartbeat(rig_can_master *m, rig_can_outbox *out)
{
    const rig_can_master_config *c = &m->config;
    if (c->master_heartbeat_ms == 0) {
        return;
    }
    if (m->heartbeat_started && m->now_us < m->next_heartbeat_us) {
        return;
    }
    rig_can_frame f;
    if (rig_co_encode_heartbeat(&f, c->master_node_id, RIG_CO_NMT_STATE_OPERATIONAL) ==
        RIG_CO_OK) {
        push(out, &f);
    }
    uint64_t period = (uint64_t)c->master_heartbeat_ms * 1000u;
    /* Keep the cadence, but never a burst after a stall. */
    m->next_heartbeat_us = m->heartbeat_started && m->next_heartbeat_us + period > m->now_us
                               ? m->next_heartbeat_us + period
                               : m->now_us + period;
    m->heartbeat_started = true;
}

void rig_can_master_end_cycle(rig_can_master *m, rig_can_outbox *out)
{
    for (int a = 0; a < (int)m->config.axis_count; a++) {
        rig_can_axis *ax = &m->axis[a];
        uint8_t node = m->config.axis[a].node_id;
        if (ax->sdo_abort_due) {
            send_sdo_abort(m, a, out);
        }
        if (m->shutting_down) {
            shut_down_axis(m, a, out);
            continue;
        }
        switch (ax->phase) {
        case RIG_CAN_AXIS_RESET:
            if (m->fault == RIG_CAN_FAULT_NONE) {
                send_nmt(out, RIG_CO_NMT_RESET_COMMUNICATION, node);
                ax->started = false;
                ax->expect_answer = false;
                ax->heartbeat_watch = false;
                ax->have_actual = false;
                ax->fault_resets = 0;
                enter_phase(m, ax, RIG_CAN_AXIS_WAIT_BOOT);
            }
            break;
        case RIG_CAN_AXIS_CONFIGURE:
            if (!ax->sdo_pending && m->fault == RIG_CAN_FAULT_NONE) {
                send_sdo_step(m, a, out);
            }
            break;
        case RIG_CAN_AXIS_START:
            if (m->fault == RIG_CAN_FAULT_NONE) {
                send_nmt(out, RIG_CO_NMT_START, node);
                ax->started = true;
                ax->start_cycle = m->cycle;
                ax->statusword = 0;
                ax->controlword = 0;
                /* The drive produces heartbeats from the 0x1017 write on. */
                ax->heartbeat_watch = m->config.heartbeat_producer_ms > 0;
                ax->last_heartbeat_us = m->now_us;
                enter_phase(m, ax, RIG_CAN_AXIS_ENABLE);
            }
            break;
        case RIG_CAN_AXIS_ENABLE:
        case RIG_CAN_AXIS_OPERATIONAL:
        case RIG_CAN_AXIS_FAULT:
            if (ax->started) {
                send_rpdo(m, a, out);
            }
            break;
        case RIG_CAN_AXIS_WAIT_BOOT:
        default:
            break;
        }
    }
    send_own_heartbeat(m, out);
    rig_can_frame sync;
    rig_can_master_next_sync(m, &sync);
    m->sync_count = sync.len == 1u ? sync.data[0] : 0u; /* the counter it carries */
    m->sync_sent_us = m->now_us;
    push(out, &sync);
    m->stats.syncs++;
    for (int a = 0; a < (int)m->config.axis_count; a++) {
        rig_can_axis *ax = &m->axis[a];
        /* A silent axis stays expected after its fault: fresh bits must keep telling. */
        ax->expect_answer = ax->started && !ax->ended;
    }
    m->cycle++;
}

void rig_can_master_sync_sent(rig_can_master *m, uint64_t now_us)
{
    m->sync_sent_us = now_us;
}

bool rig_can_master_ready(const rig_can_master *m)
{
    if (m->fault != RIG_CAN_FAULT_NONE) {
        return false;
    }
    for (int a = 0; a < (int)m->config.axis_count; a++) {
        if (m->axis[a].phase != RIG_CAN_AXIS_OPERATIONAL) {
            return false;
        }
    }
    return true;
}

bool rig_can_master_waiting(const rig_can_master *m)
{
    for (int a = 0; a < (int)m->config.axis_count; a++) {
        const rig_can_axis *ax = &m->axis[a];
        if (ax->fault != RIG_CAN_FAULT_NONE) {
            continue;
        }
        if (ax->phase == RIG_CAN_AXIS_WAIT_BOOT || (ax->sdo_pending) ||
            (ax->expect_answer && !ax->answered && !ax->late_this_cycle)) {
            return true;
        }
    }
    return false;
}

int rig_can_master_reset(rig_can_master *m)
{
    if (m->bus_off) {
        return RIG_CAN_ERR_BUS;
    }
    for (int a = 0; a < (int)m->config.axis_count; a++) {
        rig_can_axis *ax = &m->axis[a];
        rig_can_fault_reason why = ax->fault;
        ax->fault = RIG_CAN_FAULT_NONE;
        ax->fault_detail = 0;
        ax->missed_in_row = 0;
        ax->emcy_error = 0;
        ax->late_in_row = 0;
        /* A drive that still talks is walked back to operation enabled (from FAULT or
         * the quick stop the master sent); one that went silent or restarted, or never
         * finished start-up, starts again from the NMT reset. */
        bool reachable = ax->started && why != RIG_CAN_FAULT_HEARTBEAT_LOST &&
                         why != RIG_CAN_FAULT_NMT_STATE && why != RIG_CAN_FAULT_SILENT;
        if (reachable) {
            ax->fault_resets = 0;
            ax->last_heartbeat_us = m->now_us;
            enter_phase(m, ax, RIG_CAN_AXIS_ENABLE);
        } else {
            enter_phase(m, ax, RIG_CAN_AXIS_RESET);
        }
    }
    m->fault = RIG_CAN_FAULT_NONE;
    m->fault_axis = -1;
    m->fault_detail = 0;
    m->halted = false;
    return RIG_CAN_OK;
}

const rig_can_sdo_step *rig_can_master_failed_step(const rig_can_master *m, int a)
{
    if (a < 0 || a >= (int)m->config.axis_count) {
        return NULL;
    }
    const rig_can_axis *ax = &m->axis[a];
    bool sdo_fault = ax->fault == RIG_CAN_FAULT_SDO_ABORT ||
                     ax->fault == RIG_CAN_FAULT_SDO_TIMEOUT ||
                     ax->fault == RIG_CAN_FAULT_CONFIG_MISMATCH;
    return sdo_fault && ax->step < ax->plan_length ? &ax->current : NULL;
}

const char *rig_can_fault_name(rig_can_fault_reason reason)
{
    switch (reason) {
    case RIG_CAN_FAULT_NONE:
        return "none";
    case RIG_CAN_FAULT_SILENT:
        return "axis silent";
    case RIG_CAN_FAULT_HEARTBEAT_LOST:
        return "heartbeat lost";
    case RIG_CAN_FAULT_EMCY:
        return "emergency";
    case RIG_CAN_FAULT_DRIVE_FAULT:
        return "drive fault";
    case RIG_CAN_FAULT_FOLLOWING_ERROR:
        return "following error";
    case RIG_CAN_FAULT_NOT_ENABLED:
        return "left operation enabled";
    case RIG_CAN_FAULT_NMT_STATE:
        return "nmt state";
    case RIG_CAN_FAULT_BUS_OFF:
        return "bus off";
    case RIG_CAN_FAULT_BOOT_TIMEOUT:
        return "boot-up timeout";
    case RIG_CAN_FAULT_SDO_ABORT:
        return "sdo abort";
    case RIG_CAN_FAULT_SDO_TIMEOUT:
        return "sdo timeout";
    case RIG_CAN_FAULT_CONFIG_MISMATCH:
        return "configuration mismatch";
    case RIG_CAN_FAULT_ENABLE_TIMEOUT:
        return "enable timeout";
    case RIG_CAN_FAULT_COB_COLLISION:
        return "COB-ID collision";
    case RIG_CAN_FAULT_LATE:
        return "late replies";
    case RIG_CAN_FAULT_COUNT:
    default:
        return "unknown";
    }
}

const char *rig_can_axis_phase_name(rig_can_axis_phase phase)
{
    switch (phase) {
    case RIG_CAN_AXIS_RESET:
        return "reset";
    case RIG_CAN_AXIS_WAIT_BOOT:
        return "wait boot-up";
    case RIG_CAN_AXIS_CONFIGURE:
        return "configure";
    case RIG_CAN_AXIS_START:
        return "start";
    case RIG_CAN_AXIS_ENABLE:
        return "enable";
    case RIG_CAN_AXIS_OPERATIONAL:
        return "operational";
    case RIG_CAN_AXIS_FAULT:
        return "fault";
    default:
        return "unknown";
    }
}
