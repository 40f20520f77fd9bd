// Corner geometry (8): each rule's radius on the paper task, the arc's largest deviation from
// the objective path, tangent continuity, and fitting into half of each segment.

#include "corner.hpp"
#include "path.hpp"

#include <cmath>
#include "test_support.hpp" // last: see there

using rig::Vec3;

namespace {

const Vec3 A{0.35, 0.00, 0.10}, B{0.41, 0.10, 0.15}, C{0.28, -0.10, 0.30}, D{0.35, 0.00, 0.35};

double distance_to_line(const Vec3 &p, const Vec3 &a, const Vec3 &b) {
    const Vec3 u = (b - a).normalized();
    return ((p - a) - (p - a).dot(u) * u).norm();
}

// Largest over the arc of the distance to the nearer of the lines AB, BC.
double sampled_deviation(const rig::Corner &k, const Vec3 &a, const Vec3 &c) {
    double worst = 0;
    for (int i = 0; i <= 20000; ++i) {
        const Vec3 p = rig::arc_point(k, k.arc_length() * i / 20000.0);
        worst = std::max(worst, std::min(distance_to_line(p, a, k.vertex),
                                         distance_to_line(p, k.vertex, c)));
    }
    return worst;
}

void paper_task_angles_are_as_reported(void **) {
    const double b1 = rig::interior_angle(A, B, C) * 180 / M_PI;
    const double b2 = rig::interior_angle(B, C, D) * 180 / M_PI;
    std::printf("beta = %.2f deg, %.2f deg (paper: 55.41, 54.47)\n", b1, b2);
    assert_true(std::fabs(b1 - 55.41) < 0.005 && std::fabs(b2 - 54.47) < 0.005);
}

void reported_radii_option_gives_the_papers_radii(void **) {
    const double rho = 0.004;
    const double r1 = rig::corner_radius(rig::CornerRule::paper_reported, rig::interior_angle(A, B, C), rho);
    const double r2 = rig::corner_radius(rig::CornerRule::paper_reported, rig::interior_angle(B, C, D), rho);
    std::printf("paper-reported: r = %.4f mm, %.4f mm (paper: 3.74, 3.69)\n", r1 * 1e3, r2 * 1e3);
    assert_true(std::fabs(r1 * 1e3 - 3.74) < 0.005 && std::fabs(r2 * 1e3 - 3.69) < 0.005);
}

void each_rule_gives_its_documented_radius(void **) {
    const double rho = 0.004, b1 = rig::interior_angle(A, B, C), b2 = rig::interior_angle(B, C, D);
    const struct {
        rig::CornerRule rule;
        double r1, r2; // mm, seed-notes.md
    } cases[] = {{rig::CornerRule::tube, 7.47, 7.38},
                 {rig::CornerRule::vertex, 3.47, 3.38},
                 {rig::CornerRule::paper_printed, 14.95, 14.75}};
    for (const auto &c : cases) {
        const double r1 = rig::corner_radius(c.rule, b1, rho) * 1e3;
        const double r2 = rig::corner_radius(c.rule, b2, rho) * 1e3;
        std::printf("%s: r = %.3f, %.3f mm (expected %.2f, %.2f)\n", rig::corner_rule_name(c.rule),
                    r1, r2, c.r1, c.r2);
        assert_true(std::fabs(r1 - c.r1) < 0.006 && std::fabs(r2 - c.r2) < 0.006);
    }
}

void tube_arc_deviation_equals_allowance(void **) {
    const double rho = 0.004, beta = rig::interior_angle(A, B, C);
    const rig::Corner k = rig::make_corner(A, B, C, rig::corner_radius(rig::CornerRule::tube, beta, rho));
    const double dev = sampled_deviation(k, A, C);
    std::printf("tube rule: sampled deviation from the path %.9f mm (rho 4 mm)\n", dev * 1e3);
    assert_true(std::fabs(dev - rho) < 1e-9);
    assert_true(std::fabs(rig::deviation_from_path(k.radius, beta) - rho) < 1e-15);
}

void vertex_arc_apex_is_allowance_from_the_vertex(void **) {
    const double rho = 0.004, beta = rig::interior_angle(A, B, C);
    const rig::Corner k = rig::make_corner(A, B, C, rig::corner_radius(rig::CornerRule::vertex, beta, rho));
    double nearest = 1;
    for (int i = 0; i <= 20000; ++i)
        nearest = std::min(nearest, (rig::arc_point(k, k.arc_length() * i / 20000.0) - B).norm());
    std::printf("vertex rule: closest approach to the vertex %.9f mm (rho 4 mm)\n", nearest * 1e3);
    assert_true(std::fabs(nearest - rho) < 1e-9);
}

void paper_options_deviations_are_as_documented(void **) {
    const double rho = 0.004, beta = rig::interior_angle(A, B, C);
    const double rr = rig::corner_radius(rig::CornerRule::paper_reported, beta, rho);
    const double rp = rig::corner_radius(rig::CornerRule::paper_printed, beta, rho);
    std::printf("paper-reported: %.3f mm from the path, %.3f mm from the vertex\n",
                rig::deviation_from_path(rr, beta) * 1e3, rig::deviation_from_vertex(rr, beta) * 1e3);
    std::printf("paper-printed:  %.3f mm from the path, %.3f mm from the vertex\n",
                rig::deviation_from_path(rp, beta) * 1e3, rig::deviation_from_vertex(rp, beta) * 1e3);
    assert_true(std::fabs(rig::deviation_from_path(rr, beta) - rho / 2) < 1e-15);
    assert_true(std::fabs(rig::deviation_from_vertex(rr, beta) * 1e3 - 4.30) < 0.005);
    assert_true(std::fabs(rig::deviation_from_path(rp, beta) - 2 * rho) < 1e-15);
}

void arc_is_tangent_to_both_lines(void **) {
    const double beta = rig::interior_angle(A, B, C);
    const rig::Corner k = rig::make_corner(A, B, C, 0.0075);
    const Vec3 in = (B - A).normalized(), out = (C - B).normalized();
    // Position and direction continuous at both tangent points.
    assert_true((rig::arc_point(k, 0) - k.entry).norm() < 1e-15);
    assert_true(distance_to_line(k.entry, A, B) < 1e-15);
    assert_true((rig::arc_point(k, k.arc_length() * (1 - 1e-12)) - k.exit).norm() < 1e-12);
    assert_true(distance_to_line(k.exit, B, C) < 1e-15);
    assert_true((rig::arc_tangent(k, 0) - in).norm() < 1e-12);
    assert_true((rig::arc_tangent(k, k.arc_length()) - out).norm() < 1e-12);
    assert_true(std::fabs(k.tangent_length - 0.0075 / std::tan(beta / 2)) < 1e-15);
    // The curvature vector points at the centre with magnitude 1/r.
    const Vec3 mid = rig::arc_point(k, k.arc_length() / 2);
    assert_true((rig::arc_curvature(k, k.arc_length() / 2) - (k.centre - mid) / (0.0075 * 0.0075)).norm() < 1e-9);
    // In the plane of ABC.
    const Vec3 normal = (B - A).cross(C - B).normalized();
    assert_true(std::fabs((mid - B).dot(normal)) < 1e-15);
}

void corners_shrink_into_half_of_a_short_segment(void **) {
    std::string toml = rig_test::paper_task_toml();
    toml = rig_test::edit(toml, "corners = [[0.41, 0.10, 0.15], [0.28, -0.10, 0.30]]",
                          "corners = [[0.41, 0.10, 0.15], [0.405, 0.11, 0.16]]");
    toml = rig_test::edit(toml, "rule = \"tube\"", "rule = \"tube\"\nfit = \"shrink\"");
    const rig::Task task = rig_test::task_from(toml);
    auto path = rig::build_path(task);
    assert_true(path.ok());
    const double seg = (task.waypoints[2] - task.waypoints[1]).norm();
    for (const rig::Corner &k : path->corners) {
        std::printf("shrunk %d: tangent length %.4f mm, half-segment %.4f mm\n", k.shrunk,
                    k.tangent_length * 1e3, seg / 2 * 1e3);
        assert_true(k.tangent_length <= seg / 2 * (1 + 1e-12));
    }
    assert_true(path->corners[0].shrunk && path->corners[1].shrunk);
}

void collinear_corner_is_a_plain_line(void **) {
    const Vec3 m = (A + B) / 2;
    const rig::Corner k = rig::make_corner(A, m, B, 0.01);
    assert_true(k.collinear);
    assert_true(k.arc_length() == 0.0);
}

} // namespace

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(paper_task_angles_are_as_reported),
        cmocka_unit_test(reported_radii_option_gives_the_papers_radii),
        cmocka_unit_test(each_rule_gives_its_documented_radius),
        cmocka_unit_test(tube_arc_deviation_equals_allowance),
        cmocka_unit_test(vertex_arc_apex_is_allowance_from_the_vertex),
        cmocka_unit_test(paper_options_deviations_are_as_documented),
        cmocka_unit_test(arc_is_tangent_to_both_lines),
        cmocka_unit_test(corners_shrink_into_half_of_a_short_segment),
        cmocka_unit_test(collinear_corner_is_a_plain_line),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
