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
#include <cstddef>
#include <vector>

namespace rig {

// One sample: what the taught data and the CSV hold of it, and what measuring it needs.
struct Sample {
    Vec3 q{0, 0, 0}; // joint positions, rad: the taught data
    Vec3 p{0, 0, 0}; // forward(q): where the arm is told to be, m
    double s = 0;    // path parameter (arc length along the planned path), m
    // The objective segments the sample lies on or beside (second is -1 on a line), so its
    // deviation is measured against them.
    std::array<int, 2> near_segments{0, -1};
};

// The one generator of a time law's samples, one at a time and in order: the planner
// measures them as they are made, and makes them again, bit for bit the same, to write them,
// so no stage holds them all (memory O(path), not O(samples); docs/planner.md).
class SampleGenerator {
public:
    SampleGenerator(const ArmGeometry &arm, const PlannedPath &path, const TimeLaw &law,
                    double period);
    // How many samples the law makes: sample_count(law.duration, period).
    std::size_t count() const { return static_cast<std::size_t>(steps_) + 1; }
    // The next sample (k = 0, 1, ... count() - 1) into `out`, or an error if it leaves the
    // workspace.
    Expected<bool> next(Sample &out);

private:
    const ArmGeometry &arm_;
    const PlannedPath &path_;
    const TimeLaw &law_;
    double period_;
    std::vector<double> offset_; // path parameter at each piece's start
    long steps_ = 0, k_ = 0;
    std::size_t span_ = 0;
    Vec3 previous_q_{0, 0, 0}; // each sample's joints are unwrapped near the previous one's
};

// A running digest (64-bit FNV-1a) of samples' bytes (q, p and s, in order): the samples
// written are checked against the samples measured by it.
struct SampleDigest {
    std::uint64_t value = 1469598103934665603ull;
    void add(const Sample &sample);
};

// The samples whole, for tests and small tools (SampledTrajectory below); the planner itself
// never holds them.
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

// All the samples of the law, from SampleGenerator; refuses as check_sample_count does
// before it starts.
Expected<SampledTrajectory> sample_time_law(const ArmGeometry &arm, const PlannedPath &path,
                                            const TimeLaw &law, double period,
                                            std::uint64_t max_samples = 0);

} // namespace rig
