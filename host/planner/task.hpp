#pragma once
// The task: what the user asks for, as read from the task file (docs/task-file.md).
// Plain values in SI units (m, rad, s); the source lines are kept so that a refusal can say
// where in the file the offending value is.

#include "kinematics.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace rig {

// The smallest allowance (rho, m) a task or a program's G64 P may give: below a nanometre the
// rounding of positions (about 1e-16 m at 1 m) and of the corner's geometry is no longer small
// against it, so the plan could not be held to it; and no arm is placed that finely.
constexpr double kMinAllowance = 1e-9;

// How a corner's radius follows from the allowance (docs/planner.md, "Corners").
enum class CornerRule {
    tube,           // default: largest deviation from the objective path = allowance
    vertex,         // largest distance from the corner vertex = allowance (Grbl, LinuxCNC)
    paper_printed,  // the paper's printed eq. (8), r = 2 rho/(1 - sin(beta/2)): exceeds rho
    paper_reported, // the radii the paper reports, r = rho/(2(1 - sin(beta/2)))
    g2,             // a curvature-continuous blend, deviation = allowance (corner_g2.hpp)
};

// How fast the tool moves along the planned path (docs/planner.md, "Time laws").
enum class TimeLawKind {
    paper,        // default: the paper's arcs at constant speed, MJAS/AVS/MJDS lines
    time_optimal, // reachability on the rounded path, arcs at variable speed (time_law_optimal.hpp)
    jerk_limited, // joint jerk limits too, on G2 corners (time_law_jerk.hpp)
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
    // limits.joint_velocity, rad/s per joint (optional: the paper's method has none);
    // infinity when the task gives none.
    Vec3 velocity_limit{std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::infinity()};
    // Joint jerk limits, rad/s^3 (limits.joint_jerk); infinity: none. Given only with the
    // jerk-limited time law, and checked on the samples' third differences.
    Vec3 jerk_limit = Vec3::Constant(std::numeric_limits<double>::infinity());
    TimeLawKind time_law = TimeLawKind::paper;
    bool constant_corner_speed = true; // motion.corner_speed = "constant" (or "variable")
    std::vector<Vec3> waypoints;         // start, corners..., end (m)
    double allowance = 0;                // rho of (7), m
    double tracking_reserve = 0;         // part of rho kept for tracking error not modelled, m
    double assigned_velocity = 0;        // v_a of (6), m/s
    double sample_period = 0;            // t_s, s
    CornerRule corner_rule = CornerRule::tube;
    CornerFit corner_fit = CornerFit::shrink; // as TOTG, LinuxCNC and Grbl do
    // Given: the planner shrinks the corners until the servo model's realized path stays within
    // rho - tracking_reserve (plan_paper, servo_model.hpp). Absent: only the plan is within rho.
    std::optional<ServoPoles> servo;
    // Where each field was found: "path.corners[0]" -> line. 0 when unknown.
    std::map<std::string, int> lines;
    std::vector<std::string> waypoint_names; // "path.start", "path.corners[0]", ..., "path.end"
    // The file a field was read from when it is not `file` (a G-code program's waypoints).
    std::map<std::string, std::string> sources;

    // A path whose speed and allowance change along it (a G-code program's F and G64 P,
    // docs/gcode.md). Empty: every segment at assigned_velocity, every corner at allowance;
    // otherwise one entry per segment (waypoint i -> i + 1) and per corner (at waypoint c + 1).
    // A corner allowance of 0 is an exact stop (G61): no arc, the arm comes to rest there.
    // assigned_velocity and allowance are then the largest of these.
    std::vector<double> segment_velocity; // m/s
    std::vector<double> corner_rho;       // m
    // A program of one move with no tolerance in force (G61, or neither G64 P nor
    // motion.allowance): its line has no allowance, as one between exact stops (line_rho).
    bool exact_line = false;
    // Where the path came from a program: [path] gcode in the task file (resolved against the
    // task file's folder), or rig-plan's program argument. Empty for a path in the task file.
    std::string gcode_program;
    // From the task file: the speed of G0 (rapid) moves, m/s; 0 when not given.
    double rapid_velocity = 0;
    // Outputs switched along the path (a program's M3/M5, M7/M8/M9): each at the waypoint where
    // the tool is when it is read (docs/gcode.md, "Events").
    struct Event {
        std::size_t waypoint = 0; // the event happens where the tool reaches this waypoint
        // 0 spindle or dispenser (M3, M4 on; M5 off; value: S), 1 mist (M7), 2 flood (M8;
        // M9 turns both off), 3 tool select (T; value: the tool number)
        std::uint16_t output = 0;
        bool on = false;
        double value = 0;
        std::string word; // "M3", for messages and reports
        int line = 0;     // in the program
    };
    std::vector<Event> events;
};

// "file:line: field" for messages about a field of the task.
std::string where(const Task &task, const std::string &field);

// The allowance the corner rule may use: rho minus the tracking reserve.
inline double planning_allowance(const Task &task) {
    return task.allowance - task.tracking_reserve;
}

// The assigned velocity of segment i and the allowance of corner c (0: an exact stop).
double segment_velocity(const Task &task, std::size_t segment);
double corner_rho(const Task &task, std::size_t corner);
// The allowance of line i (waypoint i -> i + 1): the larger rho of the corners at its ends,
// or allowance on a path of one line; 0 when it has none (only exact stops at its ends, or
// exact_line). Such a line holds its samples to the path (exact_stop_tolerance) and not its
// chords between samples: no sample period holds a joint-space chord to a nanometre.
double line_rho(const Task &task, std::size_t segment);
// What corner c's rule may use: its rho less the tracking reserve and chord_deviation_bound
// (0 at an exact stop).
double corner_planning_allowance(const Task &task, std::size_t corner);

// How far, at most, the servo's reference leaves the planned path between two samples, m.
// The runtime interpolates joint positions linearly over each period h = t_s; a C^1 joint
// trajectory with |qdd_j| <= A_j leaves its chord by at most e_j = A_j h^2 / 8, and
// forward() moves by at most sum_j |dp/dq_j| e_j for such an offset, where |dp/dq_1| is the
// wrist radius (at most the waypoints' largest, since the path lies in their convex hull,
// plus what e moves it), |dp/dq_2| the shoulder-to-wrist distance (<= L2 + L3) and
// |dp/dq_3| = L3. Every corner's rule is given this much less, so the chords stay within
// rho; grows as t_s^2 (docs/planner.md, "Between samples").
double chord_deviation_bound(const Task &task);

const char *corner_rule_name(CornerRule rule);
const char *time_law_name(TimeLawKind law);

// Whether the task limits joint jerk (some limits.joint_jerk given).
inline bool has_jerk_limit(const Task &task) { return task.jerk_limit.allFinite(); }

} // namespace rig
