#pragma once
// The servo model: what the arm will do with the taught data, as the planner predicts it
// (task file [servo]). Each joint follows its reference r through the closed loop
//   y = G(s) r,   G(s) = mu1 mu2 / ((s - mu1)(s - mu2)),
// which is what eq. (15)'s pole-zero compensator makes of the servo (docs/compensator.md).
// The reference is taken as linear between samples and the response is computed exactly (the
// sampled system's transition matrix, no integration error) at every sample and between
// them, from rest at the first sample, through the last, and on at the last sample until it
// has settled (ten of the slower pole's time constants).
//
// On the paper task this predicts rig-simulate's realized deviation from the objective path
// to within 0.001 mm (docs/planner.md, "The servo model"). plan_paper uses it to shrink the
// corners until the predicted motion, not only the plan, is within the allowance.

#include "path.hpp"
#include "sampling.hpp"
#include "task.hpp"

#include <Eigen/Dense>

#include <array>
#include <cstddef>
#include <deque>
#include <vector>

namespace rig {

struct ServoPrediction {
    ServoPoles poles;
    // m: the largest distance of the predicted tool point to the objective path, between the
    // samples too (servo_substeps points a period), while the plan runs and while it settles.
    double peak_deviation = 0;
    double peak_time = 0;     // when, s from the first sample
    Vec3 peak_point{0, 0, 0}; // where, m
    // Per corner: the largest predicted deviation among the points nearest to that corner's
    // vertex (every predicted point counts for the corner nearest to it).
    std::vector<double> corner_peak;
};

// The predicted joint positions for the samples q at period t_s: q.size() values and then
// `settle_samples` more with the reference held at q.back().
std::vector<Vec3> servo_response(const ServoPoles &poles, const std::vector<Vec3> &q,
                                 double period, std::size_t settle_samples);

// Samples to follow the last one for: ten time constants of the slower pole.
std::size_t servo_settle_samples(const ServoPoles &poles, double period);

// Points a period at which the prediction is evaluated (1 to 64).
std::size_t servo_substeps(const Task &task);

// The closed loop of every joint fed its reference one point at a time, period apart, from
// rest at the first: feed(r) gives the response at the point before r (the reference is
// linear between the two, and the step exact).
class ServoLoop {
public:
    ServoLoop(const ServoPoles &poles, double period);
    // False for the first point (nothing before it); else y is the response at the previous.
    bool feed(const Vec3 &r, Vec3 &y);

private:
    Eigen::Matrix2d phi_;
    Eigen::Vector2d g_u_, g_w_;
    double period_;
    bool started_ = false;
    Vec3 previous_{0, 0, 0};
    std::array<Eigen::Vector2d, 3> x_; // [y, y'] per joint
};

// predict_servo's prediction for samples fed one at a time, in order, holding only the
// lag's window of their segments: the planner streams its samples through it (memory
// O(lag), not O(samples)).
class ServoPredictor {
public:
    ServoPredictor(const Task &task, const PlannedPath &path, const ServoPoles &poles,
                   double period);
    void add(const Sample &sample);
    ServoPrediction finish();

private:
    void interpolate(const Vec3 &from, const Vec3 &to); // feeds the substeps from `from`
    void feed(const Vec3 &r);
    void evaluate(const Vec3 &y); // the response at fine point f_
    const Task &task_;
    const PlannedPath &path_;
    std::size_t m_;      // servo_substeps
    double h_;           // period / m
    std::size_t back_;   // samples of ten lags
    ServoLoop loop_;
    ServoPrediction out_;
    std::size_t f_ = 0;  // fine points evaluated
    long n_ = 0;         // samples added
    Vec3 last_q_{0, 0, 0};
    // near_segments of samples first_ .. n_ - 1 (then .. now of the newest fine point)
    std::deque<std::array<int, 2>> near_;
    std::size_t first_ = 0;
};

ServoPrediction predict_servo(const Task &task, const PlannedPath &path,
                              const SampledTrajectory &samples, const ServoPoles &poles);

} // namespace rig
