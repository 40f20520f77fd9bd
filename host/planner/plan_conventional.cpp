#include "plan.hpp"
#include "stop_reserve.hpp"

namespace rig {

namespace {

// The objective polyline itself as a planned path: zero-radius "arcs" at the corners.
PlannedPath raw_polyline(const Task &task) {
    PlannedPath path;
    path.waypoints = task.waypoints;
    const auto &w = task.waypoints;
    for (std::size_t i = 0; i + 1 < w.size(); ++i) {
        Piece line;
        line.index = static_cast<int>(i);
        line.a = w[i];
        line.b = w[i + 1];
        line.length = (w[i + 1] - w[i]).norm();
        line.dir = (w[i + 1] - w[i]) / line.length;
        path.pieces.push_back(line);
        if (i + 2 < w.size()) {
            path.corners.push_back(make_corner(w[i], w[i + 1], w[i + 2], 0.0));
            Piece arc;
            arc.is_arc = true;
            arc.index = static_cast<int>(i);
            arc.a = arc.b = w[i + 1];
            path.pieces.push_back(arc);
        }
    }
    return path;
}

// v_a everywhere, from the first sample to the last: no acceleration phase at all.
TimeLaw uniform_time_law(const PlannedPath &path, double v_a) {
    TimeLaw law;
    for (std::size_t i = 0; i < path.pieces.size(); ++i) {
        const Piece &piece = path.pieces[i];
        if (piece.is_arc) {
            CornerSummary c;
            c.speed = v_a;
            law.corners.push_back(c);
            continue;
        }
        Span span;
        span.piece = static_cast<int>(i);
        span.t0 = law.duration;
        span.duration = piece.length / v_a;
        span.v0 = v_a;
        law.spans.push_back(span);
        law.duration += span.duration;
        LineSummary line;
        line.segment = piece.index;
        line.length = line.avs_length = piece.length;
        line.avs_time = span.duration;
        line.entry_speed = line.exit_speed = line.peak_speed = v_a;
        law.lines.push_back(line);
    }
    return law;
}

} // namespace

Expected<Plan> plan_conventional(const Task &task, std::uint64_t max_samples) {
    Plan plan;
    plan.planner = "rig-plan/conventional";
    plan.task = task;
    plan.path = raw_polyline(task);
    plan.law = uniform_time_law(plan.path, task.assigned_velocity);
    if (auto fits = check_sample_count(plan.law.duration, task.sample_period, max_samples); !fits)
        return fits.error();
    if (auto measured = measure_samples(plan, PredictServo::no); !measured)
        return measured.error();
    plan.attempts = 1;
    plan.claimed_limits = task.accel_limit.cwiseMax(plan.measures.peak_accel);
    if (auto reserved = attach_stop_reserve(plan); !reserved)
        return reserved.error();
    return plan;
}

} // namespace rig
