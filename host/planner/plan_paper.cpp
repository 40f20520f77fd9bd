#include "plan.hpp"
#include "stop_reserve.hpp"
#include "time_law_optimal.hpp"
#include "time_law_jerk.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

namespace rig {

namespace {

std::string mm(double metres) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4g mm", metres * 1e3);
    return buf;
}

// The task's time law (motion.time_law) on the path.
Expected<TimeLaw> time_law_of(const Task &task, const PlannedPath &path,
                              const TimeLawLimits &limits) {
    switch (task.time_law) {
    case TimeLawKind::paper: return paper_time_law(task.arm, path, limits);
    case TimeLawKind::time_optimal: return optimal_time_law(task.arm, path, limits);
    case TimeLawKind::jerk_limited: return jerk_limited_time_law(task.arm, path, limits);
    }
    return Error{"planner", "unknown time law"};
}

// The paper's method on a given planned path: the time law, sampled and measured, redone with
// tighter limits until the samples meet them.
Expected<Plan> plan_on_path(const Task &task, const PlannedPath &path,
                            const std::vector<double> &corner_allowance,
                            const PaperOptions &options) {
    Plan plan;
    const bool optimal = task.time_law == TimeLawKind::time_optimal;
    plan.planner = std::string("rig-plan/") + time_law_name(task.time_law);
    plan.task = task;
    plan.path = path;
    plan.corner_allowance = corner_allowance;
    plan.claimed_limits = task.accel_limit;
    const double margin = optimal ? options.optimal_margin : options.initial_margin;
    plan.limit_factor = 1.0 - margin;
    plan.jerk_factor = 1.0 - options.initial_margin;
    // Rounding in the samples' forward kinematics is ~1e-16 m on steps of ~1e-4 m: a margin of
    // 1e-9 on the speed keeps the measured speed below v_a.
    plan.speed_factor = 1.0 - 1e-9;
    // First differences of the joints are their mean velocity over a period, never above the
    // planned peak; between line knots |q'_j| may rise a little (~1e-7 at 0.5 mm knots): the
    // re-plan loop below takes what this margin leaves.
    plan.velocity_factor = 1.0 - 1e-6;
    for (plan.attempts = 1; plan.attempts <= options.max_attempts; ++plan.attempts) {
        TimeLawLimits limits;
        limits.accel_limit = task.accel_limit * plan.limit_factor;
        limits.speed_limit = task.assigned_velocity * plan.speed_factor;
        limits.velocity_limit = task.velocity_limit * plan.velocity_factor;
        for (const double v : task.segment_velocity)
            limits.segment_speed_limit.push_back(v * plan.speed_factor);
        limits.knot_spacing = options.knot_spacing;
        limits.jerk_limit = task.jerk_limit * plan.jerk_factor;
        limits.constant_corner_speed = task.constant_corner_speed;
        // At an exact stop the servo is given time to settle: ten of its slower time constants.
        if (task.servo)
            limits.stop_dwell = 10.0 / std::min(std::fabs(task.servo->mu1), std::fabs(task.servo->mu2));
        const auto done = [&](const char *stage) {
            if (options.progress)
                options.progress(std::string(stage) + " (attempt " + std::to_string(plan.attempts) + ")");
        };
        auto law = time_law_of(task, plan.path, limits);
        if (!law)
            return law.error();
        done("time law");
        if (auto fits = check_sample_count(law->duration, task.sample_period,
                                           options.max_samples);
            !fits)
            return fits.error();
        plan.law = std::move(law.value());
        if (auto measured = measure_samples(plan, PredictServo::from_task_model); !measured)
            return measured.error();
        done("sampling and measuring");
        if (!plan.measures.within_joint_limits)
            return Error{"sampling", "a sample breaks a joint position limit"};
        if (plan.measures.meets_limits()) {
            if (auto reserved = attach_stop_reserve(plan); !reserved)
                return reserved.error();
            done("stop reserve");
            return plan;
        }
        // Tighten by the measured excess (and a little more) and plan again.
        const double worst = plan.measures.worst_accel_ratio();
        if (worst > 1.0)
            plan.limit_factor *= optimal ? (1.0 - margin) / worst : std::min(0.99, 0.995 / worst);
        if (plan.measures.speed_ratio > 1.0)
            plan.speed_factor *= (1.0 - 1e-9) / plan.measures.speed_ratio;
        const double worst_velocity = plan.measures.worst_velocity_ratio();
        if (worst_velocity > 1.0)
            plan.velocity_factor *= (1.0 - 1e-6) / worst_velocity;
        const double worst_jerk = plan.measures.worst_jerk_ratio();
        if (worst_jerk > 1.0)
            plan.jerk_factor *= std::min(0.99, 0.995 / worst_jerk);
    }
    char buf[240];
    std::snprintf(buf, sizeof buf,
                  "could not meet the limits on the sampled data in %d plans (worst joint "
                  "acceleration ratio %.6g, joint velocity ratio %.6g, speed ratio %.6g, joint "
                  "jerk ratio %.6g)",
                  options.max_attempts, plan.measures.worst_accel_ratio(),
                  plan.measures.worst_velocity_ratio(), plan.measures.speed_ratio,
                  plan.measures.worst_jerk_ratio());
    return Error{"planner", buf};
}

Error servo_refusal(const Task &task, const Plan &plan, const std::string &why) {
    const ServoPrediction &p = *plan.servo;
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "servo model mu1 = %.6g, mu2 = %.6g 1/s: the predicted motion reaches %s from "
                  "the path at (%.6g, %.6g, %.6g) m, %.4g s into the plan, and the bound is %s "
                  "(rho - tracking_reserve, less %.3g %%); ",
                  p.poles.mu1, p.poles.mu2, mm(p.peak_deviation).c_str(), p.peak_point[0],
                  p.peak_point[1], p.peak_point[2],
                  p.peak_time,
                  mm(plan.servo_target).c_str(), 100.0 * (1.0 - plan.servo_target /
                                                         planning_allowance(task)));
    return Error{where(task, "servo"), buf + why +
                                           ": lower motion.assigned_velocity or the joint "
                                           "limits, or raise motion.allowance"};
}

} // namespace

Expected<Plan> plan_paper(const Task &task, const PaperOptions &options) {
    const std::size_t corners = task.waypoints.size() >= 2 ? task.waypoints.size() - 2 : 0;
    // Per corner (a program's G64 P changes along the path): what its rule may use, and the
    // bound its predicted motion is brought within. An exact stop (0) has no arc to narrow:
    // its prediction is reported, not bounded.
    std::vector<double> full(corners), target(corners), tolerance(corners);
    for (std::size_t c = 0; c < corners; ++c) {
        full[c] = corner_planning_allowance(task, c);
        target[c] = full[c] * (1.0 - options.servo_margin);
        // A corner is done when its predicted motion is within [target - tolerance, target],
        // or below it with the whole allowance given to its rule.
        tolerance[c] = options.servo_band * full[c];
    }
    std::vector<double> allowance = full;
    const double path_target = planning_allowance(task) * (1.0 - options.servo_margin);
    std::optional<Plan> best; // the last plan whose prediction is within the bound
    for (int round = 1;; ++round) {
        auto path = build_path(task, allowance);
        if (!path)
            return path.error();
        auto planned = plan_on_path(task, path.value(), allowance, options);
        if (!planned || !task.servo)
            return planned;
        Plan &plan = planned.value(); // plan.servo: measured with its samples
        if (options.progress)
            options.progress("servo model (round " + std::to_string(round) + ")");
        plan.servo_target = path_target;
        plan.servo_rounds = round;
        // paper-printed is eq. (8) as printed, there to show that it leaves the allowance:
        // it is planned as printed and the prediction only reported.
        if (task.corner_rule == CornerRule::paper_printed)
            return planned;
        // Every predicted point counts for its nearest corner, so with corners the peak is
        // some corner's; without, the whole path is held to the one bound.
        bool within = corners > 0 || plan.servo->peak_deviation <= path_target;
        for (std::size_t c = 0; c < corners; ++c)
            within = within && (plan.path.corners[c].exact_stop ||
                                plan.servo->corner_peak[c] <= target[c]);
        if (within)
            best = plan;
        // Move each corner's arc by its predicted excess (or shortfall). The servo's contour
        // error changes little with the radius (the corner speed falls with it, v_t^max^2 / r
        // is set by the joint limits), so this converges in a round or two; the band keeps
        // it from chasing the small changes the new samples bring.
        bool settled = true;
        std::vector<double> next = allowance;
        int hopeless = -1; // the corner whose arc is furthest from absorbing its excess
        double hopeless_by = 0;
        for (std::size_t c = 0; c < corners; ++c) {
            const Corner &k = plan.path.corners[c];
            const double peak = plan.servo->corner_peak[c];
            if (k.collinear || k.exact_stop ||
                (peak <= target[c] && (peak >= target[c] - tolerance[c] || allowance[c] >= full[c])))
                continue;
            const double arc = corner_deviation_from_path(k);
            const double wanted = arc - (peak - (target[c] - 0.5 * tolerance[c]));
            if (wanted <= 0) {
                if (!within && -wanted >= hopeless_by) {
                    hopeless = static_cast<int>(c);
                    hopeless_by = -wanted;
                }
                continue;
            }
            next[c] = std::min(full[c], wanted / rule_deviation_per_allowance(task.corner_rule, k.beta));
            settled = settled && next[c] == allowance[c];
        }
        if (hopeless >= 0) {
            const std::size_t c = static_cast<std::size_t>(hopeless);
            const Corner &k = plan.path.corners[c];
            const double arc = corner_deviation_from_path(k);
            return servo_refusal(task, plan, "at " + task.waypoint_names[c + 1] + " it is " +
                                                  mm(plan.servo->corner_peak[c]) +
                                                  ", of which the arc is only " + mm(arc));
        }
        if (settled || round == options.max_servo_rounds) {
            if (best)
                return *best;
            return servo_refusal(task, plan, settled ? "not at a corner, so narrowing the "
                                                       "corners cannot help"
                                                     : "it is still there after " +
                                                           std::to_string(round) +
                                                           " rounds of narrowing the corners");
        }
        allowance = next;
    }
}

} // namespace rig
