// The taught data of a plan, encoded by the firmware's own writer (rig_taught_data.h), so
// the host and the device share one implementation of the format.
#include "output.hpp"

#include "taught_data_file.hpp" // host/common: the one encoder of taught data

#include <cmath>
#include <cstdio>

namespace rig {

Expected<std::vector<std::uint8_t>> taught_data_bytes(const Plan &plan) {
    TaughtData data;
    rig_td_header &header = data.header;
    header.format_version = RIG_TD_FORMAT_VERSION; // 2: samples in CRC blocks
    header.block_samples = kTaughtDataBlockSamples;
    header.stop_samples = plan.stop_samples;
    header.joint_count = 3;
    header.period_ns = static_cast<std::uint32_t>(std::llround(plan.task.sample_period * 1e9));
    header.sample_count = static_cast<std::uint32_t>(plan.samples.q.size());
    for (int j = 0; j < 3; ++j)
        header.accel_limit[j] = plan.claimed_limits[j];
    std::snprintf(header.robot_model, sizeof header.robot_model, "%s",
                  plan.task.robot_model.c_str());
    std::snprintf(header.planner, sizeof header.planner, "%s", plan.planner.c_str());
    if (plan.samples.q.size() > RIG_TD_MAX_SAMPLES)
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
    data.positions.reserve(3 * plan.samples.q.size());
    for (const Vec3 &q : plan.samples.q)
        data.positions.insert(data.positions.end(), {q[0], q[1], q[2]});
    std::vector<std::uint8_t> bytes;
    std::string error;
    if (!encode_taught_data(data, bytes, error))
        return Error{"taught data", error};
    return bytes;
}

} // namespace rig
