#pragma once
// Whether a stretch of Cartesian path stays where the arm can follow it: reachable, away from
// singularities, inside the joint position limits. Checked at the end points and at least
// every millimetre between them.

#include "kinematics.hpp"

#include <functional>
#include <optional>
#include <string>

namespace rig {

// Spacing of the checks along a path, m.
constexpr double workspace_check_step = 1e-3;

// nullopt if every checked point is fine, else what is wrong and where.
std::optional<std::string> check_workspace_point(const ArmGeometry &arm, const Vec3 &p);
std::optional<std::string> check_workspace_along(const ArmGeometry &arm,
                                                 const std::function<Vec3(double)> &point_at,
                                                 double length);

} // namespace rig
