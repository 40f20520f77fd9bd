#pragma once
// The time-optimal time law (task file `time_law = "time-optimal"`): reachability analysis in
// the phase plane (TOPP-RA: Pham & Pham, "A new approach to time-optimal path parameterization
// based on reachability analysis", IEEE T-RO 2018) on the rounded path, arcs at variable
// speed.
//
// Along the path s (arc length), every joint's acceleration is qdd = q' u + q'' x with
// x = sd^2 and u = sdd (kinematics.hpp). Grid points split each piece into intervals; over an
// interval u is constant, so x is linear in s: x(sigma) = x_k + 2 u (sigma - s_k), and one
// interval is exactly one Span. The constraints are linear in (x_k, u) at every point sigma of
// the interval:
//   |q'_j(sigma) u + q''_j(sigma) x(sigma)| <= qdd_j^max       joint acceleration
//   q'_j(sigma)^2 x(sigma) <= qd_j^max^2                        joint velocity
//   x(sigma) <= v_a^2 of the piece                              Cartesian speed (F)
// and they are imposed at both ends of the interval and at `checks` - 1 points inside it, so
// the limits hold between the grid points too (q' and q'' vary smoothly inside a piece).
// Pieces are gridded separately and meet at a shared grid point whose constraints use each
// piece's own (one-sided) derivatives: the curvature jump at a line/arc junction is exact.
//
// A backward pass finds, at every grid point, the largest x from which the rest of the path
// can still be followed to the end (the controllable sets, [0, K_k]: rest is always
// allowed); a forward pass then takes the largest u at each interval that stays within them.
// That greedy profile is time-optimal for the discretized problem (TOPP-RA, Theorem 1).

#include "time_law.hpp"

#include <functional>

namespace rig {

// One piece of the path as the phase-plane solver sees it.
struct PhasePiece {
    int piece = 0;           // the Span's piece: index into PlannedPath::pieces
    double length = 0;       // m (> 0)
    bool curved = false;     // an arc: gridded at PhaseGrid::curved_spacing
    double speed_limit = 0;  // m/s: the cap on sd (v_a of the piece)
    bool rest_at_end = false; // the motion must be at rest at its end (an exact stop)
    double dwell_at_end = 0;  // s: resting there before the next piece
};

// q' and q'' of phase piece `index` at s in [0, length], the piece's own derivatives (so at
// its ends they are one-sided).
using PhaseDerivatives = std::function<Expected<PathDerivatives>(std::size_t index, double s)>;

struct PhaseGrid {
    double spacing = 0.1e-3; // m between grid points
    // ... on arcs. Where the optimum rides the limit curve (a corner taken at the joint limits),
    // a constant u per interval must leave slack for the curve's slope at both ends of the
    // interval, which costs time in proportion to the spacing: arcs are short, so they get a
    // fine grid.
    double curved_spacing = 0.01e-3;
    int min_intervals = 16;  // per piece (short arcs)
    int checks = 2;          // each interval's constraints are imposed at checks + 1 points
};

// The time-optimal profile on a chain of pieces, from rest to rest. `velocity_limit` per joint
// (rad/s; infinity: none). The spans cover every piece; lines and corners are not summarised.
Expected<TimeLaw> phase_plane_time_law(const std::vector<PhasePiece> &pieces,
                                       const PhaseDerivatives &derivatives,
                                       const Vec3 &accel_limit, const Vec3 &velocity_limit,
                                       const PhaseGrid &grid = {});

// The time-optimal law on a planned path, with its line and corner summaries for the report:
// a line's MJAS / AVS / MJDS / held are its accelerating, at-v_a, decelerating and steady
// below v_a stretches; a corner's speed is the lowest on its arc. Rests at every exact-stop
// corner for limits.stop_dwell, starts and ends at rest.
Expected<TimeLaw> optimal_time_law(const ArmGeometry &arm, const PlannedPath &path,
                                   const TimeLawLimits &limits, const PhaseGrid &grid = {});

} // namespace rig
