#include "rig_plan_check.h"

#include <string.h>

static rig_plan_verdict format_error(rig_plan_report *report, const rig_td_reader *reader)
{
    report->verdict = RIG_PLAN_FORMAT;
    report->format_error = reader->error;
    report->error_offset = reader->error_offset;
    report->error_field = reader->error_field;
    return report->verdict;
}

rig_plan_verdict rig_plan_check(rig_td_reader *reader, const uint8_t *bytes, size_t size,
                                const rig_device_config *device, uint32_t fifo_capacity,
                                rig_plan_report *report)
{
    memset(report, 0, sizeof *report);
    report->fifo_capacity = fifo_capacity;
    rig_td_reader_init(reader);
    rig_td_device_expectation expect = rig_device_config_expectation(device);
    rig_sample_check check;
    double lo[RIG_MAX_JOINTS], hi[RIG_MAX_JOINTS];
    for (int j = 0; j < device->joint_count; j++) {
        lo[j] = device->joint[j].position_min;
        hi[j] = device->joint[j].position_max;
    }

    size_t at = 0;
    for (;;) {
        size_t consumed = 0;
        rig_td_result r = rig_td_reader_feed(reader, bytes + at, size - at, &consumed);
        at += consumed;
        if (r == RIG_TD_HEADER) {
            report->header = reader->header;
            uint16_t joint = 0;
            rig_td_result fit = rig_td_check_device(&reader->header, &expect, &joint);
            if (fit != RIG_TD_HEADER) {
                report->verdict = RIG_PLAN_DEVICE;
                report->format_error = fit;
                report->joint = joint;
                return report->verdict;
            }
            const rig_td_header *h = &reader->header;
            if (h->stop_samples == 0 || h->stop_samples >= fifo_capacity) {
                report->verdict = RIG_PLAN_RESERVE;
                return report->verdict;
            }
            rig_sample_check_init(&check, h->joint_count, (double)h->period_ns * 1e-9,
                                  h->accel_limit, lo, hi);
        } else if (r == RIG_TD_SAMPLE) {
            if (rig_sample_check_push(&check, reader->sample, &report->sample) != RIG_SAMPLE_OK) {
                report->verdict = RIG_PLAN_SAMPLE;
                return report->verdict;
            }
        } else if (r == RIG_TD_COMPLETE) {
            if (rig_sample_check_finish(&check, &report->sample) != RIG_SAMPLE_OK) {
                report->verdict = RIG_PLAN_SAMPLE;
                return report->verdict;
            }
            report->length = at;
            return RIG_PLAN_OK;
        } else if (r == RIG_TD_NEED_MORE) {
            /* The partition ended before the file did. */
            if (at >= size) {
                report->verdict = RIG_PLAN_FORMAT;
                report->format_error = RIG_TD_ERR_TRUNCATED;
                report->error_offset = at;
                report->error_field = "the end of the plan's memory";
                return report->verdict;
            }
        } else {
            return format_error(report, reader);
        }
    }
}

const char *rig_plan_verdict_name(rig_plan_verdict verdict)
{
    switch (verdict) {
    case RIG_PLAN_OK: return "ok";
    case RIG_PLAN_FORMAT: return "not an intact taught-data file";
    case RIG_PLAN_DEVICE: return "does not fit the device";
    case RIG_PLAN_SAMPLE: return "a sample breaks its limits";
    case RIG_PLAN_RESERVE: return "stop reserve missing or beyond the sample FIFO";
    }
    return "unknown";
}
