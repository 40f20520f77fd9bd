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

#include <cstddef>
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

ServoPrediction predict_servo(const Task &task, const PlannedPath &path,
                              const SampledTrajectory &samples, const ServoPoles &poles);

} // namespace rig
