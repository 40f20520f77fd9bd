#pragma once
// Stage 3, sampling: the time law read at the fixed period t_s and turned into joint
// positions by inverse kinematics (2). The result is the taught data before it is written.
//
// The first and last samples are the start and end points, each once: the runtime holds a
// plan at its first sample before it starts and at its last after it ends
// (firmware/core/rig_sample_check.h), which is where the arm is at rest.

#include "expected.hpp"
#include "path.hpp"
#include "time_law.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace rig {

struct SampledTrajectory {
    double period = 0;
    std::vector<Vec3> q;   // joint positions, rad: the taught data
    std::vector<Vec3> p;   // forward(q): where the arm is told to be, m
    std::vector<double> s; // path parameter (arc length along the planned path), m
    // The objective segments a sample lies on or beside (second is -1 on a line), so its
    // deviation is measured against them.
    std::vector<std::array<int, 2>> near_segments;
};

// How many samples sample_time_law makes of a time law of this duration (as a double, so a
// duration no format could hold does not overflow).
double sample_count(double duration, double period);

// Refuses, before any sample is made, a plan of more samples than the taught-data format
// holds (RIG_TD_MAX_SAMPLES) or than max_samples (0: no limit of its own), naming both.
Expected<bool> check_sample_count(double duration, double period, std::uint64_t max_samples);

// Refuses as check_sample_count does before it starts.
Expected<SampledTrajectory> sample_time_law(const ArmGeometry &arm, const PlannedPath &path,
                                            const TimeLaw &law, double period,
                                            std::uint64_t max_samples = 0);

} // namespace rig
