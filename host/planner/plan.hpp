#pragma once
// A plan: every stage's result for one task, and the two planners that make one.
//   task -> build_path (geometry) -> time law -> sample_time_law (sampling) -> measure
// Output (output.hpp) only writes a Plan; nothing is written for a task that fails a stage.

#include "expected.hpp"
#include "measure.hpp"
#include "path.hpp"
#include "sampling.hpp"
#include "task.hpp"
#include "time_law.hpp"

#include <cstdint>
#include <string>

namespace rig {

struct Plan {
    std::string planner; // identifier written into the taught data
    Task task;
    PlannedPath path;
    TimeLaw law;
    SampledTrajectory samples;
    Measures measures;
    Vec3 claimed_limits{0, 0, 0}; // the acceleration limits the taught data says it honours
    double limit_factor = 1;      // the time law planned with limits * limit_factor
    double speed_factor = 1;      // ... and v_a * speed_factor
    int attempts = 0;             // how many plans it took to meet the limits when sampled
    // Written into the taught data: how many samples ahead of the current one a controlled
    // stop along the path needs in the worst case (stop_reserve.hpp); 0 = unknown.
    std::uint32_t stop_samples = 0;
    double stop_time = 0;     // s, that worst stop's time to rest
    double stop_distance = 0; // m along the tool path
    std::uint32_t stop_from_sample = 0;
    bool within_allowance() const { return measures.deviation_ratio <= 1.0; }
};

struct PaperOptions {
    double initial_margin = 0.005; // plan with limits * (1 - margin) at first
    int max_attempts = 12;
    double knot_spacing = 0.5e-3; // m
};

// The paper's method with the gaps closed. The limits are guaranteed on the sampled data:
// the time law is planned with a margin, the samples are measured, and while any ratio
// exceeds 1 the plan is redone with the limits tightened by the measured excess. A plan that
// cannot be brought within the limits is an error, never a file.
Expected<Plan> plan_paper(const Task &task, const PaperOptions &options = {});

// The conventional method of the paper's comparison: the raw polyline sampled uniformly at
// v_a, sharp corners and all. Its measures show the violations; it claims, in the taught
// data, the accelerations it actually needs (so a device with the task's limits refuses it).
Expected<Plan> plan_conventional(const Task &task);

} // namespace rig
