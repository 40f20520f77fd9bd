// The time law's gaps closed: lines too short for v_a, corner speeds a line cannot reach,
// every joint (not only the slowest) within its limit, velocity continuous.

#include "plan.hpp"

#include <cmath>
#include "test_support.hpp" // last: see there

using rig_test::edit;

namespace {

rig::Plan plan_of(const std::string &toml) {
    auto plan = rig::plan_paper(rig_test::task_from(toml));
    if (!plan) {
        std::fprintf(stderr, "%s\n", plan.error().text().c_str());
        fail();
    }
    return plan.value();
}

void short_line_never_reaches_v_a(void **) {
    std::string toml = edit(rig_test::paper_task_toml(), "corners = [[0.41, 0.10, 0.15], [0.28, -0.10, 0.30]]\n", "");
    toml = edit(toml, "end = [0.35, 0.00, 0.35]", "end = [0.36, 0.01, 0.11]");
    toml = edit(toml, "assigned_velocity = 0.4", "assigned_velocity = 1.0");
    const rig::Plan plan = plan_of(toml);
    const rig::LineSummary &l = plan.law.lines[0];
    std::printf("short line %.2f mm: peak %.4f m/s (v_a 1), MJAS %.2f mm, AVS %.2f mm, MJDS %.2f mm\n",
                l.length * 1e3, l.peak_speed, l.mjas_length * 1e3, l.avs_length * 1e3, l.mjds_length * 1e3);
    assert_true(l.peak_speed < 0.5);
    assert_true(l.avs_length == 0.0);
    assert_true(std::fabs(l.mjas_length + l.mjds_length + l.held_length - l.length) < 1e-12);
    assert_true(plan.measures.meets_limits());
}

void corner_speeds_are_lowered_to_what_the_lines_can_reach_and_shed(void **) {
    // Collinear waypoints 12.7 mm after the start and before the end: no arc, so nothing but
    // the short lines limits their speed (from rest, and back to rest).
    const std::string toml = edit(rig_test::paper_task_toml(),
                                  "corners = [[0.41, 0.10, 0.15], [0.28, -0.10, 0.30]]",
                                  "corners = [[0.356, 0.01, 0.105], [0.41, 0.10, 0.15], "
                                  "[0.28, -0.10, 0.30], [0.343, -0.01, 0.345]]");
    const rig::Plan plan = plan_of(toml);
    for (std::size_t i : {std::size_t{0}, std::size_t{3}}) {
        const rig::CornerSummary &c = plan.law.corners[i];
        std::printf("collinear corner %zu: planned %.4f m/s (v_a 0.4), line in exits %.4f, "
                    "line out enters %.4f\n",
                    i, c.speed, plan.law.lines[i].exit_speed, plan.law.lines[i + 1].entry_speed);
        assert_true(plan.path.corners[i].collinear);
        assert_true(c.speed < 0.9 * 0.4);
        assert_true(std::fabs(plan.law.lines[i].exit_speed - c.speed) < 1e-12);
        assert_true(std::fabs(plan.law.lines[i + 1].entry_speed - c.speed) < 1e-12);
    }
    assert_true(plan.measures.meets_limits());
}

void velocity_is_continuous_across_spans(void **) {
    const rig::Plan plan = plan_of(rig_test::paper_task_toml());
    const auto &spans = plan.law.spans;
    double worst = 0;
    for (std::size_t i = 0; i + 1 < spans.size(); ++i) {
        const double v_end = spans[i].v0 + spans[i].a * spans[i].duration;
        worst = std::max(worst, std::fabs(v_end - spans[i + 1].v0));
        assert_true(std::fabs(spans[i].t0 + spans[i].duration - spans[i + 1].t0) < 1e-12);
    }
    std::printf("largest speed jump between spans %.3g m/s\n", worst);
    assert_true(worst < 1e-9);
    assert_true(spans.front().v0 == 0.0);
    const auto &last = spans.back();
    assert_true(std::fabs(last.v0 + last.a * last.duration) < 1e-9);
}

// Joint acceleration q' a + q'' v^2 at both ends of every line span, for all three joints.
void every_joint_stays_within_its_limit_on_the_lines(void **) {
    const rig::Task task = rig_test::task_from(rig_test::paper_task_toml());
    auto planned = rig::plan_paper(task);
    assert_true(planned.ok());
    const rig::Plan &plan = planned.value();
    rig::Vec3 worst = rig::Vec3::Zero();
    for (const rig::Span &sp : plan.law.spans) {
        const rig::Piece &piece = plan.path.pieces[static_cast<std::size_t>(sp.piece)];
        if (piece.is_arc)
            continue;
        for (double tau : {0.0, sp.duration}) {
            const double s = sp.s0 + sp.v0 * tau + 0.5 * sp.a * tau * tau;
            const double v = sp.v0 + sp.a * tau;
            const rig::Vec3 q = rig::inverse(task.arm, rig::piece_point(plan.path, piece, s)).q;
            const rig::PathDerivatives d = rig::path_derivatives(task.arm, q, piece.dir, rig::Vec3::Zero());
            const rig::Vec3 qdd = d.dq * sp.a + d.ddq * v * v;
            worst = worst.cwiseMax(qdd.cwiseAbs().cwiseQuotient(task.accel_limit * plan.limit_factor));
        }
    }
    std::printf("lines: peak |qdd| / planning limit %.9f %.9f %.9f\n", worst[0], worst[1], worst[2]);
    for (int j = 0; j < 3; ++j)
        assert_true(worst[j] <= 1.0 + 1e-9);
}

} // namespace

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(short_line_never_reaches_v_a),
        cmocka_unit_test(corner_speeds_are_lowered_to_what_the_lines_can_reach_and_shed),
        cmocka_unit_test(velocity_is_continuous_across_spans),
        cmocka_unit_test(every_joint_stays_within_its_limit_on_the_lines),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
