#include "time_law_jerk.hpp"

#include "s_curve.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rig {

namespace {

constexpr double unlimited = std::numeric_limits<double>::infinity();

Expected<PathDerivatives> derivatives_at(const ArmGeometry &arm, const PlannedPath &path,
                                         const Piece &piece, double s) {
    const IkResult ik = inverse(arm, piece_point(path, piece, s));
    if (ik.status != IkStatus::ok)
        return Error{"time law", "a point of the path left the workspace: " + ik.why};
    return path_derivatives(arm, ik.q, piece_tangent(path, piece, s),
                            piece_curvature(path, piece, s));
}

// Over one piece: the largest |q'_j|, |q''_j|, |q'''_j| (m1, m2, m3), and the largest constant
// speed at which every point keeps every joint within its acceleration, jerk and velocity
// limits.
struct PieceBounds {
    Vec3 m1 = Vec3::Zero(), m2 = Vec3::Zero(), m3 = Vec3::Zero();
    double constant_speed = unlimited;
};

Expected<PieceBounds> piece_bounds(const ArmGeometry &arm, const PlannedPath &path,
                                   const Piece &piece, const TimeLawLimits &limits) {
    PieceBounds b;
    const int n = std::max(32, static_cast<int>(std::ceil(piece.length / limits.knot_spacing)));
    // q''' by a central difference of the analytic q'' (one-sided at the ends, inside the
    // piece): q'' is smooth within a piece, and h is far below the spacing of the points.
    const double h = std::min(1e-6, 0.25 * piece.length / n);
    for (int k = 0; k <= n; ++k) {
        const double s = piece.length * k / n;
        const double lo = std::max(0.0, s - h), hi = std::min(piece.length, s + h);
        auto d = derivatives_at(arm, path, piece, s);
        auto d_lo = derivatives_at(arm, path, piece, lo);
        auto d_hi = derivatives_at(arm, path, piece, hi);
        if (!d || !d_lo || !d_hi)
            return !d ? d.error() : !d_lo ? d_lo.error() : d_hi.error();
        const Vec3 dddq = (d_hi->ddq - d_lo->ddq) / (hi - lo);
        for (int j = 0; j < 3; ++j) {
            const double q1 = std::fabs(d->dq[j]), q2 = std::fabs(d->ddq[j]), q3 = std::fabs(dddq[j]);
            b.m1[j] = std::max(b.m1[j], q1);
            b.m2[j] = std::max(b.m2[j], q2);
            b.m3[j] = std::max(b.m3[j], q3);
            if (q1 > 0)
                b.constant_speed = std::min(b.constant_speed, limits.velocity_limit[j] / q1);
            if (q2 > 0)
                b.constant_speed = std::min(b.constant_speed, std::sqrt(limits.accel_limit[j] / q2));
            if (q3 > 0)
                b.constant_speed = std::min(b.constant_speed, std::cbrt(limits.jerk_limit[j] / q3));
        }
    }
    return b;
}

// Path limits (V, A, J) under which every joint keeps both limits anywhere on the piece
// (time_law_jerk.hpp): half of each joint's budget for the geometry at speed V, the rest for
// the path's acceleration and jerk; and V m1_j within the joint velocity limit.
PathLimits s_curve_limits(const PieceBounds &b, const TimeLawLimits &limits, double speed_cap) {
    const Vec3 &acc = limits.accel_limit, &jerk = limits.jerk_limit;
    PathLimits l;
    l.speed = speed_cap;
    for (int j = 0; j < 3; ++j) {
        if (b.m1[j] > 0)
            l.speed = std::min(l.speed, limits.velocity_limit[j] / b.m1[j]);
        if (b.m2[j] > 0)
            l.speed = std::min(l.speed, std::sqrt(0.5 * acc[j] / b.m2[j]));
        if (b.m3[j] > 0)
            l.speed = std::min(l.speed, std::cbrt(0.5 * jerk[j] / b.m3[j]));
    }
    const double V = l.speed;
    l.accel = unlimited;
    for (int j = 0; j < 3; ++j) {
        if (b.m1[j] > 0)
            l.accel = std::min(l.accel, (acc[j] - b.m2[j] * V * V) / b.m1[j]);
        if (b.m2[j] * V > 0)
            l.accel = std::min(l.accel, 0.5 * (jerk[j] - b.m3[j] * V * V * V) / (3.0 * b.m2[j] * V));
    }
    l.jerk = unlimited;
    for (int j = 0; j < 3; ++j)
        if (b.m1[j] > 0)
            l.jerk = std::min(l.jerk, (jerk[j] - b.m3[j] * V * V * V - 3.0 * b.m2[j] * V * l.accel) /
                                          b.m1[j]);
    return l;
}

// What each piece's profile is held to.
struct PiecePlan {
    bool constant = false; // crossed at one speed (a corner with corner_speed constant, or empty)
    PathLimits limits;     // S-curve limits; limits.speed is the piece's speed cap either way
};

void add_summaries(const PlannedPath &path, std::size_t k, const std::vector<Span> &spans,
                   double cap, TimeLaw &law) {
    const Piece &piece = path.pieces[k];
    double duration = 0;
    for (const Span &sp : spans)
        duration += sp.duration;
    if (piece.is_arc) {
        CornerSummary &c = law.corners[static_cast<std::size_t>(piece.index)];
        c.speed = spans.empty() ? 0.0 : spans.front().v0;
        c.duration += duration;
        return;
    }
    LineSummary sum;
    sum.segment = piece.index;
    sum.length = piece.length;
    sum.entry_speed = spans.empty() ? 0.0 : spans.front().v0;
    for (const Span &sp : spans) {
        const double t = sp.duration;
        const double v1 = sp.v0 + sp.a * t + sp.j * t * t / 2;
        const double ds = sp.v0 * t + sp.a * t * t / 2 + sp.j * t * t * t / 6;
        sum.peak_speed = std::max({sum.peak_speed, sp.v0, v1});
        sum.exit_speed = v1;
        if (sp.a == 0.0 && sp.j == 0.0) {
            const bool at_cap = sp.v0 >= cap * (1.0 - 1e-6);
            (at_cap ? sum.avs_length : sum.held_length) += ds;
            (at_cap ? sum.avs_time : sum.held_time) += t;
        } else if (v1 >= sp.v0) {
            sum.mjas_length += ds;
            sum.mjas_time += t;
        } else {
            sum.mjds_length += ds;
            sum.mjds_time += t;
        }
    }
    law.lines.push_back(sum);
}

} // namespace

Expected<TimeLaw> jerk_limited_time_law(const ArmGeometry &arm, const PlannedPath &path,
                                        const TimeLawLimits &limits) {
    TimeLaw law;
    const std::size_t pieces = path.pieces.size();
    const auto line_limit = [&](std::size_t i) {
        return limits.segment_speed_limit.empty() ? limits.speed_limit
                                                  : limits.segment_speed_limit.at(i);
    };
    for (const Corner &k : path.corners) {
        CornerSummary c;
        if (!k.collinear && !k.exact_stop)
            c.arc = max_tangential_velocity(arm, k, limits.accel_limit);
        law.corners.push_back(c);
    }

    std::vector<PiecePlan> plan(pieces);
    for (std::size_t k = 0; k < pieces; ++k) {
        const Piece &piece = path.pieces[k];
        const std::size_t i = static_cast<std::size_t>(piece.index);
        const double cap = piece.is_arc ? std::min(line_limit(i), line_limit(i + 1)) : line_limit(i);
        PiecePlan &p = plan[k];
        if (piece.length <= 0.0) { // a collinear corner, or an exact stop (at rest there)
            p.constant = true;
            p.limits.speed = piece.is_arc && path.corners[i].exact_stop ? 0.0 : unlimited;
            continue;
        }
        auto bounds = piece_bounds(arm, path, piece, limits);
        if (!bounds)
            return bounds.error();
        if (piece.is_arc && limits.constant_corner_speed) {
            p.constant = true;
            p.limits.speed = std::min(cap, bounds->constant_speed);
        } else {
            p.limits = s_curve_limits(bounds.value(), limits, cap);
            if (!(p.limits.speed > 0 && p.limits.accel > 0 && p.limits.jerk > 0))
                return Error{"time law", "the joint limits allow no jerk-limited motion along "
                                         "piece " + std::to_string(k) + " of the path"};
        }
    }

    // Junction speeds: junction k is the start of piece k; at rest at both ends.
    std::vector<double> v(pieces + 1, 0.0);
    for (std::size_t k = 1; k < pieces; ++k)
        v[k] = std::min(plan[k - 1].limits.speed, plan[k].limits.speed);
    for (std::size_t k = pieces; k-- > 0;) { // backward: what each piece can shed
        const double length = path.pieces[k].length;
        v[k] = plan[k].constant ? std::min(v[k], v[k + 1])
                                : s_curve_highest_start(v[k + 1], v[k], length, plan[k].limits);
    }
    for (std::size_t k = 0; k < pieces; ++k) { // forward: what each piece can reach
        const double length = path.pieces[k].length;
        v[k + 1] = plan[k].constant ? std::min(v[k + 1], v[k])
                                    : s_curve_highest_end(v[k], v[k + 1], length, plan[k].limits);
    }

    for (std::size_t k = 0; k < pieces; ++k) {
        const Piece &piece = path.pieces[k];
        std::vector<Span> spans;
        if (piece.length > 0.0 && plan[k].constant) {
            if (v[k] <= 0.0)
                return Error{"time law", "corner " + std::to_string(piece.index) +
                                             " would be crossed at rest"};
            spans.push_back({static_cast<int>(k), law.duration, piece.length / v[k], 0.0, v[k], 0.0, 0.0});
        } else if (piece.length > 0.0) {
            for (const JerkPhase &ph : s_curve_piece(piece.length, v[k], v[k + 1], plan[k].limits)) {
                spans.push_back({static_cast<int>(k), law.duration, ph.duration, ph.s0, ph.v0, ph.a0, ph.j});
                law.duration += ph.duration;
            }
        }
        if (plan[k].constant && !spans.empty())
            law.duration += spans.back().duration;
        // At an exact stop, rest before the next line (the servo settles, stop_dwell).
        if (piece.is_arc && path.corners[static_cast<std::size_t>(piece.index)].exact_stop &&
            limits.stop_dwell > 0) {
            spans.push_back({static_cast<int>(k + 1), law.duration, limits.stop_dwell, 0.0, 0.0, 0.0, 0.0});
            law.duration += limits.stop_dwell;
        }
        const std::size_t i = static_cast<std::size_t>(piece.index);
        add_summaries(path, k, spans,
                      piece.is_arc ? std::min(line_limit(i), line_limit(i + 1)) : line_limit(i), law);
        law.spans.insert(law.spans.end(), spans.begin(), spans.end());
    }
    return law;
}

} // namespace rig
