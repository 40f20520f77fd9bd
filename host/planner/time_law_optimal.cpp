#include "time_law_optimal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rig {

namespace {

// cu u + cx x <= hi, for the interval's (x at its start, u).
struct HalfPlane {
    double cu, cx, hi;
};

struct Interval {
    std::size_t phase = 0;  // its PhasePiece
    double s0 = 0, ds = 0;  // where it starts on the piece, and its length
    double cap_x = 0;       // the most x its start may take: speed and velocity bounds, 0 at rest
    std::size_t first = 0, count = 0; // its half-planes
};

struct Grid {
    std::vector<Interval> intervals;
    std::vector<HalfPlane> planes;
};

// Imposes every constraint of interval (s0, ds) at checks + 1 points sigma of it; d[m] are the
// derivatives at sigma = s0 + ds m / checks.
void add_constraints(const std::vector<PathDerivatives> &d, double ds, double speed_limit,
                     const Vec3 &accel, const Vec3 &velocity, Interval &iv,
                     std::vector<HalfPlane> &planes) {
    iv.first = planes.size();
    const std::size_t m_count = d.size();
    iv.cap_x = speed_limit * speed_limit;
    for (std::size_t m = 0; m < m_count; ++m) {
        const double from_start = ds * static_cast<double>(m) / static_cast<double>(m_count - 1);
        // x(sigma) = x + 2 from_start u
        for (int j = 0; j < 3; ++j) {
            const double cu = d[m].dq[j] + 2.0 * from_start * d[m].ddq[j];
            const double cx = d[m].ddq[j];
            planes.push_back({cu, cx, accel[j]});
            planes.push_back({-cu, -cx, accel[j]});
            if (std::isfinite(velocity[j]) && d[m].dq[j] != 0.0) {
                const double q2 = d[m].dq[j] * d[m].dq[j];
                planes.push_back({2.0 * from_start * q2, q2, velocity[j] * velocity[j]});
                if (m == 0)
                    iv.cap_x = std::min(iv.cap_x, velocity[j] * velocity[j] / q2);
            }
        }
    }
    // The speed at the interval's end (x is linear in s, so its ends bound it); its start is
    // cap_x, imposed by the solver.
    planes.push_back({2.0 * ds, 1.0, speed_limit * speed_limit});
    iv.count = planes.size() - iv.first;
}

// The allowed u at x for an interval whose end may take at most next_max: [*lo, *hi], empty
// when *lo > *hi.
void u_range(const Grid &g, const Interval &iv, double next_max, double x, double *lo,
             double *hi) {
    const double two_ds = 2.0 * iv.ds;
    *lo = -x / two_ds;             // x + 2 ds u >= 0
    *hi = (next_max - x) / two_ds; // x + 2 ds u <= next_max
    for (std::size_t i = iv.first; i < iv.first + iv.count; ++i) {
        const HalfPlane &h = g.planes[i];
        const double r = h.hi - h.cx * x;
        if (h.cu > 0.0)
            *hi = std::min(*hi, r / h.cu);
        else if (h.cu < 0.0)
            *lo = std::max(*lo, r / h.cu);
        else if (r < -1e-12 * std::fabs(h.hi)) { // a bound on x alone; the slack is rounding
            *lo = 1.0;
            *hi = -1.0;
            return;
        }
    }
}

Expected<Grid> build_grid(const std::vector<PhasePiece> &pieces,
                          const PhaseDerivatives &derivatives, const Vec3 &accel,
                          const Vec3 &velocity, const PhaseGrid &spec) {
    Grid g;
    const int checks = std::max(1, spec.checks);
    for (std::size_t p = 0; p < pieces.size(); ++p) {
        const PhasePiece &piece = pieces[p];
        const double spacing = piece.curved ? spec.curved_spacing : spec.spacing;
        const int n = std::max(spec.min_intervals, static_cast<int>(std::ceil(piece.length / spacing)));
        const double ds = piece.length / n;
        // The derivatives at every check point of the piece, ends included (one-sided there).
        std::vector<PathDerivatives> d;
        d.reserve(static_cast<std::size_t>(n * checks) + 1);
        for (int i = 0; i <= n * checks; ++i) {
            const double s = i == n * checks ? piece.length : ds * i / checks;
            auto at = derivatives(p, s);
            if (!at)
                return at.error();
            d.push_back(at.value());
        }
        for (int k = 0; k < n; ++k) {
            Interval iv;
            iv.phase = p;
            iv.s0 = ds * k;
            iv.ds = ds;
            const auto from = d.begin() + static_cast<long>(k) * checks;
            add_constraints(std::vector<PathDerivatives>(from, from + checks + 1), ds,
                            piece.speed_limit, accel, velocity, iv, g.planes);
            // At rest after an exact stop (the path's start is handled by the forward pass).
            if (k == 0 && p > 0 && pieces[p - 1].rest_at_end)
                iv.cap_x = 0.0;
            g.intervals.push_back(iv);
        }
    }
    return g;
}

// The largest x at the start of interval iv from which its end can reach [0, next_max].
// The u allowed at x is [lo(x), hi(x)]: lo a maximum and hi a minimum of lines in x, so
// g = hi - lo is concave and piecewise linear, and g(0) >= 0 (rest). Newton's method from the
// right end converges to g's root from above in a few steps: for concave g, the tangent's
// root never lies left of g's.
double top_of_controllable(const Grid &g, const Interval &iv, double next_max) {
    const double two_ds = 2.0 * iv.ds;
    double x_max = iv.cap_x;
    for (std::size_t i = iv.first; i < iv.first + iv.count; ++i) {
        const HalfPlane &h = g.planes[i];
        if (h.cu == 0.0 && h.cx > 0.0)
            x_max = std::min(x_max, h.hi / h.cx); // a bound on x alone
    }
    double x = std::max(0.0, x_max);
    for (int step = 0; step < 60; ++step) {
        double lo = -x / two_ds, lo_slope = -1.0 / two_ds;
        double hi = (next_max - x) / two_ds, hi_slope = -1.0 / two_ds;
        for (std::size_t i = iv.first; i < iv.first + iv.count; ++i) {
            const HalfPlane &h = g.planes[i];
            if (h.cu == 0.0)
                continue;
            const double u = (h.hi - h.cx * x) / h.cu, slope = -h.cx / h.cu;
            if (h.cu > 0.0 && (u < hi || (u == hi && slope < hi_slope))) {
                hi = u;
                hi_slope = slope;
            } else if (h.cu < 0.0 && (u > lo || (u == lo && slope > lo_slope))) {
                lo = u;
                lo_slope = slope;
            }
        }
        const double gap = hi - lo, slope = hi_slope - lo_slope;
        if (gap >= -1e-12 * std::max(1.0, std::fabs(hi)))
            return x;
        if (!(slope < 0.0))
            return 0.0; // g < 0 left of here too: only rounding at rest can get here
        const double next = std::max(0.0, x - gap / slope);
        if (!(next < x))
            return next;
        x = next;
    }
    return x;
}

// Backward pass: K[k], the largest x at grid point k from which the end can be reached at rest.
std::vector<double> controllable(const Grid &g) {
    const std::size_t n = g.intervals.size();
    std::vector<double> K(n + 1, 0.0);
    for (std::size_t k = n; k-- > 0;)
        K[k] = top_of_controllable(g, g.intervals[k], K[k + 1]);
    return K;
}

} // namespace

Expected<TimeLaw> phase_plane_time_law(const std::vector<PhasePiece> &pieces,
                                       const PhaseDerivatives &derivatives,
                                       const Vec3 &accel_limit, const Vec3 &velocity_limit,
                                       const PhaseGrid &grid) {
    auto built = build_grid(pieces, derivatives, accel_limit, velocity_limit, grid);
    if (!built)
        return built.error();
    const Grid &g = built.value();
    const std::vector<double> K = controllable(g);

    // Forward pass: from rest, the largest u that keeps the next grid point controllable.
    const std::size_t n = g.intervals.size();
    std::vector<double> x(n + 1, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
        double lo, hi;
        u_range(g, g.intervals[k], K[k + 1], x[k], &lo, &hi);
        const double u = hi >= lo ? hi : 0.5 * (lo + hi); // lo > hi only by rounding
        x[k + 1] = std::clamp(x[k] + 2.0 * g.intervals[k].ds * u, 0.0, K[k + 1]);
    }

    TimeLaw law;
    for (std::size_t k = 0; k < n; ++k) {
        const Interval &iv = g.intervals[k];
        const PhasePiece &piece = pieces[iv.phase];
        const double v0 = std::sqrt(x[k]), v1 = std::sqrt(x[k + 1]);
        if (v0 + v1 <= 0.0)
            return Error{"time law", "the time-optimal speed profile is stuck at rest: the "
                                     "joint limits allow no motion along the path"};
        Span span;
        span.piece = piece.piece;
        span.t0 = law.duration;
        span.duration = 2.0 * iv.ds / (v0 + v1);
        span.s0 = iv.s0;
        span.v0 = v0;
        span.a = (x[k + 1] - x[k]) / (2.0 * iv.ds);
        law.spans.push_back(span);
        law.duration += span.duration;
        const bool piece_ends = k + 1 == n || g.intervals[k + 1].phase != iv.phase;
        if (piece_ends && piece.rest_at_end && piece.dwell_at_end > 0 && k + 1 < n) {
            Span rest; // at the start of the next piece
            rest.piece = pieces[g.intervals[k + 1].phase].piece;
            rest.t0 = law.duration;
            rest.duration = piece.dwell_at_end;
            law.spans.push_back(rest);
            law.duration += rest.duration;
        }
    }
    return law;
}

Expected<TimeLaw> optimal_time_law(const ArmGeometry &arm, const PlannedPath &path,
                                   const TimeLawLimits &limits, const PhaseGrid &grid) {
    const auto line_limit = [&](std::size_t i) {
        return limits.segment_speed_limit.empty() ? limits.speed_limit
                                                  : limits.segment_speed_limit.at(i);
    };
    std::vector<PhasePiece> pieces;
    for (std::size_t p = 0; p < path.pieces.size(); ++p) {
        const Piece &piece = path.pieces[p];
        if (piece.length <= 0.0)
            continue; // a collinear corner or an exact stop: no arc
        PhasePiece pp;
        pp.piece = static_cast<int>(p);
        pp.length = piece.length;
        pp.curved = piece.is_arc;
        const std::size_t i = p / 2;
        pp.speed_limit = piece.is_arc ? std::min(line_limit(i), line_limit(i + 1)) : line_limit(i);
        if (!piece.is_arc && i < path.corners.size() && path.corners[i].exact_stop) {
            pp.rest_at_end = true;
            pp.dwell_at_end = limits.stop_dwell;
        }
        pieces.push_back(pp);
    }
    const PhaseDerivatives derivatives = [&](std::size_t index,
                                             double s) -> Expected<PathDerivatives> {
        const Piece &piece = path.pieces[static_cast<std::size_t>(pieces[index].piece)];
        const IkResult ik = inverse(arm, piece_point(path, piece, s));
        if (ik.status != IkStatus::ok)
            return Error{"time law", "a grid point left the workspace: " + ik.why};
        return path_derivatives(arm, ik.q, piece_tangent(path, piece, s),
                                piece_curvature(path, piece, s));
    };
    auto solved = phase_plane_time_law(pieces, derivatives, limits.accel_limit,
                                       limits.velocity_limit, grid);
    if (!solved)
        return solved.error();
    TimeLaw law = std::move(solved.value());

    // The report's summaries, from the spans.
    const std::size_t corners = path.corners.size();
    law.lines.resize(corners + 1);
    law.corners.resize(corners);
    std::vector<bool> seen(path.pieces.size(), false);
    for (std::size_t i = 0; i <= corners; ++i) {
        law.lines[i].segment = static_cast<int>(i);
        law.lines[i].length = path.pieces[2 * i].length;
    }
    for (std::size_t i = 0; i < corners; ++i) {
        law.corners[i].arc = max_tangential_velocity(arm, path.corners[i], limits.accel_limit);
        const ArcSpeed cap = max_arc_speed_for_joint_velocity(arm, path.corners[i], limits.velocity_limit);
        law.corners[i].joint_velocity_cap = cap.v_t_max;
        law.corners[i].joint_velocity_joint = cap.binding_joint;
        law.corners[i].speed = std::numeric_limits<double>::infinity();
        if (path.pieces[2 * i + 1].length <= 0.0)
            law.corners[i].speed = path.corners[i].exact_stop ? 0.0 : law.corners[i].speed;
    }
    for (const Span &sp : law.spans) {
        const std::size_t p = static_cast<std::size_t>(sp.piece), i = p / 2;
        const double v1 = sp.v0 + sp.a * sp.duration;
        const bool rest = sp.v0 == 0.0 && sp.a == 0.0;
        if (p % 2 == 1) {
            law.corners[i].speed = std::min({law.corners[i].speed, sp.v0, v1});
            law.corners[i].duration += sp.duration;
            continue;
        }
        if (rest) { // the dwell at exact-stop corner i - 1, before this line
            law.corners[i - 1].duration += sp.duration;
            continue;
        }
        LineSummary &l = law.lines[i];
        if (!seen[p])
            l.entry_speed = sp.v0;
        seen[p] = true;
        l.exit_speed = v1;
        l.peak_speed = std::max(l.peak_speed, v1);
        const double cap = line_limit(i);
        const double ds = sp.v0 * sp.duration + 0.5 * sp.a * sp.duration * sp.duration;
        const double tol = 1e-9 * cap * cap / std::max(ds, 1e-300);
        if (sp.a > tol) {
            l.mjas_length += ds;
            l.mjas_time += sp.duration;
        } else if (sp.a < -tol) {
            l.mjds_length += ds;
            l.mjds_time += sp.duration;
        } else if (sp.v0 >= cap * (1.0 - 1e-6)) {
            l.avs_length += ds;
            l.avs_time += sp.duration;
        } else {
            l.held_length += ds;
            l.held_time += sp.duration;
        }
    }
    for (CornerSummary &c : law.corners)
        if (!std::isfinite(c.speed))
            c.speed = 0.0; // collinear: no arc
    return law;
}

} // namespace rig
