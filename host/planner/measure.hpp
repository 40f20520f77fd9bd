#pragma once
// What the servo will see, measured on the sampled data itself (not on the plan):
//   joint acceleration  |q[k+1] - 2 q[k] + q[k-1]| / t_s^2   against qdd_j^max   (5)
//   joint velocity      |q[k] - q[k-1]| / t_s                against qd_j^max (limits.joint_velocity)
//   speed               |p[k] - p[k-1]| / t_s                against v_a         (6)
//   deviation           distance of p[k] to the objective path against rho       (7)
//   joint positions     against the robot's joint limits
//   joint jerk          |q[k+2] - 3 q[k+1] + 3 q[k] - q[k-1]| / t_s^3  against the jerk
//                       limits, when the task gives them (limits.joint_jerk)
// The differences run across the holds before the first sample and after the last, as the
// runtime plays them (rig_sample_check.h): the start and the end at rest are checked too.
// The planner refuses to hand out taught data whose measured ratios exceed 1.

#include "path.hpp"
#include "sampling.hpp"
#include "task.hpp"

namespace rig {

struct Measures {
    Vec3 peak_accel{0, 0, 0};  // largest |second difference| / t_s^2 per joint, rad/s^2
    Vec3 accel_ratio{0, 0, 0}; // peak_accel / qdd_j^max
    std::array<std::size_t, 3> peak_accel_sample{0, 0, 0};
    std::size_t over_limit_samples = 0; // samples where some joint exceeds its limit
    Vec3 peak_velocity{0, 0, 0};  // largest |first difference| / t_s per joint, rad/s
    Vec3 velocity_ratio{0, 0, 0}; // peak_velocity / qd_j^max (0 where the task has no limit)
    std::array<std::size_t, 3> peak_velocity_sample{0, 0, 0};
    double peak_speed = 0, speed_ratio = 0; // m/s; the largest step speed / its v_a
    std::size_t peak_speed_sample = 0;
    // m; the largest deviation / the whole allowance of its sample (sample_allowance)
    double max_deviation = 0, deviation_ratio = 0;
    std::size_t max_deviation_sample = 0;
    // Between samples: the servo interpolates joint positions linearly, and forward() of that
    // joint-space chord bows away from the Cartesian path. m, the largest distance of a chord
    // point (every 1/8 of each step) to the objective path, and / the larger allowance of
    // its two samples. Planned within by chord_deviation_bound (task.hpp); measured here.
    double max_chord_deviation = 0, chord_deviation_ratio = 0;
    std::size_t max_chord_deviation_sample = 0; // the step into this sample
    bool within_joint_limits = true;
    // Largest |third difference| / t_s^3 per joint, rad/s^3, and its ratio to the jerk limit
    // (both 0 when the task has no jerk limits).
    Vec3 peak_jerk{0, 0, 0};
    Vec3 jerk_ratio{0, 0, 0};
    std::array<std::size_t, 3> peak_jerk_sample{0, 0, 0};
    double worst_accel_ratio() const { return accel_ratio.maxCoeff(); }
    double worst_velocity_ratio() const { return velocity_ratio.maxCoeff(); }
    double worst_jerk_ratio() const { return jerk_ratio.maxCoeff(); }
    bool meets_limits() const {
        return worst_accel_ratio() <= 1.0 && worst_velocity_ratio() <= 1.0 &&
               speed_ratio <= 1.0 && worst_jerk_ratio() <= 1.0 && within_joint_limits;
    }
};

// measure() one sample at a time, in order, holding only the last few (the differences'
// window) and running maxima: add() each sample, then finish().
class Measurer {
public:
    Measurer(const Task &task, const PlannedPath &path, double period);
    void add(const Sample &sample);
    Measures finish();

private:
    const Sample &back(std::size_t i) const; // the sample i before the last one added
    void second_difference(long k);          // of sample k, once q[k + 1] is known
    void third_difference(long k);           // q[k + 2] - 3 q[k + 1] + 3 q[k] - q[k - 1]
    const Vec3 &held(long k) const;          // q[k] for k within the window, held at both ends
    const Task &task_;
    const PlannedPath &path_;
    double ts_;
    Measures m_;
    long n_ = 0;                // samples added
    std::array<Sample, 4> ring_; // the last four, at k % 4
};

// How close to its vertex the plan must pass an exact-stop corner (rho 0, G61), m: rounding.
constexpr double exact_stop_tolerance = 1e-9;

// The speed the step from a sample near `from` to one near `to` may have: the highest v_a of
// the pieces it crosses (per segment when the speed changes along the path,
// task.segment_velocity).
double step_speed_limit(const Task &task, const std::array<int, 2> &from,
                        const std::array<int, 2> &to);
// The allowance a sample near these segments is held against: its corner's rho (per corner
// when it changes along the path, task.corner_rho), at least exact_stop_tolerance.
double sample_allowance(const Task &task, const std::array<int, 2> &near);

} // namespace rig
