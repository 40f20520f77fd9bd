#include "workspace_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rig {

namespace {

std::string show_point(const Vec3 &p) {
    char buf[120];
    std::snprintf(buf, sizeof buf, "(%.6g, %.6g, %.6g) m", p[0], p[1], p[2]);
    return buf;
}

std::optional<std::string> check_limits(const ArmGeometry &arm, const Vec3 &q, const Vec3 &p) {
    for (int j = 0; j < 3; ++j) {
        if (q[j] < arm.joint_min[j] || q[j] > arm.joint_max[j]) {
            char buf[200];
            std::snprintf(buf, sizeof buf,
                          "joint %d would be at %.6g rad, outside its limits [%.6g, %.6g], at ",
                          j + 1, q[j], arm.joint_min[j], arm.joint_max[j]);
            return buf + show_point(p);
        }
    }
    return std::nullopt;
}

std::optional<std::string> ik_problem(const IkResult &ik, const Vec3 &p) {
    if (ik.status == IkStatus::unreachable)
        return "unreachable point " + show_point(p) + ": " + ik.why;
    if (ik.status == IkStatus::near_singular)
        return "point near a singularity " + show_point(p) + ": " + ik.why;
    return std::nullopt;
}

} // namespace

std::optional<std::string> check_workspace_point(const ArmGeometry &arm, const Vec3 &p) {
    const IkResult ik = inverse(arm, p);
    if (auto bad = ik_problem(ik, p))
        return bad;
    return check_limits(arm, ik.q, p);
}

std::optional<std::string> check_workspace_along(const ArmGeometry &arm,
                                                 const std::function<Vec3(double)> &point_at,
                                                 double length) {
    const int steps = std::max(8, static_cast<int>(std::ceil(length / workspace_check_step)));
    Vec3 previous{0, 0, 0};
    for (int k = 0; k <= steps; ++k) {
        const Vec3 p = point_at(length * k / steps);
        const IkResult ik = inverse(arm, p);
        if (auto bad = ik_problem(ik, p))
            return bad;
        // Follow the joints continuously, as the sampler does, before checking limits.
        const Vec3 q = k == 0 ? ik.q : unwrap_near(ik.q, previous);
        if (auto bad = check_limits(arm, q, p))
            return bad;
        previous = q;
    }
    return std::nullopt;
}

} // namespace rig
