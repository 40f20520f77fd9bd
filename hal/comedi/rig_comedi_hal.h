#ifndef RIG_COMEDI_HAL_H
#define RIG_COMEDI_HAL_H

/* The Comedi back-end behind the rig_hal interface (Linux, docs/dac.md): the paper's set-up of
 * a PC sending velocity commands as voltages to analogue servo amplifiers, through a DAQ card
 * that Comedi drives (NI M-series, Advantech, Measurement Computing, ...).
 *
 *   open:           opens the card, finds its AO subdevice, checks every channel and range
 *                   against the configuration (a range must hold +/-(volts_limit + |offset|))
 *                   and the feedback the same way, all before anything is written; then locks
 *                   the AO and counter subdevices (EBUSY: another program holds them), sets
 *                   up each counter as a quadrature decoder, and writes 0 V on every AO
 *                   channel.
 *   write_command:  velocity mode only: volts = sign * command + offset per joint, converted
 *                   with the board's calibration (comedi_get_softcal_converter and
 *                   comedi_from_physical where the board is soft-calibrated, comedi_from_phys
 *                   otherwise), in one comedi_do_insnlist.
 *   read_feedback:  one comedi_do_insnlist of every joint's counter (unwrapped and scaled,
 *                   rig_comedi_encoder) or AI channel (volts to radians). An AI reading at
 *                   the end of its range is not a measurement: the joint is not fresh.
 *   close:          0 V on every AO channel, unlock, close.
 * A failed instruction (the card went away) is RIG_HAL_ERR_IO, with 0 V written on every AO
 * channel where that still works; error names the device, subdevice, channel and errno.
 * No heap after open, one write and one read per tick. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_comedi_encoder.h"
#include "rig_comedi_lib.h"
#include "rig_hal.h"

#define RIG_COMEDI_PATH_SIZE 64
#define RIG_COMEDI_ERROR_SIZE 320
#define RIG_COMEDI_MAX_AO_CHANNELS 32 /* zeroed at open, close and on failure */
#define RIG_COMEDI_FIND -1            /* a subdevice or range to be found, not named */

typedef enum rig_comedi_feedback {
    RIG_COMEDI_FEEDBACK_COUNTER = 0, /* quadrature encoders on counter subdevices */
    RIG_COMEDI_FEEDBACK_ANALOG = 1   /* analogue position sensors on AI channels */
} rig_comedi_feedback;

typedef struct rig_comedi_joint_config {
    unsigned ao_channel;
    int sign;             /* +1 or -1: the polarity of the command at the amplifier */
    double offset_volts;  /* added to every command: trims the amplifier's input offset */
    double volts_limit;   /* the runtime's bound on the command, V */
    /* Counter feedback. */
    int counter_subdevice; /* RIG_COMEDI_FIND: the joint's turn among the counter subdevices */
    double counts_per_rad; /* nonzero; negative when the encoder counts against the joint */
    double position_at_open; /* rad: where the joint is when the counters are set up */
    /* Analogue feedback: position = (volts - ai_volts_at_zero) / ai_volts_per_rad. */
    unsigned ai_channel;
    double ai_volts_per_rad; /* nonzero */
    double ai_volts_at_zero;
    double position_min, position_max; /* rad: the AI range must hold their voltages */
} rig_comedi_joint_config;

typedef struct rig_comedi_config {
    char device[RIG_COMEDI_PATH_SIZE];
    char feedback_device[RIG_COMEDI_PATH_SIZE]; /* analogue feedback: "" for the same card */
    int ao_subdevice; /* or RIG_COMEDI_FIND */
    int ao_range;     /* or RIG_COMEDI_FIND: the narrowest range that holds the bound */
    rig_comedi_feedback feedback;
    int ai_subdevice;
    int ai_range;
    unsigned ai_reference; /* AREF_GROUND, AREF_COMMON or AREF_DIFF */
    uint16_t joint_count;
    rig_comedi_joint_config joint[RIG_MAX_JOINTS];
} rig_comedi_config;

/* Lockstep, a test mode for an emulated bench (tests/comedi): after every write the HAL tells
 * the plant a command is out, and the next read first waits until the plant has answered.
 * await_feedback returns 0, or -1 when no answer came: the joints are then not fresh. */
typedef struct rig_comedi_hooks {
    void (*command_written)(void *user);
    int (*await_feedback)(void *user);
    void *user;
} rig_comedi_hooks;

/* One analogue channel as set up: where it is and how raw values map to volts. */
typedef struct rig_comedi_converter {
    unsigned subdevice, channel, range;
    bool soft_calibrated;
    comedi_polynomial_t polynomial; /* soft-calibrated: raw <-> volts in the direction used */
    comedi_range range_volts;
    lsampl_t maxdata;
} rig_comedi_converter;

typedef struct rig_comedi_hal {
    const rig_comedi_lib *lib;
    rig_comedi_config config;
    comedi_t *device;
    comedi_t *feedback_device; /* == device unless analogue feedback is on another card */
    unsigned ao_subdevice;
    unsigned ao_channel_count; /* zeroed: min(the subdevice's channels, the maximum above) */
    rig_comedi_converter command[RIG_MAX_JOINTS];
    rig_comedi_converter feedback[RIG_MAX_JOINTS]; /* analogue feedback */
    unsigned counter_subdevice[RIG_MAX_JOINTS];
    rig_comedi_encoder encoder[RIG_MAX_JOINTS];
    uint32_t locked; /* bit s: subdevice s of device is locked by us (s < 32) */
    /* The instruction lists of a tick and of zeroing, built at open. */
    comedi_insn write_insn[RIG_MAX_JOINTS], read_insn[RIG_MAX_JOINTS];
    lsampl_t write_data[RIG_MAX_JOINTS], read_data[RIG_MAX_JOINTS];
    comedi_insn zero_insn[RIG_COMEDI_MAX_AO_CHANNELS];
    lsampl_t zero_data[RIG_COMEDI_MAX_AO_CHANNELS];
    comedi_insnlist write_list, read_list, zero_list;
    bool outputs_driven; /* open succeeded: close writes 0 V */
    bool command_pending;
    rig_comedi_hooks hooks;
    uint32_t io_errors;
    uint32_t lockstep_timeouts;
    int last_errno;                   /* comedi_errno() of the first failure, 0 if none */
    char error[RIG_COMEDI_ERROR_SIZE]; /* what failed first, "" if nothing did */
} rig_comedi_hal;

/* Returns 0; RIG_HAL_ERR_ARGUMENT when the configuration does not fit the card (nothing was
 * written to it), RIG_HAL_ERR_BUSY when another program holds a subdevice, RIG_HAL_ERR_IO
 * otherwise; error says what and where. lib is rig_comedilib or a test's table. On failure
 * everything opened is closed again. */
int rig_comedi_hal_open(rig_comedi_hal *hal, const rig_comedi_config *config,
                        const rig_comedi_lib *lib);

/* 0 V on every AO channel, then unlock and close. Safe to call twice. */
void rig_comedi_hal_close(rig_comedi_hal *hal);

/* 0 V on every AO channel now: 0, or -1 if the card refused. */
int rig_comedi_hal_zero(rig_comedi_hal *hal);
/* The same for a crash's signal handler (rig-play): async-signal-safe as far as comedilib's
 * comedi_do_insnlist is (one ioctl on the open descriptor, no allocation), so it records no
 * error text; the list it writes was built at open. 0, or -1 if the card did not take it
 * (or is not open). */
int rig_comedi_hal_zero_now(rig_comedi_hal *hal);

rig_hal rig_comedi_hal_as_hal(rig_comedi_hal *hal);

#endif
