#pragma once
// The jerk-limited time law (motion.time_law = "jerk-limited"): joint accelerations and joint
// jerks within their limits, the speed within v_a, on a path with G2 corners (corner_g2.hpp;
// on a circular arc the curvature jumps and no finite jerk can follow it).
//
// Along the path, with s' the speed, s'' the path acceleration, s''' the path jerk,
//     qdd  = q'(s) s'' + q''(s) s'^2
//     qddd = q'''(s) s'^3 + 3 q''(s) s' s'' + q'(s) s'''
// Each piece gets path limits (V, A, J) from the largest |q'_j|, |q''_j|, |q'''_j| over it
// (m1, m2, m3, sampled densely): with V m1 within the joint velocity limit (if any) and
// V^2 m2 and V^3 m3 each at most half the joint's limit,
//     A = min_j (qdd_max_j - m2_j V^2) / m1_j     (and 3 m2 V A at most half what is left of
//     J = min_j (qddd_max_j - m3_j V^3 - 3 m2_j V A) / m1_j          the jerk after m3 V^3),
// so at every point of the piece, at any speed <= V, acceleration <= A and jerk <= J, every
// joint is within both limits. On a piece the speed follows an S-curve (s_curve.hpp) that
// starts and ends with zero path acceleration, so the pieces join with continuous
// acceleration whatever their limits; junction speeds come from a backward and a forward
// sweep, as in the paper's law. With corner_speed = "constant" (the paper's promise) a corner
// is crossed at one speed, the largest with every joint within both limits at every point,
// min_j,s of sqrt(qdd_max_j / |q''_j|), cbrt(qddd_max_j / |q'''_j|) and qd_max_j / |q'_j|;
// with "variable" it is planned as the lines are. The whole path starts and ends at rest.
//
// This is rigorous but not time-optimal: the per-piece worst case (the largest |q'_j| over a
// whole line sets its path acceleration) and the zero acceleration at every junction give
// time away; a time-optimal law on the same path is the yardstick (issue 12).

#include "expected.hpp"
#include "path.hpp"
#include "time_law.hpp"

namespace rig {

Expected<TimeLaw> jerk_limited_time_law(const ArmGeometry &arm, const PlannedPath &path,
                                        const TimeLawLimits &limits);

} // namespace rig
