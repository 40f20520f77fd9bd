// The paper's test task end to end: the paper planner meets every limit on its sampled data;
// the conventional planner does not; the taught data reads back through the firmware's reader.

#include "arc_speed.hpp"
#include "output.hpp"
#include "plan.hpp"


#include <cmath>
#include "test_support.hpp" // last: see there

namespace {

rig::Task paper_task(const std::string &rule = "tube") {
    return rig_test::task_from(rig_test::paper_task_toml(rule));
}

void paper_task_meets_every_limit_on_its_samples(void **) {
    auto plan = rig::plan_paper(paper_task());
    assert_true(plan.ok());
    const rig::Measures &m = plan->measures;
    std::printf("paper task: duration %.6f s, %zu samples, %d attempt(s), limit factor %.4f\n",
                plan->law.duration, plan->sample_count, plan->attempts, plan->limit_factor);
    for (std::size_t i = 0; i < plan->path.corners.size(); ++i)
        std::printf("  corner %zu: r %.4f mm, v_t^max at the planning limits %.4f m/s (joint %d), speed %.4f m/s\n", i,
                    plan->path.corners[i].radius * 1e3, plan->law.corners[i].arc.v_t_max,
                    plan->law.corners[i].arc.binding_joint + 1, plan->law.corners[i].speed);
    std::printf("  peak |qdd|/limit %.6f %.6f %.6f, speed/v_a %.9f, deviation/rho %.6f\n",
                m.accel_ratio[0], m.accel_ratio[1], m.accel_ratio[2], m.speed_ratio,
                m.deviation_ratio);
    assert_true(m.worst_accel_ratio() <= 1.0);
    assert_true(m.speed_ratio <= 1.0);
    assert_true(m.deviation_ratio <= 1.0);
    assert_true(m.within_joint_limits);
    // The method uses the limits, it does not hide under them: some joint comes within 3 %.
    assert_true(m.worst_accel_ratio() > 0.97);
    // v_a is reached on the long middle line.
    assert_true(plan->law.lines[1].avs_length > 0.1);
}

void paper_task_starts_and_ends_at_rest_at_its_points(void **) {
    const rig::Task task = paper_task();
    auto plan = rig::plan_paper(task);
    assert_true(plan.ok());
    const rig::SampledTrajectory samples = rig::samples_of(plan.value()).value();
    const auto &p = samples.p;
    const auto &q = samples.q;
    assert_true((p.front() - task.waypoints.front()).norm() < 1e-12);
    assert_true((p.back() - task.waypoints.back()).norm() < 1e-12);
    // No sample is repeated at either end (the runtime holds the first and the last): the
    // plan moves from its first step, and the step out of rest and into it are within the
    // limits as second differences across those holds.
    assert_true(q[0] != q[1]);
    assert_true(q[q.size() - 1] != q[q.size() - 2]);
    const double ts = task.sample_period;
    for (int j = 0; j < 3; ++j) {
        assert_true(std::fabs(q[1][j] - q[0][j]) / (ts * ts) <= task.accel_limit[j]);
        assert_true(std::fabs(q[q.size() - 2][j] - q.back()[j]) / (ts * ts) <= task.accel_limit[j]);
    }
    // Its samples are k t_s for k = 0 .. ceil(T / t_s): no period added at either end.
    assert_true(q.size() == static_cast<std::size_t>(std::ceil(plan->law.duration / ts)) + 1);
}

void corner_speeds_are_below_v_t_max(void **) {
    auto plan = rig::plan_paper(paper_task());
    assert_true(plan.ok());
    for (const rig::CornerSummary &c : plan->law.corners) {
        assert_true(c.speed <= c.arc.v_t_max);
        assert_true(c.speed > 0.9 * c.arc.v_t_max); // not needlessly slow
    }
}

// (9) must find the worst point of the arc; compare with a brute-force scan 50x as dense.
void v_t_max_finds_the_worst_point_of_the_arc(void **) {
    const rig::Task task = paper_task();
    auto path = rig::build_path(task);
    assert_true(path.ok());
    for (const rig::Corner &k : path->corners) {
        const rig::ArcSpeed fast = rig::max_tangential_velocity(task.arm, k, task.accel_limit);
        double worst = 0;
        for (int i = 0; i <= 100000; ++i)
            for (int j = 0; j < 3; ++j)
                worst = std::max(worst, rig::arc_phi(task.arm, k, j, k.arc_length() * i / 100000.0) /
                                            task.accel_limit[j]);
        const double brute = 1 / std::sqrt(worst);
        std::printf("v_t^max %.12f m/s, brute force %.12f m/s\n", fast.v_t_max, brute);
        assert_true(fast.v_t_max <= brute * (1 + 1e-12));
        assert_true(fast.v_t_max >= brute * (1 - 1e-9));
    }
}

void reported_radii_option_plans_with_the_papers_radii(void **) {
    auto plan = rig::plan_paper(paper_task("paper-reported"));
    assert_true(plan.ok());
    const double r1 = plan->path.corners[0].radius * 1e3, r2 = plan->path.corners[1].radius * 1e3;
    std::printf("paper-reported: r %.3f / %.3f mm, v_t^max %.4f / %.4f m/s, duration %.4f s, "
                "deviation/rho %.4f\n",
                r1, r2, plan->law.corners[0].arc.v_t_max, plan->law.corners[1].arc.v_t_max,
                plan->law.duration, plan->measures.deviation_ratio);
    assert_true(std::fabs(r1 - 3.74) < 0.005 && std::fabs(r2 - 3.69) < 0.005);
    assert_true(plan->measures.meets_limits());
    assert_true(plan->measures.deviation_ratio <= 0.5 + 1e-9); // rho/2 from the path
}

void printed_eq8_option_leaves_the_allowance(void **) {
    auto plan = rig::plan_paper(paper_task("paper-printed"));
    assert_true(plan.ok());
    std::printf("paper-printed: deviation/rho %.4f\n", plan->measures.deviation_ratio);
    assert_true(plan->measures.meets_limits());
    assert_true(plan->measures.deviation_ratio > 1.9 && !plan->within_allowance());
}

void tracking_reserve_narrows_the_corners(void **) {
    const std::string toml = rig_test::edit(rig_test::paper_task_toml(), "rule = \"tube\"",
                                            "rule = \"tube\"\ntracking_reserve = 0.0029");
    auto plan = rig::plan_paper(rig_test::task_from(toml));
    assert_true(plan.ok());
    std::printf("reserve 2.9 mm: r %.4f mm, deviation %.4f mm\n",
                plan->path.corners[0].radius * 1e3, plan->measures.max_deviation * 1e3);
    assert_true(plan->measures.max_deviation <= 0.0011 + 1e-12);
}

// The conventional method on the example task, [servo] and all (as tools/demo.sh plans it):
// no servo prediction (it rounds no corner), and its report is written (a prediction without
// the corners' allowances indexed past them).
void conventional_method_reports_the_example_task(void **) {
    auto task = rig::load_task(RIG_EXAMPLES_DIR "/paper_task.toml");
    assert_true(task.ok());
    assert_true(task->servo.has_value());
    auto plan = rig::plan_conventional(task.value());
    assert_true(plan.ok());
    assert_false(plan->servo.has_value());
    const std::string report = rig::report_text(plan.value());
    assert_true(report.find(" samples\n") != std::string::npos);
    assert_true(report.find("servo model [servo]") == std::string::npos);
}

void conventional_method_violates_the_acceleration_limits(void **) {
    auto plan = rig::plan_conventional(paper_task());
    assert_true(plan.ok());
    const rig::Measures &m = plan->measures;
    std::printf("conventional: peak |qdd|/limit %.1f %.1f %.1f, duration %.4f s\n",
                m.accel_ratio[0], m.accel_ratio[1], m.accel_ratio[2], plan->law.duration);
    for (int j = 0; j < 3; ++j)
        assert_true(m.accel_ratio[j] > 1.0);
    // Not only at the start and end (where it jumps from rest to v_a): at the corners too.
    const rig::SampledTrajectory samples = rig::samples_of(plan.value()).value();
    const auto &q = samples.q;
    double corner_ratio = 0;
    for (std::size_t k = 4; k + 4 < q.size(); ++k)
        for (int j = 0; j < 3; ++j)
            corner_ratio = std::max(corner_ratio, std::fabs(q[k + 1][j] - 2 * q[k][j] + q[k - 1][j]) /
                                                      (1e-6 * 11.8));
    std::printf("conventional: away from the start and end, peak |qdd|/limit %.1f; %zu samples over\n",
                corner_ratio, m.over_limit_samples);
    assert_true(corner_ratio > 1.0);
    // It claims what it needs, so a device with the task's limits refuses it.
    rig_td_device_expectation device{};
    device.joint_count = 3;
    device.period_ns = 1000000;
    for (int j = 0; j < 3; ++j)
        device.accel_limit[j] = 11.8;
    auto bytes = rig::taught_data_bytes(plan.value());
    assert_true(bytes.ok());
    rig_td_reader reader;
    rig_td_reader_init(&reader);
    std::size_t used = 0;
    assert_int_equal(rig_td_reader_feed(&reader, bytes->data(), bytes->size(), &used), RIG_TD_HEADER);
    uint16_t joint = 0;
    assert_int_equal(rig_td_check_device(&reader.header, &device, &joint), RIG_TD_ERR_LIMIT_MISMATCH);
}

void taught_data_reads_back_sample_for_sample(void **) {
    auto plan = rig::plan_paper(paper_task());
    assert_true(plan.ok());
    auto bytes = rig::taught_data_bytes(plan.value());
    assert_true(bytes.ok());
    const rig::SampledTrajectory samples = rig::samples_of(plan.value()).value();
    rig_td_reader reader;
    rig_td_reader_init(&reader);
    const uint8_t *data = bytes->data();
    std::size_t left = bytes->size(), k = 0;
    rig_td_result r = RIG_TD_NEED_MORE;
    while (left > 0) {
        std::size_t used = 0;
        r = rig_td_reader_feed(&reader, data, std::min<std::size_t>(left, 37), &used);
        data += used;
        left -= used;
        assert_true(r >= 0);
        if (r == RIG_TD_HEADER) {
            assert_int_equal(reader.header.period_ns, 1000000);
            assert_int_equal(reader.header.sample_count, samples.q.size());
            assert_string_equal(reader.header.planner, "rig-plan/paper");
            assert_string_equal(reader.header.robot_model, "rig-default-3r");
            assert_true(reader.header.accel_limit[2] == 11.8);
        }
        if (r == RIG_TD_SAMPLE) {
            for (int j = 0; j < 3; ++j)
                assert_true(reader.sample[j] == samples.q[k][j]);
            ++k;
        }
    }
    assert_int_equal(rig_td_reader_finish(&reader), RIG_TD_COMPLETE);
    assert_int_equal(k, samples.q.size());
}

void csv_round_trips_the_samples(void **) {
    auto plan = rig::plan_paper(paper_task());
    assert_true(plan.ok());
    const std::string csv = rig::csv_text(plan.value());
    assert_true(csv.rfind("t,q1,q2,q3,x,y,z,speed", 0) == 0);
    // Line 100 (sample 98): q1 parses back to the same double.
    std::size_t at = 0;
    for (int i = 0; i < 99; ++i)
        at = csv.find('\n', at) + 1;
    double t, q1;
    assert_int_equal(std::sscanf(csv.c_str() + at, "%lf,%lf", &t, &q1), 2);
    assert_true(q1 == rig::samples_of(plan.value())->q[98][0]);
}

void report_json_names_the_figures(void **) {
    auto plan = rig::plan_paper(paper_task());
    assert_true(plan.ok());
    const std::string json = rig::report_json(plan.value());
    for (const char *key : {"\"v_t_max\"", "\"mjas\"", "\"avs\"", "\"mjds\"", "\"duration\"",
                            "\"joint_acceleration_ratio\"", "\"speed_ratio\"", "\"deviation_ratio\""})
        assert_true(json.find(key) != std::string::npos);
}

} // namespace

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(paper_task_meets_every_limit_on_its_samples),
        cmocka_unit_test(paper_task_starts_and_ends_at_rest_at_its_points),
        cmocka_unit_test(corner_speeds_are_below_v_t_max),
        cmocka_unit_test(v_t_max_finds_the_worst_point_of_the_arc),
        cmocka_unit_test(reported_radii_option_plans_with_the_papers_radii),
        cmocka_unit_test(printed_eq8_option_leaves_the_allowance),
        cmocka_unit_test(tracking_reserve_narrows_the_corners),
        cmocka_unit_test(conventional_method_violates_the_acceleration_limits),
        cmocka_unit_test(conventional_method_reports_the_example_task),
        cmocka_unit_test(taught_data_reads_back_sample_for_sample),
        cmocka_unit_test(csv_round_trips_the_samples),
        cmocka_unit_test(report_json_names_the_figures),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
