/* A bench probe for the Comedi tests (tests/comedi/comedi_test.py), in range 0 of a card:
 *   comedi_probe read DEV          the voltage on every AI channel: "ai0=V ai1=V ..."
 *   comedi_probe write DEV VOLTS   VOLTS on every AO channel (a known value that a test
 *                                  expects to find unchanged, or replaced by 0 V)
 *   comedi_probe hold DEV READY    locks the AO subdevice, as another program driving the
 *                                  card would, writes READY and holds it until SIGTERM */
#define _POSIX_C_SOURCE 200809L
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <comedilib.h>

static int fail(const char *what, const char *device)
{
    fprintf(stderr, "comedi_probe: %s: %s: %s\n", device, what, comedi_strerror(comedi_errno()));
    return 1;
}

static int read_all(comedi_t *device, const char *path)
{
    int s = comedi_find_subdevice_by_type(device, COMEDI_SUBD_AI, 0);
    if (s < 0) return fail("no analog input", path);
    comedi_range *range = comedi_get_range(device, (unsigned)s, 0, 0);
    lsampl_t maxdata = comedi_get_maxdata(device, (unsigned)s, 0);
    int channels = comedi_get_n_channels(device, (unsigned)s);
    comedi_set_global_oor_behavior(COMEDI_OOR_NUMBER);
    for (int c = 0; c < channels; c++) {
        lsampl_t raw = 0;
        if (comedi_data_read(device, (unsigned)s, (unsigned)c, 0, AREF_GROUND, &raw) < 0) {
            return fail("comedi_data_read", path);
        }
        printf("%sai%d=%.9g", c ? " " : "", c, comedi_to_phys(raw, range, maxdata));
    }
    printf("\n");
    return 0;
}

static int write_all(comedi_t *device, const char *path, double volts)
{
    int s = comedi_find_subdevice_by_type(device, COMEDI_SUBD_AO, 0);
    if (s < 0) return fail("no analog output", path);
    comedi_range *range = comedi_get_range(device, (unsigned)s, 0, 0);
    lsampl_t maxdata = comedi_get_maxdata(device, (unsigned)s, 0);
    int channels = comedi_get_n_channels(device, (unsigned)s);
    for (int c = 0; c < channels; c++) {
        if (comedi_data_write(device, (unsigned)s, (unsigned)c, 0, AREF_GROUND,
                              comedi_from_phys(volts, range, maxdata)) < 0) {
            return fail("comedi_data_write", path);
        }
    }
    return 0;
}

static volatile sig_atomic_t stop_requested = 0;

static void on_signal(int signal_number)
{
    (void)signal_number;
    stop_requested = 1;
}

static int hold(comedi_t *device, const char *path, const char *ready)
{
    int s = comedi_find_subdevice_by_type(device, COMEDI_SUBD_AO, 0);
    if (s < 0) return fail("no analog output", path);
    struct sigaction action;
    memset(&action, 0, sizeof action);
    action.sa_handler = on_signal;
    sigaction(SIGTERM, &action, NULL);
    if (comedi_lock(device, (unsigned)s) < 0) return fail("comedi_lock", path);
    FILE *f = fopen(ready, "w");
    if (f == NULL) return 1;
    fclose(f);
    while (!stop_requested) pause();
    comedi_unlock(device, (unsigned)s);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: comedi_probe read DEV | write DEV VOLTS | hold DEV READY\n");
        return 2;
    }
    comedi_t *device = comedi_open(argv[2]);
    if (device == NULL) return fail("comedi_open", argv[2]);
    int rc = 2;
    if (!strcmp(argv[1], "read")) rc = read_all(device, argv[2]);
    else if (!strcmp(argv[1], "write") && argc == 4) rc = write_all(device, argv[2], strtod(argv[3], NULL));
    else if (!strcmp(argv[1], "hold") && argc == 4) rc = hold(device, argv[2], argv[3]);
    comedi_close(device);
    return rc;
}
