#pragma once
// Stage 3, sampling: the time law read at the fixed period t_s and turned into joint
// positions by inverse kinematics (2). The result is the taught data before it is written.
//
// The first and last samples are the start and end points, each repeated once so that the
// servo sees the arm at rest before the first step and after the last.

#include "expected.hpp"
#include "path.hpp"
#include "time_law.hpp"

#include <array>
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

Expected<SampledTrajectory> sample_time_law(const ArmGeometry &arm, const PlannedPath &path,
                                            const TimeLaw &law, double period);

} // namespace rig
