#pragma once
// How much planning one fuzz input may ask for. The planner's time grows with the samples a
// plan has (path time / sample period) and with its rounds (limit retries, servo rounds), so
// a fuzzer left alone spends seconds on one slow, legal task and finds little. The targets
// that plan (fuzz_task_file, fuzz_gcode) plan only tasks under these bounds and with fewer
// rounds than rig-plan allows; everything else about the task is still read and checked.

#include "plan.hpp"
#include "task.hpp"

#include <algorithm>
#include <cstddef>

namespace rig::fuzz {

constexpr std::size_t max_waypoints = 5;
constexpr double max_samples = 1000;

// An over-estimate of the plan's samples: the path at its slowest segment's speed, plus a
// ramp from and to rest at every waypoint at the smallest joint limit on a 0.1 m lever.
inline double estimated_samples(const Task &task) {
    double length = 0, v_min = task.assigned_velocity, v_max = task.assigned_velocity;
    for (std::size_t i = 0; i + 1 < task.waypoints.size(); ++i) {
        length += (task.waypoints[i + 1] - task.waypoints[i]).norm();
        v_min = std::min(v_min, segment_velocity(task, i));
        v_max = std::max(v_max, segment_velocity(task, i));
    }
    const double a_min = task.accel_limit.minCoeff();
    const double seconds = length / v_min + double(task.waypoints.size()) * v_max / (a_min * 0.1);
    return seconds / task.sample_period;
}

inline bool small_enough_to_plan(const Task &task) {
    if (task.waypoints.size() < 2 || task.waypoints.size() > max_waypoints)
        return false;
    const double samples = estimated_samples(task);
    return samples >= 0 && samples <= max_samples; // false for NaN too
}

// rig-plan's defaults but fewer rounds: each round is a whole plan.
inline PaperOptions bounded_options() {
    PaperOptions options;
    options.max_attempts = 3;
    options.max_servo_rounds = 2;
    options.knot_spacing = 5e-3;
    return options;
}

} // namespace rig::fuzz
