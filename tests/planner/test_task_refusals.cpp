// Every bad task is refused before anything is written, with file, line, field and value.

#include "path.hpp"
#include "plan.hpp"

#include <initializer_list>
#include "test_support.hpp" // last: see there

using rig_test::edit;
using rig_test::paper_task_toml;

namespace {

// The refusal message for a task, from whichever stage refuses it; fails if none does.
std::string refusal(const std::string &toml) {
    auto parsed = rig::parse_task(toml, "test.toml");
    if (!parsed)
        return parsed.error().text();
    auto checked = rig::check_task(parsed.value());
    if (!checked)
        return checked.error().text();
    auto path = rig::build_path(checked.value());
    if (!path)
        return path.error().text();
    std::fprintf(stderr, "the task was accepted\n");
    fail();
    return "";
}

void expect_refusal(const std::string &toml, std::initializer_list<const char *> parts) {
    const std::string message = refusal(toml);
    std::printf("refused: %s\n", message.c_str());
    for (const char *part : parts) {
        if (message.find(part) == std::string::npos) {
            std::fprintf(stderr, "message lacks \"%s\"\n", part);
            fail();
        }
    }
}

void refuses_invalid_toml(void **) {
    expect_refusal(edit(paper_task_toml(), "allowance = 0.004", "allowance = = 0.004"),
                   {"test.toml:16", "not valid TOML"});
}

void refuses_missing_field(void **) {
    expect_refusal(edit(paper_task_toml(), "allowance = 0.004\n", ""),
                   {"motion.allowance", "missing"});
}

void refuses_missing_path_end(void **) {
    expect_refusal(edit(paper_task_toml(), "end = [0.35, 0.00, 0.35]\n", ""),
                   {"path.end", "missing"});
}

void refuses_non_finite_allowance(void **) {
    expect_refusal(edit(paper_task_toml(), "allowance = 0.004", "allowance = nan"),
                   {"test.toml:16", "motion.allowance", "finite", "nan"});
}

void refuses_infinite_velocity(void **) {
    expect_refusal(edit(paper_task_toml(), "assigned_velocity = 0.4", "assigned_velocity = inf"),
                   {"test.toml:17", "motion.assigned_velocity", "finite", "inf"});
}

void refuses_non_finite_waypoint(void **) {
    expect_refusal(edit(paper_task_toml(), "[0.28, -0.10, 0.30]", "[0.28, -nan, 0.30]"),
                   {"test.toml:13", "path.corners[1][1]", "finite"});
}

void refuses_non_positive_allowance(void **) {
    expect_refusal(edit(paper_task_toml(), "allowance = 0.004", "allowance = 0.0"),
                   {"test.toml:16", "motion.allowance", "positive", "found 0"});
}

void refuses_negative_assigned_velocity(void **) {
    expect_refusal(edit(paper_task_toml(), "assigned_velocity = 0.4", "assigned_velocity = -0.4"),
                   {"test.toml:17", "motion.assigned_velocity", "positive", "-0.4"});
}

void refuses_non_positive_acceleration_limit(void **) {
    expect_refusal(edit(paper_task_toml(), "[11.8, 11.8, 11.8]", "[11.8, 0, 11.8]"),
                   {"test.toml:10", "limits.joint_acceleration[1]", "positive", "found 0"});
}

void refuses_non_positive_sample_period(void **) {
    expect_refusal(edit(paper_task_toml(), "sample_period = 0.001", "sample_period = -0.001"),
                   {"test.toml:18", "motion.sample_period", "positive", "-0.001"});
}

void refuses_period_not_whole_nanoseconds(void **) {
    expect_refusal(edit(paper_task_toml(), "sample_period = 0.001", "sample_period = 0.0010000004"),
                   {"test.toml:18", "motion.sample_period", "nanoseconds"});
}

void refuses_wrong_type(void **) {
    expect_refusal(edit(paper_task_toml(), "L2 = 0.30", "L2 = \"0.30\""),
                   {"test.toml:4", "robot.L2", "must be a number", "a string"});
}

void refuses_unknown_field(void **) {
    expect_refusal(edit(paper_task_toml(), "rule = \"tube\"", "rule = \"tube\"\nreserve = 0.001"),
                   {"test.toml:21", "corner.reserve", "unknown field"});
}

void refuses_unreachable_point(void **) {
    expect_refusal(edit(paper_task_toml(), "end = [0.35, 0.00, 0.35]", "end = [0.75, 0.00, 0.35]"),
                   {"test.toml:14", "path.end", "unreachable", "0.75"});
}

void refuses_point_near_elbow_singularity(void **) {
    // Shoulder-to-wrist distance 0.5995 m: the elbow almost stretched (L2 + L3 = 0.6 m).
    expect_refusal(edit(paper_task_toml(), "end = [0.35, 0.00, 0.35]", "end = [0.6995, 0.00, 0.0]"),
                   {"test.toml:14", "path.end", "near a singularity", "sin theta3"});
}

void refuses_point_near_base_axis(void **) {
    expect_refusal(edit(paper_task_toml(), "start = [0.35, 0.00, 0.10]", "start = [0.01, 0.02, 0.30]"),
                   {"test.toml:12", "path.start", "near a singularity", "wrist radius"});
}

void refuses_segment_through_base_axis(void **) {
    // Both ends fine, the straight line between them passes over the base axis.
    std::string toml = edit(paper_task_toml(), "start = [0.35, 0.00, 0.10]", "start = [-0.20, 0.25, 0.30]");
    toml = edit(toml, "corners = [[0.41, 0.10, 0.15], [0.28, -0.10, 0.30]]", "corners = [[0.20, -0.25, 0.30]]");
    toml = edit(toml, "joint_min = [-2.8, -0.5, 0.2]", "joint_min = [-2.8, -1.5, 0.2]");
    expect_refusal(toml, {"test.toml:12", "path.start", "segment to path.corners[0]",
                          "near a singularity"});
}

void refuses_joint_position_limit(void **) {
    expect_refusal(edit(paper_task_toml(), "joint_min = [-2.8, -0.5, 0.2]", "joint_min = [-0.2, -0.5, 0.2]"),
                   {"path.corners[1]", "joint 1", "outside its limits"});
}

void refuses_duplicate_consecutive_waypoints(void **) {
    expect_refusal(edit(paper_task_toml(), "[[0.41, 0.10, 0.15], [0.28, -0.10, 0.30]]",
                        "[[0.41, 0.10, 0.15], [0.41, 0.10, 0.15], [0.28, -0.10, 0.30]]"),
                   {"test.toml:13", "path.corners[1]", "duplicate", "0.41"});
}

void refuses_reversal_corner(void **) {
    expect_refusal(edit(paper_task_toml(), "[[0.41, 0.10, 0.15], [0.28, -0.10, 0.30]]",
                        "[[0.41, 0.10, 0.15], [0.38, 0.05, 0.125]]"),
                   {"test.toml:13", "path.corners[0]", "reversal corner", "interior angle"});
}

void refuses_segment_too_short_for_its_corners(void **) {
    // With fit = "refuse" (the default, "shrink", narrows the corner instead).
    expect_refusal(edit(edit(paper_task_toml(), "[[0.41, 0.10, 0.15], [0.28, -0.10, 0.30]]",
                             "[[0.41, 0.10, 0.15], [0.405, 0.11, 0.16]]"),
                        "rule = \"tube\"", "rule = \"tube\"\nfit = \"refuse\""),
                   {"test.toml:13", "path.corners[0]", "segment too short for its corners",
                    "tangent length"});
}

void refuses_reserve_not_below_allowance(void **) {
    expect_refusal(edit(paper_task_toml(), "rule = \"tube\"", "rule = \"tube\"\ntracking_reserve = 0.004"),
                   {"test.toml:21", "corner.tracking_reserve", "less than motion.allowance"});
}

void refuses_unknown_corner_rule(void **) {
    expect_refusal(edit(paper_task_toml(), "rule = \"tube\"", "rule = \"round\""),
                   {"test.toml:20", "corner.rule", "round"});
}

// [servo], appended to the paper task: lines 21 to 23.
std::string with_servo(const std::string &mu1, const std::string &mu2) {
    return paper_task_toml() + "[servo]\nmu1 = " + mu1 + "\nmu2 = " + mu2 + "\n";
}

void refuses_unstable_servo_pole(void **) {
    expect_refusal(with_servo("-60.0", "60.0"),
                   {"test.toml:23", "servo.mu2", "stable pole", "found 60"});
}

void refuses_servo_pole_at_zero(void **) {
    expect_refusal(with_servo("0", "-60.0"), {"test.toml:22", "servo.mu1", "stable pole", "found 0"});
}

void refuses_servo_pole_slower_than_a_servo(void **) {
    expect_refusal(with_servo("-0.05", "-60.0"),
                   {"test.toml:22", "servo.mu1", "-0.1 1/s or faster", "found -0.05"});
}

void refuses_non_finite_servo_pole(void **) {
    expect_refusal(with_servo("-60.0", "-inf"), {"test.toml:23", "servo.mu2", "finite", "-inf"});
}

void refuses_servo_pole_of_wrong_type(void **) {
    expect_refusal(with_servo("\"-60\"", "-60.0"),
                   {"test.toml:22", "servo.mu1", "must be a number", "a string"});
}

void refuses_servo_without_its_second_pole(void **) {
    expect_refusal(paper_task_toml() + "[servo]\nmu1 = -60.0\n",
                   {"test.toml:21", "servo.mu2", "missing"});
}

void refuses_unknown_servo_field(void **) {
    expect_refusal(with_servo("-60.0", "-60.0") + "kv = 150\n",
                   {"test.toml:24", "servo.kv", "unknown field"});
}

void refuses_servo_that_is_not_a_table(void **) {
    expect_refusal("servo = -60.0\n" + paper_task_toml(),
                   {"test.toml:1", "servo", "must be a table"});
}

void refuses_servo_whose_error_the_corners_cannot_absorb(void **) {
    // A servo ten times slower than the paper's: its contour error at a corner is several
    // times rho, more than any arc could give back.
    const rig::Task task = rig_test::task_from(with_servo("-6.0", "-6.0"));
    auto plan = rig::plan_paper(task);
    assert_false(plan.ok());
    const std::string message = plan.error().text();
    std::printf("refused: %s\n", message.c_str());
    for (const char *part : {"test.toml:21: servo", "mu1 = -6", "predicted motion", "bound",
                             "of which the arc is only"})
        if (message.find(part) == std::string::npos) {
            std::fprintf(stderr, "message lacks \"%s\"\n", part);
            fail();
        }
}

void accepts_collinear_corner(void **) {
    // A waypoint in the middle of the first segment: angle pi, not an error, no arc.
    const std::string toml = edit(paper_task_toml(), "corners = [[0.41, 0.10, 0.15],",
                                  "corners = [[0.38, 0.05, 0.125], [0.41, 0.10, 0.15],");
    const rig::Task task = rig_test::task_from(toml);
    auto plan = rig::plan_paper(task);
    if (!plan)
        std::fprintf(stderr, "%s\n", plan.error().text().c_str());
    assert_true(plan.ok());
    assert_true(plan->path.corners[0].collinear);
    std::printf("collinear corner: crossed at %.4g m/s; ratios %.4f %.4f %.4f\n",
                plan->law.corners[0].speed, plan->measures.accel_ratio[0],
                plan->measures.accel_ratio[1], plan->measures.accel_ratio[2]);
    assert_true(plan->measures.meets_limits());
}

} // namespace

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(refuses_invalid_toml),
        cmocka_unit_test(refuses_missing_field),
        cmocka_unit_test(refuses_missing_path_end),
        cmocka_unit_test(refuses_non_finite_allowance),
        cmocka_unit_test(refuses_infinite_velocity),
        cmocka_unit_test(refuses_non_finite_waypoint),
        cmocka_unit_test(refuses_non_positive_allowance),
        cmocka_unit_test(refuses_negative_assigned_velocity),
        cmocka_unit_test(refuses_non_positive_acceleration_limit),
        cmocka_unit_test(refuses_non_positive_sample_period),
        cmocka_unit_test(refuses_period_not_whole_nanoseconds),
        cmocka_unit_test(refuses_wrong_type),
        cmocka_unit_test(refuses_unknown_field),
        cmocka_unit_test(refuses_unreachable_point),
        cmocka_unit_test(refuses_point_near_elbow_singularity),
        cmocka_unit_test(refuses_point_near_base_axis),
        cmocka_unit_test(refuses_segment_through_base_axis),
        cmocka_unit_test(refuses_joint_position_limit),
        cmocka_unit_test(refuses_duplicate_consecutive_waypoints),
        cmocka_unit_test(refuses_reversal_corner),
        cmocka_unit_test(refuses_segment_too_short_for_its_corners),
        cmocka_unit_test(refuses_reserve_not_below_allowance),
        cmocka_unit_test(refuses_unknown_corner_rule),
        cmocka_unit_test(refuses_unstable_servo_pole),
        cmocka_unit_test(refuses_servo_pole_at_zero),
        cmocka_unit_test(refuses_servo_pole_slower_than_a_servo),
        cmocka_unit_test(refuses_non_finite_servo_pole),
        cmocka_unit_test(refuses_servo_pole_of_wrong_type),
        cmocka_unit_test(refuses_servo_without_its_second_pole),
        cmocka_unit_test(refuses_unknown_servo_field),
        cmocka_unit_test(refuses_servo_that_is_not_a_table),
        cmocka_unit_test(refuses_servo_whose_error_the_corners_cannot_absorb),
        cmocka_unit_test(accepts_collinear_corner),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
