#include "rig_plan_check.h"

#include <string.h>

void rig_plan_checker_init(rig_plan_checker *c, const rig_device_config *device,
                           uint32_t fifo_capacity)
{
    memset(c, 0, sizeof *c);
    c->report.fifo_capacity = fifo_capacity;
    c->device = device;
    for (int j = 0; j < RIG_MAX_JOINTS; j++) {
        c->position_min[j] = j < device->joint_count ? device->joint[j].position_min : 0.0;
        c->position_max[j] = j < device->joint_count ? device->joint[j].position_max : 0.0;
    }
}

rig_plan_verdict rig_plan_checker_header(rig_plan_checker *c, const rig_td_header *h)
{
    rig_plan_report *r = &c->report;
    r->header = *h;
    rig_td_device_expectation expect = rig_device_config_expectation(c->device);
    uint16_t joint = 0;
    rig_td_result fit = rig_td_check_device(h, &expect, &joint);
    if (fit != RIG_TD_HEADER) {
        r->verdict = RIG_PLAN_DEVICE;
        r->format_error = fit;
        r->joint = joint;
        return r->verdict;
    }
    if (h->stop_samples == 0 || h->stop_samples >= r->fifo_capacity) {
        r->verdict = RIG_PLAN_RESERVE;
        return r->verdict;
    }
    if (h->event_count > RIG_EVENT_CAPACITY) {
        r->verdict = RIG_PLAN_EVENTS;
        return r->verdict;
    }
    rig_sample_check_init(&c->samples, h->joint_count, (double)h->period_ns * 1e-9,
                          h->accel_limit, c->position_min, c->position_max);
    return RIG_PLAN_OK;
}

rig_plan_verdict rig_plan_checker_sample(rig_plan_checker *c, const double *positions)
{
    if (rig_sample_check_push(&c->samples, positions, &c->report.sample) != RIG_SAMPLE_OK) {
        c->report.verdict = RIG_PLAN_SAMPLE;
    }
    return c->report.verdict;
}

rig_plan_verdict rig_plan_checker_event(rig_plan_checker *c, const rig_td_event *event)
{
    (void)event; /* its order and output are the reader's checks; the count the header's */
    return c->report.verdict;
}

rig_plan_verdict rig_plan_checker_complete(rig_plan_checker *c, size_t length)
{
    if (rig_sample_check_finish(&c->samples, &c->report.sample) != RIG_SAMPLE_OK) {
        c->report.verdict = RIG_PLAN_SAMPLE;
    } else {
        c->report.length = length;
    }
    return c->report.verdict;
}

rig_plan_verdict rig_plan_checker_format(rig_plan_checker *c, rig_td_result error,
                                         uint64_t offset, const char *field)
{
    c->report.verdict = RIG_PLAN_FORMAT;
    c->report.format_error = error;
    c->report.error_offset = offset;
    c->report.error_field = field;
    return c->report.verdict;
}

rig_plan_verdict rig_plan_check(rig_td_reader *reader, const uint8_t *bytes, size_t size,
                                const rig_device_config *device, uint32_t fifo_capacity,
                                rig_plan_report *report)
{
    static const char end_of_memory[] = "the end of the plan's memory";
    rig_plan_checker c;
    rig_plan_checker_init(&c, device, fifo_capacity);
    rig_td_reader_init(reader);
    rig_plan_verdict v = RIG_PLAN_OK;
    size_t at = 0;
    for (;;) {
        size_t consumed = 0;
        rig_td_result r = rig_td_reader_feed(reader, bytes + at, size - at, &consumed);
        at += consumed;
        if (r == RIG_TD_HEADER) {
            v = rig_plan_checker_header(&c, &reader->header);
        } else if (r == RIG_TD_SAMPLE) {
            v = rig_plan_checker_sample(&c, reader->sample);
        } else if (r == RIG_TD_EVENT) {
            v = rig_plan_checker_event(&c, &reader->event);
        } else if (r == RIG_TD_COMPLETE) {
            v = rig_plan_checker_complete(&c, at);
            break;
        } else if (r == RIG_TD_NEED_MORE) {
            /* Only once every byte was taken: the memory ended before the file did. */
            v = rig_plan_checker_format(&c, RIG_TD_ERR_TRUNCATED, at, end_of_memory);
        } else {
            v = rig_plan_checker_format(&c, reader->error, reader->error_offset,
                                        reader->error_field);
        }
        if (v != RIG_PLAN_OK) break;
    }
    *report = c.report;
    return v;
}

const char *rig_plan_verdict_name(rig_plan_verdict verdict)
{
    switch (verdict) {
    case RIG_PLAN_OK: return "ok";
    case RIG_PLAN_FORMAT: return "not an intact taught-data file";
    case RIG_PLAN_DEVICE: return "does not fit the device";
    case RIG_PLAN_SAMPLE: return "a sample breaks its limits";
    case RIG_PLAN_RESERVE: return "stop reserve missing or beyond the sample FIFO";
    case RIG_PLAN_EVENTS: return "more events than the runtime holds";
    }
    return "unknown";
}
