#pragma once
// Jerk-limited speed changes along the path (S-curves), the building block of the
// jerk-limited time law (time_law_jerk.hpp).
//
// A change from speed v0 to v1 that starts and ends with zero path acceleration, within path
// acceleration A and path jerk J, is fastest as jerk +-J for t_j, constant acceleration for
// t_a, jerk -+J for t_j:
//     |v1 - v0| >= A^2 / J:  t_j = A / J,                t_a = |v1 - v0| / A - A / J
//     otherwise:              t_j = sqrt(|v1 - v0| / J),  t_a = 0 (peak acceleration J t_j)
// taking T = 2 t_j + t_a. Its acceleration is symmetric in time, so the distance it covers is
// (v0 + v1) / 2 * T.
//
// On a piece of length L entered at v_in and left at v_out, the profile speeds up to a peak
// v_p <= V, cruises there, and slows down: the largest v_p whose two changes fit in L.

#include <vector>

namespace rig {

struct PathLimits {
    double speed = 0; // V, m/s
    double accel = 0; // A, m/s^2
    double jerk = 0;  // J, m/s^3
};

// Duration and distance of the S-curve from v0 to v1.
double s_curve_time(double v0, double v1, const PathLimits &limits);
double s_curve_distance(double v0, double v1, const PathLimits &limits);

// The highest speed, up to `cap`, from which the speed `to` can be reached within `length`
// by one S-curve (slowing down; `to` itself when cap <= to).
double s_curve_highest_start(double to, double cap, double length, const PathLimits &limits);
// The highest speed, up to `cap`, reachable from `from` within `length` (speeding up).
double s_curve_highest_end(double from, double cap, double length, const PathLimits &limits);

// One stretch of a profile: constant path jerk j from (s0, v0, a0) for `duration`.
struct JerkPhase {
    double duration = 0;
    double s0 = 0, v0 = 0, a0 = 0, j = 0;
};

// The profile of one piece of length `length` from v_in to v_out (which must be reachable
// within it: s_curve_distance(v_in, v_out) <= length), peaking at the largest v_p <= V that
// fits: up to seven phases (jerk, constant acceleration, jerk; cruise; jerk, constant
// deceleration, jerk), phases of zero duration left out. The last phase ends at `length`.
std::vector<JerkPhase> s_curve_piece(double length, double v_in, double v_out,
                                     const PathLimits &limits);

} // namespace rig
