#ifndef RIG_PLAN_CHECK_H
#define RIG_PLAN_CHECK_H

/* The whole-plan check a generator runs before a plan may be armed: the format and every CRC
 * (rig_td_reader), the header against the device (rig_td_check_device), a stop reserve the
 * sample FIFO can hold, every sample against the claimed limits and the device's range
 * (rig_sample_check), and rest at the end. One implementation, in two forms: rig_plan_check
 * on bytes in memory (the image's boot, rig-image), and rig_plan_checker fed the reader's
 * events one at a time by a caller that reads in steps (the serial link's commit, which reads
 * its partition 64 bytes per poll). Constant memory. */

#include <stddef.h>
#include <stdint.h>

#include "rig_device_config.h"
#include "rig_events.h"
#include "rig_sample_check.h"
#include "rig_taught_data.h"

typedef enum rig_plan_verdict {
    RIG_PLAN_OK = 0,
    RIG_PLAN_FORMAT = 1,  /* the bytes are not a whole, intact taught-data file */
    RIG_PLAN_DEVICE = 2,  /* the header does not fit the device */
    RIG_PLAN_SAMPLE = 3,  /* a sample breaks a limit or the range */
    RIG_PLAN_RESERVE = 4, /* no stop reserve, or more than the FIFO holds */
    RIG_PLAN_EVENTS = 5   /* more events than the runtime holds (RIG_EVENT_CAPACITY) */
} rig_plan_verdict;

typedef struct rig_plan_report {
    rig_plan_verdict verdict;
    rig_td_result format_error;  /* FORMAT, DEVICE: the reader's or the device check's result */
    uint64_t error_offset;       /* FORMAT: byte offset of the offending field */
    const char *error_field;     /* FORMAT: its name */
    uint16_t joint;              /* DEVICE: the joint of a limit mismatch */
    rig_sample_problem sample;   /* SAMPLE */
    uint32_t fifo_capacity;      /* RESERVE: what the FIFO holds */
    rig_td_header header;        /* once the header has been read */
    size_t length;               /* OK: the file's length in bytes */
} rig_plan_report;

/* The checker: init, then one call per reader event; each returns RIG_PLAN_OK to go on, or
 * the verdict with the report filled. */
typedef struct rig_plan_checker {
    rig_plan_report report;
    const rig_device_config *device;
    rig_sample_check samples;
    double position_min[RIG_MAX_JOINTS], position_max[RIG_MAX_JOINTS];
} rig_plan_checker;

void rig_plan_checker_init(rig_plan_checker *checker, const rig_device_config *device,
                           uint32_t fifo_capacity);
rig_plan_verdict rig_plan_checker_header(rig_plan_checker *checker, const rig_td_header *header);
rig_plan_verdict rig_plan_checker_sample(rig_plan_checker *checker, const double *positions);
/* One event record (version 3; the reader has checked its order and output already). */
rig_plan_verdict rig_plan_checker_event(rig_plan_checker *checker, const rig_td_event *event);
/* The reader said COMPLETE after length bytes: the end at rest. */
rig_plan_verdict rig_plan_checker_complete(rig_plan_checker *checker, size_t length);
/* The reader failed (or the bytes ran out): a FORMAT verdict naming where. */
rig_plan_verdict rig_plan_checker_format(rig_plan_checker *checker, rig_td_result error,
                                         uint64_t offset, const char *field);

/* The whole check over bytes in memory, size of which may be read (a partition: the file may
 * end before it). */
rig_plan_verdict rig_plan_check(rig_td_reader *reader, const uint8_t *bytes, size_t size,
                                const rig_device_config *device, uint32_t fifo_capacity,
                                rig_plan_report *report);

const char *rig_plan_verdict_name(rig_plan_verdict verdict);

#endif
