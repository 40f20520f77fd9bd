#include "path.hpp"

#include "workspace_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rig {

double PlannedPath::length() const {
    double total = 0;
    for (const Piece &p : pieces)
        total += p.length;
    return total;
}

Vec3 piece_point(const PlannedPath &path, const Piece &piece, double s) {
    if (piece.is_arc)
        return arc_point(path.corners[static_cast<std::size_t>(piece.index)], s);
    if (s <= 0.0)
        return piece.a;
    if (s >= piece.length)
        return piece.b;
    return piece.a + s * piece.dir;
}

Vec3 piece_tangent(const PlannedPath &path, const Piece &piece, double s) {
    if (piece.is_arc)
        return arc_tangent(path.corners[static_cast<std::size_t>(piece.index)], s);
    return piece.dir;
}

Vec3 piece_curvature(const PlannedPath &path, const Piece &piece, double s) {
    if (piece.is_arc)
        return arc_curvature(path.corners[static_cast<std::size_t>(piece.index)], s);
    return Vec3::Zero();
}

double distance_to_segment(const PlannedPath &path, int segment, const Vec3 &p) {
    const Vec3 &a = path.waypoints[static_cast<std::size_t>(segment)];
    const Vec3 &b = path.waypoints[static_cast<std::size_t>(segment) + 1];
    const Vec3 ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return (a + t * ab - p).norm();
}

namespace {

std::string mm(double metres) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4g mm", metres * 1e3);
    return buf;
}

// Corner i sits at waypoint i + 1 and may use half of each adjacent segment.
Expected<std::vector<Corner>> make_corners(const Task &task,
                                          const std::vector<double> &corner_allowance) {
    const std::vector<Vec3> &w = task.waypoints;
    std::vector<Corner> corners;
    for (std::size_t i = 1; i + 1 < w.size(); ++i) {
        // A hair under the allowance, so that rounding in the samples' kinematics (~1e-16 m)
        // cannot put an apex sample a hair outside it.
        const double rho = corner_allowance[i - 1] * (1.0 - 1e-9);
        const double beta = interior_angle(w[i - 1], w[i], w[i + 1]);
        const bool turning = M_PI - beta >= collinear_turn;
        const bool g2 = task.corner_rule == CornerRule::g2;
        // The rule's size, the arc's radius or the G2 blend's length (both proportional to
        // the allowance), and the tangent length per metre of it.
        const double turn = M_PI - beta;
        const double rule_size = !turning ? 0.0
                                 : g2     ? rho / g2_unit_deviation(turn)
                                          : corner_radius(task.corner_rule, beta, rho);
        const double tangent_per_size = !turning ? 0.0
                                        : g2     ? g2_unit_tangent_length(turn)
                                                 : 1.0 / std::tan(beta / 2.0);
        const double share = 0.5 * std::min((w[i] - w[i - 1]).norm(), (w[i + 1] - w[i]).norm());
        double size = rule_size;
        bool shrunk = false;
        if (turning && rule_size * tangent_per_size > share) {
            if (task.corner_fit == CornerFit::refuse) {
                const std::string what = g2 ? "the G2 blend (length " + mm(rule_size) + ")"
                                            : "the arc (r = " + mm(rule_size) + ")";
                return Error{where(task, task.waypoint_names[i]),
                             "segment too short for its corners: " + what +
                                 " needs a tangent length of " +
                                 mm(rule_size * tangent_per_size) + " but may use only " +
                                 mm(share) + " (half of the shorter adjacent segment); "
                                 "lower the allowance or set corner.fit = \"shrink\""};
            }
            size = share / tangent_per_size;
            shrunk = true;
        }
        // An exact stop (allowance 0, G61) has no arc: the lines meet at the vertex at rest.
        const bool stop = corner_rho(task, i - 1) <= 0.0;
        Corner k = g2 ? make_g2_corner(w[i - 1], w[i], w[i + 1], stop ? 0.0 : size)
                      : make_corner(w[i - 1], w[i], w[i + 1], stop ? 0.0 : size);
        k.rule_radius = stop ? 0.0 : g2 && turning ? rule_size / (2.0 * turn) : rule_size;
        k.shrunk = shrunk;
        k.exact_stop = stop;
        corners.push_back(k);
    }
    return corners;
}

} // namespace

double rule_deviation_per_allowance(CornerRule rule, double beta) {
    if (rule == CornerRule::g2)
        return 1.0; // L = rho / Y(1/2): the blend's deviation is its allowance
    return deviation_from_path(corner_radius(rule, beta, 1.0), beta);
}

Expected<PlannedPath> build_path(const Task &task) {
    const std::size_t corners = task.waypoints.size() >= 2 ? task.waypoints.size() - 2 : 0;
    std::vector<double> allowance(corners);
    for (std::size_t c = 0; c < corners; ++c)
        allowance[c] = corner_planning_allowance(task, c);
    return build_path(task, allowance);
}

Expected<PlannedPath> build_path(const Task &task, const std::vector<double> &corner_allowance) {
    PlannedPath path;
    path.waypoints = task.waypoints;
    if (corner_allowance.size() + 2 != task.waypoints.size())
        return Error{"planner", "build_path: one corner allowance per corner is required"};
    auto corners = make_corners(task, corner_allowance);
    if (!corners)
        return corners.error();
    path.corners = corners.value();
    Vec3 from = task.waypoints.front();
    for (std::size_t i = 0; i <= path.corners.size(); ++i) {
        const Vec3 to = i < path.corners.size() ? path.corners[i].entry : task.waypoints.back();
        Piece line;
        line.index = static_cast<int>(i);
        line.a = from;
        line.b = to;
        line.length = (to - from).norm();
        line.dir = (task.waypoints[i + 1] - task.waypoints[i]).normalized();
        path.pieces.push_back(line);
        if (i < path.corners.size()) {
            Piece arc;
            arc.is_arc = true;
            arc.index = static_cast<int>(i);
            arc.length = path.corners[i].arc_length();
            arc.a = path.corners[i].entry;
            arc.b = path.corners[i].exit;
            path.pieces.push_back(arc);
            from = path.corners[i].exit;
        }
    }
    for (const Piece &piece : path.pieces) {
        const std::string name = piece.is_arc
                                     ? task.waypoint_names[static_cast<std::size_t>(piece.index) + 1] +
                                           " (its arc)"
                                     : task.waypoint_names[static_cast<std::size_t>(piece.index)] +
                                           " -> next waypoint (its line)";
        const auto at = [&](double s) { return piece_point(path, piece, s); };
        if (auto bad = check_workspace_along(task.arm, at, piece.length))
            return Error{where(task, task.waypoint_names[static_cast<std::size_t>(
                                         piece.is_arc ? piece.index + 1 : piece.index)]),
                         name + ": " + *bad};
    }
    return path;
}

} // namespace rig
