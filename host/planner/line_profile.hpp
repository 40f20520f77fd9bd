#pragma once
// The speed profile of one straight line, (10)-(14) with the paper's gaps closed.
//
// Knots k = 0..N split the line into intervals of length ds. Over an interval the path
// acceleration u is uniform, so x = v^2 is linear: x[k+1] = x[k] + 2 ds u. Joint j's
// acceleration is q'_j u + q''_j x (kinematics.hpp); it must stay within its limit at both
// knots of the interval, for every joint, not only the slowest one (the gap in (11)). The
// joints follow the line exactly (positions by inverse kinematics, velocity q' v), so
// position and velocity stay continuous (the gap between (12) and "the inverse of (3)").
//
// MJDS is the backward pass: the largest x[k] from which the line can still slow to its exit
// speed. MJAS is the forward pass: from the entry speed, the largest u at each knot that keeps
// x[k+1] within what the backward pass allows, so the two profiles meet and the lower one
// wins, and a line too short to reach v_a never overshoots. AVS is where both sit at v_a.

#include "kinematics.hpp"

#include <vector>

namespace rig {

struct LineKnots {
    double ds = 0;
    std::vector<Vec3> dq, ddq; // q' and q'' at each knot
    // The most x = v^2 each knot may take beyond cap_x, e.g. from the joint velocity limits
    // (|q'_j| v <= qd_j^max); empty: none.
    std::vector<double> cap_x;
};

// The most x = v^2 at each knot from which the exit speed^2 `exit_x` can still be reached,
// capped by `cap_x` (v_a^2) and by knots.cap_x. Entry 0 is what the line's start can take.
std::vector<double> mjds_backward(const LineKnots &knots, const Vec3 &limit, double cap_x,
                                  double exit_x);

// From entry x (clamped to reachable[0]), the fastest profile within `reachable`.
std::vector<double> mjas_forward(const LineKnots &knots, const Vec3 &limit,
                                 const std::vector<double> &reachable, double entry_x);

} // namespace rig
