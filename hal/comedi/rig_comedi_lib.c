#include "rig_comedi_lib.h"

#include <stdlib.h>

static int softcal_converter(comedi_t *device, unsigned subdevice, unsigned channel,
                             unsigned range, enum comedi_conversion_direction direction,
                             comedi_polynomial_t *polynomial)
{
    char *path = comedi_get_default_calibration_path(device);
    if (path == NULL) return -1;
    comedi_calibration_t *calibration = comedi_parse_calibration_file(path);
    free(path);
    if (calibration == NULL) return -1;
    int rc = comedi_get_softcal_converter(subdevice, channel, range, direction, calibration,
                                          polynomial);
    comedi_cleanup_calibration(calibration);
    return rc < 0 ? -1 : 0;
}

const rig_comedi_lib rig_comedilib = {
    .open = comedi_open,
    .close = comedi_close,
    .lock = comedi_lock,
    .unlock = comedi_unlock,
    .get_n_subdevices = comedi_get_n_subdevices,
    .get_subdevice_type = comedi_get_subdevice_type,
    .find_subdevice_by_type = comedi_find_subdevice_by_type,
    .get_subdevice_flags = comedi_get_subdevice_flags,
    .get_n_channels = comedi_get_n_channels,
    .get_n_ranges = comedi_get_n_ranges,
    .get_range = comedi_get_range,
    .get_maxdata = comedi_get_maxdata,
    .softcal_converter = softcal_converter,
    .do_insnlist = comedi_do_insnlist,
    .do_insn = comedi_do_insn,
    .last_errno = comedi_errno,
};
