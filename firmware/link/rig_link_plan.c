#include "rig_link_plan.h"

#include <string.h>

#include "rig_crc32.h"

void rig_link_plan_init(rig_link_plan *plan, const rig_link_store *store)
{
    memset(plan, 0, sizeof *plan);
    plan->store = *store;
    plan->state = RIG_LINK_PLAN_STATE_NONE;
}

rig_link_reason rig_link_plan_begin(rig_link_plan *plan, uint32_t size)
{
    /* Forget the old plan before anything else: from here on nothing may arm it. */
    plan->state = RIG_LINK_PLAN_STATE_NONE;
    plan->feeding = false;
    if (size == 0 || size > plan->store.capacity) return RIG_LINK_BAD_PAYLOAD;
    if (plan->store.erase(plan->store.context) != 0) return RIG_LINK_STORE_FAILED;
    plan->size = size;
    plan->received = 0;
    plan->state = RIG_LINK_PLAN_STATE_UPLOADING;
    return RIG_LINK_OK;
}

rig_link_reason rig_link_plan_chunk(rig_link_plan *plan, uint32_t offset, const uint8_t *data,
                                    uint32_t size)
{
    if (plan->state != RIG_LINK_PLAN_STATE_UPLOADING) return RIG_LINK_NO_PLAN;
    if (offset != plan->received || size > plan->size - plan->received) {
        return RIG_LINK_UPLOAD_OFFSET;
    }
    if (plan->store.write(plan->store.context, offset, data, size) != 0) {
        plan->state = RIG_LINK_PLAN_STATE_NONE;
        return RIG_LINK_STORE_FAILED;
    }
    plan->received += size;
    return RIG_LINK_OK;
}

static void pass_begin(rig_link_plan_pass *pass)
{
    rig_td_reader_init(&pass->reader);
    pass->read_at = 0;
    pass->chunk_filled = 0;
    pass->chunk_at = 0;
    pass->crc = 0;
    pass->sample_ready = false;
    pass->ended = false;
    pass->result = RIG_TD_NEED_MORE;
}

/* The pass has used up its chunk: its next step reads the partition (or ends the file). */
static bool pass_needs_read(const rig_link_plan_pass *pass)
{
    return pass->chunk_at == pass->chunk_filled && rig_td_reader_pending(&pass->reader) == 0;
}

/* Advances the pass to its next reader event (a header, a sample, the end, an error) or until
 * one chunk of the partition has been used up. Returns the reader's result; RIG_TD_NEED_MORE
 * means "call again". A read failure ends the pass with RIG_TD_ERR_TRUNCATED and
 * *read_failed set. */
static rig_td_result pass_step(rig_link_plan *plan, rig_link_plan_pass *pass, bool *read_failed)
{
    *read_failed = false;
    if (pass->ended) return pass->result;
    if (pass_needs_read(pass)) {
        uint32_t left = plan->size - pass->read_at;
        if (left == 0) {
            pass->ended = true;
            pass->result = rig_td_reader_finish(&pass->reader);
            return pass->result;
        }
        uint32_t n = left < RIG_LINK_PLAN_STEP_BYTES ? left : RIG_LINK_PLAN_STEP_BYTES;
        if (plan->store.read(plan->store.context, pass->read_at, pass->chunk, n) != 0) {
            *read_failed = true;
            pass->ended = true;
            pass->result = RIG_TD_ERR_TRUNCATED;
            return pass->result;
        }
        pass->crc = rig_crc32(pass->crc, pass->chunk, n);
        pass->read_at += n;
        pass->chunk_filled = n;
        pass->chunk_at = 0;
    }
    size_t consumed = 0;
    rig_td_result result = rig_td_reader_feed(&pass->reader, pass->chunk + pass->chunk_at,
                                              pass->chunk_filled - pass->chunk_at, &consumed);
    pass->chunk_at += (uint32_t)consumed;
    if (result == RIG_TD_SAMPLE) pass->sample_ready = true;
    /* COMPLETE before the last byte: whatever follows is trailing data, found on the next
     * step by the reader itself, so only an error or a complete file with nothing left ends. */
    if (result < 0 || (result == RIG_TD_COMPLETE && pass->read_at == plan->size &&
                       pass->chunk_at == pass->chunk_filled)) {
        pass->ended = true;
        pass->result = result;
    }
    return result;
}

static void check_begin(rig_link_plan *plan, const rig_device_config *device)
{
    rig_plan_checker_init(&plan->checker, device, RIG_SAMPLE_FIFO_CAPACITY);
    memset(&plan->problem, 0, sizeof plan->problem);
    pass_begin(&plan->pass);
    plan->state = RIG_LINK_PLAN_STATE_CHECKING;
}

rig_link_reason rig_link_plan_commit(rig_link_plan *plan, uint32_t crc,
                                     const rig_device_config *device)
{
    if (plan->state != RIG_LINK_PLAN_STATE_UPLOADING) return RIG_LINK_NO_PLAN;
    if (plan->received != plan->size) return RIG_LINK_UPLOAD_OFFSET;
    plan->expected_crc = crc;
    plan->host_crc = true;
    check_begin(plan, device);
    return RIG_LINK_OK;
}

void rig_link_plan_check_stored(rig_link_plan *plan, uint32_t size,
                                const rig_device_config *device)
{
    plan->feeding = false;
    plan->state = RIG_LINK_PLAN_STATE_NONE;
    if (size == 0 || size > plan->store.capacity) return;
    plan->size = size;
    plan->received = size;
    plan->host_crc = false;
    check_begin(plan, device);
}

static rig_link_plan_state refuse(rig_link_plan *plan, rig_link_plan_problem kind,
                                  uint32_t detail, uint32_t where, uint8_t joint)
{
    plan->problem.command = RIG_LINK_CMD_UPLOAD_COMMIT;
    plan->problem.reason = RIG_LINK_PLAN_INVALID;
    plan->problem.kind = (uint8_t)kind;
    plan->problem.joint = joint;
    plan->problem.detail = detail;
    plan->problem.where = where;
    plan->state = RIG_LINK_PLAN_STATE_INVALID;
    return plan->state;
}

/* The checker's verdict as the commit's refusal. */
static rig_link_plan_state refuse_verdict(rig_link_plan *plan)
{
    const rig_plan_report *r = &plan->checker.report;
    switch (r->verdict) {
    case RIG_PLAN_DEVICE:
        return refuse(plan, RIG_LINK_PLAN_PROBLEM_DEVICE, (uint32_t)(-(int)r->format_error), 0,
                      (uint8_t)r->joint);
    case RIG_PLAN_RESERVE:
        return refuse(plan, RIG_LINK_PLAN_PROBLEM_RESERVE, r->header.stop_samples,
                      r->fifo_capacity - 1u, 0xFF);
    case RIG_PLAN_SAMPLE:
        return refuse(plan, RIG_LINK_PLAN_PROBLEM_SAMPLE, (uint32_t)r->sample.verdict,
                      r->sample.sample, (uint8_t)r->sample.joint);
    case RIG_PLAN_EVENTS:
        return refuse(plan, RIG_LINK_PLAN_PROBLEM_EVENTS, r->header.event_count,
                      RIG_EVENT_CAPACITY, 0xFF);
    case RIG_PLAN_FORMAT:
    case RIG_PLAN_OK:
        break;
    }
    return refuse(plan, RIG_LINK_PLAN_PROBLEM_FORMAT, (uint32_t)(-(int)r->format_error),
                  (uint32_t)r->error_offset, 0xFF);
}

rig_link_plan_state rig_link_plan_check_step(rig_link_plan *plan)
{
    if (plan->state != RIG_LINK_PLAN_STATE_CHECKING) return plan->state;
    rig_link_plan_pass *pass = &plan->pass;
    uint32_t reads_left = 1; /* one chunk of the partition, and the samples it completes */
    while (!pass->ended) {
        if (pass_needs_read(pass) && reads_left-- == 0) break;
        bool read_failed;
        rig_td_result result = pass_step(plan, pass, &read_failed);
        if (read_failed) {
            return refuse(plan, RIG_LINK_PLAN_PROBLEM_READ, 0, pass->read_at, 0xFF);
        }
        rig_plan_checker *checker = &plan->checker;
        rig_plan_verdict verdict = RIG_PLAN_OK;
        if (result == RIG_TD_HEADER) {
            verdict = rig_plan_checker_header(checker, &pass->reader.header);
        } else if (result == RIG_TD_SAMPLE) {
            pass->sample_ready = false;
            verdict = rig_plan_checker_sample(checker, pass->reader.sample);
        } else if (result == RIG_TD_EVENT) {
            verdict = rig_plan_checker_event(checker, &pass->reader.event);
        }
        if (verdict != RIG_PLAN_OK) return refuse_verdict(plan);
        if (pass->ended && pass->result != RIG_TD_COMPLETE) {
            return refuse(plan, RIG_LINK_PLAN_PROBLEM_FORMAT, (uint32_t)(-(int)pass->result),
                          (uint32_t)pass->reader.error_offset, 0xFF);
        }
    }
    if (!pass->ended) return plan->state;
    if (rig_plan_checker_complete(&plan->checker, plan->size) != RIG_PLAN_OK) {
        return refuse_verdict(plan);
    }
    if (plan->host_crc && pass->crc != plan->expected_crc) {
        return refuse(plan, RIG_LINK_PLAN_PROBLEM_CRC, pass->crc, plan->size, 0xFF);
    }
    plan->crc = pass->crc;
    plan->header = pass->reader.header;
    plan->state = RIG_LINK_PLAN_STATE_VALID;
    return plan->state;
}

void rig_link_plan_feed_begin(rig_link_plan *plan)
{
    pass_begin(&plan->pass);
    plan->feeding = plan->state == RIG_LINK_PLAN_STATE_VALID;
}

uint32_t rig_link_plan_feed(rig_link_plan *plan, rig_runtime *rt, uint32_t max_samples)
{
    rig_link_plan_pass *pass = &plan->pass;
    uint32_t pushed = 0;
    uint32_t reads_left = 1; /* one chunk of the partition per call */
    while (plan->feeding && pushed < max_samples) {
        if (pass->sample_ready) {
            rig_result result = rig_runtime_push_sample(rt, pass->reader.sample);
            if (result == RIG_ERR_FULL) break;
            pass->sample_ready = false;
            if (result != RIG_OK) {
                plan->feeding = false; /* refused: the runtime has its reason */
                break;
            }
            pushed++;
            continue;
        }
        if (pass->ended) {
            plan->feeding = false;
            break;
        }
        if (pass_needs_read(pass) && reads_left-- == 0) break;
        bool read_failed;
        rig_td_result result = pass_step(plan, pass, &read_failed);
        if (result < 0) plan->feeding = false; /* the partition changed since its check */
        /* A version 3 plan's events come before its samples, so they are all queued while
         * the runtime is IDLE (ARM feeds the FIFO before it arms); one the runtime refuses
         * ends the feed, and ARM then finds too few samples queued. */
        if (result == RIG_TD_EVENT && rig_runtime_push_event(rt, &pass->reader.event) != RIG_OK) {
            plan->feeding = false;
        }
    }
    return pushed;
}
