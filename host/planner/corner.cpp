#include "corner.hpp"

#include <algorithm>
#include <cmath>

namespace rig {

// 1 - sin(beta/2) without cancellation: near a straight line (beta near pi) the difference
// would round to 0 below a turn of about 2e-8 rad, and r to infinity.
static double one_minus_sin_half(double beta) {
    const double q = std::sin((M_PI - beta) / 4.0);
    return 2.0 * q * q;
}

double corner_radius(CornerRule rule, double beta, double rho) {
    const double s = std::sin(beta / 2.0);
    const double c = one_minus_sin_half(beta);
    switch (rule) {
    case CornerRule::tube: return rho / c;             // apex on the inner offset vertex H
    case CornerRule::vertex: return rho * s / c;       // apex rho from B
    case CornerRule::paper_printed: return 2.0 * rho / c; // eq. (8) as printed
    case CornerRule::paper_reported: return rho / (2.0 * c); // fits 3.74 / 3.69 mm
    case CornerRule::g2: // the blend's smallest radius of curvature, L / (2 turn)
        return rho / g2_unit_deviation(M_PI - beta) / (2.0 * (M_PI - beta));
    }
    return 0.0;
}

double deviation_from_path(double r, double beta) { return r * one_minus_sin_half(beta); }

double deviation_from_vertex(double r, double beta) {
    return r * (1.0 / std::sin(beta / 2.0) - 1.0);
}

double interior_angle(const Vec3 &a, const Vec3 &b, const Vec3 &c) {
    const Vec3 ba = (a - b).normalized();
    const Vec3 bc = (c - b).normalized();
    // atan2 of cross and dot keeps precision near 0 and pi, where acos does not.
    return std::atan2(ba.cross(bc).norm(), ba.dot(bc));
}

Corner make_corner(const Vec3 &a, const Vec3 &b, const Vec3 &c, double radius) {
    Corner k;
    k.vertex = b;
    k.beta = interior_angle(a, b, c);
    k.turn = M_PI - k.beta;
    k.in_dir = (b - a).normalized();
    k.out_dir = (c - b).normalized();
    k.entry = b;
    k.exit = b;
    if (k.turn < collinear_turn || radius <= 0.0) {
        k.collinear = k.turn < collinear_turn;
        return k;
    }
    k.radius = radius;
    k.rule_radius = radius;
    const double half = k.beta / 2.0;
    k.tangent_length = radius / std::tan(half);
    k.entry = b - k.tangent_length * k.in_dir;
    k.exit = b + k.tangent_length * k.out_dir;
    const Vec3 bisector = (k.out_dir - k.in_dir).normalized(); // into the corner
    k.centre = b + bisector * (radius / std::sin(half));
    k.radial = (k.entry - k.centre).normalized();
    return k;
}

Vec3 arc_point(const Corner &k, double s) {
    if (k.g2)
        return g2_point(k, s);
    if (s <= 0.0)
        return k.entry;
    if (s >= k.arc_length())
        return k.exit;
    const double sigma = s / k.radius;
    return k.centre + k.radius * (std::cos(sigma) * k.radial + std::sin(sigma) * k.in_dir);
}

Vec3 arc_tangent(const Corner &k, double s) {
    if (k.g2)
        return g2_tangent(k, s);
    const double sigma = std::clamp(s, 0.0, k.arc_length()) / k.radius;
    return -std::sin(sigma) * k.radial + std::cos(sigma) * k.in_dir;
}

Vec3 arc_curvature(const Corner &k, double s) {
    if (k.g2)
        return g2_curvature(k, s);
    const double sigma = std::clamp(s, 0.0, k.arc_length()) / k.radius;
    return -(std::cos(sigma) * k.radial + std::sin(sigma) * k.in_dir) / k.radius;
}

double corner_deviation_from_path(const Corner &k) {
    return k.g2 ? g2_deviation_from_path(k) : deviation_from_path(k.radius, k.beta);
}

double corner_deviation_from_vertex(const Corner &k) {
    return k.g2 ? g2_deviation_from_vertex(k) : deviation_from_vertex(k.radius, k.beta);
}

} // namespace rig
