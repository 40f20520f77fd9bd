#include "time_law.hpp"

#include "line_profile.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace rig {

namespace {

// x = v^2 at which the fastest joint is at its velocity limit: |q'_j| v <= qd_j^max.
double joint_velocity_cap_x(const Vec3 &dq, const Vec3 &velocity_limit) {
    double cap = std::numeric_limits<double>::infinity();
    for (int j = 0; j < 3; ++j)
        if (std::isfinite(velocity_limit[j]) && dq[j] != 0.0)
            cap = std::min(cap, velocity_limit[j] / std::fabs(dq[j]));
    return cap * cap;
}

Expected<LineKnots> line_knots(const ArmGeometry &arm, const Piece &line, double spacing,
                               const Vec3 &velocity_limit) {
    LineKnots n;
    const bool capped = velocity_limit.array().isFinite().any();
    const int count = std::max(4, static_cast<int>(std::ceil(line.length / spacing)));
    n.ds = line.length / count;
    for (int k = 0; k <= count; ++k) {
        const Vec3 p = line.a + line.dir * (n.ds * k);
        const IkResult ik = inverse(arm, p);
        if (ik.status != IkStatus::ok)
            return Error{"time law", "a line knot left the workspace: " + ik.why};
        const PathDerivatives d = path_derivatives(arm, ik.q, line.dir, Vec3::Zero());
        n.dq.push_back(d.dq);
        n.ddq.push_back(d.ddq);
        if (capped)
            n.cap_x.push_back(joint_velocity_cap_x(d.dq, velocity_limit));
    }
    return n;
}

// Appends the spans of one line and classifies its intervals as MJAS, AVS, MJDS or held.
Expected<LineSummary> add_line_spans(const LineKnots &n, const std::vector<double> &x, int piece,
                                     int segment, double cap_x, TimeLaw &law) {
    LineSummary sum;
    sum.segment = segment;
    sum.entry_speed = std::sqrt(x.front());
    sum.exit_speed = std::sqrt(x.back());
    const double tol = 1e-9 * cap_x;
    for (std::size_t k = 0; k + 1 < x.size(); ++k) {
        const double v0 = std::sqrt(x[k]), v1 = std::sqrt(x[k + 1]);
        sum.length += n.ds;
        sum.peak_speed = std::max(sum.peak_speed, v1);
        if (n.ds == 0.0)
            continue;
        if (v0 + v1 <= 0.0)
            return Error{"time law", "the speed profile of a line is stuck at rest: the joint "
                                     "acceleration limits allow no motion along it"};
        Span span;
        span.piece = piece;
        span.t0 = law.duration;
        span.duration = 2.0 * n.ds / (v0 + v1); // uniform acceleration over the interval
        span.s0 = n.ds * static_cast<double>(k);
        span.v0 = v0;
        span.a = (x[k + 1] - x[k]) / (2.0 * n.ds);
        law.spans.push_back(span);
        law.duration += span.duration;
        const double dx = x[k + 1] - x[k];
        // At a joint velocity limit the speed follows the cap, which changes along the line.
        const bool at_velocity_cap = !n.cap_x.empty() && x[k] >= n.cap_x[k] * (1.0 - 1e-6) &&
                                     x[k + 1] >= n.cap_x[k + 1] * (1.0 - 1e-6);
        if (at_velocity_cap && x[k] < cap_x * (1.0 - 1e-6)) {
            sum.held_length += n.ds;
            sum.held_time += span.duration;
        } else if (dx > tol) {
            sum.mjas_length += n.ds;
            sum.mjas_time += span.duration;
        } else if (dx < -tol) {
            sum.mjds_length += n.ds;
            sum.mjds_time += span.duration;
        } else if (x[k] >= cap_x * (1.0 - 1e-6)) {
            sum.avs_length += n.ds;
            sum.avs_time += span.duration;
        } else {
            sum.held_length += n.ds;
            sum.held_time += span.duration;
        }
    }
    return sum;
}

} // namespace

Expected<TimeLaw> paper_time_law(const ArmGeometry &arm, const PlannedPath &path,
                                 const TimeLawLimits &limits) {
    TimeLaw law;
    const std::size_t corners = path.corners.size();
    const auto line_limit = [&](std::size_t i) {
        return limits.segment_speed_limit.empty() ? limits.speed_limit
                                                  : limits.segment_speed_limit.at(i);
    };

    // Corners: constant speed within v_t^max (9) and the v_a (6) of both lines beside it; at
    // rest at an exact stop.
    std::vector<double> corner_x(corners);
    for (std::size_t i = 0; i < corners; ++i) {
        CornerSummary c;
        c.arc = max_tangential_velocity(arm, path.corners[i], limits.accel_limit);
        const ArcSpeed joint_velocity =
            max_arc_speed_for_joint_velocity(arm, path.corners[i], limits.velocity_limit);
        c.joint_velocity_cap = joint_velocity.v_t_max;
        c.joint_velocity_joint = joint_velocity.binding_joint;
        const double v = std::min(
            {line_limit(i), line_limit(i + 1), c.arc.v_t_max, c.joint_velocity_cap});
        corner_x[i] = path.corners[i].exact_stop ? 0.0 : v * v;
        law.corners.push_back(c);
    }

    std::vector<LineKnots> knots;
    for (std::size_t i = 0; i <= corners; ++i) {
        auto n = line_knots(arm, path.pieces[2 * i], limits.knot_spacing, limits.velocity_limit);
        if (!n)
            return n.error();
        knots.push_back(n.value());
    }
    const auto entry_x = [&](std::size_t i) { return i == 0 ? 0.0 : corner_x[i - 1]; };
    const auto exit_x = [&](std::size_t i) { return i == corners ? 0.0 : corner_x[i]; };

    // Backward sweep (MJDS): a corner speed the next line cannot shed is lowered.
    std::vector<std::vector<double>> reach(corners + 1);
    for (std::size_t i = corners + 1; i-- > 0;) {
        const double cap_x = line_limit(i) * line_limit(i);
        reach[i] = mjds_backward(knots[i], limits.accel_limit, cap_x, exit_x(i));
        if (i > 0)
            corner_x[i - 1] = std::min(corner_x[i - 1], reach[i][0]);
    }
    // Forward sweep (MJAS): a corner speed the previous line cannot reach is lowered.
    std::vector<std::vector<double>> x(corners + 1);
    for (std::size_t i = 0; i <= corners; ++i) {
        x[i] = mjas_forward(knots[i], limits.accel_limit, reach[i], entry_x(i));
        if (i < corners && path.corners[i].exact_stop)
            x[i].back() = 0.0; // at rest at the vertex, exactly
        if (i < corners)
            corner_x[i] = x[i].back();
    }
    x[corners].back() = 0.0; // at rest at the end

    for (std::size_t i = 0; i <= corners; ++i) {
        auto line = add_line_spans(knots[i], x[i], static_cast<int>(2 * i), static_cast<int>(i),
                                   line_limit(i) * line_limit(i), law);
        if (!line)
            return line.error();
        law.lines.push_back(line.value());
        if (i == corners)
            break;
        const Piece &arc = path.pieces[2 * i + 1];
        CornerSummary &c = law.corners[i];
        c.speed = std::sqrt(corner_x[i]);
        if (path.corners[i].exact_stop && limits.stop_dwell > 0) {
            Span rest; // at the vertex, the start of the next line
            rest.piece = static_cast<int>(2 * i + 2);
            rest.t0 = law.duration;
            rest.duration = limits.stop_dwell;
            law.spans.push_back(rest);
            law.duration += rest.duration;
            c.duration = rest.duration;
        }
        if (arc.length <= 0.0)
            continue; // collinear or an exact stop: no arc
        if (c.speed <= 0.0)
            return Error{"time law", "corner " + std::to_string(i) + " would be crossed at rest"};
        Span span;
        span.piece = static_cast<int>(2 * i + 1);
        span.t0 = law.duration;
        span.duration = arc.length / c.speed;
        span.v0 = c.speed;
        law.spans.push_back(span);
        law.duration += span.duration;
        c.duration = span.duration;
    }
    return law;
}

} // namespace rig
