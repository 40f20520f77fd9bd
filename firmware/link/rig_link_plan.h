#ifndef RIG_LINK_PLAN_H
#define RIG_LINK_PLAN_H

/* The plan partition as the link sees it: an upload in chunks (begin, chunks at increasing
 * offsets, commit), the commit's check of the whole plan as stored, and the feeder that plays
 * a valid plan from the partition into the runtime's sample FIFO.
 *
 * A plan may be armed only once its commit has checked it whole, from the bytes read back
 * from the partition: the taught-data reader (format, header, every block CRC, the trailer),
 * every sample against the plan's claimed limits and the device's range (rig_sample_check),
 * and the CRC-32 of all its bytes against the one the host sent with the commit. Beginning an
 * upload forgets the previous plan at once, so a partial upload is never armed. Whether the
 * plan fits the device (joints, period, limits, model, stop reserve) is the runtime's own
 * check at arm.
 *
 * No heap. Each call does bounded work: the check and the feeder each read at most
 * RIG_LINK_PLAN_STEP_BYTES from the partition per call and handle the samples those bytes
 * complete (at most one block of RIG_TD_MAX_BLOCK_SAMPLES). */

#include <stdbool.h>
#include <stdint.h>

#include "rig_link_frame.h"
#include "rig_link_messages.h"
#include "rig_runtime.h"
#include "rig_plan_check.h"
#include "rig_sample_check.h"
#include "rig_taught_data.h"

#define RIG_LINK_PLAN_STEP_BYTES 64u

/* The partition, provided by the port: flash on the device, RAM or a file on Linux. Each
 * call returns 0 on success, anything else on failure. erase leaves the partition ready to
 * be written from offset 0 (it may take long on flash: the port says how long in its docs). */
typedef struct rig_link_store {
    uint32_t capacity; /* bytes */
    int (*erase)(void *context);
    int (*write)(void *context, uint32_t offset, const uint8_t *data, uint32_t size);
    int (*read)(void *context, uint32_t offset, uint8_t *data, uint32_t size);
    void *context;
} rig_link_store;

/* Why a commit's check refused the plan: the refusal's kind (rig_link_refusal.kind). */
typedef enum rig_link_plan_problem {
    RIG_LINK_PLAN_PROBLEM_FORMAT = 1,   /* detail: -rig_td_result, where: byte offset */
    RIG_LINK_PLAN_PROBLEM_SAMPLE = 2,   /* detail: rig_sample_verdict, where: sample, joint */
    RIG_LINK_PLAN_PROBLEM_CRC = 3,      /* detail: CRC-32 of the bytes stored */
    RIG_LINK_PLAN_PROBLEM_READ = 4,     /* the partition could not be read; where: offset */
    RIG_LINK_PLAN_PROBLEM_DEVICE = 5,   /* the header does not fit the device; detail:
                                           -rig_td_result, joint: of a limit mismatch */
    RIG_LINK_PLAN_PROBLEM_RESERVE = 6,  /* detail: the plan's stop reserve (0: none), where:
                                           the samples the FIFO holds */
    RIG_LINK_PLAN_PROBLEM_EVENTS = 7    /* detail: the plan's event count, where: what the
                                           runtime holds */
} rig_link_plan_problem;

/* One pass over the stored bytes, for the check or the feed. */
typedef struct rig_link_plan_pass {
    rig_td_reader reader;
    uint32_t read_at; /* next partition offset to read */
    uint8_t chunk[RIG_LINK_PLAN_STEP_BYTES];
    uint32_t chunk_filled, chunk_at;
    uint32_t crc; /* CRC-32 of the bytes read so far */
    bool sample_ready; /* reader.sample holds a sample not yet used */
    bool ended;        /* the reader has returned COMPLETE or an error */
    rig_td_result result;
} rig_link_plan_pass;

typedef struct rig_link_plan {
    rig_link_store store;
    rig_link_plan_state state;
    uint32_t size;     /* announced by begin */
    uint32_t received; /* bytes written in order so far */
    uint32_t expected_crc;
    bool host_crc; /* a commit: the bytes must have the host's CRC (not so for a stored plan) */
    uint32_t crc; /* CRC-32 of the plan's bytes as stored, once valid */
    rig_td_header header; /* once valid */
    rig_link_plan_pass pass;
    rig_plan_checker checker; /* the one whole-plan check (rig_plan_check.h) */
    rig_link_refusal problem; /* why the last commit was refused (reason PLAN_INVALID) */
    bool feeding;             /* a feed is under way */
} rig_link_plan;

void rig_link_plan_init(rig_link_plan *plan, const rig_link_store *store);

/* Forgets the plan and erases the partition for one of size bytes. */
rig_link_reason rig_link_plan_begin(rig_link_plan *plan, uint32_t size);
/* Writes the next chunk: offset must be the bytes received so far, and the chunk must fit. */
rig_link_reason rig_link_plan_chunk(rig_link_plan *plan, uint32_t offset, const uint8_t *data,
                                    uint32_t size);
/* Every byte announced has arrived: starts the check (state CHECKING) against the device's
 * position ranges; crc is the host's CRC-32 of the whole plan. */
rig_link_reason rig_link_plan_commit(rig_link_plan *plan, uint32_t crc,
                                     const rig_device_config *device);
/* A plan already in the partition (flashed with the image, or kept from an earlier upload),
 * size bytes from offset 0: starts the same check as a commit, with no host CRC to compare. */
void rig_link_plan_check_stored(rig_link_plan *plan, uint32_t size,
                                const rig_device_config *device);
/* One bounded step of the check. Returns the state: CHECKING while under way, then VALID,
 * or INVALID with plan->problem filled. */
rig_link_plan_state rig_link_plan_check_step(rig_link_plan *plan);

/* A valid plan: starts feeding it from its first sample. */
void rig_link_plan_feed_begin(rig_link_plan *plan);
/* Pushes samples into the runtime's FIFO until it is full, max_samples have gone, or a
 * step's bytes are used up. Returns the samples pushed. A sample the runtime refuses, or a
 * partition that no longer reads as the plan, ends the feed: the runtime then stops or
 * faults on its own (an underrun or a refused sample), never plays past what was checked. */
uint32_t rig_link_plan_feed(rig_link_plan *plan, rig_runtime *rt, uint32_t max_samples);

#endif
