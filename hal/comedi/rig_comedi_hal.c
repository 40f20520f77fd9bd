#define _GNU_SOURCE /* strerrorname_np: errors name their errno (EBUSY, ENODEV, ...) */
#include "rig_comedi_hal.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include <comedi_errno.h>

static const char *subdevice_kind(int type)
{
    switch (type) {
    case COMEDI_SUBD_AI: return "analog input";
    case COMEDI_SUBD_AO: return "analog output";
    case COMEDI_SUBD_DI: return "digital input";
    case COMEDI_SUBD_DO: return "digital output";
    case COMEDI_SUBD_DIO: return "digital I/O";
    case COMEDI_SUBD_COUNTER: return "counter";
    case COMEDI_SUBD_TIMER: return "timer";
    case COMEDI_SUBD_UNUSED: return "unused";
    default: return "other";
    }
}

/* "EBUSY (Device or resource busy)", or comedilib's own text for its codes. */
static void errno_text(int error, char *text, size_t size)
{
    const char *name = error > 0 && error < COMEDI_NOERROR ? strerrorname_np(error) : NULL;
    snprintf(text, size, "%s (%s)", name ? name : "comedilib error", comedi_strerror(error));
}

/* Records the first failure; later ones (the same card gone, again) keep the first message. */
static int fail(rig_comedi_hal *hal, int status, const char *format, ...)
{
    if (hal->error[0] == '\0') {
        va_list args;
        va_start(args, format);
        vsnprintf(hal->error, sizeof hal->error, format, args);
        va_end(args);
    }
    return status;
}

/* The same, for a comedilib call that failed: its errno goes into the message. */
static int fail_call(rig_comedi_hal *hal, int status, const char *where, const char *call,
                     const char *consequence)
{
    int error = hal->lib->last_errno();
    char text[96];
    errno_text(error, text, sizeof text);
    if (hal->error[0] == '\0') hal->last_errno = error;
    return fail(hal, status, "%s: %s: %s%s%s", where, call, text, consequence[0] ? ": " : "",
                consequence);
}

static const char *path_of(const rig_comedi_hal *hal, const comedi_t *device)
{
    return device != hal->device ? hal->config.feedback_device : hal->config.device;
}

static int open_device(rig_comedi_hal *hal, const char *path, comedi_t **device)
{
    *device = hal->lib->open(path);
    if (*device == NULL) {
        int error = hal->lib->last_errno();
        hal->last_errno = error;
        char text[96];
        errno_text(error, text, sizeof text);
        return fail(hal, RIG_HAL_ERR_IO, "%s: cannot open the Comedi device: %s%s", path, text,
                    error == ENODEV ? ": no board is attached to it (comedi_config)" : "");
    }
    return RIG_HAL_OK;
}

/* The subdevice named (checked to be of the type) or, for RIG_COMEDI_FIND, the nth of the
 * type. */
static int find_subdevice(rig_comedi_hal *hal, comedi_t *device, int wanted, int type,
                          unsigned nth, const char *purpose, unsigned *out)
{
    const char *path = path_of(hal, device);
    if (wanted == RIG_COMEDI_FIND) {
        int found = -1;
        unsigned start = 0;
        for (unsigned k = 0; k <= nth; k++) {
            found = hal->lib->find_subdevice_by_type(device, type, start);
            if (found < 0) break;
            start = (unsigned)found + 1u;
        }
        if (found < 0) {
            return fail(hal, RIG_HAL_ERR_ARGUMENT, "%s: no %s subdevice%s for %s", path,
                        subdevice_kind(type), nth > 0 ? " left" : "", purpose);
        }
        *out = (unsigned)found;
        return RIG_HAL_OK;
    }
    int count = hal->lib->get_n_subdevices(device);
    if (wanted < 0 || wanted >= count) {
        return fail(hal, RIG_HAL_ERR_ARGUMENT, "%s: subdevice %d (%s) does not exist: the "
                    "board has %d subdevices", path, wanted, purpose, count);
    }
    int actual = hal->lib->get_subdevice_type(device, (unsigned)wanted);
    if (actual != type) {
        return fail(hal, RIG_HAL_ERR_ARGUMENT, "%s: subdevice %d (%s) is %s %s, not %s %s",
                    path, wanted, purpose, actual == COMEDI_SUBD_AI || actual == COMEDI_SUBD_AO
                                               ? "an" : "a",
                    subdevice_kind(actual), type == COMEDI_SUBD_AI || type == COMEDI_SUBD_AO
                                               ? "an" : "a",
                    subdevice_kind(type));
    }
    *out = (unsigned)wanted;
    return RIG_HAL_OK;
}

static int check_channel(rig_comedi_hal *hal, comedi_t *device, unsigned subdevice,
                         unsigned channel, int joint)
{
    int count = hal->lib->get_n_channels(device, subdevice);
    if (count < 0 || channel >= (unsigned)count) {
        return fail(hal, RIG_HAL_ERR_ARGUMENT, "%s subdevice %u: joint %d names channel %u, "
                    "the subdevice has %d (0 to %d)", path_of(hal, device), subdevice,
                    joint + 1, channel, count, count - 1);
    }
    return RIG_HAL_OK;
}

/* A range in volts that holds [low, high]; the narrowest of them for RIG_COMEDI_FIND. */
static int choose_range(rig_comedi_hal *hal, comedi_t *device, unsigned subdevice,
                        unsigned channel, int wanted, double low, double high, int joint,
                        const char *what, unsigned *out)
{
    const char *path = path_of(hal, device);
    int count = hal->lib->get_n_ranges(device, subdevice, channel);
    if (wanted != RIG_COMEDI_FIND && (wanted < 0 || wanted >= count)) {
        return fail(hal, RIG_HAL_ERR_ARGUMENT, "%s subdevice %u channel %u: range %d does not "
                    "exist (the channel has %d ranges)", path, subdevice, channel, wanted, count);
    }
    int best = -1;
    double best_width = (double)INFINITY; /* float in C11: -Wdouble-promotion under clang */
    for (int r = 0; r < count; r++) {
        if (wanted != RIG_COMEDI_FIND && r != wanted) continue;
        const comedi_range *range = hal->lib->get_range(device, subdevice, channel, (unsigned)r);
        if (range == NULL || range->unit != UNIT_volt) continue;
        if (range->min <= low && range->max >= high && range->max - range->min < best_width) {
            best = r;
            best_width = range->max - range->min;
        }
    }
    if (best < 0) {
        if (wanted != RIG_COMEDI_FIND) {
            const comedi_range *range =
                hal->lib->get_range(device, subdevice, channel, (unsigned)wanted);
            return fail(hal, RIG_HAL_ERR_ARGUMENT, "%s subdevice %u channel %u: range %d "
                        "(%g to %g %s) cannot hold joint %d's %s of %g to %g V", path,
                        subdevice, channel, wanted, range ? range->min : 0.0,
                        range ? range->max : 0.0,
                        range && range->unit == UNIT_volt ? "V" : "not volts", joint + 1, what,
                        low, high);
        }
        return fail(hal, RIG_HAL_ERR_ARGUMENT, "%s subdevice %u channel %u: no range found "
                    "that holds joint %d's %s of %g to %g V", path, subdevice, channel,
                    joint + 1, what, low, high);
    }
    *out = (unsigned)best;
    return RIG_HAL_OK;
}

static int set_up_converter(rig_comedi_hal *hal, comedi_t *device, unsigned subdevice,
                            unsigned channel, unsigned range,
                            enum comedi_conversion_direction direction,
                            rig_comedi_converter *converter)
{
    memset(converter, 0, sizeof *converter);
    converter->subdevice = subdevice;
    converter->channel = channel;
    converter->range = range;
    converter->maxdata = hal->lib->get_maxdata(device, subdevice, channel);
    const comedi_range *volts = hal->lib->get_range(device, subdevice, channel, range);
    if (volts == NULL || converter->maxdata == 0) {
        return fail_call(hal, RIG_HAL_ERR_IO, path_of(hal, device), "comedi_get_range", "");
    }
    converter->range_volts = *volts;
    int flags = hal->lib->get_subdevice_flags(device, subdevice);
    if (flags >= 0 && (flags & SDF_SOFT_CALIBRATED)) {
        if (hal->lib->softcal_converter(device, subdevice, channel, range, direction,
                                        &converter->polynomial) != 0) {
            return fail(hal, RIG_HAL_ERR_ARGUMENT, "%s subdevice %u channel %u: the board is "
                        "soft-calibrated and has no usable calibration file: run "
                        "comedi_soft_calibrate -f %s", path_of(hal, device), subdevice,
                        channel, path_of(hal, device));
        }
        converter->soft_calibrated = true;
    }
    return RIG_HAL_OK;
}

static lsampl_t volts_to_raw(const rig_comedi_converter *c, double volts)
{
    if (c->soft_calibrated) {
        lsampl_t raw = comedi_from_physical(volts, &c->polynomial);
        return raw > c->maxdata ? c->maxdata : raw;
    }
    comedi_range range = c->range_volts; /* comedi_from_phys takes a non-const pointer */
    return comedi_from_phys(volts, &range, c->maxdata);
}

/* NaN for a reading at either end of the range (the input is out of range). */
static double raw_to_volts(const rig_comedi_converter *c, lsampl_t raw)
{
    if (raw == 0 || raw >= c->maxdata) return (double)NAN;
    if (c->soft_calibrated) return comedi_to_physical(raw, &c->polynomial);
    comedi_range range = c->range_volts;
    return comedi_to_phys(raw, &range, c->maxdata);
}

static int lock_subdevice(rig_comedi_hal *hal, unsigned subdevice, const char *purpose)
{
    if (subdevice < 32u && (hal->locked & (1u << subdevice))) return RIG_HAL_OK;
    if (hal->lib->lock(hal->device, subdevice) < 0) {
        char where[160];
        snprintf(where, sizeof where, "%s subdevice %u (%s)", hal->config.device, subdevice,
                 purpose);
        bool busy = hal->lib->last_errno() == EBUSY;
        return fail_call(hal, busy ? RIG_HAL_ERR_BUSY : RIG_HAL_ERR_IO, where, "comedi_lock",
                         busy ? "another program holds it" : "");
    }
    if (subdevice < 32u) hal->locked |= 1u << subdevice;
    return RIG_HAL_OK;
}

static int config_insn(rig_comedi_hal *hal, unsigned subdevice, lsampl_t *data, unsigned n,
                       const char *step, int joint)
{
    comedi_insn insn;
    memset(&insn, 0, sizeof insn);
    insn.insn = INSN_CONFIG;
    insn.n = n;
    insn.data = data;
    insn.subdev = subdevice;
    insn.chanspec = CR_PACK(0, 0, 0);
    if (hal->lib->do_insn(hal->device, &insn) < 0) {
        char where[160], consequence[96];
        snprintf(where, sizeof where, "%s subdevice %u (counter of joint %d)",
                 hal->config.device, subdevice, joint + 1);
        snprintf(consequence, sizeof consequence, "%s",
                 data[0] == INSN_CONFIG_SET_COUNTER_MODE
                     ? "the counter cannot decode quadrature (X4, up/down from A and B)"
                     : "");
        return fail_call(hal, RIG_HAL_ERR_ARGUMENT, where, step, consequence);
    }
    return RIG_HAL_OK;
}

/* An NI general-purpose counter as a quadrature decoder, as comedilib's gpct_encoder demo
 * does: reset, load 0, no gate, X4 counting with the direction from A and B, armed now. The
 * A/B/Z inputs stay on the board's default pins (docs/dac.md, wiring). */
static int set_up_counter(rig_comedi_hal *hal, int j)
{
    unsigned s = hal->counter_subdevice[j];
    lsampl_t reset[1] = {INSN_CONFIG_RESET};
    int rc = config_insn(hal, s, reset, 1, "INSN_CONFIG_RESET", j);
    if (rc != RIG_HAL_OK) return rc;
    int channels = hal->lib->get_n_channels(hal->device, s);
    /* Channel 0 is the count; NI's channels 1 and 2 are its load registers A and B. */
    for (int c = 0; c < (channels > 3 ? 3 : channels); c++) {
        lsampl_t zero = 0;
        comedi_insn write;
        memset(&write, 0, sizeof write);
        write.insn = INSN_WRITE;
        write.n = 1;
        write.data = &zero;
        write.subdev = s;
        write.chanspec = CR_PACK((unsigned)c, 0, 0);
        if (hal->lib->do_insn(hal->device, &write) < 0) {
            char where[160];
            snprintf(where, sizeof where, "%s subdevice %u channel %d (counter of joint %d)",
                     hal->config.device, s, c, j + 1);
            return fail_call(hal, RIG_HAL_ERR_IO, where, "loading 0", "");
        }
    }
    for (lsampl_t gate = 0; gate < 2; gate++) {
        lsampl_t no_gate[3] = {INSN_CONFIG_SET_GATE_SRC, gate, NI_GPCT_DISABLED_GATE_SELECT};
        rc = config_insn(hal, s, no_gate, 3, "INSN_CONFIG_SET_GATE_SRC", j);
        if (rc != RIG_HAL_OK) return rc;
    }
    lsampl_t mode[2] = {INSN_CONFIG_SET_COUNTER_MODE,
                        NI_GPCT_COUNTING_MODE_QUADRATURE_X4_BITS |
                            NI_GPCT_COUNTING_DIRECTION_HW_UP_DOWN_BITS};
    rc = config_insn(hal, s, mode, 2, "INSN_CONFIG_SET_COUNTER_MODE", j);
    if (rc != RIG_HAL_OK) return rc;
    lsampl_t arm[2] = {INSN_CONFIG_ARM, NI_GPCT_ARM_IMMEDIATE};
    rc = config_insn(hal, s, arm, 2, "INSN_CONFIG_ARM", j);
    if (rc != RIG_HAL_OK) return rc;
    lsampl_t maxdata = hal->lib->get_maxdata(hal->device, s, 0);
    const rig_comedi_joint_config *c = &hal->config.joint[j];
    if (rig_comedi_encoder_init(&hal->encoder[j], maxdata, c->counts_per_rad,
                                c->position_at_open) != 0) {
        return fail(hal, RIG_HAL_ERR_ARGUMENT, "%s subdevice %u: joint %d: counter maxdata %u "
                    "or counts_per_rad %g not usable", hal->config.device, s, j + 1, maxdata,
                    c->counts_per_rad);
    }
    return RIG_HAL_OK;
}

static void fill_insn(comedi_insn *insn, unsigned kind, unsigned subdevice, unsigned chanspec,
                      lsampl_t *data)
{
    memset(insn, 0, sizeof *insn);
    insn->insn = kind;
    insn->n = 1;
    insn->data = data;
    insn->subdev = subdevice;
    insn->chanspec = chanspec;
}

static int check_config(rig_comedi_hal *hal)
{
    const rig_comedi_config *c = &hal->config;
    if (c->joint_count < 1 || c->joint_count > RIG_MAX_JOINTS) {
        return fail(hal, RIG_HAL_ERR_ARGUMENT, "%s: %u joints (1 to %d)", c->device,
                    c->joint_count, RIG_MAX_JOINTS);
    }
    for (int j = 0; j < c->joint_count; j++) {
        const rig_comedi_joint_config *jc = &c->joint[j];
        bool usable = (jc->sign == 1 || jc->sign == -1) && isfinite(jc->offset_volts) &&
                      jc->volts_limit > 0.0 && isfinite(jc->volts_limit);
        if (c->feedback == RIG_COMEDI_FEEDBACK_ANALOG) {
            usable = usable && jc->ai_volts_per_rad != 0.0 && isfinite(jc->ai_volts_per_rad) &&
                     isfinite(jc->ai_volts_at_zero) && jc->position_min < jc->position_max;
        }
        if (!usable) {
            return fail(hal, RIG_HAL_ERR_ARGUMENT, "%s: joint %d: sign, offset, volts limit or "
                        "feedback scale not usable", c->device, j + 1);
        }
        for (int k = 0; k < j; k++) {
            if (c->joint[k].ao_channel == jc->ao_channel) {
                return fail(hal, RIG_HAL_ERR_ARGUMENT, "%s: joints %d and %d both name AO "
                            "channel %u", c->device, k + 1, j + 1, jc->ao_channel);
            }
        }
    }
    return RIG_HAL_OK;
}

/* Every check that only asks the card: nothing is written before all of them pass. */
static int check_outputs(rig_comedi_hal *hal)
{
    const rig_comedi_config *c = &hal->config;
    int rc = find_subdevice(hal, hal->device, c->ao_subdevice, COMEDI_SUBD_AO, 0,
                            "the velocity commands", &hal->ao_subdevice);
    if (rc != RIG_HAL_OK) return rc;
    for (int j = 0; j < c->joint_count; j++) {
        const rig_comedi_joint_config *jc = &c->joint[j];
        rc = check_channel(hal, hal->device, hal->ao_subdevice, jc->ao_channel, j);
        if (rc != RIG_HAL_OK) return rc;
        double reach = jc->volts_limit + fabs(jc->offset_volts);
        unsigned range = 0;
        rc = choose_range(hal, hal->device, hal->ao_subdevice, jc->ao_channel, c->ao_range,
                          -reach, reach, j, "command (volts_limit plus offset)", &range);
        if (rc != RIG_HAL_OK) return rc;
        rc = set_up_converter(hal, hal->device, hal->ao_subdevice, jc->ao_channel, range,
                              COMEDI_FROM_PHYSICAL, &hal->command[j]);
        if (rc != RIG_HAL_OK) return rc;
    }
    return RIG_HAL_OK;
}

static int check_feedback(rig_comedi_hal *hal)
{
    const rig_comedi_config *c = &hal->config;
    if (c->feedback == RIG_COMEDI_FEEDBACK_COUNTER) {
        for (int j = 0; j < c->joint_count; j++) {
            char purpose[48];
            snprintf(purpose, sizeof purpose, "joint %d's encoder", j + 1);
            int rc = find_subdevice(hal, hal->device, c->joint[j].counter_subdevice,
                                    COMEDI_SUBD_COUNTER, (unsigned)j, purpose,
                                    &hal->counter_subdevice[j]);
            if (rc != RIG_HAL_OK) return rc;
            if (hal->counter_subdevice[j] >= 32u) {
                return fail(hal, RIG_HAL_ERR_ARGUMENT, "%s: counter subdevice %u: only "
                            "subdevices 0 to 31 are supported", c->device,
                            hal->counter_subdevice[j]);
            }
            for (int k = 0; k < j; k++) {
                if (hal->counter_subdevice[k] == hal->counter_subdevice[j]) {
                    return fail(hal, RIG_HAL_ERR_ARGUMENT, "%s: joints %d and %d both name "
                                "counter subdevice %u", c->device, k + 1, j + 1,
                                hal->counter_subdevice[j]);
                }
            }
        }
        return RIG_HAL_OK;
    }
    unsigned ai = 0;
    int rc = find_subdevice(hal, hal->feedback_device, c->ai_subdevice, COMEDI_SUBD_AI, 0,
                            "the position feedback", &ai);
    if (rc != RIG_HAL_OK) return rc;
    for (int j = 0; j < c->joint_count; j++) {
        const rig_comedi_joint_config *jc = &c->joint[j];
        rc = check_channel(hal, hal->feedback_device, ai, jc->ai_channel, j);
        if (rc != RIG_HAL_OK) return rc;
        double a = jc->ai_volts_at_zero + jc->ai_volts_per_rad * jc->position_min;
        double b = jc->ai_volts_at_zero + jc->ai_volts_per_rad * jc->position_max;
        unsigned range = 0;
        rc = choose_range(hal, hal->feedback_device, ai, jc->ai_channel, c->ai_range,
                          fmin(a, b), fmax(a, b), j, "position sensor over its position range",
                          &range);
        if (rc != RIG_HAL_OK) return rc;
        rc = set_up_converter(hal, hal->feedback_device, ai, jc->ai_channel, range,
                              COMEDI_TO_PHYSICAL, &hal->feedback[j]);
        if (rc != RIG_HAL_OK) return rc;
    }
    return RIG_HAL_OK;
}

static void build_lists(rig_comedi_hal *hal)
{
    const rig_comedi_config *c = &hal->config;
    for (int j = 0; j < c->joint_count; j++) {
        const rig_comedi_converter *out = &hal->command[j];
        fill_insn(&hal->write_insn[j], INSN_WRITE, out->subdevice,
                  CR_PACK(out->channel, out->range, AREF_GROUND), &hal->write_data[j]);
        if (c->feedback == RIG_COMEDI_FEEDBACK_COUNTER) {
            fill_insn(&hal->read_insn[j], INSN_READ, hal->counter_subdevice[j], CR_PACK(0, 0, 0),
                      &hal->read_data[j]);
        } else {
            const rig_comedi_converter *in = &hal->feedback[j];
            fill_insn(&hal->read_insn[j], INSN_READ, in->subdevice,
                      CR_PACK(in->channel, in->range, c->ai_reference), &hal->read_data[j]);
        }
    }
    hal->write_list.n_insns = c->joint_count;
    hal->write_list.insns = hal->write_insn;
    hal->read_list.n_insns = c->joint_count;
    hal->read_list.insns = hal->read_insn;
}

/* 0 V on every AO channel: in the range the joint's channel uses, the first range else. */
static int build_zero_list(rig_comedi_hal *hal)
{
    int count = hal->lib->get_n_channels(hal->device, hal->ao_subdevice);
    hal->ao_channel_count = count < 0 ? 0u
                            : (unsigned)count > RIG_COMEDI_MAX_AO_CHANNELS
                                ? RIG_COMEDI_MAX_AO_CHANNELS
                                : (unsigned)count;
    for (unsigned ch = 0; ch < hal->ao_channel_count; ch++) {
        rig_comedi_converter converter;
        const rig_comedi_converter *use = NULL;
        for (int j = 0; j < hal->config.joint_count; j++) {
            if (hal->command[j].channel == ch) use = &hal->command[j];
        }
        if (use == NULL) {
            int rc = set_up_converter(hal, hal->device, hal->ao_subdevice, ch, 0,
                                      COMEDI_FROM_PHYSICAL, &converter);
            if (rc != RIG_HAL_OK) return rc;
            use = &converter;
        }
        hal->zero_data[ch] = volts_to_raw(use, 0.0);
        fill_insn(&hal->zero_insn[ch], INSN_WRITE, hal->ao_subdevice,
                  CR_PACK(ch, use->range, AREF_GROUND), &hal->zero_data[ch]);
    }
    hal->zero_list.n_insns = hal->ao_channel_count;
    hal->zero_list.insns = hal->zero_insn;
    return RIG_HAL_OK;
}

int rig_comedi_hal_open(rig_comedi_hal *hal, const rig_comedi_config *config,
                        const rig_comedi_lib *lib)
{
    memset(hal, 0, sizeof *hal);
    hal->lib = lib;
    hal->config = *config;
    int rc = check_config(hal);
    if (rc != RIG_HAL_OK) return rc;
    rc = open_device(hal, config->device, &hal->device);
    if (rc != RIG_HAL_OK) return rc;
    hal->feedback_device = hal->device;
    if (config->feedback == RIG_COMEDI_FEEDBACK_ANALOG && config->feedback_device[0] &&
        strcmp(config->feedback_device, config->device) != 0) {
        rc = open_device(hal, config->feedback_device, &hal->feedback_device);
        if (rc != RIG_HAL_OK) goto out_close;
    }
    rc = check_outputs(hal);
    if (rc == RIG_HAL_OK) rc = check_feedback(hal);
    if (rc == RIG_HAL_OK) rc = build_zero_list(hal);
    if (rc != RIG_HAL_OK) goto out_close;
    build_lists(hal);

    /* From here on the card is ours and is written to. */
    rc = lock_subdevice(hal, hal->ao_subdevice, "analog output");
    for (int j = 0; rc == RIG_HAL_OK && j < config->joint_count &&
                    config->feedback == RIG_COMEDI_FEEDBACK_COUNTER; j++) {
        rc = lock_subdevice(hal, hal->counter_subdevice[j], "counter");
    }
    for (int j = 0; rc == RIG_HAL_OK && j < config->joint_count &&
                    config->feedback == RIG_COMEDI_FEEDBACK_COUNTER; j++) {
        rc = set_up_counter(hal, j);
    }
    if (rc == RIG_HAL_OK && rig_comedi_hal_zero(hal) != 0) rc = RIG_HAL_ERR_IO;
    if (rc != RIG_HAL_OK) goto out_close;
    hal->outputs_driven = true;
    return RIG_HAL_OK;

out_close:
    rig_comedi_hal_close(hal);
    return rc;
}

int rig_comedi_hal_zero_now(rig_comedi_hal *hal)
{
    if (hal->device == NULL || hal->zero_list.n_insns == 0) return -1;
    int done = hal->lib->do_insnlist(hal->device, &hal->zero_list);
    return done < (int)hal->zero_list.n_insns ? -1 : 0;
}

int rig_comedi_hal_zero(rig_comedi_hal *hal)
{
    if (hal->device == NULL || hal->zero_list.n_insns == 0) return -1;
    if (rig_comedi_hal_zero_now(hal) != 0) {
        char where[160];
        snprintf(where, sizeof where, "%s subdevice %u (analog output)", hal->config.device,
                 hal->ao_subdevice);
        fail_call(hal, RIG_HAL_ERR_IO, where, "writing 0 V on every channel", "");
        return -1;
    }
    return 0;
}

void rig_comedi_hal_close(rig_comedi_hal *hal)
{
    if (hal->device == NULL) return;
    /* A refused open wrote nothing to the outputs and leaves them alone. */
    if (hal->outputs_driven) (void)rig_comedi_hal_zero(hal);
    hal->outputs_driven = false;
    for (unsigned s = 0; s < 32u; s++) {
        if (hal->locked & (1u << s)) (void)hal->lib->unlock(hal->device, s);
    }
    hal->locked = 0;
    if (hal->feedback_device != NULL && hal->feedback_device != hal->device) {
        (void)hal->lib->close(hal->feedback_device);
    }
    (void)hal->lib->close(hal->device);
    hal->device = NULL;
    hal->feedback_device = NULL;
}

/* The card stopped answering: 0 V where that still works, and the first failure named. */
static int io_failure(rig_comedi_hal *hal, comedi_t *device, const comedi_insnlist *list,
                      int done, const char *what)
{
    const comedi_insn *insn = &list->insns[done < 0 ? 0 : done];
    char where[160];
    snprintf(where, sizeof where, "%s subdevice %u channel %u", path_of(hal, device),
             insn->subdev, CR_CHAN(insn->chanspec));
    hal->io_errors++;
    int rc = fail_call(hal, RIG_HAL_ERR_IO, where, what, "");
    (void)rig_comedi_hal_zero(hal);
    return rc;
}

static int comedi_read_feedback(void *context, rig_hal_feedback *feedback)
{
    rig_comedi_hal *hal = context;
    memset(feedback, 0, sizeof *feedback);
    if (hal->command_pending && hal->hooks.await_feedback) {
        hal->command_pending = false;
        if (hal->hooks.await_feedback(hal->hooks.user) != 0) {
            hal->lockstep_timeouts++;
            return RIG_HAL_OK; /* nothing fresh: the runtime's stale-feedback check acts */
        }
    }
    hal->command_pending = false;
    int done = hal->lib->do_insnlist(hal->feedback_device, &hal->read_list);
    if (done < (int)hal->read_list.n_insns) {
        return io_failure(hal, hal->feedback_device, &hal->read_list, done, "reading feedback");
    }
    for (int j = 0; j < hal->config.joint_count; j++) {
        double position;
        if (hal->config.feedback == RIG_COMEDI_FEEDBACK_COUNTER) {
            position = rig_comedi_encoder_update(&hal->encoder[j], hal->read_data[j]);
        } else {
            const rig_comedi_joint_config *c = &hal->config.joint[j];
            double volts = raw_to_volts(&hal->feedback[j], hal->read_data[j]);
            position = (volts - c->ai_volts_at_zero) / c->ai_volts_per_rad;
        }
        if (isfinite(position)) {
            feedback->position[j] = rig_pos_from_rad(position); /* the runtime's fixed point */
            feedback->fresh_mask |= 1u << j;
        }
    }
    return RIG_HAL_OK;
}

static int comedi_write_command(void *context, const rig_hal_command *command)
{
    rig_comedi_hal *hal = context;
    if (command->mode != RIG_OUTPUT_VELOCITY) return RIG_HAL_ERR_ARGUMENT;
    for (int j = 0; j < hal->config.joint_count; j++) {
        const rig_comedi_joint_config *c = &hal->config.joint[j];
        double volts = (double)c->sign * (double)command->volts[j] + c->offset_volts;
        hal->write_data[j] = volts_to_raw(&hal->command[j], volts);
    }
    int done = hal->lib->do_insnlist(hal->device, &hal->write_list);
    if (done < (int)hal->write_list.n_insns) {
        return io_failure(hal, hal->device, &hal->write_list, done, "writing the command");
    }
    if (hal->hooks.command_written) hal->hooks.command_written(hal->hooks.user);
    hal->command_pending = true;
    return RIG_HAL_OK;
}

static const rig_hal_ops comedi_ops = {
    .read_feedback = comedi_read_feedback,
    .write_command = comedi_write_command,
};

rig_hal rig_comedi_hal_as_hal(rig_comedi_hal *hal)
{
    rig_hal out = {.ops = &comedi_ops, .context = hal};
    return out;
}
