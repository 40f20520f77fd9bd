#ifndef RIG_COMEDI_LIB_H
#define RIG_COMEDI_LIB_H

/* The few comedilib calls the Comedi back-end makes, as a const table: rig_comedilib is the
 * real one (comedilib, Debian libcomedi-dev); a unit test passes a table of its own, which is
 * how the counter set-up is tested without a board that has counters (comedi_test has none).
 * Every function has comedilib's own signature and meaning; failures leave the reason in
 * last_errno (comedi_errno: a system errno such as EBUSY, or a comedilib code). */

#include <comedilib.h>

typedef struct rig_comedi_lib {
    comedi_t *(*open)(const char *path);
    int (*close)(comedi_t *device);
    int (*lock)(comedi_t *device, unsigned subdevice);
    int (*unlock)(comedi_t *device, unsigned subdevice);
    int (*get_n_subdevices)(comedi_t *device);
    int (*get_subdevice_type)(comedi_t *device, unsigned subdevice);
    int (*find_subdevice_by_type)(comedi_t *device, int type, unsigned start);
    int (*get_subdevice_flags)(comedi_t *device, unsigned subdevice);
    int (*get_n_channels)(comedi_t *device, unsigned subdevice);
    int (*get_n_ranges)(comedi_t *device, unsigned subdevice, unsigned channel);
    comedi_range *(*get_range)(comedi_t *device, unsigned subdevice, unsigned channel,
                               unsigned range);
    lsampl_t (*get_maxdata)(comedi_t *device, unsigned subdevice, unsigned channel);
    /* The board's software calibration for one channel and range, from its default
     * calibration file (comedi_soft_calibrate writes it): comedi_parse_calibration_file then
     * comedi_get_softcal_converter. 0, or -1 when there is no usable calibration. */
    int (*softcal_converter)(comedi_t *device, unsigned subdevice, unsigned channel,
                             unsigned range, enum comedi_conversion_direction direction,
                             comedi_polynomial_t *polynomial);
    int (*do_insnlist)(comedi_t *device, comedi_insnlist *list);
    int (*do_insn)(comedi_t *device, comedi_insn *insn);
    int (*last_errno)(void);
} rig_comedi_lib;

extern const rig_comedi_lib rig_comedilib;

#endif
