#include "s_curve.hpp"

#include <algorithm>
#include <cmath>

namespace rig {

namespace {

struct Change {
    double t_j = 0, t_a = 0, peak_accel = 0;
};

Change change(double v0, double v1, const PathLimits &l) {
    const double dv = std::fabs(v1 - v0);
    Change c;
    if (dv >= l.accel * l.accel / l.jerk) {
        c.t_j = l.accel / l.jerk;
        c.t_a = dv / l.accel - c.t_j;
    } else {
        c.t_j = std::sqrt(dv / l.jerk);
    }
    c.peak_accel = l.jerk * c.t_j;
    return c;
}

// The largest v in [lo, hi] with fits(v), given fits(lo) and fits increasing-false in v.
template <class Fits> double largest(double lo, double hi, Fits fits) {
    if (fits(hi))
        return hi;
    for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
        const double mid = 0.5 * (lo + hi);
        (fits(mid) ? lo : hi) = mid;
    }
    return lo;
}

// Appends the phases of the change v0 -> v1 from the end state of `out` (or s = 0).
void append_change(std::vector<JerkPhase> &out, double s, double v0, double v1,
                   const PathLimits &l) {
    if (v1 == v0)
        return;
    const double sign = v1 > v0 ? 1.0 : -1.0;
    const Change c = change(v0, v1, l);
    const double jerks[3] = {sign * l.jerk, 0.0, -sign * l.jerk};
    const double durations[3] = {c.t_j, c.t_a, c.t_j};
    double v = v0, a = 0;
    for (int k = 0; k < 3; ++k) {
        if (durations[k] <= 0.0)
            continue;
        const double t = durations[k], j = jerks[k];
        out.push_back({t, s, v, a, j});
        s += v * t + a * t * t / 2 + j * t * t * t / 6;
        v += a * t + j * t * t / 2;
        a += j * t;
    }
}

} // namespace

double s_curve_time(double v0, double v1, const PathLimits &limits) {
    const Change c = change(v0, v1, limits);
    return 2.0 * c.t_j + c.t_a;
}

double s_curve_distance(double v0, double v1, const PathLimits &limits) {
    return 0.5 * (v0 + v1) * s_curve_time(v0, v1, limits);
}

double s_curve_highest_start(double to, double cap, double length, const PathLimits &limits) {
    if (cap <= to)
        return cap;
    return largest(to, cap, [&](double v) { return s_curve_distance(v, to, limits) <= length; });
}

double s_curve_highest_end(double from, double cap, double length, const PathLimits &limits) {
    if (cap <= from)
        return cap;
    return largest(from, cap,
                   [&](double v) { return s_curve_distance(from, v, limits) <= length; });
}

std::vector<JerkPhase> s_curve_piece(double length, double v_in, double v_out,
                                     const PathLimits &limits) {
    const double low = std::max(v_in, v_out);
    const auto both = [&](double v) {
        return s_curve_distance(v_in, v, limits) + s_curve_distance(v, v_out, limits);
    };
    const double peak = low >= limits.speed
                            ? low
                            : largest(low, limits.speed, [&](double v) { return both(v) <= length; });
    std::vector<JerkPhase> out;
    append_change(out, 0.0, v_in, peak, limits);
    const double up = s_curve_distance(v_in, peak, limits);
    const double cruise = std::max(0.0, length - both(peak));
    if (cruise > 0.0 && peak > 0.0)
        out.push_back({cruise / peak, up, peak, 0.0, 0.0});
    append_change(out, up + cruise, peak, v_out, limits);
    return out;
}

} // namespace rig
