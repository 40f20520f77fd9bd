/* The loopback plant of the Comedi tests (tests/comedi/comedi_test.py): the servo amplifiers
 * and the arm of a bench, for comedi_test cards whose AO channels loop back to the AI channel
 * of the same number.
 *
 * Each step it reads, from the command card's AI channel j, the voltage that rig-play's
 * Comedi HAL wrote on AO channel j (through the kernel driver), takes it as the velocity
 * command w = sign * (V + amplifier_offset) / volts_per_rad_s of an amplifier (whose input
 * offset the device file's output_offset_volts trims away), advances hal/sim's plant of eq. (4)
 * (rig_plant, the same code rig-simulate runs) one period, and writes the joint's position as
 * a voltage, ai_volts_per_rad * theta, on the feedback card's AO channel j: the analogue
 * position sensor, which the HAL reads back from that card's AI channel j.
 *
 * It takes turns with the HAL through rig_comedi_lockstep (qemu TCG keeps no time) and logs
 * one line per step: step, then theta and the voltage read, per joint. With --pause-at N it
 * creates --pause-file after step N and waits until the test removes it (so that a signal
 * or a card pulled out lands at a known tick). It exits after --idle-exit-ms without a
 * command, or on SIGTERM/SIGINT. */
#define _DEFAULT_SOURCE /* usleep */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <comedilib.h>

#include "rig_comedi_lockstep.h"
#include "rig_joints.h"
#include "rig_plant.h"

typedef struct options {
    const char *command_device, *feedback_device, *lockstep, *log, *ready, *pause_file;
    int joints;
    double initial[RIG_MAX_JOINTS];
    double sign[RIG_MAX_JOINTS];
    double amplifier_offset[RIG_MAX_JOINTS];
    long pause_at;
    double kp, kv, period, volts_per_rad_s, ai_volts_per_rad;
    unsigned range;
    unsigned idle_exit_ms;
} options;

static volatile sig_atomic_t stop_requested = 0;

static void on_signal(int signal_number)
{
    (void)signal_number;
    stop_requested = 1;
}

static int parse_list(const char *text, double *out, int capacity)
{
    int n = 0;
    char *copy = strdup(text), *save = NULL;
    for (char *item = strtok_r(copy, ",", &save); item && n < capacity;
         item = strtok_r(NULL, ",", &save)) {
        out[n++] = strtod(item, NULL);
    }
    free(copy);
    return n;
}

static int usage(void)
{
    fprintf(stderr, "usage: loopback_plant --command-device DEV --feedback-device DEV "
                    "--initial Q1,Q2,.. [--sign S1,..] [--amplifier-offset V1,..] [--kp 23] [--kv 150] [--period 0.001] "
                    "[--volts-per-rad-s 2.5] [--ai-volts-per-rad 3] [--range 0] "
                    "--lockstep NAME --log FILE --ready FILE [--idle-exit-ms 60000] "
                    "[--pause-at STEP --pause-file FILE]\n");
    return 2;
}

static int parse(int argc, char **argv, options *o)
{
    *o = (options){.kp = 23.0, .kv = 150.0, .period = 0.001, .volts_per_rad_s = 2.5,
                   .ai_volts_per_rad = 3.0, .idle_exit_ms = 60000, .pause_at = -1};
    for (int j = 0; j < RIG_MAX_JOINTS; j++) o->sign[j] = 1.0;
    for (int i = 1; i + 1 < argc; i += 2) {
        const char *key = argv[i], *value = argv[i + 1];
        if (!strcmp(key, "--command-device")) o->command_device = value;
        else if (!strcmp(key, "--feedback-device")) o->feedback_device = value;
        else if (!strcmp(key, "--lockstep")) o->lockstep = value;
        else if (!strcmp(key, "--log")) o->log = value;
        else if (!strcmp(key, "--ready")) o->ready = value;
        else if (!strcmp(key, "--initial")) o->joints = parse_list(value, o->initial, RIG_MAX_JOINTS);
        else if (!strcmp(key, "--sign")) (void)parse_list(value, o->sign, RIG_MAX_JOINTS);
        else if (!strcmp(key, "--amplifier-offset")) (void)parse_list(value, o->amplifier_offset, RIG_MAX_JOINTS);
        else if (!strcmp(key, "--pause-at")) o->pause_at = strtol(value, NULL, 10);
        else if (!strcmp(key, "--pause-file")) o->pause_file = value;
        else if (!strcmp(key, "--kp")) o->kp = strtod(value, NULL);
        else if (!strcmp(key, "--kv")) o->kv = strtod(value, NULL);
        else if (!strcmp(key, "--period")) o->period = strtod(value, NULL);
        else if (!strcmp(key, "--volts-per-rad-s")) o->volts_per_rad_s = strtod(value, NULL);
        else if (!strcmp(key, "--ai-volts-per-rad")) o->ai_volts_per_rad = strtod(value, NULL);
        else if (!strcmp(key, "--range")) o->range = (unsigned)strtoul(value, NULL, 10);
        else if (!strcmp(key, "--idle-exit-ms")) o->idle_exit_ms = (unsigned)strtoul(value, NULL, 10);
        else return usage();
    }
    if (!o->command_device || !o->feedback_device || !o->lockstep || !o->log || !o->ready ||
        o->joints < 1) {
        return usage();
    }
    return 0;
}

typedef struct card {
    comedi_t *device;
    unsigned subdevice;
    comedi_range *range;
    lsampl_t maxdata;
} card;

static int open_card(const char *path, int type, unsigned range, card *out)
{
    out->device = comedi_open(path);
    if (out->device == NULL) {
        fprintf(stderr, "loopback_plant: %s: %s\n", path, comedi_strerror(comedi_errno()));
        return -1;
    }
    int s = comedi_find_subdevice_by_type(out->device, type, 0);
    if (s < 0) {
        fprintf(stderr, "loopback_plant: %s: no subdevice of type %d\n", path, type);
        return -1;
    }
    out->subdevice = (unsigned)s;
    out->range = comedi_get_range(out->device, out->subdevice, 0, range);
    out->maxdata = comedi_get_maxdata(out->device, out->subdevice, 0);
    return out->range ? 0 : -1;
}

static int write_positions(const card *feedback, const rig_plant *plant, const options *o)
{
    for (int j = 0; j < o->joints; j++) {
        lsampl_t raw = comedi_from_phys(o->ai_volts_per_rad * plant[j].position,
                                        feedback->range, feedback->maxdata);
        if (comedi_data_write(feedback->device, feedback->subdevice, (unsigned)j, o->range,
                              AREF_GROUND, raw) < 0) {
            return -1;
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    options o;
    if (parse(argc, argv, &o) != 0) return 2;
    struct sigaction action;
    memset(&action, 0, sizeof action);
    action.sa_handler = on_signal;
    sigaction(SIGTERM, &action, NULL);
    sigaction(SIGINT, &action, NULL);

    card command, feedback;
    if (open_card(o.command_device, COMEDI_SUBD_AI, o.range, &command) != 0 ||
        open_card(o.feedback_device, COMEDI_SUBD_AO, o.range, &feedback) != 0) {
        return 1;
    }
    rig_plant plant[RIG_MAX_JOINTS];
    for (int j = 0; j < o.joints; j++) {
        if (rig_plant_init(&plant[j], o.kp, o.kv, o.period, o.initial[j]) != 0) {
            fprintf(stderr, "loopback_plant: gains or period not usable\n");
            return 2;
        }
    }
    FILE *log = fopen(o.log, "w");
    if (log == NULL || write_positions(&feedback, plant, &o) != 0) {
        fprintf(stderr, "loopback_plant: cannot write %s or the first positions\n", o.log);
        return 1;
    }

    rig_comedi_lockstep_unlink(o.lockstep);
    rig_comedi_lockstep lockstep;
    if (rig_comedi_lockstep_open(&lockstep, o.lockstep, o.idle_exit_ms) != 0) {
        fprintf(stderr, "loopback_plant: lockstep %s: %s\n", o.lockstep, strerror(errno));
        return 1;
    }
    FILE *ready = fopen(o.ready, "w");
    if (ready == NULL) return 1;
    fclose(ready);

    long step = 0;
    fprintf(log, "%ld", step);
    for (int j = 0; j < o.joints; j++) fprintf(log, " %.17g 0", plant[j].position);
    fprintf(log, "\n");
    int status = 0, feedback_lost = 0;
    while (!stop_requested) {
        if (rig_comedi_lockstep_await_command(&lockstep) != 0) break; /* idle, or a signal */
        double volts[RIG_MAX_JOINTS];
        for (int j = 0; j < o.joints; j++) {
            lsampl_t raw = 0;
            if (comedi_data_read(command.device, command.subdevice, (unsigned)j, o.range,
                                 AREF_GROUND, &raw) < 0) {
                fprintf(stderr, "loopback_plant: reading joint %d's command: %s\n", j + 1,
                        comedi_strerror(comedi_errno()));
                status = 1;
                break;
            }
            volts[j] = comedi_to_phys(raw, command.range, command.maxdata);
            double w = o.sign[j] * (volts[j] + o.amplifier_offset[j]) / o.volts_per_rad_s;
            rig_plant_step_velocity(&plant[j], w);
        }
        if (status != 0) break;
        /* A feedback card that has gone away (a test detaches it) does not stop the arm:
         * keep moving and taking turns, so that the HAL is the one to find out. */
        if (write_positions(&feedback, plant, &o) != 0 && !feedback_lost) {
            fprintf(stderr, "loopback_plant: step %ld: writing the positions: %s\n", step + 1,
                    comedi_strerror(comedi_errno()));
            feedback_lost = 1;
        }
        rig_comedi_lockstep_feedback_written(&lockstep);
        step++;
        fprintf(log, "%ld", step);
        for (int j = 0; j < o.joints; j++) fprintf(log, " %.17g %.9g", plant[j].position, volts[j]);
        fprintf(log, "\n");
        if (step == o.pause_at && o.pause_file) {
            FILE *mark = fopen(o.pause_file, "w");
            if (mark) fclose(mark);
            while (access(o.pause_file, F_OK) == 0 && !stop_requested) usleep(10000);
        }
    }
    fclose(log);
    rig_comedi_lockstep_close(&lockstep);
    rig_comedi_lockstep_unlink(o.lockstep);
    comedi_close(command.device);
    comedi_close(feedback.device);
    return status;
}
