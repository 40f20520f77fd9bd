#pragma once
// Corner geometry, section 3.1.1 and eq. (8): a sharp corner ABC (interior angle beta) is
// replaced by a circular arc in the plane of ABC, tangent to AB and BC (so the path has no
// kink and the velocity is continuous), with its centre on the bisector.
//
// A tangent fillet of radius r has its apex at r (1 - sin(beta/2)) from the lines AB, BC (the
// deviation from the objective path, the allowance tube's measure) and at
// r (1/sin(beta/2) - 1) from the vertex B (the vertex measure). The rule picks r.

#include "corner_g2.hpp"
#include "kinematics.hpp"
#include "task.hpp"

#include <memory>

namespace rig {

// The radius a rule gives for interior angle beta and allowance rho (before fitting).
double corner_radius(CornerRule rule, double beta, double rho);

// Deviations of a tangent fillet of radius r at interior angle beta.
double deviation_from_path(double r, double beta);
double deviation_from_vertex(double r, double beta);

// Turning angles below this are collinear: no arc, the lines simply continue.
constexpr double collinear_turn = 1e-9; // rad
// Interior angles below this are reversals (the path folds back on itself): refused.
constexpr double reversal_angle = 1.0 * 3.14159265358979323846 / 180.0; // rad

// Interior angle at B of the path A -> B -> C.
double interior_angle(const Vec3 &a, const Vec3 &b, const Vec3 &c);

struct Corner {
    Vec3 vertex{0, 0, 0};   // B
    double beta = 0;        // interior angle, rad
    double radius = 0;      // r, m (0: collinear)
    double rule_radius = 0; // r before fitting into the segments
    double tangent_length = 0; // |B - tangent point| = r / tan(beta/2)
    double turn = 0;           // pi - beta: the angle the arc sweeps
    Vec3 entry{0, 0, 0};       // tangent point on AB
    Vec3 exit{0, 0, 0};        // tangent point on BC
    Vec3 centre{0, 0, 0};
    Vec3 radial{0, 0, 0};      // unit vector centre -> entry
    Vec3 in_dir{0, 0, 0};      // unit direction of AB, the arc's tangent at entry
    Vec3 out_dir{0, 0, 0};     // unit direction of BC
    bool collinear = false;
    bool shrunk = false; // the rule's radius did not fit its share and was reduced
    bool exact_stop = false; // allowance 0 (G61): no arc, the arm comes to rest at the vertex
    // The G2 rule's blend (corner_g2.hpp) in place of the arc; null for a circular arc. Shared:
    // corners are copied with their paths, the blend's table is not changed after it is made.
    std::shared_ptr<const G2Blend> g2;

    double arc_length() const { return g2 ? g2->length : radius * turn; }
};

// A fillet of radius r at B between directions in_dir (A->B) and out_dir (B->C).
Corner make_corner(const Vec3 &a, const Vec3 &b, const Vec3 &c, double radius);

// Position, unit tangent and curvature vector (toward the centre, |.| = 1/r) at arc length s
// from the entry. s <= 0 and s >= arc_length() give the tangent points exactly. A G2 corner's
// blend is evaluated by corner_g2.hpp.
Vec3 arc_point(const Corner &corner, double s);
Vec3 arc_tangent(const Corner &corner, double s);
Vec3 arc_curvature(const Corner &corner, double s);

// The corner piece's largest distance from the objective lines and from the vertex: the
// fillet's closed forms above, or the G2 blend's.
double corner_deviation_from_path(const Corner &corner);
double corner_deviation_from_vertex(const Corner &corner);

} // namespace rig
