// The servo model ([servo]): its response against closed forms, and the paper planner
// narrowing the corners until the motion it predicts, not only the plan, is within rho.

#include "output.hpp"
#include "plan.hpp"
#include "servo_model.hpp"

#include <cmath>
#include <vector>
#include "test_support.hpp" // last: see there

namespace {

const rig::ServoPoles paper_poles{-60.0, -60.0};

std::string with_servo(const std::string &toml) {
    return toml + "[servo]\nmu1 = -60.0\nmu2 = -60.0\n";
}

rig::Task task(const std::string &rule = "tube") {
    return rig_test::task_from(with_servo(rig_test::paper_task_toml(rule)));
}

// A unit step in the samples, 0 then 1: the reference is linear between samples, so the
// input is a ramp from 0 to 1 over the first period, and the response is the step
// response's integral S over [t - h, t], divided by h. Against S in closed form.
void step_response_matches_the_closed_form(void **) {
    const double h = 1e-3;
    std::vector<rig::Vec3> q{rig::Vec3::Zero()};
    q.push_back(rig::Vec3::Ones());
    // Double pole mu: the step response is 1 - (1 - mu t) e^(mu t).
    const auto integral = [](double t) { // of that step response, from 0 to t
        const double mu = -60.0;
        if (t <= 0)
            return 0.0;
        return t - (2.0 / -mu) + std::exp(mu * t) * (2.0 / -mu + t);
    };
    const std::vector<rig::Vec3> y = rig::servo_response(paper_poles, q, h, 400);
    double worst = 0;
    for (std::size_t k = 0; k < y.size(); ++k) {
        const double t = static_cast<double>(k) * h;
        const double expected = (integral(t) - integral(t - h)) / h;
        worst = std::max(worst, std::fabs(y[k][0] - expected));
    }
    std::printf("double pole -60: largest error against the closed form %.3g\n", worst);
    assert_true(worst < 1e-12);

    // Distinct poles: the step response is 1 + (mu2 e^(mu1 t) - mu1 e^(mu2 t)) / (mu1 - mu2).
    const rig::ServoPoles distinct{-28.0, -120.0};
    const std::vector<rig::Vec3> held(2, rig::Vec3::Ones());
    std::vector<rig::Vec3> from_zero{rig::Vec3::Zero()};
    from_zero.insert(from_zero.end(), held.begin(), held.end());
    const std::vector<rig::Vec3> z = rig::servo_response(distinct, from_zero, h, 400);
    const auto step_integral_distinct = [](double t) {
        const double a = -28.0, b = -120.0;
        if (t <= 0)
            return 0.0;
        return t + (b * (std::exp(a * t) - 1.0) / a - a * (std::exp(b * t) - 1.0) / b) / (a - b);
    };
    worst = 0;
    for (std::size_t k = 0; k < z.size(); ++k) {
        const double t = static_cast<double>(k) * h;
        const double expected = (step_integral_distinct(t) - step_integral_distinct(t - h)) / h;
        worst = std::max(worst, std::fabs(z[k][0] - expected));
    }
    std::printf("poles -28, -120: largest error against the closed form %.3g\n", worst);
    assert_true(worst < 1e-12);
}

// On a ramp the response lags by -1/mu1 - 1/mu2 once it has settled: 33.3 ms for the paper's.
void ramp_lags_by_the_sum_of_the_time_constants(void **) {
    const double h = 1e-3;
    std::vector<rig::Vec3> q;
    for (int k = 0; k <= 1000; ++k)
        q.push_back(rig::Vec3::Constant(0.5 * k * h));
    const std::vector<rig::Vec3> y = rig::servo_response(paper_poles, q, h, 0);
    const double lag = (q[1000][1] - y[1000][1]) / 0.5;
    std::printf("ramp: lag %.6f s\n", lag);
    assert_true(std::fabs(lag - 1.0 / 30.0) < 1e-9);
}

// The paper task with the paper's servo: the predicted motion is within the bound, and uses
// it (within the band below it); without [servo] the same model predicts 1.11 rho.
void paper_task_prediction_is_within_rho(void **) {
    auto plain = rig::plan_paper(rig_test::task_from(rig_test::paper_task_toml()));
    auto plan = rig::plan_paper(task());
    assert_true(plain.ok() && plan.ok());
    const rig::ServoPrediction before =
        rig::predict_servo(plain->task, plain->path, rig::samples_of(plain.value()).value(), paper_poles);
    const rig::ServoPrediction &after = *plan->servo;
    const double rho = plan->task.allowance;
    const rig::PaperOptions options;
    std::printf("without [servo]: predicted %.4f rho (plan %.4f rho); with: predicted %.4f rho "
                "(plan %.4f rho, bound %.4f rho) in %d round(s); r %.3f / %.3f mm\n",
                before.peak_deviation / rho, plain->measures.deviation_ratio,
                after.peak_deviation / rho, plan->measures.deviation_ratio,
                plan->servo_target / rho, plan->servo_rounds, plan->path.corners[0].radius * 1e3,
                plan->path.corners[1].radius * 1e3);
    assert_true(before.peak_deviation > 1.1 * rho);
    assert_true(plan->servo_target == rho * (1.0 - options.servo_margin));
    assert_true(after.peak_deviation <= plan->servo_target);
    assert_true(after.peak_deviation >= plan->servo_target - options.servo_band * rho);
    for (std::size_t c = 0; c < 2; ++c) {
        assert_true(after.corner_peak[c] <= plan->servo_target);
        assert_true(plan->path.corners[c].radius < plain->path.corners[c].radius);
        assert_true(plan->corner_allowance[c] < rho);
    }
    assert_true(plan->measures.meets_limits() && plan->within_allowance());
    const std::string json = rig::report_json(plan.value());
    for (const char *key : {"\"servo\": {", "\"predicted_deviation_ratio\"", "\"corner_allowance\""})
        assert_true(json.find(key) != std::string::npos);
    assert_true(rig::report_json(plain.value()).find("\"servo\": null") != std::string::npos);
}

// A tracking reserve with [servo] is kept beyond what the model predicts.
void tracking_reserve_is_kept_beyond_the_prediction(void **) {
    const std::string toml = with_servo(rig_test::edit(
        rig_test::paper_task_toml(), "rule = \"tube\"", "rule = \"tube\"\ntracking_reserve = 0.001"));
    auto plan = rig::plan_paper(rig_test::task_from(toml));
    assert_true(plan.ok());
    std::printf("reserve 1 mm: predicted %.4f mm, bound %.4f mm\n",
                plan->servo->peak_deviation * 1e3, plan->servo_target * 1e3);
    assert_true(plan->servo->peak_deviation <= 0.003 * (1.0 - rig::PaperOptions{}.servo_margin));
    assert_true(plan->servo->peak_deviation > 0.0029);
}

// Corners whose prediction is already within the bound keep their rule's radius: the
// paper's radii stay the paper's; eq. (8) as printed is planned as printed.
void corners_within_the_bound_are_left_alone(void **) {
    auto reported = rig::plan_paper(task("paper-reported"));
    assert_true(reported.ok());
    std::printf("paper-reported with [servo]: r %.3f / %.3f mm, predicted %.4f rho\n",
                reported->path.corners[0].radius * 1e3, reported->path.corners[1].radius * 1e3,
                reported->servo->peak_deviation / reported->task.allowance);
    assert_true(std::fabs(reported->path.corners[0].radius * 1e3 - 3.74) < 0.005);
    assert_true(std::fabs(reported->path.corners[1].radius * 1e3 - 3.69) < 0.005);
    assert_int_equal(reported->servo_rounds, 1);
    auto printed = rig::plan_paper(task("paper-printed"));
    assert_true(printed.ok());
    assert_true(printed->measures.deviation_ratio > 1.9 && !printed->within_allowance());
    assert_true(printed->servo->peak_deviation > 2.0 * printed->task.allowance);
}

} // namespace

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(step_response_matches_the_closed_form),
        cmocka_unit_test(ramp_lags_by_the_sum_of_the_time_constants),
        cmocka_unit_test(paper_task_prediction_is_within_rho),
        cmocka_unit_test(tracking_reserve_is_kept_beyond_the_prediction),
        cmocka_unit_test(corners_within_the_bound_are_left_alone),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
