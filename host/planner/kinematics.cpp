#include "kinematics.hpp"

#include <cmath>
#include <cstdio>

namespace rig {

namespace {

std::string format(const char *fmt, double a, double b) {
    char buf[160];
    std::snprintf(buf, sizeof buf, fmt, a, b);
    return buf;
}

} // namespace

Vec3 forward(const ArmGeometry &arm, const Vec3 &q) {
    const double reach = arm.L1 + arm.L2 * std::sin(q[1]) + arm.L3 * std::sin(q[1] + q[2]);
    return {reach * std::cos(q[0]), reach * std::sin(q[0]),
            arm.L2 * std::cos(q[1]) + arm.L3 * std::cos(q[1] + q[2])};
}

double elbow_sine(const Vec3 &q) { return std::sin(q[2]); }

double wrist_radius(const ArmGeometry &arm, const Vec3 &q) {
    return arm.L1 + arm.L2 * std::sin(q[1]) + arm.L3 * std::sin(q[1] + q[2]);
}

IkResult inverse(const ArmGeometry &arm, const Vec3 &p) {
    IkResult result;
    const double horizontal = std::hypot(p[0], p[1]);
    // theta1 is undefined on the base axis and ill-conditioned near it.
    if (horizontal < arm.min_wrist_radius) {
        result.status = IkStatus::near_singular;
        result.why = format("wrist radius %.6g m is below min_wrist_radius %.6g m", horizontal,
                            arm.min_wrist_radius);
        return result;
    }
    const double c = horizontal - arm.L1; // erratum: (2)'s L0 is (1)'s L1
    const double z = p[2];
    const double d2 = c * c + z * z;
    const double cos3 = (d2 - arm.L2 * arm.L2 - arm.L3 * arm.L3) / (2.0 * arm.L2 * arm.L3);
    if (!(cos3 >= -1.0 && cos3 <= 1.0)) {
        result.status = IkStatus::unreachable;
        result.why = format("shoulder-to-wrist distance %.6g m is outside the arm's reach "
                            "(cos theta3 = %.6g)",
                            std::sqrt(d2), cos3);
        return result;
    }
    const double sin3 = std::sqrt(1.0 - cos3 * cos3);
    if (sin3 < arm.min_elbow_sine) {
        result.status = IkStatus::near_singular;
        result.why = format("|sin theta3| = %.6g is below min_elbow_sine %.6g (elbow stretched "
                            "or folded)",
                            sin3, arm.min_elbow_sine);
        return result;
    }
    const double q3 = arm.elbow == Elbow::up ? std::atan2(sin3, cos3) : std::atan2(-sin3, cos3);
    // theta2 from the vertical: the angle to the wrist minus the elbow's offset from it.
    const double q2 = std::atan2(c, z) - std::atan2(arm.L3 * std::sin(q3), arm.L2 + arm.L3 * cos3);
    result.q = {std::atan2(p[1], p[0]), q2, q3};
    return result;
}

Mat3 jacobian(const ArmGeometry &arm, const Vec3 &q) {
    const double s1 = std::sin(q[0]), c1 = std::cos(q[0]);
    const double reach = wrist_radius(arm, q);                                    // L1+L2S2+L3S23
    const double z = arm.L2 * std::cos(q[1]) + arm.L3 * std::cos(q[1] + q[2]);    // L2C2+L3C23
    const double w = arm.L3 * std::cos(q[1] + q[2]);                              // L3C23
    const double h = arm.L2 * std::sin(q[1]) + arm.L3 * std::sin(q[1] + q[2]);    // L2S2+L3S23
    const double g = arm.L3 * std::sin(q[1] + q[2]);                              // L3S23
    Mat3 J;
    J << -s1 * reach, c1 * z, c1 * w, //
        c1 * reach, s1 * z, s1 * w,   //
        0.0, -h, -g;
    return J;
}

Mat3 jacobian_rate(const ArmGeometry &arm, const Vec3 &q, const Vec3 &qd) {
    const double s1 = std::sin(q[0]), c1 = std::cos(q[0]);
    const double reach = wrist_radius(arm, q);
    const double z = arm.L2 * std::cos(q[1]) + arm.L3 * std::cos(q[1] + q[2]);
    const double w = arm.L3 * std::cos(q[1] + q[2]);
    const double h = arm.L2 * std::sin(q[1]) + arm.L3 * std::sin(q[1] + q[2]);
    const double g = arm.L3 * std::sin(q[1] + q[2]);
    const double q23d = qd[1] + qd[2];
    // Time derivatives of the terms of (3).
    const double reach_d = z * qd[1] + w * qd[2];
    const double z_d = -h * qd[1] - g * qd[2];
    const double w_d = -g * q23d;
    const double h_d = reach_d;
    const double g_d = w * q23d;
    Mat3 Jd;
    Jd << -c1 * qd[0] * reach - s1 * reach_d, -s1 * qd[0] * z + c1 * z_d, -s1 * qd[0] * w + c1 * w_d,
        -s1 * qd[0] * reach + c1 * reach_d, c1 * qd[0] * z + s1 * z_d, c1 * qd[0] * w + s1 * w_d,
        0.0, -h_d, -g_d;
    return Jd;
}

PathDerivatives path_derivatives(const ArmGeometry &arm, const Vec3 &q, const Vec3 &tangent,
                                 const Vec3 &curvature) {
    const Eigen::PartialPivLU<Mat3> lu(jacobian(arm, q));
    PathDerivatives d;
    d.dq = lu.solve(tangent);
    d.ddq = lu.solve(curvature - jacobian_rate(arm, q, d.dq) * d.dq);
    return d;
}

Vec3 unwrap_near(const Vec3 &q, const Vec3 &reference) {
    Vec3 out = q;
    for (int j = 0; j < 3; ++j)
        out[j] += 2.0 * M_PI * std::round((reference[j] - q[j]) / (2.0 * M_PI));
    return out;
}

} // namespace rig
