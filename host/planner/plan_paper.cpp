#include "plan.hpp"
#include "stop_reserve.hpp"

#include <algorithm>
#include <cstdio>

namespace rig {

Expected<Plan> plan_paper(const Task &task, const PaperOptions &options) {
    auto path = build_path(task);
    if (!path)
        return path.error();
    Plan plan;
    plan.planner = "rig-plan/paper";
    plan.task = task;
    plan.path = path.value();
    plan.claimed_limits = task.accel_limit;
    plan.limit_factor = 1.0 - options.initial_margin;
    // Rounding in the samples' forward kinematics is ~1e-16 m on steps of ~1e-4 m: a margin of
    // 1e-9 on the speed keeps the measured speed below v_a.
    plan.speed_factor = 1.0 - 1e-9;
    for (plan.attempts = 1; plan.attempts <= options.max_attempts; ++plan.attempts) {
        TimeLawLimits limits;
        limits.accel_limit = task.accel_limit * plan.limit_factor;
        limits.speed_limit = task.assigned_velocity * plan.speed_factor;
        limits.knot_spacing = options.knot_spacing;
        auto law = paper_time_law(task.arm, plan.path, limits);
        if (!law)
            return law.error();
        auto samples = sample_time_law(task.arm, plan.path, law.value(), task.sample_period);
        if (!samples)
            return samples.error();
        plan.law = std::move(law.value());
        plan.samples = std::move(samples.value());
        plan.measures = measure(task, plan.path, plan.samples);
        if (!plan.measures.within_joint_limits)
            return Error{"sampling", "a sample breaks a joint position limit"};
        if (plan.measures.meets_limits()) {
            attach_stop_reserve(plan);
            return plan;
        }
        // Tighten by the measured excess (and a little more) and plan again.
        const double worst = plan.measures.worst_accel_ratio();
        if (worst > 1.0)
            plan.limit_factor *= std::min(0.99, 0.995 / worst);
        if (plan.measures.speed_ratio > 1.0)
            plan.speed_factor *= (1.0 - 1e-9) / plan.measures.speed_ratio;
    }
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "could not meet the limits on the sampled data in %d plans (worst joint "
                  "acceleration ratio %.6g, speed ratio %.6g)",
                  options.max_attempts, plan.measures.worst_accel_ratio(),
                  plan.measures.speed_ratio);
    return Error{"planner", buf};
}

} // namespace rig
