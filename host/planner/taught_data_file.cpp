// The taught data of a plan, encoded by the firmware's own writer (rig_taught_data.h), so
// the host and the device share one implementation of the format.
#include "output.hpp"

extern "C" {
#include "rig_taught_data.h"
}

#include <cmath>
#include <cstdio>
#include <cstring>

namespace rig {

Expected<std::vector<std::uint8_t>> taught_data_bytes(const Plan &plan) {
    rig_td_header header;
    std::memset(&header, 0, sizeof header);
    header.format_version = RIG_TD_FORMAT_VERSION;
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

    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(rig_td_file_size(&header)));
    rig_td_writer writer;
    rig_td_result r = rig_td_writer_begin(&writer, &header, bytes.data());
    if (r != RIG_TD_HEADER)
        return Error{"taught data", std::string("header refused: ") + rig_td_result_text(r)};
    std::size_t at = RIG_TD_HEADER_SIZE;
    const std::size_t step = rig_td_sample_size(3);
    for (const Vec3 &q : plan.samples.q) {
        const double positions[3] = {q[0], q[1], q[2]};
        r = rig_td_writer_sample(&writer, positions, bytes.data() + at);
        if (r != RIG_TD_SAMPLE)
            return Error{"taught data", std::string("sample refused: ") + rig_td_result_text(r)};
        at += step;
    }
    r = rig_td_writer_end(&writer, bytes.data() + at);
    if (r != RIG_TD_COMPLETE)
        return Error{"taught data", std::string("trailer refused: ") + rig_td_result_text(r)};
    return bytes;
}

} // namespace rig
