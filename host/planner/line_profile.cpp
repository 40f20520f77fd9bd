#include "line_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rig {

namespace {

// lo <= cu u + cx x <= hi, one bound of one joint (or of the next knot's speed).
struct Bound {
    double cu, cx, lo, hi;
};

// The bounds on (x[k], u) for interval k -> k+1 whose next knot may take at most next_max.
std::vector<Bound> interval_bounds(const LineKnots &n, std::size_t k, const Vec3 &limit,
                                   double next_max) {
    std::vector<Bound> b;
    b.reserve(7);
    for (int j = 0; j < 3; ++j) {
        // Joint j at knot k: q'_j u + q''_j x[k].
        b.push_back({n.dq[k][j], n.ddq[k][j], -limit[j], limit[j]});
        // Joint j at knot k+1: q'_j u + q''_j (x[k] + 2 ds u).
        b.push_back({n.dq[k + 1][j] + 2.0 * n.ds * n.ddq[k + 1][j], n.ddq[k + 1][j], -limit[j],
                     limit[j]});
    }
    // 0 <= x[k+1] = x[k] + 2 ds u <= next_max.
    b.push_back({2.0 * n.ds, 1.0, 0.0, next_max});
    return b;
}

// The interval of u allowed at x; empty when lo > hi.
void u_range(const std::vector<Bound> &bounds, double x, double *lo, double *hi) {
    *lo = -std::numeric_limits<double>::infinity();
    *hi = std::numeric_limits<double>::infinity();
    for (const Bound &b : bounds) {
        const double rlo = b.lo - b.cx * x, rhi = b.hi - b.cx * x;
        if (b.cu == 0.0) {
            // The bound does not involve u: it holds at this x or no u helps. A tiny slack
            // absorbs rounding at x = 0, which is always feasible with u = 0.
            const double slack = 1e-12 * (std::fabs(b.hi) + std::fabs(b.lo));
            if (rlo > slack || rhi < -slack) {
                *lo = 1.0;
                *hi = -1.0;
                return;
            }
            continue;
        }
        double ulo = rlo / b.cu, uhi = rhi / b.cu;
        if (b.cu < 0.0)
            std::swap(ulo, uhi);
        *lo = std::max(*lo, ulo);
        *hi = std::min(*hi, uhi);
    }
}

bool feasible(const std::vector<Bound> &bounds, double x) {
    double lo, hi;
    u_range(bounds, x, &lo, &hi);
    return lo <= hi + 1e-12 * std::max(1.0, std::fabs(hi));
}

} // namespace

std::vector<double> mjds_backward(const LineKnots &n, const Vec3 &limit, double cap_x,
                                  double exit_x) {
    const std::size_t last = n.dq.size() - 1;
    const auto cap_at = [&](std::size_t k) {
        return n.cap_x.empty() ? cap_x : std::min(cap_x, n.cap_x[k]);
    };
    std::vector<double> reach(last + 1, 0.0);
    reach[last] = std::min(cap_at(last), exit_x);
    for (std::size_t k = last; k-- > 0;) {
        const std::vector<Bound> bounds = interval_bounds(n, k, limit, reach[k + 1]);
        // The feasible x form an interval containing 0 (standing still is always allowed),
        // so the largest one is found by bisection unless the cap itself is feasible.
        const double cap = cap_at(k);
        if (feasible(bounds, cap)) {
            reach[k] = cap;
            continue;
        }
        double lo = 0.0, hi = cap;
        for (int i = 0; i < 80 && hi - lo > 1e-15 * cap; ++i) {
            const double mid = 0.5 * (lo + hi);
            (feasible(bounds, mid) ? lo : hi) = mid;
        }
        reach[k] = lo;
    }
    return reach;
}

std::vector<double> mjas_forward(const LineKnots &n, const Vec3 &limit,
                                 const std::vector<double> &reachable, double entry_x) {
    const std::size_t last = n.dq.size() - 1;
    std::vector<double> x(last + 1, 0.0);
    x[0] = std::min(entry_x, reachable[0]);
    for (std::size_t k = 0; k < last; ++k) {
        const std::vector<Bound> bounds = interval_bounds(n, k, limit, reachable[k + 1]);
        double lo, hi;
        u_range(bounds, x[k], &lo, &hi);
        // The largest allowed uniform acceleration: at least one joint (or the speed bound)
        // is at its limit, as (10)-(11) intend. lo > hi only by rounding.
        const double u = hi >= lo ? hi : 0.5 * (lo + hi);
        x[k + 1] = std::clamp(x[k] + 2.0 * n.ds * u, 0.0, reachable[k + 1]);
    }
    return x;
}

} // namespace rig
