#include "stop_reserve.hpp"

#include <algorithm>
#include <vector>

#include "kinematics.hpp"

extern "C" {
#include "rig_playback.h"
}

namespace rig {

StopReserve stop_reserve(const Plan &plan, double share)
{
    const std::vector<Vec3> &q = plan.samples.q;
    std::vector<double> flat;
    flat.reserve(q.size() * 3);
    for (const Vec3 &p : q) flat.insert(flat.end(), {p[0], p[1], p[2]});
    double limits[3] = {plan.claimed_limits[0], plan.claimed_limits[1], plan.claimed_limits[2]};
    rig_stop_need need = rig_playback_stop_need(flat.data(), static_cast<uint32_t>(q.size()), 3,
                                                plan.task.sample_period, limits, share);
    StopReserve reserve;
    reserve.samples_ahead = need.samples_ahead > 0 ? need.samples_ahead : 1;
    reserve.ticks = need.ticks;
    reserve.from_sample = need.from_sample;
    // Along the polyline of the tool positions the stop passes; it ends short of the last
    // sample it reads (the window), so this is an upper bound by at most a few samples.
    std::size_t last = std::min(q.size() - 1, std::size_t(need.from_sample) + need.samples_ahead);
    for (std::size_t k = need.from_sample; k < last; k++) {
        reserve.distance += (forward(plan.task.arm, q[k + 1]) -
                             forward(plan.task.arm, q[k])).norm();
    }
    return reserve;
}

void attach_stop_reserve(Plan &plan)
{
    StopReserve stop = stop_reserve(plan, 1.0);
    plan.stop_time = stop.ticks * plan.task.sample_period;
    plan.stop_distance = stop.distance;
    plan.stop_from_sample = stop.from_sample;
    StopReserve gentle = stop_reserve(plan, RIG_PLAYBACK_GENTLE_STOP);
    plan.stop_samples = gentle.samples_ahead;
    plan.gentle_stop_time = gentle.ticks * plan.task.sample_period;
    plan.gentle_stop_distance = gentle.distance;
}

} // namespace rig
