#include "arc_speed.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace rig {

namespace {

// Golden-section search for the maximum of f on [lo, hi]; returns the best value seen.
template <class F> double refine_maximum(F f, double lo, double hi, double best_seen,
                                         double *where) {
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double a = lo, b = hi;
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = f(c), fd = f(d);
    double best = best_seen;
    for (int i = 0; i < 60 && b - a > 1e-12; ++i) {
        if (fc > fd) {
            b = d; d = c; fd = fc;
            c = b - g * (b - a); fc = f(c);
        } else {
            a = c; c = d; fc = fd;
            d = a + g * (b - a); fd = f(d);
        }
        if (fc > best) { best = fc; *where = c; }
        if (fd > best) { best = fd; *where = d; }
    }
    return best;
}

// The largest |f_j(s)| / limit_j over the arc and joints, found as documented for
// max_tangential_velocity; f gives |q''| or |q'| at arc length s.
struct WorstOnArc {
    double ratio = 0;
    int joint = -1;
    double s = 0;
};

template <class F>
WorstOnArc worst_on_arc(const Corner &corner, F f, const Vec3 &limit) {
    WorstOnArc worst;
    const double length = corner.arc_length();
    const int n = std::max(64, static_cast<int>(std::ceil(length / 1e-4)));
    std::vector<Vec3> value(static_cast<std::size_t>(n) + 1);
    for (int i = 0; i <= n; ++i)
        value[static_cast<std::size_t>(i)] = f(length * i / n);
    for (int j = 0; j < 3; ++j) {
        const auto fj = [&](double s) { return f(s)[j]; };
        for (int i = 0; i <= n; ++i) {
            const double here = value[static_cast<std::size_t>(i)][j];
            const double left = i > 0 ? value[static_cast<std::size_t>(i) - 1][j] : -1.0;
            const double right = i < n ? value[static_cast<std::size_t>(i) + 1][j] : -1.0;
            if (here < left || here < right)
                continue; // not a sampled local maximum
            double where = length * i / n;
            const double lo = length * std::max(0, i - 1) / n;
            const double hi = length * std::min(n, i + 1) / n;
            const double peak = refine_maximum(fj, lo, hi, here, &where);
            const double ratio = peak / limit[j];
            if (ratio > worst.ratio) {
                worst.ratio = ratio;
                worst.joint = j;
                worst.s = where;
            }
        }
    }
    return worst;
}

PathDerivatives arc_derivatives(const ArmGeometry &arm, const Corner &corner, double s) {
    const IkResult ik = inverse(arm, arc_point(corner, s));
    return path_derivatives(arm, ik.q, arc_tangent(corner, s), arc_curvature(corner, s));
}

} // namespace

ArcSpeed max_tangential_velocity(const ArmGeometry &arm, const Corner &corner,
                                 const Vec3 &accel_limit) {
    ArcSpeed result;
    result.v_t_max = std::numeric_limits<double>::infinity();
    if (corner.radius <= 0.0)
        return result;
    const WorstOnArc worst = worst_on_arc(
        corner, [&](double s) -> Vec3 { return arc_derivatives(arm, corner, s).ddq.cwiseAbs(); },
        accel_limit);
    result.binding_joint = worst.joint;
    result.binding_s = worst.s;
    if (worst.ratio > 0.0)
        result.v_t_max = 1.0 / std::sqrt(worst.ratio); // (9)
    return result;
}

ArcSpeed max_arc_speed_for_joint_velocity(const ArmGeometry &arm, const Corner &corner,
                                          const Vec3 &velocity_limit) {
    ArcSpeed result;
    result.v_t_max = std::numeric_limits<double>::infinity();
    if (corner.radius <= 0.0 || !velocity_limit.array().isFinite().any())
        return result;
    const WorstOnArc worst = worst_on_arc(
        corner, [&](double s) -> Vec3 { return arc_derivatives(arm, corner, s).dq.cwiseAbs(); },
        velocity_limit);
    result.binding_joint = worst.joint;
    result.binding_s = worst.s;
    if (worst.ratio > 0.0)
        result.v_t_max = 1.0 / worst.ratio; // qd_j = q'_j v
    return result;
}

double arc_phi(const ArmGeometry &arm, const Corner &corner, int joint, double s) {
    return std::fabs(arc_derivatives(arm, corner, s).ddq[joint]);
}

} // namespace rig
