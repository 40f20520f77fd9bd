#pragma once
// The task: what the user asks for, as read from the task file (docs/task-file.md).
// Plain values in SI units (m, rad, s); the source lines are kept so that a refusal can say
// where in the file the offending value is.

#include "kinematics.hpp"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace rig {

// How a corner's radius follows from the allowance (docs/planner.md, "Corners").
enum class CornerRule {
    tube,           // default: largest deviation from the objective path = allowance
    vertex,         // largest distance from the corner vertex = allowance (Grbl, LinuxCNC)
    paper_printed,  // the paper's printed eq. (8), r = 2 rho/(1 - sin(beta/2)): exceeds rho
    paper_reported, // the radii the paper reports, r = rho/(2(1 - sin(beta/2)))
};

// What to do when a corner's tangent length does not fit its share (half) of a segment.
enum class CornerFit { refuse, shrink };

// The servo's closed loop as the planner models it (task file [servo]): every joint realises
// y = G(s) r with G(s) = mu1 mu2 / ((s - mu1)(s - mu2)), two real stable poles in 1/s. With
// eq. (15)'s pole-zero compensator these are the device file's mu1, mu2 (docs/task-file.md).
struct ServoPoles {
    double mu1 = 0, mu2 = 0;
};

struct Task {
    std::string file; // where it was read from, for messages
    std::string robot_model;
    ArmGeometry arm;
    Vec3 accel_limit{0, 0, 0};           // theta_j^max of (5), rad/s^2
    std::vector<Vec3> waypoints;         // start, corners..., end (m)
    double allowance = 0;                // rho of (7), m
    double tracking_reserve = 0;         // part of rho kept for tracking error not modelled, m
    double assigned_velocity = 0;        // v_a of (6), m/s
    double sample_period = 0;            // t_s, s
    CornerRule corner_rule = CornerRule::tube;
    CornerFit corner_fit = CornerFit::refuse;
    // Given: the planner shrinks the corners until the servo model's realized path stays within
    // rho - tracking_reserve (plan_paper, servo_model.hpp). Absent: only the plan is within rho.
    std::optional<ServoPoles> servo;
    // Where each field was found: "path.corners[0]" -> line. 0 when unknown.
    std::map<std::string, int> lines;
    std::vector<std::string> waypoint_names; // "path.start", "path.corners[0]", ..., "path.end"
};

// "file:line: field" for messages about a field of the task.
std::string where(const Task &task, const std::string &field);

// The allowance the corner rule may use: rho minus the tracking reserve.
inline double planning_allowance(const Task &task) {
    return task.allowance - task.tracking_reserve;
}

const char *corner_rule_name(CornerRule rule);

} // namespace rig
