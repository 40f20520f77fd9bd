// Joint velocity limits (limits.joint_velocity, issue 12): every plan rig-plan accepts keeps
// every joint within its velocity limit on the first differences of its samples, computed
// here from the samples themselves; a limit below what the plan would otherwise need binds;
// bad values are refused naming file, line, field and value.

#include "plan.hpp"
#include "random_task.hpp"

#include <cinttypes>
#include <cmath>
#include <initializer_list>
#include <random>
#include "test_support.hpp" // last: see there

using rig::Vec3;
using rig_test::edit;
using rig_test::paper_task_toml;
using rig_test::task_from;

namespace {

constexpr std::uint64_t seed = 20261215;
constexpr int task_count = 200;

using rig_test::Random;

// A random reachable-looking polyline task with joint velocity limits around what its v_a
// needs (the arm's q' is about 1-5 rad/m here, so 0.1-1 m/s asks 0.1-5 rad/s): some bind, some not.
rig::Task shaped_task(Random &rnd) {
    rig_test::TaskShape shape;
    shape.max_waypoints = 10;
    shape.min_velocity = 0.1;
    shape.velocity_lo = 0.3;
    shape.velocity_hi = 6.0;
    shape.random_rule = false;
    return rig_test::random_task(rnd, shape);
}

// The largest |q[k] - q[k-1]| / t_s / qd_j^max over the samples and joints.
double velocity_ratio_of_samples(const rig::Task &task, const rig::SampledTrajectory &x) {
    double worst = 0;
    for (std::size_t k = 1; k < x.q.size(); ++k)
        for (int j = 0; j < 3; ++j)
            worst = std::max(worst, std::fabs(x.q[k][j] - x.q[k - 1][j]) / x.period /
                                        task.velocity_limit[j]);
    return worst;
}

void random_tasks_keep_their_joint_velocity_limits(void **) {
    Random rnd;
    rnd.engine.seed(seed);
    int planned = 0, binding = 0, drawn = 0;
    double worst = 0;
    while (planned < task_count) {
        ++drawn;
        auto task = rig::check_task(shaped_task(rnd));
        if (!task)
            continue; // not reachable: draw another
        auto plan = rig::plan_paper(task.value());
        if (!plan) {
            std::fprintf(stderr, "task %d refused: %s\n", planned, plan.error().text().c_str());
            fail();
        }
        const double ratio = velocity_ratio_of_samples(task.value(), rig::samples_of(plan.value()).value());
        // measure() finds the same figure the test computes.
        assert_true(std::fabs(ratio - plan->measures.worst_velocity_ratio()) <= 1e-12 * ratio);
        if (!(ratio <= 1.0 && plan->measures.meets_limits() && plan->within_allowance())) {
            std::fprintf(stderr, "task %d: velocity ratio %.12f, accel %.9f, speed %.9f\n", planned,
                         ratio, plan->measures.worst_accel_ratio(), plan->measures.speed_ratio);
            fail();
        }
        worst = std::max(worst, ratio);
        binding += ratio > 0.999;
        ++planned;
    }
    std::printf("seed %" PRIu64 ": %d tasks planned (%d drawn); worst velocity ratio %.12f; the "
                "limit binds (ratio > 0.999) in %d\n",
                seed, planned, drawn, worst, binding);
    // The limits were drawn to bind in a good share of the tasks, so the cap was exercised.
    assert_true(binding >= task_count / 5);
}

rig::Plan plan_of(const std::string &toml) {
    auto plan = rig::plan_paper(task_from(toml));
    if (!plan) {
        std::fprintf(stderr, "refused: %s\n", plan.error().text().c_str());
        fail();
    }
    return plan.value();
}

std::string with_velocity_limit(const std::string &limit) {
    return edit(paper_task_toml(), "[path]\n", "joint_velocity = " + limit + "\n[path]\n");
}

// On the paper task the joints reach 1.08-1.16 rad/s on the lines at v_a = 0.4 m/s: a limit
// of 0.8 rad/s binds there, the plan keeps it on its samples and takes longer.
void velocity_limit_binds_on_the_lines(void **) {
    const rig::Plan free = plan_of(paper_task_toml());
    const rig::Plan held = plan_of(with_velocity_limit("[0.8, 0.8, 0.8]"));
    std::printf("peak |qd| without a limit %.6f rad/s, with 0.8: %.6f; duration %.6f -> %.6f s\n",
                free.measures.peak_velocity.maxCoeff(), held.measures.peak_velocity.maxCoeff(),
                free.law.duration, held.law.duration);
    assert_true(free.measures.peak_velocity.maxCoeff() > 1.0);
    assert_true(held.measures.worst_velocity_ratio() <= 1.0);
    assert_true(held.measures.worst_velocity_ratio() > 0.999); // the limit, not v_a, binds
    double held_below_v_a = 0; // where the joint velocity limit, not v_a, sets the speed
    for (const rig::LineSummary &l : held.law.lines)
        held_below_v_a += l.held_length;
    assert_true(held_below_v_a > 0.1);
    assert_true(held.law.duration > 1.1 * free.law.duration); // 1.17 measured
    assert_true(held.measures.meets_limits() && held.within_allowance());
}

// A limit of 0.3 rad/s binds on the arcs too: their planned speed is the joint velocity cap,
// below v_t^max of (9).
void velocity_limit_binds_on_the_arcs(void **) {
    const rig::Plan held = plan_of(with_velocity_limit("[0.3, 0.3, 0.3]"));
    for (const rig::CornerSummary &c : held.law.corners) {
        std::printf("corner: v_t^max %.6f, joint velocity cap %.6f (joint %d), speed %.6f m/s\n",
                    c.arc.v_t_max, c.joint_velocity_cap, c.joint_velocity_joint + 1, c.speed);
        assert_true(c.joint_velocity_cap < c.arc.v_t_max);
        assert_true(c.joint_velocity_joint >= 0);
        assert_true(std::fabs(c.speed - c.joint_velocity_cap) <= 1e-9 * c.speed);
    }
    assert_true(held.measures.worst_velocity_ratio() <= 1.0);
    assert_true(held.measures.worst_velocity_ratio() > 0.999);
    const std::string report = rig::report_text(held);
    assert_true(report.find("joint velocity limits 0.3, 0.3, 0.3 rad/s") != std::string::npos);
    assert_true(report.find("joint velocity cap") != std::string::npos);
    assert_true(rig::report_json(held).find("\"joint_velocity_ratio\": [") != std::string::npos);
}

void expect_refusal(const std::string &limit, std::initializer_list<const char *> parts) {
    auto parsed = rig::parse_task(with_velocity_limit(limit), "test.toml");
    assert_false(static_cast<bool>(parsed));
    const std::string message = parsed.error().text();
    std::printf("joint_velocity = %s: %s\n", limit.c_str(), message.c_str());
    for (const char *part : parts)
        if (message.find(part) == std::string::npos) {
            std::fprintf(stderr, "message lacks \"%s\"\n", part);
            fail();
        }
}

void refuses_bad_velocity_limits(void **) {
    // Line 11: the field sits just after joint_acceleration in [limits].
    expect_refusal("[1.0, -0.5, 1.0]", {"test.toml:11", "limits.joint_velocity[1]", "positive", "-0.5"});
    expect_refusal("[1.0, 1.0, 0]", {"test.toml:11", "limits.joint_velocity[2]", "positive", "found 0"});
    expect_refusal("[nan, 1.0, 1.0]", {"test.toml:11", "limits.joint_velocity[0]", "finite", "nan"});
    expect_refusal("[1.0, inf, 1.0]", {"test.toml:11", "limits.joint_velocity[1]", "finite", "inf"});
    expect_refusal("[1.0, \"fast\", 1.0]", {"test.toml:11", "limits.joint_velocity[1]", "number", "a string"});
    expect_refusal("\"1.0\"", {"test.toml:11", "limits.joint_velocity", "3 numbers", "a string"});
    expect_refusal("1.0", {"test.toml:11", "limits.joint_velocity", "3 numbers", "a number"});
    expect_refusal("[1.0, 1.0]", {"test.toml:11", "limits.joint_velocity", "3 numbers", "an array of 2"});
    expect_refusal("[1.0, 1.0, 1.0, 1.0]", {"test.toml:11", "limits.joint_velocity", "an array of 4"});
}

// Absent, there is no limit: the task reads as before and the report says so.
void absent_velocity_limit_is_none(void **) {
    const rig::Task task = task_from(paper_task_toml());
    for (int j = 0; j < 3; ++j)
        assert_true(std::isinf(task.velocity_limit[j]));
    const rig::Task given = task_from(with_velocity_limit("[1, 2, 3.5]"));
    assert_true(given.velocity_limit == Vec3(1, 2, 3.5));
}

} // namespace

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(absent_velocity_limit_is_none),
        cmocka_unit_test(refuses_bad_velocity_limits),
        cmocka_unit_test(velocity_limit_binds_on_the_lines),
        cmocka_unit_test(velocity_limit_binds_on_the_arcs),
        cmocka_unit_test(random_tasks_keep_their_joint_velocity_limits),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
