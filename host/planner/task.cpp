#include "task.hpp"

#include <algorithm>
#include <cmath>

namespace rig {

std::string where(const Task &task, const std::string &field) {
    const auto it = task.lines.find(field);
    const auto source = task.sources.find(field);
    std::string out = source != task.sources.end() ? source->second : task.file;
    if (it != task.lines.end() && it->second > 0)
        out += ":" + std::to_string(it->second);
    return out + ": " + field;
}

double segment_velocity(const Task &task, std::size_t segment) {
    return task.segment_velocity.empty() ? task.assigned_velocity
                                         : task.segment_velocity.at(segment);
}

double corner_rho(const Task &task, std::size_t corner) {
    return task.corner_rho.empty() ? task.allowance : task.corner_rho.at(corner);
}

double line_rho(const Task &task, std::size_t segment) {
    const std::size_t corners = task.waypoints.size() - 2;
    if (corners == 0)
        return task.exact_line ? 0.0 : task.allowance;
    double rho = 0;
    if (segment > 0)
        rho = std::max(rho, corner_rho(task, segment - 1));
    if (segment < corners)
        rho = std::max(rho, corner_rho(task, segment));
    return rho;
}

double corner_planning_allowance(const Task &task, std::size_t corner) {
    const double rho = corner_rho(task, corner);
    return rho > 0 ? rho - task.tracking_reserve - chord_deviation_bound(task) : 0.0;
}

double chord_deviation_bound(const Task &task) {
    const double h2 = task.sample_period * task.sample_period / 8.0;
    const Vec3 e = task.accel_limit * h2; // per joint, rad
    double radius = 0;
    for (const Vec3 &w : task.waypoints)
        radius = std::max(radius, std::hypot(w[0], w[1]));
    const double arm = task.arm.L2 + task.arm.L3;
    // The offset point's wrist radius differs by at most L2 |e_2| + L3 |e_2 + e_3|.
    radius += arm * e[1] + task.arm.L3 * e[2];
    return radius * e[0] + arm * e[1] + task.arm.L3 * e[2];
}

const char *corner_rule_name(CornerRule rule) {
    switch (rule) {
    case CornerRule::tube: return "tube";
    case CornerRule::vertex: return "vertex";
    case CornerRule::paper_printed: return "paper-printed";
    case CornerRule::paper_reported: return "paper-reported";
    case CornerRule::g2: return "g2";
    }
    return "?";
}

const char *time_law_name(TimeLawKind law) {
    switch (law) {
    case TimeLawKind::paper: return "paper";
    case TimeLawKind::time_optimal: return "time-optimal";
    case TimeLawKind::jerk_limited: return "jerk-limited";
    }
    return "?";
}

} // namespace rig
