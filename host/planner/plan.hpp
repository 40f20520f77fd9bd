#pragma once
// A plan: every stage's result for one task, and the two planners that make one.
//   task -> build_path (geometry) -> time law -> measure_samples (sampling, measuring)
//        -> stop reserve
// Output (output.hpp) only writes a Plan, making its samples again; nothing is written for a
// task that fails a stage.

#include "event_samples.hpp"
#include "expected.hpp"
#include "measure.hpp"
#include "path.hpp"
#include "sampling.hpp"
#include "servo_model.hpp"
#include "task.hpp"
#include "time_law.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace rig {

struct Plan {
    std::string planner; // identifier written into the taught data: rig-plan/<time law>
    Task task;
    PlannedPath path;
    TimeLaw law;
    // The samples are never held: SampleGenerator makes them from the law, once to measure
    // them (measure_samples) and again, bit for bit the same, to write them.
    std::size_t sample_count = 0;
    std::uint64_t sample_digest = 0; // SampleDigest of the samples measured
    bool samples_finite = true;      // every joint position a finite number
    Measures measures;
    Vec3 claimed_limits{0, 0, 0}; // the acceleration limits the taught data says it honours
    double limit_factor = 1;      // the time law planned with limits * limit_factor
    double speed_factor = 1;      // ... and v_a * speed_factor
    double velocity_factor = 1;   // ... and the joint velocity limits * velocity_factor
    double jerk_factor = 1;       // ... and the jerk limits * jerk_factor (jerk-limited law)
    int attempts = 0;             // how many plans it took to meet the limits when sampled
    // Written into the taught data: how many samples ahead of the current one a controlled
    // stop along the path needs in the worst case (stop_reserve.hpp); 0 = unknown.
    std::uint32_t stop_samples = 0;
    double stop_time = 0;     // s, the worst stop at the full limits: time to rest
    double stop_distance = 0; // m along the tool path
    std::uint32_t stop_from_sample = 0;
    double gentle_stop_time = 0, gentle_stop_distance = 0; // the same at half the limits
    // The allowance each corner's rule was given (m, one per corner): rho - tracking_reserve,
    // less what the servo model's contour error needs at that corner.
    std::vector<double> corner_allowance;
    // With a [servo] model (the paper planner): the motion it predicts for these samples, the
    // bound it was brought within, (rho - tracking_reserve) x (1 - servo_margin), and in how
    // many rounds of shrinking the corners.
    std::optional<ServoPrediction> servo;
    double servo_target = 0;
    int servo_rounds = 0;
    // The task's events (a program's M3/M5 ...) at the samples where they fire.
    std::vector<PlannedEvent> events;
    bool within_allowance() const { return measures.deviation_ratio <= 1.0; }
};

// The measuring pass: plan.law's samples made one at a time and measured as they are made
// (plan.measures, sample_count, sample_digest, samples_finite, events, and with
// task.servo, plan.servo), none held. An error if a sample leaves the workspace.
// Whether measuring also predicts the servo's motion from the task's [servo] model: the
// method's plans do; the conventional method's do not (it rounds no corner, and its report
// has no servo section).
enum class PredictServo { from_task_model, no };
Expected<bool> measure_samples(Plan &plan, PredictServo predict);

// The samples of a plan made again for writing, one at a time, with the check that they are
// the ones measured.
class PlanSamples {
public:
    explicit PlanSamples(const Plan &plan);
    // The next sample; after an error (which measuring would have found) a copy of the last.
    const Sample &next();
    // After the last: an error if one could not be made, or if they differ from the samples
    // measured (their digest), so that a file of them is not put in place.
    Expected<bool> check() const;

private:
    const Plan &plan_;
    SampleGenerator samples_;
    Sample sample_;
    SampleDigest digest_;
    std::optional<Error> error_;
};

// The samples of a plan whole, made again (for tests and small tools).
Expected<SampledTrajectory> samples_of(const Plan &plan);

struct PaperOptions {
    double initial_margin = 0.005; // plan with limits * (1 - margin) at first
    // ... with time_law = "time-optimal": its law bounds the constraints between its grid
    // points, so a smaller margin suffices (and a re-plan tightens by the excess and this).
    double optimal_margin = 0.001;
    int max_attempts = 12;
    double knot_spacing = 0.5e-3; // m
    // With a [servo] model: the predicted deviation must be within
    // (rho - tracking_reserve) x (1 - servo_margin): the margin covers what the model leaves
    // out (the runtime's sampled compensator, DAC and encoder quantisation; 0.01 % of rho on
    // the paper task, docs/planner.md).
    double servo_margin = 0.002;
    // ... and a corner is done once its prediction is within servo_band x rho below that.
    double servo_band = 0.004;
    int max_servo_rounds = 12;
    // Refuse, before sampling, a plan of more samples than this (0: only the taught-data
    // format's cap; rig-plan --max-samples).
    std::uint64_t max_samples = 0;
    // Told the name of each stage as it ends ("time law", "sampling and measuring", "stop
    // reserve", ...; with the attempt or servo round), for a progress line on long plans
    // (rig-plan); may be empty.
    std::function<void(const std::string &stage)> progress;
};

// The paper's method with the gaps closed (or, with motion.time_law = "jerk-limited", its
// stages around the jerk-limited time law of time_law_jerk.hpp). The limits are guaranteed on the sampled data:
// the time law is planned with a margin, the samples are measured, and while any ratio
// exceeds 1 the plan is redone with the limits tightened by the measured excess. A plan that
// cannot be brought within the limits is an error, never a file.
// With task.servo, the motion the servo model predicts is measured too, and every corner
// whose predicted deviation exceeds the bound is narrowed by its excess and the task planned
// again (up to max_servo_rounds); a task whose prediction the corners cannot bring within the
// bound is refused.
Expected<Plan> plan_paper(const Task &task, const PaperOptions &options = {});

// The conventional method of the paper's comparison: the raw polyline sampled uniformly at
// v_a, sharp corners and all. Its measures show the violations; it claims, in the taught
// data, the accelerations it actually needs (so a device with the task's limits refuses it).
Expected<Plan> plan_conventional(const Task &task, std::uint64_t max_samples = 0);

} // namespace rig
