#pragma once
// Kinematics of the paper's 3-joint arm, eqs. (1)-(3), with the errata of seed-notes.md:
// (2) uses the same horizontal offset L1 as (1) (the printed L0 is a slip), and the elbow
// configuration is an explicit choice.

#include <Eigen/Dense>
#include <array>
#include <string>

namespace rig {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

enum class Elbow { up, down }; // up: theta3 > 0, the configuration printed in (2)

struct ArmGeometry {
    double L1 = 0.10; // horizontal offset of the shoulder from the base axis, m
    double L2 = 0.30; // upper arm, m
    double L3 = 0.30; // forearm, m
    Elbow elbow = Elbow::up;
    Vec3 joint_min{-2.8, -0.5, 0.2}; // joint position limits, rad (examples/paper_task.toml)
    Vec3 joint_max{2.8, 1.5, 2.8};
    // How close to a singularity a point may be: |sin theta3| (elbow stretched or folded) and
    // the wrist's horizontal distance from the base axis (theta1 undefined there), m.
    double min_elbow_sine = 0.1;
    double min_wrist_radius = 0.05;
};

enum class IkStatus { ok, unreachable, near_singular };

struct IkResult {
    IkStatus status = IkStatus::ok;
    Vec3 q = Vec3::Zero();
    std::string why; // for unreachable / near_singular: which measure and its value
};

// (1): end-effector position of joint angles q.
Vec3 forward(const ArmGeometry &arm, const Vec3 &q);
// (2) with the chosen elbow configuration; theta1 in (-pi, pi].
IkResult inverse(const ArmGeometry &arm, const Vec3 &p);
// (3): pdot = J(q) qdot.
Mat3 jacobian(const ArmGeometry &arm, const Vec3 &q);
// dJ/dt for joint velocity qd; what (9) needs: qdd = J^-1 (pdd - Jdot qd).
Mat3 jacobian_rate(const ArmGeometry &arm, const Vec3 &q, const Vec3 &qd);

// Joint-space derivatives along a Cartesian path p(s) of arc length s: dq/ds and d2q/ds2 for
// tangent p' and curvature vector p''. Then qdd = q' sdd + q'' sd^2, so on an arc at constant
// speed qdd = q'' v^2: q'' is the phi of (9).
struct PathDerivatives {
    Vec3 dq;  // q'
    Vec3 ddq; // q''
};
PathDerivatives path_derivatives(const ArmGeometry &arm, const Vec3 &q, const Vec3 &tangent,
                                 const Vec3 &curvature);

// The two singularity measures of a configuration (see ArmGeometry).
// det J = L2 L3 sin(theta3) * wrist_radius: (3) is singular exactly where one of them is 0.
double elbow_sine(const Vec3 &q);
double wrist_radius(const ArmGeometry &arm, const Vec3 &q);

// Shifts each angle of q by whole turns to lie closest to reference (theta1 wraps at +-pi).
Vec3 unwrap_near(const Vec3 &q, const Vec3 &reference);

} // namespace rig
