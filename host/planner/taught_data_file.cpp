// The taught data of a plan, encoded by the firmware's own writer (rig_taught_data.h), so
// the host and the device share one implementation of the format. It is streamed into the
// file as it is encoded, from the samples made again one at a time: nothing the size of the
// samples is held.
#include "output.hpp"

#include "taught_data_file.hpp" // host/common: the one encoder of taught data

#include <cmath>
#include <cstdio>
#include <functional>
#include <ostream>

namespace rig {

namespace {

// The header and the event track of a plan, or an error if the format cannot hold it.
Expected<TaughtData> header_of(const Plan &plan) {
    TaughtData data;
    rig_td_header &header = data.header;
    header.format_version = RIG_TD_FORMAT_VERSION; // 2: samples in CRC blocks
    header.block_samples = kTaughtDataBlockSamples;
    header.stop_samples = plan.stop_samples;
    header.joint_count = 3;
    header.period_ns = static_cast<std::uint32_t>(std::llround(plan.task.sample_period * 1e9));
    header.sample_count = static_cast<std::uint32_t>(plan.sample_count);
    for (int j = 0; j < 3; ++j)
        header.accel_limit[j] = plan.claimed_limits[j];
    std::snprintf(header.robot_model, sizeof header.robot_model, "%s",
                  plan.task.robot_model.c_str());
    std::snprintf(header.planner, sizeof header.planner, "%s", plan.planner.c_str());
    if (plan.sample_count > RIG_TD_MAX_SAMPLES)
        return Error{"taught data", "too many samples for the format"};
    // A plan with events (a program's M3/M5 ...) is written in version 3, with its event
    // track; one without stays in version 2, which every reader since it reads.
    if (!plan.events.empty()) {
        header.format_version = RIG_TD_EVENTS_VERSION;
        header.event_count = static_cast<std::uint32_t>(plan.events.size());
        for (const PlannedEvent &e : plan.events) {
            rig_td_event event{};
            event.sample = e.sample;
            event.output = e.event.output;
            event.on = e.event.on ? 1 : 0;
            event.value = e.event.value;
            data.events.push_back(event);
        }
    }
    return data;
}

// The encoded taught data, put piece by piece; the samples made again as the writer asks
// for them (in order, k = 0, 1, ...), and checked against those measured.
bool stream_plan(const Plan &plan, const TaughtData &data,
                 const std::function<bool(const std::uint8_t *, std::size_t)> &put,
                 std::string &error) {
    PlanSamples samples(plan);
    // Vec3 is three contiguous doubles: the writer reads the sample where it lies.
    if (!stream_taught_data(
            data.header, data.events, [&](std::uint32_t) { return samples.next().q.data(); },
            put, error))
        return false;
    if (auto same = samples.check(); !same) {
        error = same.error().text();
        return false;
    }
    return true;
}

} // namespace

Expected<bool> check_taught_data(const Plan &plan) {
    auto data = header_of(plan);
    if (!data)
        return data.error();
    rig_td_writer writer;
    std::uint8_t header[RIG_TD_HEADER_SIZE];
    const rig_td_result r = rig_td_writer_begin(&writer, &data->header, header);
    if (r != RIG_TD_HEADER)
        return Error{"taught data", std::string("header refused: ") + rig_td_result_text(r)};
    if (!plan.samples_finite)
        return Error{"taught data", "a sample is not a finite number"};
    return true;
}

bool write_taught_data(const Plan &plan, std::ostream &out, std::string &error) {
    auto data = header_of(plan);
    if (!data) {
        error = data.error().text();
        return false;
    }
    return stream_plan(
               plan, data.value(),
               [&](const std::uint8_t *piece, std::size_t size) {
                   out.write(reinterpret_cast<const char *>(piece),
                             static_cast<std::streamsize>(size));
                   return static_cast<bool>(out);
               },
               error) &&
           static_cast<bool>(out);
}

Expected<std::vector<std::uint8_t>> taught_data_bytes(const Plan &plan) {
    auto data = header_of(plan);
    if (!data)
        return data.error();
    std::vector<std::uint8_t> bytes;
    std::string error;
    if (!stream_plan(
            plan, data.value(),
            [&](const std::uint8_t *piece, std::size_t size) {
                bytes.insert(bytes.end(), piece, piece + size);
                return true;
            },
            error))
        return Error{"taught data", error};
    return bytes;
}

} // namespace rig
