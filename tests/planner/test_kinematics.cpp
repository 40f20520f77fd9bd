// Kinematics (1)-(3): inverse is the inverse of forward, the Jacobian and its rate agree with
// finite differences, path derivatives agree with differentiating the inverse along a curve.

#include "kinematics.hpp"

#include <cmath>
#include "test_support.hpp" // last: see there

using rig::Vec3;

namespace {

rig::ArmGeometry arm_with(rig::Elbow elbow) {
    rig::ArmGeometry arm;
    arm.elbow = elbow;
    return arm;
}

void inverse_then_forward_returns_the_point(void **) {
    double worst = 0;
    for (rig::Elbow elbow : {rig::Elbow::up, rig::Elbow::down}) {
        const rig::ArmGeometry arm = arm_with(elbow);
        for (double r = 0.15; r <= 0.60; r += 0.05)
            for (double a = -2.5; a <= 2.5; a += 0.5)
                for (double z = -0.3; z <= 0.4; z += 0.05) {
                    const Vec3 p{r * std::cos(a), r * std::sin(a), z};
                    const rig::IkResult ik = rig::inverse(arm, p);
                    if (ik.status != rig::IkStatus::ok)
                        continue;
                    assert_true((elbow == rig::Elbow::up) == (ik.q[2] > 0));
                    worst = std::max(worst, (rig::forward(arm, ik.q) - p).norm());
                }
    }
    std::printf("round trip: worst |forward(inverse(p)) - p| = %.3g m (bound 1e-12)\n", worst);
    assert_true(worst < 1e-12);
}

void forward_then_inverse_returns_the_angles(void **) {
    const rig::ArmGeometry arm = arm_with(rig::Elbow::up);
    double worst = 0;
    for (double q1 = -2.0; q1 <= 2.0; q1 += 0.4)
        for (double q2 = -0.6; q2 <= 1.2; q2 += 0.3)
            for (double q3 = 0.3; q3 <= 2.6; q3 += 0.3) {
                const Vec3 q{q1, q2, q3};
                // Behind the base axis inverse() gives the other (theta1 + pi) solution.
                if (rig::wrist_radius(arm, q) < arm.min_wrist_radius)
                    continue;
                const rig::IkResult ik = rig::inverse(arm, rig::forward(arm, q));
                if (ik.status != rig::IkStatus::ok)
                    continue;
                worst = std::max(worst, (ik.q - q).norm());
            }
    std::printf("round trip: worst |inverse(forward(q)) - q| = %.3g rad (bound 1e-9)\n", worst);
    assert_true(worst < 1e-9);
}

void jacobian_matches_finite_differences(void **) {
    const rig::ArmGeometry arm = arm_with(rig::Elbow::up);
    double worst = 0;
    const double h = 1e-6;
    for (const Vec3 &q : {Vec3{0.3, 0.2, 1.9}, Vec3{-1.2, -0.4, 0.8}, Vec3{2.0, 0.9, 2.4}}) {
        const rig::Mat3 J = rig::jacobian(arm, q);
        for (int i = 0; i < 3; ++i) {
            Vec3 dq = Vec3::Zero();
            dq[i] = h;
            const Vec3 fd = (rig::forward(arm, q + dq) - rig::forward(arm, q - dq)) / (2 * h);
            worst = std::max(worst, (fd - J.col(i)).norm());
        }
    }
    std::printf("jacobian vs central differences: worst %.3g (bound 1e-8)\n", worst);
    assert_true(worst < 1e-8);
}

void jacobian_rate_matches_finite_differences(void **) {
    const rig::ArmGeometry arm = arm_with(rig::Elbow::up);
    const Vec3 q{0.4, 0.1, 1.7}, qd{0.7, -1.3, 2.1};
    const double h = 1e-6;
    const rig::Mat3 fd = (rig::jacobian(arm, q + h * qd) - rig::jacobian(arm, q - h * qd)) / (2 * h);
    const double err = (fd - rig::jacobian_rate(arm, q, qd)).norm();
    std::printf("jacobian rate vs central differences: %.3g (bound 1e-7)\n", err);
    assert_true(err < 1e-7);
}

// Along a circle p(s), q(s) = inverse(p(s)); path_derivatives must give q' and q''.
void path_derivatives_match_the_inverse_along_a_curve(void **) {
    const rig::ArmGeometry arm = arm_with(rig::Elbow::up);
    const Vec3 c{0.3, 0.05, 0.2}, e1 = Vec3{1, 1, 0}.normalized(), e2 = Vec3{0, 0.3, 1}.normalized();
    const Vec3 e2o = (e2 - e2.dot(e1) * e1).normalized();
    const double r = 0.05;
    const auto point = [&](double s) {
        return Vec3(c + r * (std::cos(s / r) * e1 + std::sin(s / r) * e2o));
    };
    const double s = 0.013, h = 1e-5;
    const Vec3 tangent = -std::sin(s / r) * e1 + std::cos(s / r) * e2o;
    const Vec3 curvature = -(std::cos(s / r) * e1 + std::sin(s / r) * e2o) / r;
    const Vec3 q0 = rig::inverse(arm, point(s)).q;
    const Vec3 qp = rig::inverse(arm, point(s + h)).q, qm = rig::inverse(arm, point(s - h)).q;
    const rig::PathDerivatives d = rig::path_derivatives(arm, q0, tangent, curvature);
    const double e1err = (d.dq - (qp - qm) / (2 * h)).norm();
    const double e2err = (d.ddq - (qp - 2 * q0 + qm) / (h * h)).norm();
    std::printf("q' error %.3g (bound 1e-7), q'' error %.3g (bound 1e-3 of |q''| = %.3g)\n", e1err,
                e2err, d.ddq.norm());
    assert_true(e1err < 1e-7);
    assert_true(e2err < 1e-3 * d.ddq.norm());
}

// det J = L2 L3 sin(theta3) * wrist radius: the two measures the planner checks are exactly
// where (3) is singular.
void jacobian_determinant_is_the_product_of_the_singularity_measures(void **) {
    const rig::ArmGeometry arm = arm_with(rig::Elbow::up);
    double worst = 0;
    for (const Vec3 &q : {Vec3{0.3, 0.2, 1.9}, Vec3{-1.0, 0.7, 0.4}, Vec3{2.5, -0.3, -1.2}})
        worst = std::max(worst, std::fabs(rig::jacobian(arm, q).determinant() -
                                          arm.L2 * arm.L3 * rig::elbow_sine(q) * rig::wrist_radius(arm, q)));
    std::printf("det J - L2 L3 sin(theta3) R: worst %.3g\n", worst);
    assert_true(worst < 1e-15);
}

void reports_unreachable_and_singular_points(void **) {
    const rig::ArmGeometry arm = arm_with(rig::Elbow::up);
    assert_int_equal(static_cast<int>(rig::inverse(arm, {0.9, 0, 0}).status),
                     static_cast<int>(rig::IkStatus::unreachable));
    // Elbow stretched: shoulder-to-wrist distance just under L2 + L3.
    assert_int_equal(static_cast<int>(rig::inverse(arm, {0.1 + 0.5995, 0, 0}).status),
                     static_cast<int>(rig::IkStatus::near_singular));
    // Wrist on the base axis.
    assert_int_equal(static_cast<int>(rig::inverse(arm, {0.01, 0.0, 0.3}).status),
                     static_cast<int>(rig::IkStatus::near_singular));
}

} // namespace

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(inverse_then_forward_returns_the_point),
        cmocka_unit_test(forward_then_inverse_returns_the_angles),
        cmocka_unit_test(jacobian_matches_finite_differences),
        cmocka_unit_test(jacobian_rate_matches_finite_differences),
        cmocka_unit_test(path_derivatives_match_the_inverse_along_a_curve),
        cmocka_unit_test(jacobian_determinant_is_the_product_of_the_singularity_measures),
        cmocka_unit_test(reports_unreachable_and_singular_points),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
