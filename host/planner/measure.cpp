#include "measure.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>

namespace rig {

namespace {

// Sample k lies on line i (near_segments {i, -1}, piece 2 i) or on the arc of corner c
// ({c, c + 1}, piece 2 c + 1).
std::size_t piece_of(const SampledTrajectory &x, std::size_t k) {
    const auto &near = x.near_segments[k];
    return near[1] < 0 ? 2 * static_cast<std::size_t>(near[0])
                       : 2 * static_cast<std::size_t>(near[0]) + 1;
}

double piece_speed_limit(const Task &task, std::size_t piece) {
    const std::size_t i = piece / 2;
    return piece % 2 == 0 ? segment_velocity(task, i)
                          : std::min(segment_velocity(task, i), segment_velocity(task, i + 1));
}

} // namespace

// The step from sample k - 1 to k moves no faster than the fastest point between them, so
// its speed is held against the highest v_a of the pieces it crosses.
double step_speed_limit(const Task &task, const SampledTrajectory &x, std::size_t k) {
    double limit = 0;
    for (std::size_t piece = piece_of(x, k - 1); piece <= piece_of(x, k); ++piece)
        limit = std::max(limit, piece_speed_limit(task, piece));
    return limit;
}

// A sample on corner c's arc is held against that corner's rho; one on a line (where the
// plan lies on the objective segment) against the larger rho of the corners at its ends. An
// exact stop (rho 0) is held to within exact_stop_tolerance.
double sample_allowance(const Task &task, const SampledTrajectory &x, std::size_t k) {
    const auto &near = x.near_segments[k];
    const std::size_t corners = task.waypoints.size() - 2;
    double rho = 0;
    if (near[1] >= 0) {
        rho = corner_rho(task, static_cast<std::size_t>(near[0]));
    } else {
        const std::size_t i = static_cast<std::size_t>(near[0]);
        if (corners == 0)
            rho = task.allowance;
        if (i > 0)
            rho = std::max(rho, corner_rho(task, i - 1));
        if (i < corners)
            rho = std::max(rho, corner_rho(task, i));
    }
    return std::max(rho, exact_stop_tolerance);
}

Measures measure(const Task &task, const PlannedPath &path, const SampledTrajectory &x) {
    Measures m;
    const double ts = x.period;
    const std::size_t n = x.q.size();
    // The differences the servo sees: the runtime holds the plan at its first sample before it
    // and at its last after it (rig_sample_check.h), so q[-1] = q[-2] = q[0] and
    // q[n] = q[n+1] = q[n-1]; the differences across those holds are the start and the end
    // at rest, checked like every other.
    const auto held = [&](long k) {
        return x.q[static_cast<std::size_t>(std::clamp(k, 0L, static_cast<long>(n) - 1))];
    };
    const long last = static_cast<long>(n) - 1;
    for (long k = 0; k <= last; ++k) {
        const Vec3 dd = (held(k + 1) - 2.0 * held(k) + held(k - 1)).cwiseAbs() / (ts * ts);
        if ((dd.array() > task.accel_limit.array()).any())
            ++m.over_limit_samples;
        for (int j = 0; j < 3; ++j)
            if (dd[j] > m.peak_accel[j]) {
                m.peak_accel[j] = dd[j];
                m.peak_accel_sample[static_cast<std::size_t>(j)] = static_cast<std::size_t>(k);
            }
    }
    for (std::size_t k = 1; k < n; ++k) {
        const Vec3 qd = (x.q[k] - x.q[k - 1]).cwiseAbs() / ts;
        for (int j = 0; j < 3; ++j)
            if (qd[j] > m.peak_velocity[j]) {
                m.peak_velocity[j] = qd[j];
                m.peak_velocity_sample[static_cast<std::size_t>(j)] = k;
            }
        const double v = (x.p[k] - x.p[k - 1]).norm() / ts;
        if (v > m.peak_speed) {
            m.peak_speed = v;
            m.peak_speed_sample = k;
        }
        m.speed_ratio = std::max(m.speed_ratio, v / step_speed_limit(task, x, k));
        const double rho = std::max(sample_allowance(task, x, k - 1), sample_allowance(task, x, k));
        for (const double f : {0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875}) {
            const Vec3 c = forward(task.arm, x.q[k - 1] + f * (x.q[k] - x.q[k - 1]));
            double e = distance_to_segment(path, x.near_segments[k - 1][0], c);
            for (const int s : {x.near_segments[k - 1][1], x.near_segments[k][0], x.near_segments[k][1]})
                if (s >= 0)
                    e = std::min(e, distance_to_segment(path, s, c));
            if (e > m.max_chord_deviation) {
                m.max_chord_deviation = e;
                m.max_chord_deviation_sample = k;
            }
            m.chord_deviation_ratio = std::max(m.chord_deviation_ratio, e / rho);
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
        m.deviation_ratio = std::max(m.deviation_ratio, e / sample_allowance(task, x, k));
        for (int j = 0; j < 3; ++j)
            if (x.q[k][j] < task.arm.joint_min[j] || x.q[k][j] > task.arm.joint_max[j])
                m.within_joint_limits = false;
    }
    m.accel_ratio = m.peak_accel.cwiseQuotient(task.accel_limit);
    m.velocity_ratio = m.peak_velocity.cwiseQuotient(task.velocity_limit); // 0 for no limit
    if (has_jerk_limit(task)) {
        // From the start's hold (q[1] - q[0]) to the end's (q[n-2] - q[n-1]).
        for (long k = -1; k <= last; ++k) {
            const Vec3 ddd =
                (held(k + 2) - 3.0 * held(k + 1) + 3.0 * held(k) - held(k - 1)).cwiseAbs() /
                (ts * ts * ts);
            for (int j = 0; j < 3; ++j)
                if (ddd[j] > m.peak_jerk[j]) {
                    m.peak_jerk[j] = ddd[j];
                    m.peak_jerk_sample[static_cast<std::size_t>(j)] =
                        static_cast<std::size_t>(std::max(k, 0L));
                }
        }
        m.jerk_ratio = m.peak_jerk.cwiseQuotient(task.jerk_limit);
    }
    return m;
}

} // namespace rig
