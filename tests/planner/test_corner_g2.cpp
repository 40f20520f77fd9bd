// The G2 corner rule (corner_g2.hpp): over random corners, near-collinear and near-reversal
// ones included, the blend's sampled deviation from the objective lines equals its proven
// value L Y(1/2) and stays within the allowance; position, tangent and curvature are
// continuous at both junctions (curvature 0 there, as on the lines) and the curvature the
// blend reports is the second derivative of its points; degenerate corners are handled.

#include "corner.hpp"
#include "path.hpp"

#include <cmath>
#include <random>
#include "test_support.hpp" // last: see there

using rig::Vec3;

namespace {

double distance_to_segment(const Vec3 &p, const Vec3 &a, const Vec3 &b) {
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    return (a + t * (b - a) - p).norm();
}

// A corner at B with interior angle beta between random directions, segments of `length`.
struct RandomCorner {
    Vec3 a, b, c;
};

RandomCorner corner_with_angle(std::mt19937_64 &rng, double beta, double length) {
    std::uniform_real_distribution<double> u(-1, 1);
    const Vec3 in = Vec3{u(rng), u(rng), u(rng)}.normalized();
    const Vec3 side = in.cross(Vec3{u(rng), u(rng), u(rng)}).normalized();
    // out makes the turn pi - beta with in.
    const double turn = M_PI - beta;
    const Vec3 out = std::cos(turn) * in + std::sin(turn) * side;
    const Vec3 b{0.35, 0.0, 0.2};
    return {b - length * in, b, b + length * out};
}

void blend_deviation_is_the_allowance_over_random_corners(void **) {
    std::mt19937_64 rng(20261215);
    std::uniform_real_distribution<double> uniform(0, 1);
    double worst_over = 0, worst_formula = 0, worst_curvature = 0;
    int count = 0;
    for (int i = 0; i < 400; ++i) {
        // Interior angles from the reversal limit (1 deg) to nearly straight (turn 1e-6 rad),
        // log-spaced at both ends so the extremes are exercised.
        double beta;
        const double pick = uniform(rng);
        if (pick < 0.25)
            beta = rig::reversal_angle * std::exp(uniform(rng) * std::log(10.0)); // 1 - 10 deg
        else if (pick < 0.5)
            beta = M_PI - 1e-6 * std::exp(uniform(rng) * std::log(1e5)); // turn 1e-6 - 0.1
        else
            beta = rig::reversal_angle + uniform(rng) * (M_PI - rig::reversal_angle);
        const double rho = 1e-4 + uniform(rng) * 1e-2;
        // Segments long enough for the blend's tangent length; the corner's own angle (from
        // its points, which carry rounding of 1e-16 / turn) sizes the blend.
        const double guess = rho / rig::g2_unit_deviation(M_PI - beta);
        const RandomCorner rc =
            corner_with_angle(rng, beta, 2.0 * guess * rig::g2_unit_tangent_length(M_PI - beta) + 0.01);
        const double turn = M_PI - rig::interior_angle(rc.a, rc.b, rc.c);
        const double length = rho / rig::g2_unit_deviation(turn);
        const double tangent = length * rig::g2_unit_tangent_length(turn);
        const rig::Corner k = rig::make_g2_corner(rc.a, rc.b, rc.c, length);
        assert_true(k.g2 != nullptr);
        assert_true(std::fabs(k.tangent_length - tangent) <= 1e-12 * tangent);
        double sampled = 0;
        const int n = 4000;
        for (int s = 0; s <= n; ++s) {
            const Vec3 p = rig::arc_point(k, length * s / n);
            sampled = std::max(sampled, std::min(distance_to_segment(p, rc.a, rc.b),
                                                 distance_to_segment(p, rc.b, rc.c)));
        }
        const double proven = rig::corner_deviation_from_path(k);
        worst_over = std::max(worst_over, sampled / rho - 1.0);
        worst_formula = std::max(worst_formula, std::fabs(proven - rho) / rho);
        // The samples never exceed the proven value, and the apex (sample n / 2) reaches it.
        assert_true(sampled <= proven * (1 + 1e-9));
        assert_true(sampled >= proven * (1 - 1e-9));
        // Curvature: 0 at both ends; its magnitude at the apex 2 turn / L.
        const double apex_kappa = rig::arc_curvature(k, length / 2).norm();
        worst_curvature = std::max(worst_curvature, std::fabs(apex_kappa * length / (2 * turn) - 1));
        assert_true(rig::arc_curvature(k, 0).norm() == 0.0);
        assert_true(rig::arc_curvature(k, length).norm() < 1e-12 * apex_kappa);
        ++count;
    }
    std::printf("%d random corners: sampled deviation / rho - 1 at most %.3g, proven value off "
                "rho by %.3g (relative), apex curvature off 2 turn / L by %.3g\n",
                count, worst_over, worst_formula, worst_curvature);
    assert_true(worst_over <= 1e-9);
    assert_true(worst_formula <= 1e-12);
    assert_true(worst_curvature <= 1e-12);
}

// Position, tangent and curvature continuous at the junctions (the lines have curvature 0),
// and the curvature the blend reports is d2p/ds2 of its own points.
void blend_is_curvature_continuous(void **) {
    const Vec3 A{0.35, 0.00, 0.10}, B{0.41, 0.10, 0.15}, C{0.28, -0.10, 0.30};
    const double turn = M_PI - rig::interior_angle(A, B, C);
    const double rho = 0.004, L = rho / rig::g2_unit_deviation(turn);
    const rig::Corner k = rig::make_g2_corner(A, B, C, L);
    const Vec3 in = (B - A).normalized(), out = (C - B).normalized();
    assert_true((rig::arc_point(k, 0) - k.entry).norm() == 0.0);
    assert_true(((k.entry - B).normalized() + in).norm() < 1e-13);
    assert_true(((k.exit - B).normalized() - out).norm() < 1e-13);
    // The blend's own end (integrated) lands on the exit point computed from the tangent length.
    const double eps = 1e-9;
    assert_true((rig::arc_point(k, L - eps) - k.exit).norm() < 2 * eps);
    assert_true((rig::arc_tangent(k, 0) - in).norm() < 1e-15);
    assert_true((rig::arc_tangent(k, L) - out).norm() < 1e-12);
    double worst_second_difference = 0, worst_jump = 0;
    const double h = 1e-5;
    for (int i = 1; i < 100; ++i) {
        const double s = L * i / 100.0;
        const Vec3 dd =
            (rig::arc_point(k, s + h) - 2 * rig::arc_point(k, s) + rig::arc_point(k, s - h)) / (h * h);
        worst_second_difference = std::max(worst_second_difference,
                                           (dd - rig::arc_curvature(k, s)).norm() * L / (2 * turn));
    }
    // Near the junctions the curvature goes to 0 like s^2: no jump.
    for (const double s : {1e-6 * L, L - 1e-6 * L})
        worst_jump = std::max(worst_jump, rig::arc_curvature(k, s).norm() * L / (2 * turn));
    std::printf("paper corner 1, rho 4 mm: L = %.4f mm, tangent length %.4f mm, smallest r %.4f mm "
                "(tube arc: r %.4f mm, tangent %.4f mm); d2p/ds2 vs curvature %.3g of the peak; "
                "curvature 1e-6 L from the ends %.3g of the peak\n",
                L * 1e3, k.tangent_length * 1e3, k.radius * 1e3,
                rig::corner_radius(rig::CornerRule::tube, M_PI - turn, rho) * 1e3,
                rig::corner_radius(rig::CornerRule::tube, M_PI - turn, rho) / std::tan((M_PI - turn) / 2) * 1e3,
                worst_second_difference, worst_jump);
    assert_true(worst_second_difference < 4e-6);
    assert_true(worst_jump < 1e-10);
    // In the plane of ABC.
    const Vec3 normal = (B - A).cross(C - B).normalized();
    assert_true(std::fabs((rig::arc_point(k, L / 3) - B).dot(normal)) < 1e-15);
}

void g2_rule_plans_the_paper_task_within_the_allowance(void **) {
    const rig::Task task = rig_test::task_from(rig_test::paper_task_toml("g2"));
    auto plan = rig::plan_paper(task);
    if (!plan)
        std::fprintf(stderr, "%s\n", plan.error().text().c_str());
    assert_true(plan.ok());
    // Each blend uses what its rule is given: rho less the chord bound (docs/planner.md).
    for (std::size_t c = 0; c < plan->path.corners.size(); ++c) {
        const rig::Corner &k = plan->path.corners[c];
        assert_true(k.g2 != nullptr);
        assert_true(std::fabs(rig::corner_deviation_from_path(k) /
                                  rig::corner_planning_allowance(task, c) - 1) < 1e-8);
    }
    std::printf("paper task, g2 corners, paper law: duration %.4f s, deviation / rho %.6f, "
                "accel ratio %.5f\n",
                plan->law.duration, plan->measures.deviation_ratio,
                plan->measures.worst_accel_ratio());
    assert_true(plan->measures.deviation_ratio <= 1.0 && plan->measures.deviation_ratio > 0.99);
    assert_true(plan->measures.meets_limits());
}

void degenerate_g2_corners_are_handled(void **) {
    // Collinear: no blend, the lines continue.
    const Vec3 A{0.35, 0.00, 0.10}, B{0.41, 0.10, 0.15};
    const rig::Corner straight = rig::make_g2_corner(A, (A + B) / 2, B, 0.01);
    assert_true(straight.collinear && straight.g2 == nullptr && straight.arc_length() == 0.0);
    // Too big for its segment: refused naming the corner and the blend, or shrunk to fit.
    std::string toml = rig_test::paper_task_toml("g2");
    toml = rig_test::edit(toml, "corners = [[0.41, 0.10, 0.15], [0.28, -0.10, 0.30]]",
                          "corners = [[0.41, 0.10, 0.15], [0.405, 0.11, 0.16]]");
    auto refused = rig::build_path(rig_test::task_from(
        rig_test::edit(toml, "rule = \"g2\"", "rule = \"g2\"\nfit = \"refuse\"")));
    assert_false(refused.ok());
    std::printf("refused: %s\n", refused.error().text().c_str());
    assert_non_null(std::strstr(refused.error().text().c_str(), "test.toml:"));
    assert_non_null(std::strstr(refused.error().text().c_str(), "G2 blend"));
    const rig::Task shrink = rig_test::task_from(rig_test::edit(toml, "rule = \"g2\"",
                                                                "rule = \"g2\"\nfit = \"shrink\""));
    auto path = rig::build_path(shrink);
    assert_true(path.ok());
    const double half = 0.5 * (shrink.waypoints[2] - shrink.waypoints[1]).norm();
    for (const rig::Corner &k : path->corners) {
        assert_true(k.shrunk && k.g2 != nullptr);
        assert_true(k.tangent_length <= half * (1 + 1e-12));
        assert_true(rig::corner_deviation_from_path(k) < shrink.allowance);
    }
    // An unknown rule is refused, naming the allowed ones.
    auto bad = rig::parse_task(rig_test::paper_task_toml("g3"), "test.toml");
    assert_false(bad.ok());
    assert_non_null(std::strstr(bad.error().text().c_str(), "corner.rule"));
    assert_non_null(std::strstr(bad.error().text().c_str(), "\"g2\""));
}

} // namespace

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(blend_deviation_is_the_allowance_over_random_corners),
        cmocka_unit_test(blend_is_curvature_continuous),
        cmocka_unit_test(g2_rule_plans_the_paper_task_within_the_allowance),
        cmocka_unit_test(degenerate_g2_corners_are_handled),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
