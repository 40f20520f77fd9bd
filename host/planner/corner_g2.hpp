#pragma once
// The G2 corner rule (corner.rule = "g2"): a curvature-continuous blend in place of the arc,
// for the jerk-limited time law. At a line/arc junction the curvature jumps from 0 to 1/r, so
// at any non-zero speed the joint accelerations jump and the jerk is unbounded; this blend
// starts and ends with zero curvature.
//
// Shape. In the plane of ABC, with u = in_dir and w the unit normal toward the turn, the blend
// of length L is parametrised by its arc length s = sigma L (sigma in [0, 1]) with curvature
//     kappa(s) = (turn / L) 2 sin^2(pi sigma),   tangent angle theta = turn F(sigma),
//     F(sigma) = sigma - sin(2 pi sigma) / (2 pi),
// so it turns by exactly turn = pi - beta, kappa and dkappa/ds are 0 at both ends (G2, and the
// curvature's slope continuous too: the joints' jerk has no jump from the geometry either),
// and p(s) = entry + L (X(sigma) u + Y(sigma) w), X = int_0^sigma cos(theta), Y = int sin.
// The curve is symmetric about the bisector (kappa(sigma) = kappa(1 - sigma)), so its end is
// tangent to BC at the same tangent length T = L Y(1) / sin(turn) from B as its start.
//
// Deviation, proven. theta in [0, turn] with turn < pi, so sin(theta) >= 0 and Y (the distance
// from line AB) is non-decreasing along the blend; by symmetry the distance from line BC is
// non-increasing. The distance to the nearer line is therefore largest where they are equal,
// at the apex sigma = 1/2, and it is exactly L Y(1/2). Up to the apex theta <= turn / 2 <
// pi / 2, so X is increasing and every point there projects onto segment AB between the entry
// and the apex's foot, which lies between the entry and B (the apex is on the bisector, at an
// angle beta/2 < pi/2 from BA): the distance to the segment equals that to the line. Hence
//     deviation from the path = L Y(1/2)  (after the apex, the same by symmetry with BC),
// and the rule takes L = rho / Y(1/2) for the allowance rho it is given. Y(1/2) and Y(1) are
// integrals of smooth functions evaluated by 8-point Gauss-Legendre on 256 panels: the error
// is far below 1e-15 relative, and the corner rule plans a hair (1e-9) under rho.

#include "kinematics.hpp"

#include <memory>
#include <vector>

namespace rig {

struct Corner;

struct G2Blend {
    double length = 0;     // L, m
    double turn = 0;       // pi - beta, rad
    Vec3 u{0, 0, 0};       // in_dir
    Vec3 w{0, 0, 0};       // unit normal to u in the plane of the corner, toward the turn
    // X(sigma), Y(sigma) of the unit blend (L = 1) at sigma = i / panels, i = 0..panels.
    std::vector<double> x, y;
};

// Of the unit blend (L = 1) turning by `turn`: the apex's distance from the lines, Y(1/2),
// and the tangent length T / L = Y(1) / sin(turn).
double g2_unit_deviation(double turn);
double g2_unit_tangent_length(double turn);

// The blend at B between directions A->B and B->C with length L, as a Corner (its `radius` is
// the smallest radius of curvature, L / (2 turn), and `g2` holds the shape). A collinear turn
// or L <= 0 gives a corner without a blend, as make_corner does.
Corner make_g2_corner(const Vec3 &a, const Vec3 &b, const Vec3 &c, double length);

// Position, unit tangent and curvature vector (dT/ds) at arc length s from the entry;
// s <= 0 and s >= L give the tangent points exactly.
Vec3 g2_point(const Corner &corner, double s);
Vec3 g2_tangent(const Corner &corner, double s);
Vec3 g2_curvature(const Corner &corner, double s);

// The blend's largest distance from the lines AB, BC (L Y(1/2), see above) and from B.
double g2_deviation_from_path(const Corner &corner);
double g2_deviation_from_vertex(const Corner &corner);

} // namespace rig
