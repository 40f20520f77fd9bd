#include "measure.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>

namespace rig {

namespace {

// A sample on line i (near_segments {i, -1}) lies on piece 2 i, one on the arc of corner c
// ({c, c + 1}) on piece 2 c + 1.
std::size_t piece_of(const std::array<int, 2> &near) {
    return near[1] < 0 ? 2 * static_cast<std::size_t>(near[0])
                       : 2 * static_cast<std::size_t>(near[0]) + 1;
}

double piece_speed_limit(const Task &task, std::size_t piece) {
    const std::size_t i = piece / 2;
    return piece % 2 == 0 ? segment_velocity(task, i)
                          : std::min(segment_velocity(task, i), segment_velocity(task, i + 1));
}

} // namespace

// The step between two samples moves no faster than the fastest point between them, so its
// speed is held against the highest v_a of the pieces it crosses.
double step_speed_limit(const Task &task, const std::array<int, 2> &from,
                        const std::array<int, 2> &to) {
    double limit = 0;
    for (std::size_t piece = piece_of(from); piece <= piece_of(to); ++piece)
        limit = std::max(limit, piece_speed_limit(task, piece));
    return limit;
}

namespace {

// A sample on corner c's arc is held against that corner's rho; one on a line (where the
// plan lies on the objective segment) against the line's, line_rho: the larger rho of the
// corners at its ends. 0: none (exact stops only).
double piece_allowance(const Task &task, const std::array<int, 2> &near) {
    const std::size_t i = static_cast<std::size_t>(near[0]);
    return near[1] >= 0 ? corner_rho(task, i) : line_rho(task, i);
}

} // namespace

// A line with no allowance (between exact stops) is held to within exact_stop_tolerance.
double sample_allowance(const Task &task, const std::array<int, 2> &near) {
    return std::max(piece_allowance(task, near), exact_stop_tolerance);
}

Measurer::Measurer(const Task &task, const PlannedPath &path, double period)
    : task_(task), path_(path), ts_(period) {}

// The differences the servo sees: the runtime holds the plan at its first sample before it
// and at its last after it (rig_sample_check.h), so q[-1] = q[-2] = q[0] and
// q[n] = q[n+1] = q[n-1]; the differences across those holds are the start and the end at
// rest, checked like every other. Only the last four samples are kept: a difference is taken
// as soon as its last sample is known, and those across the end's hold in finish().
const Vec3 &Measurer::held(long k) const {
    return ring_[static_cast<std::size_t>(std::clamp(k, 0L, n_ - 1)) % ring_.size()].q;
}

const Sample &Measurer::back(std::size_t i) const {
    return ring_[static_cast<std::size_t>(n_ - 1 - static_cast<long>(i)) % ring_.size()];
}

void Measurer::second_difference(long k) {
    const Vec3 dd = (held(k + 1) - 2.0 * held(k) + held(k - 1)).cwiseAbs() / (ts_ * ts_);
    if ((dd.array() > task_.accel_limit.array()).any())
        ++m_.over_limit_samples;
    for (int j = 0; j < 3; ++j)
        if (dd[j] > m_.peak_accel[j]) {
            m_.peak_accel[j] = dd[j];
            m_.peak_accel_sample[static_cast<std::size_t>(j)] = static_cast<std::size_t>(k);
        }
}

void Measurer::third_difference(long k) {
    if (!has_jerk_limit(task_))
        return;
    const Vec3 ddd = (held(k + 2) - 3.0 * held(k + 1) + 3.0 * held(k) - held(k - 1)).cwiseAbs() /
                     (ts_ * ts_ * ts_);
    for (int j = 0; j < 3; ++j)
        if (ddd[j] > m_.peak_jerk[j]) {
            m_.peak_jerk[j] = ddd[j];
            m_.peak_jerk_sample[static_cast<std::size_t>(j)] = static_cast<std::size_t>(std::max(k, 0L));
        }
}

void Measurer::add(const Sample &x) {
    const long k = n_;
    ring_[static_cast<std::size_t>(k) % ring_.size()] = x;
    ++n_;
    if (k >= 1) {
        second_difference(k - 1);
        third_difference(k - 2); // from the start's hold (q[1] - q[0]) on
        const Sample &before = back(1);
        const Vec3 qd = (x.q - before.q).cwiseAbs() / ts_;
        for (int j = 0; j < 3; ++j)
            if (qd[j] > m_.peak_velocity[j]) {
                m_.peak_velocity[j] = qd[j];
                m_.peak_velocity_sample[static_cast<std::size_t>(j)] = static_cast<std::size_t>(k);
            }
        const double v = (x.p - before.p).norm() / ts_;
        if (v > m_.peak_speed) {
            m_.peak_speed = v;
            m_.peak_speed_sample = static_cast<std::size_t>(k);
        }
        m_.speed_ratio = std::max(m_.speed_ratio,
                                  v / step_speed_limit(task_, before.near_segments, x.near_segments));
        // The chord is held to the allowance of the pieces at its ends; between pieces with
        // none (exact stops only, line_rho) it is measured but held to nothing.
        const double rho = std::max(piece_allowance(task_, before.near_segments),
                                    piece_allowance(task_, x.near_segments));
        for (const double f : {0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875}) {
            const Vec3 c = forward(task_.arm, before.q + f * (x.q - before.q));
            double e = distance_to_segment(path_, before.near_segments[0], c);
            for (const int s : {before.near_segments[1], x.near_segments[0], x.near_segments[1]})
                if (s >= 0)
                    e = std::min(e, distance_to_segment(path_, s, c));
            if (e > m_.max_chord_deviation) {
                m_.max_chord_deviation = e;
                m_.max_chord_deviation_sample = static_cast<std::size_t>(k);
            }
            if (rho > 0)
                m_.chord_deviation_ratio = std::max(m_.chord_deviation_ratio, e / rho);
        }
    }
    // The nearest of the objective segments beside the sample: an upper bound on the
    // distance to the whole objective path.
    double e = distance_to_segment(path_, x.near_segments[0], x.p);
    if (x.near_segments[1] >= 0)
        e = std::min(e, distance_to_segment(path_, x.near_segments[1], x.p));
    if (e > m_.max_deviation) {
        m_.max_deviation = e;
        m_.max_deviation_sample = static_cast<std::size_t>(k);
    }
    m_.deviation_ratio = std::max(m_.deviation_ratio, e / sample_allowance(task_, x.near_segments));
    for (int j = 0; j < 3; ++j)
        if (x.q[j] < task_.arm.joint_min[j] || x.q[j] > task_.arm.joint_max[j])
            m_.within_joint_limits = false;
}

Measures Measurer::finish() {
    if (n_ > 0) {
        // Across the end's hold: the last sample's second difference, and the third
        // differences up to the end's hold (q[n-2] - q[n-1]).
        second_difference(n_ - 1);
        third_difference(n_ - 2);
        third_difference(n_ - 1);
    }
    m_.accel_ratio = m_.peak_accel.cwiseQuotient(task_.accel_limit);
    m_.velocity_ratio = m_.peak_velocity.cwiseQuotient(task_.velocity_limit); // 0 for no limit
    if (has_jerk_limit(task_))
        m_.jerk_ratio = m_.peak_jerk.cwiseQuotient(task_.jerk_limit);
    return m_;
}

} // namespace rig
