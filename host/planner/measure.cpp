#include "measure.hpp"

#include <algorithm>
#include <cmath>

namespace rig {

Measures measure(const Task &task, const PlannedPath &path, const SampledTrajectory &x) {
    Measures m;
    const double ts = x.period;
    const std::size_t n = x.q.size();
    for (std::size_t k = 1; k + 1 < n; ++k) {
        const Vec3 dd = (x.q[k + 1] - 2.0 * x.q[k] + x.q[k - 1]).cwiseAbs() / (ts * ts);
        if ((dd.array() > task.accel_limit.array()).any())
            ++m.over_limit_samples;
        for (int j = 0; j < 3; ++j)
            if (dd[j] > m.peak_accel[j]) {
                m.peak_accel[j] = dd[j];
                m.peak_accel_sample[static_cast<std::size_t>(j)] = k;
            }
    }
    for (std::size_t k = 1; k < n; ++k) {
        const double v = (x.p[k] - x.p[k - 1]).norm() / ts;
        if (v > m.peak_speed) {
            m.peak_speed = v;
            m.peak_speed_sample = k;
        }
    }
    for (std::size_t k = 0; k < n; ++k) {
        // The nearest of the objective segments beside the sample: an upper bound on the
        // distance to the whole objective path.
        double e = distance_to_segment(path, x.near_segments[k][0], x.p[k]);
        if (x.near_segments[k][1] >= 0)
            e = std::min(e, distance_to_segment(path, x.near_segments[k][1], x.p[k]));
        if (e > m.max_deviation) {
            m.max_deviation = e;
            m.max_deviation_sample = k;
        }
        for (int j = 0; j < 3; ++j)
            if (x.q[k][j] < task.arm.joint_min[j] || x.q[k][j] > task.arm.joint_max[j])
                m.within_joint_limits = false;
    }
    m.accel_ratio = m.peak_accel.cwiseQuotient(task.accel_limit);
    m.speed_ratio = m.peak_speed / task.assigned_velocity;
    m.deviation_ratio = m.max_deviation / task.allowance;
    return m;
}

} // namespace rig
