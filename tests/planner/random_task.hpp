#pragma once
// Random reachable tasks for the planner's property tests (fixed seed, the same numbers on
// every platform): 3-12 waypoints in the arm's comfortable region, rho 0.5-10 mm, v_a
// 0.05-1 m/s, joint limits 2-40 rad/s^2, t_s 1/2/4 ms, tube or vertex corners, fit shrink.
// The one generator of every planner test; a TaskShape narrows or widens it per test.

#include "task.hpp"

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

namespace rig_test {

using rig::Vec3;

constexpr std::uint64_t seed = 20030101;
// Uniform in [lo, hi) from 53 random bits: the same numbers on every platform.
struct Random {
    std::mt19937_64 engine{seed};
    double uniform(double lo, double hi) {
        return lo + (hi - lo) * static_cast<double>(engine() >> 11) * 0x1.0p-53;
    }
    double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
    int integer(int lo, int hi) { return lo + static_cast<int>(engine() % static_cast<std::uint64_t>(hi - lo + 1)); }
};

inline bool in_region(const Vec3 &p) {
    const double r = std::hypot(p[0], p[1]), a = std::atan2(p[1], p[0]);
    return r > 0.2 && r < 0.5 && std::fabs(a) < 1.2 && p[2] > -0.05 && p[2] < 0.4;
}

// What a test varies (the defaults are the property test's tasks).
struct TaskShape {
    int max_waypoints = 12;
    bool random_start = false; // else from (0.35, 0, 0.15)
    double min_velocity = 0.05;
    // Joint velocity limits, log-uniform in [lo, hi] rad/s with the acceleration limits (0: none).
    double velocity_lo = 0, velocity_hi = 0;
    bool random_rule = true; // one corner in five by the vertex rule, else tube
};

inline rig::Task random_task(Random &rnd, const TaskShape &shape = {}) {
    rig::Task t;
    t.file = "random";
    t.robot_model = "rig-default-3r";
    t.arm.joint_min = {-2.8, -1.0, 0.2};
    t.arm.joint_max = {2.8, 1.5, 2.8};
    const int n = rnd.integer(3, shape.max_waypoints);
    Vec3 p{0.35, 0.0, 0.15};
    const auto draw = [&] {
        p = {rnd.uniform(0.25, 0.45), rnd.uniform(-0.2, 0.2), rnd.uniform(0.0, 0.35)};
    };
    if (shape.random_start)
        draw();
    else
        for (int tries = 0; tries < 1000 && !in_region(p); ++tries)
            draw();
    t.waypoints.push_back(p);
    while (static_cast<int>(t.waypoints.size()) < n) {
        const Vec3 dir = Vec3{rnd.uniform(-1, 1), rnd.uniform(-1, 1), rnd.uniform(-1, 1)}.normalized();
        const Vec3 next = t.waypoints.back() + dir * rnd.uniform(0.03, 0.2);
        if (in_region(next))
            t.waypoints.push_back(next);
    }
    for (int i = 0; i < n; ++i)
        t.waypoint_names.push_back(i == 0 ? "path.start" : i == n - 1 ? "path.end"
                                                      : "path.corners[" + std::to_string(i - 1) + "]");
    t.allowance = rnd.uniform(0.5e-3, 10e-3);
    t.assigned_velocity = rnd.log_uniform(shape.min_velocity, 1.0);
    for (int j = 0; j < 3; ++j) {
        t.accel_limit[j] = rnd.log_uniform(2.0, 40.0);
        if (shape.velocity_hi > 0)
            t.velocity_limit[j] = rnd.log_uniform(shape.velocity_lo, shape.velocity_hi);
    }
    const double periods[] = {0.001, 0.002, 0.004};
    t.sample_period = periods[rnd.integer(0, 2)];
    if (shape.random_rule)
        t.corner_rule = rnd.integer(0, 4) == 0 ? rig::CornerRule::vertex : rig::CornerRule::tube;
    t.corner_fit = rig::CornerFit::shrink;
    return t;
}

} // namespace rig_test
