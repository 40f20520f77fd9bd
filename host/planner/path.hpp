#pragma once
// Stage 1, geometry: the objective polyline turned into the planned path, a chain of pieces
// line, arc, line, ..., line. Each corner's arc (or, by the g2 rule, its curvature-continuous
// blend: a "corner piece", Piece::is_arc) comes from the corner rule and fits in its share
// (half) of each adjacent segment, so neighbouring arcs never overlap.

#include "corner.hpp"
#include "expected.hpp"
#include "task.hpp"

#include <vector>

namespace rig {

struct Piece {
    bool is_arc = false;
    int index = 0; // line: segment index (waypoint index of its start); arc: corner index
    double length = 0;
    // Line: from a to b along unit dir.
    Vec3 a{0, 0, 0}, b{0, 0, 0}, dir{0, 0, 0};
};

struct PlannedPath {
    std::vector<Vec3> waypoints; // the objective path
    std::vector<Corner> corners; // corners[i] is at waypoints[i + 1]
    std::vector<Piece> pieces;   // line, arc, line, ..., line; 2 * corners + 1 pieces
    double length() const;
};

// Position, unit tangent and curvature vector on a piece at arc length s from its start.
// s <= 0 and s >= length give the piece's end points exactly.
Vec3 piece_point(const PlannedPath &path, const Piece &piece, double s);
Vec3 piece_tangent(const PlannedPath &path, const Piece &piece, double s);
Vec3 piece_curvature(const PlannedPath &path, const Piece &piece, double s);

// Builds the planned path of a checked task (task_check.hpp). Refuses a corner whose rule
// radius does not fit when task.corner_fit is refuse, and a planned path that leaves the
// arm's workspace, comes near a singularity or breaks a joint limit.
Expected<PlannedPath> build_path(const Task &task);

// The same with the allowance each corner's rule may use given per corner (one entry per
// corner, in metres; build_path(task) gives every corner planning_allowance(task)). The servo
// model's loop (plan_paper) narrows the corners where the predicted motion needs it.
Expected<PlannedPath> build_path(const Task &task, const std::vector<double> &corner_allowance);

// The deviation from the path of corner rule `rule`'s arc at interior angle beta, per metre
// of the allowance it is given: 1 for tube and g2, sin(beta/2) for vertex, 1/2 paper-reported,
// 2 paper-printed (every rule's radius, or blend length, is proportional to the allowance).
double rule_deviation_per_allowance(CornerRule rule, double beta);

// Distance from p to the objective segment waypoints[i] -> waypoints[i + 1].
double distance_to_segment(const PlannedPath &path, int segment, const Vec3 &p);

} // namespace rig
