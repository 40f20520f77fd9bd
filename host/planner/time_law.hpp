#pragma once
// Stage 2, the time law: how fast the end effector moves along the planned path. The result
// is a chain of spans of constant path acceleration, so any time law (the paper's here;
// time-optimal or jerk-limited later) hands the sampler the same thing.

#include "arc_speed.hpp"
#include "expected.hpp"
#include "path.hpp"

#include <limits>
#include <vector>

namespace rig {

// s(tau) = s0 + v0 tau + a tau^2 / 2 + j tau^3 / 6 on piece `piece`, for tau in [0, duration].
// The path jerk j is 0 for the paper's law. The jerk-limited law needs it: its acceleration is
// continuous (S-curves), and a chain of constant-acceleration spans would make it a staircase
// whose every step is an unbounded jerk on the samples' third differences.
struct Span {
    int piece = 0;
    double t0 = 0, duration = 0;
    double s0 = 0, v0 = 0, a = 0;
    double j = 0;
};

// Per line, how its length and time split into the paper's sub-segments.
struct LineSummary {
    int segment = 0; // objective segment index
    double length = 0;
    double entry_speed = 0, exit_speed = 0, peak_speed = 0;
    double mjas_length = 0, mjas_time = 0; // speeding up, a joint at its limit
    double avs_length = 0, avs_time = 0;   // at the assigned velocity, (14)
    double mjds_length = 0, mjds_time = 0; // slowing down, a joint at its limit
    // Below v_a, steady or following a joint velocity limit: the joints' limits forbid v_a.
    double held_length = 0, held_time = 0;
};

struct CornerSummary {
    ArcSpeed arc;      // v_t^max by (9)
    // The most speed on the arc at which every joint stays within its velocity limit
    // (infinity when there are none), and the joint that sets it (-1: none).
    double joint_velocity_cap = std::numeric_limits<double>::infinity();
    int joint_velocity_joint = -1;
    double speed = 0;  // the constant speed planned on the arc, <= v_t^max and v_a
    double duration = 0;
};

struct TimeLaw {
    std::vector<Span> spans;
    double duration = 0;
    std::vector<LineSummary> lines;
    std::vector<CornerSummary> corners;
};

struct TimeLawLimits {
    Vec3 accel_limit{0, 0, 0}; // the limits to plan with (the task's, less a margin)
    // rad/s, the joint velocity limits to plan with, less the margin; infinity = none.
    Vec3 velocity_limit{std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::infinity()};
    double speed_limit = 0;    // v_a, less a margin
    // Per segment (line i), when the speed changes along the path (a program's F): v_a of
    // each line, less the same margin; empty: speed_limit everywhere. A corner's arc runs at
    // no more than the lower of its two lines' limits.
    std::vector<double> segment_speed_limit;
    // How long the arm rests at an exact-stop corner before the next line, s: with a servo
    // model, long enough for the servo to settle there, so the motion stops at the vertex too.
    double stop_dwell = 0;
    double knot_spacing = 0.5e-3; // distance between line knots, m
    // The jerk-limited law only (time_law_jerk.hpp): joint jerk limits, rad/s^3 (the task's,
    // less a margin), and whether each corner is crossed at one speed.
    Vec3 jerk_limit{0, 0, 0};
    bool constant_corner_speed = true;
};

// The paper's time law: arcs at constant speed min(v_t^max, v_a) (9); lines split into MJAS,
// AVS, MJDS (10)-(14), planned as knot-to-knot uniform accelerations along the line, each the
// largest that keeps every joint within its limit at both knots. Starts and ends at rest, and
// rests at every exact-stop corner (Corner::exact_stop). With joint velocity limits, each
// arc's speed and each line knot's speed are capped too: |q'_j(s)| v <= qd_j^max.
Expected<TimeLaw> paper_time_law(const ArmGeometry &arm, const PlannedPath &path,
                                 const TimeLawLimits &limits);

} // namespace rig
