#include "arc_speed.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace rig {

double arc_phi(const ArmGeometry &arm, const Corner &corner, int joint, double s) {
    const IkResult ik = inverse(arm, arc_point(corner, s));
    const PathDerivatives d =
        path_derivatives(arm, ik.q, arc_tangent(corner, s), arc_curvature(corner, s));
    return std::fabs(d.ddq[joint]);
}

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

} // namespace

ArcSpeed max_tangential_velocity(const ArmGeometry &arm, const Corner &corner,
                                 const Vec3 &accel_limit) {
    ArcSpeed result;
    result.v_t_max = std::numeric_limits<double>::infinity();
    if (corner.radius <= 0.0)
        return result;
    const double length = corner.arc_length();
    const int n = std::max(64, static_cast<int>(std::ceil(length / 1e-4)));
    std::vector<Vec3> phi(static_cast<std::size_t>(n) + 1);
    for (int i = 0; i <= n; ++i) {
        const double s = length * i / n;
        const IkResult ik = inverse(arm, arc_point(corner, s));
        phi[static_cast<std::size_t>(i)] =
            path_derivatives(arm, ik.q, arc_tangent(corner, s), arc_curvature(corner, s))
                .ddq.cwiseAbs();
    }
    double worst_ratio = 0.0; // max over j, s of |phi_j| / qdd_j^max
    for (int j = 0; j < 3; ++j) {
        const auto f = [&](double s) { return arc_phi(arm, corner, j, s); };
        for (int i = 0; i <= n; ++i) {
            const double here = phi[static_cast<std::size_t>(i)][j];
            const double left = i > 0 ? phi[static_cast<std::size_t>(i) - 1][j] : -1.0;
            const double right = i < n ? phi[static_cast<std::size_t>(i) + 1][j] : -1.0;
            if (here < left || here < right)
                continue; // not a sampled local maximum
            double where = length * i / n;
            const double lo = length * std::max(0, i - 1) / n;
            const double hi = length * std::min(n, i + 1) / n;
            const double peak = refine_maximum(f, lo, hi, here, &where);
            const double ratio = peak / accel_limit[j];
            if (ratio > worst_ratio) {
                worst_ratio = ratio;
                result.binding_joint = j;
                result.binding_s = where;
            }
        }
    }
    if (worst_ratio > 0.0)
        result.v_t_max = 1.0 / std::sqrt(worst_ratio); // (9)
    return result;
}

} // namespace rig
