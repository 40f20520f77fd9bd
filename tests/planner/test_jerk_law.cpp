// The jerk-limited time law (time_law_jerk.hpp, s_curve.hpp): S-curves against their closed
// forms; a straight line's duration against the closed form from limits computed here
// independently; over random tasks, every limit on the taught data as read back through the
// firmware's C reader, the differences taken there; the new fields' refusals.

#include "random_task.hpp"
#include "s_curve.hpp"
#include "time_law_jerk.hpp"

#include <cinttypes>
#include <cmath>
#include "test_support.hpp" // last: see there

using rig::Vec3;
using rig_test::edit;

namespace {

// Rest to rest over L within V, A, J, in closed form (A^2 / J <= V assumed for the first two).
double rest_to_rest_time(double L, double V, double A, double J) {
    if (V >= A * A / J && L >= V * (V / A + A / J)) // reaches V (and A): cruise L - 2 D(0, V)
        return L / V + V / A + A / J;
    const double v_a = A * A / J; // the peak speed at which A is just reached
    if (L >= v_a * (v_a / A + A / J)) {
        // reaches A, not V: the peak v solves v (v / A + A / J) = L
        const double v = 0.5 * A * (-A / J + std::sqrt(A * A / (J * J) + 4.0 * L / A));
        return 2.0 * (v / A + A / J);
    }
    const double v = std::cbrt(L * L * J / 4.0); // neither: 2 v^(3/2) / sqrt(J) = L
    return 4.0 * std::sqrt(v / J);
}

double phases_time(const std::vector<rig::JerkPhase> &phases) {
    double t = 0;
    for (const auto &p : phases)
        t += p.duration;
    return t;
}

void s_curves_match_their_closed_forms(void **) {
    const rig::PathLimits l{0.4, 2.0, 40.0}; // A^2 / J = 0.1 m/s <= V
    struct Case {
        double length;
        const char *regime;
    } cases[] = {{0.5, "reaches V"}, {0.06, "reaches A, not V"}, {0.004, "reaches neither"}};
    for (const Case &c : cases) {
        const auto phases = rig::s_curve_piece(c.length, 0.0, 0.0, l);
        const double t = phases_time(phases), expected = rest_to_rest_time(c.length, l.speed, l.accel, l.jerk);
        // Walk the phases: continuous s, v, a; within the limits; ends at rest at `length`.
        double s = 0, v = 0, a = 0, peak_v = 0, peak_a = 0;
        for (const auto &p : phases) {
            assert_true(std::fabs(p.s0 - s) < 1e-15 && std::fabs(p.v0 - v) < 1e-15 &&
                        std::fabs(p.a0 - a) < 1e-13);
            assert_true(std::fabs(p.j) <= l.jerk);
            const double T = p.duration;
            s = p.s0 + p.v0 * T + p.a0 * T * T / 2 + p.j * T * T * T / 6;
            v = p.v0 + p.a0 * T + p.j * T * T / 2;
            a = p.a0 + p.j * T;
            peak_v = std::max(peak_v, v);
            peak_a = std::max(peak_a, std::fabs(a));
        }
        std::printf("%s: L %.4g m, %zu phases, %.12f s (closed form %.12f s), peak v %.6f, a %.6f\n",
                    c.regime, c.length, phases.size(), t, expected, peak_v, peak_a);
        assert_true(std::fabs(t - expected) < 1e-9 * expected);
        assert_true(std::fabs(s - c.length) < 1e-12 && std::fabs(v) < 1e-12 && std::fabs(a) < 1e-9);
        assert_true(peak_v <= l.speed * (1 + 1e-12) && peak_a <= l.accel * (1 + 1e-12));
    }
    // Between speeds: the change's time is |dv| / A + A / J once A is reached.
    assert_true(std::fabs(rig::s_curve_time(0.1, 0.4, l) - (0.3 / 2.0 + 2.0 / 40.0)) < 1e-15);
    assert_true(std::fabs(rig::s_curve_distance(0.4, 0.1, l) - 0.25 * (0.3 / 2.0 + 2.0 / 40.0)) < 1e-15);
}

std::string jerk_task_toml(const std::string &extra_motion = "") {
    std::string toml = rig_test::paper_task_toml("g2");
    toml = edit(toml, "joint_acceleration = [11.8, 11.8, 11.8]",
                "joint_acceleration = [11.8, 11.8, 11.8]\njoint_jerk = [300, 300, 300]");
    return edit(toml, "sample_period = 0.001",
                "sample_period = 0.001\ntime_law = \"jerk-limited\"" + extra_motion);
}

// One straight line, rest to rest: the duration is the S-curve's closed form with the path
// limits the law's rule gives, computed here from joint derivatives by finite differences of
// inverse kinematics (not the planner's analytic ones).
void straight_line_takes_its_closed_form_time(void **) {
    std::string toml = edit(jerk_task_toml(), "corners = [[0.41, 0.10, 0.15], [0.28, -0.10, 0.30]]\n", "");
    toml = edit(toml, "end = [0.35, 0.00, 0.35]", "end = [0.30, 0.12, 0.30]");
    const rig::Task task = rig_test::task_from(toml);
    auto plan = rig::plan_paper(task);
    assert_true(plan.ok());
    assert_int_equal(plan->attempts, 1);
    const Vec3 a = task.waypoints[0], b = task.waypoints[1];
    const double L = (b - a).norm(), h = 1e-3;
    const Vec3 dir = (b - a) / L;
    const auto q = [&](double s) { return rig::inverse(task.arm, a + s * dir).q; };
    Vec3 m1 = Vec3::Zero(), m2 = Vec3::Zero(), m3 = Vec3::Zero();
    for (int k = 0; k <= 20000; ++k) {
        const double s = L * k / 20000.0;
        const Vec3 d1 = (q(s + h) - q(s - h)) / (2 * h);
        const Vec3 d2 = (q(s + h) - 2 * q(s) + q(s - h)) / (h * h);
        const Vec3 d3 = (q(s + 2 * h) - 2 * q(s + h) + 2 * q(s - h) - q(s - 2 * h)) / (2 * h * h * h);
        m1 = m1.cwiseMax(d1.cwiseAbs());
        m2 = m2.cwiseMax(d2.cwiseAbs());
        m3 = m3.cwiseMax(d3.cwiseAbs());
    }
    const Vec3 acc = task.accel_limit * plan->limit_factor, jerk = task.jerk_limit * plan->jerk_factor;
    double V = task.assigned_velocity * plan->speed_factor, A = 1e300, J = 1e300;
    for (int j = 0; j < 3; ++j)
        V = std::min({V, std::sqrt(0.5 * acc[j] / m2[j]), std::cbrt(0.5 * jerk[j] / m3[j])});
    for (int j = 0; j < 3; ++j)
        A = std::min({A, (acc[j] - m2[j] * V * V) / m1[j],
                      0.5 * (jerk[j] - m3[j] * V * V * V) / (3 * m2[j] * V)});
    for (int j = 0; j < 3; ++j)
        J = std::min(J, (jerk[j] - m3[j] * V * V * V - 3 * m2[j] * V * A) / m1[j]);
    const double expected = rest_to_rest_time(L, V, A, J);
    std::printf("line %.4f m: V %.6f m/s, A %.6f m/s^2, J %.6f m/s^3; duration %.9f s, closed form "
                "%.9f s (%.3g relative); jerk ratio %.5f, accel ratio %.5f\n",
                L, V, A, J, plan->law.duration, expected, plan->law.duration / expected - 1,
                plan->measures.worst_jerk_ratio(), plan->measures.worst_accel_ratio());
    assert_true(std::fabs(plan->law.duration / expected - 1) < 1e-5);
    assert_true(plan->measures.meets_limits());
}

// The taught data as the runtime reads it: joint positions through the firmware's reader.
std::vector<Vec3> read_back(const rig::Plan &plan) {
    auto bytes = rig::taught_data_bytes(plan);
    assert_true(bytes.ok());
    rig_td_reader reader;
    rig_td_reader_init(&reader);
    std::vector<Vec3> q;
    const uint8_t *data = bytes->data();
    std::size_t left = bytes->size();
    while (left > 0) {
        std::size_t used = 0;
        const rig_td_result r = rig_td_reader_feed(&reader, data, left, &used);
        assert_true(r >= 0);
        data += used;
        left -= used;
        if (r == RIG_TD_SAMPLE)
            q.push_back({reader.sample[0], reader.sample[1], reader.sample[2]});
    }
    assert_int_equal(rig_td_reader_finish(&reader), RIG_TD_COMPLETE);
    return q;
}

double distance_to_polyline(const std::vector<Vec3> &w, const Vec3 &p) {
    double best = 1e300;
    for (std::size_t i = 0; i + 1 < w.size(); ++i) {
        const Vec3 ab = w[i + 1] - w[i];
        const double t = std::clamp((p - w[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        best = std::min(best, (w[i] + t * ab - p).norm());
    }
    return best;
}

struct Ratios {
    double accel = 0, jerk = 0, speed = 0, deviation = 0;
};

// Every ratio from the read-back samples alone.
// Over the samples as the runtime plays them (held before the first and after the last).
Ratios ratios_of(const rig::Task &task, const std::vector<Vec3> &file) {
    const std::vector<Vec3> q = rig_test::as_played(file);
    Ratios r;
    const double ts = task.sample_period;
    for (std::size_t k = 0; k < q.size(); ++k) {
        const Vec3 p = rig::forward(task.arm, q[k]);
        r.deviation = std::max(r.deviation, distance_to_polyline(task.waypoints, p) / task.allowance);
        if (k >= 1)
            r.speed = std::max(r.speed, (p - rig::forward(task.arm, q[k - 1])).norm() / ts /
                                            task.assigned_velocity);
        if (k >= 1 && k + 1 < q.size())
            r.accel = std::max(r.accel, ((q[k + 1] - 2 * q[k] + q[k - 1]).cwiseAbs() / (ts * ts))
                                            .cwiseQuotient(task.accel_limit).maxCoeff());
        if (k >= 1 && k + 2 < q.size())
            r.jerk = std::max(r.jerk, ((q[k + 2] - 3 * q[k + 1] + 3 * q[k] - q[k - 1]).cwiseAbs() /
                                       (ts * ts * ts))
                                          .cwiseQuotient(task.jerk_limit).maxCoeff());
    }
    return r;
}

void random_tasks_meet_every_limit_read_back(void **) {
    constexpr int count = 200;
    rig_test::Random rnd;
    rnd.engine.seed(rig_test::seed + 12);
    Ratios worst;
    double worst_mismatch = 0, total_time = 0, worst_jerk_found = 0;
    int rejected = 0, replanned = 0, variable = 0;
    std::printf("seed %" PRIu64 ", %d tasks\n", rig_test::seed + 12, count);
    for (int i = 0; i < count;) {
        rig::Task t = rig_test::random_task(rnd);
        t.time_law = rig::TimeLawKind::jerk_limited;
        t.corner_rule = rig::CornerRule::g2;
        for (int j = 0; j < 3; ++j)
            t.jerk_limit[j] = rnd.log_uniform(20.0, 2000.0);
        t.constant_corner_speed = rnd.integer(0, 1) == 0;
        auto task = rig::check_task(t);
        if (!task) {
            ++rejected;
            continue;
        }
        auto plan = rig::plan_paper(task.value());
        if (!plan) {
            std::fprintf(stderr, "task %d refused: %s\n", i, plan.error().text().c_str());
            fail();
        }
        const std::vector<Vec3> q = read_back(plan.value());
        const Ratios r = ratios_of(task.value(), q);
        // The planner's own measures agree with these (its deviation is to the segments beside
        // each sample, an upper bound on this distance to the whole polyline).
        const rig::Measures &m = plan->measures;
        worst_mismatch = std::max({worst_mismatch, std::fabs(r.accel - m.worst_accel_ratio()),
                                   std::fabs(r.jerk - m.worst_jerk_ratio())});
        assert_true(r.deviation <= m.deviation_ratio + 1e-12);
        if (!(r.accel <= 1 && r.jerk <= 1 && r.speed <= 1 && r.deviation <= 1 &&
              !(q.front() == q[1]))) {
            std::fprintf(stderr, "task %d fails: accel %.9f jerk %.9f speed %.12f deviation %.9f\n",
                         i, r.accel, r.jerk, r.speed, r.deviation);
            fail();
        }
        worst.accel = std::max(worst.accel, r.accel);
        worst.jerk = std::max(worst.jerk, r.jerk);
        worst.speed = std::max(worst.speed, r.speed);
        worst.deviation = std::max(worst.deviation, r.deviation);
        worst_jerk_found = std::max(worst_jerk_found, r.jerk);
        total_time += plan->law.duration;
        replanned += plan->attempts > 1;
        variable += !t.constant_corner_speed;
        ++i;
    }
    std::printf("%d redrawn (not reachable), %d with variable corner speed, %d re-planned; "
                "worst accel %.6f, jerk %.6f, speed %.12f, deviation %.6f (read back); planner's "
                "measures differ by at most %.3g; total duration %.1f s\n",
                rejected, variable, replanned, worst.accel, worst.jerk, worst.speed,
                worst.deviation, worst_mismatch, total_time);
    assert_true(worst_mismatch < 1e-9);
    // The law uses its budget: some plan comes near a jerk limit.
    assert_true(worst_jerk_found > 0.5);
}

// The paper task under the jerk-limited law: both corner-speed modes plan within every limit.
void paper_task_plans_with_both_corner_speeds(void **) {
    for (const char *mode : {"constant", "variable"}) {
        const rig::Task task = rig_test::task_from(
            jerk_task_toml(std::string("\ncorner_speed = \"") + mode + "\""));
        auto plan = rig::plan_paper(task);
        assert_true(plan.ok());
        std::printf("paper task, jerk-limited (300 rad/s^3), corner speed %s: duration %.4f s, "
                    "accel %.5f, jerk %.5f, deviation %.5f, corner speeds %.4f / %.4f m/s\n",
                    mode, plan->law.duration, plan->measures.worst_accel_ratio(),
                    plan->measures.worst_jerk_ratio(), plan->measures.deviation_ratio,
                    plan->law.corners[0].speed, plan->law.corners[1].speed);
        assert_true(plan->measures.meets_limits() && plan->within_allowance());
        assert_string_equal(plan->planner.c_str(), "rig-plan/jerk-limited");
    }
}

void refusal_names(const std::string &toml, std::initializer_list<const char *> parts) {
    auto parsed = rig::parse_task(toml, "test.toml");
    assert_false(parsed.ok());
    const std::string message = parsed.error().text();
    std::printf("refused: %s\n", message.c_str());
    for (const char *part : parts)
        if (message.find(part) == std::string::npos) {
            std::fprintf(stderr, "message lacks \"%s\"\n", part);
            fail();
        }
}

void new_fields_refuse_bad_values(void **) {
    const std::string good = jerk_task_toml();
    const std::string jerk = "joint_jerk = [300, 300, 300]";
    refusal_names(edit(good, jerk, "joint_jerk = [300, -1, 300]"),
                  {"test.toml:11", "limits.joint_jerk[1]", "positive", "-1"});
    refusal_names(edit(good, jerk, "joint_jerk = [300, 300, 0]"),
                  {"test.toml:11", "limits.joint_jerk[2]", "positive", "0"});
    refusal_names(edit(good, jerk, "joint_jerk = [nan, 300, 300]"),
                  {"test.toml:11", "limits.joint_jerk[0]", "finite", "nan"});
    refusal_names(edit(good, jerk, "joint_jerk = \"fast\""),
                  {"test.toml:11", "limits.joint_jerk", "array of 3 numbers"});
    refusal_names(edit(good, jerk, "joint_jerk = [300, \"x\", 300]"),
                  {"test.toml:11", "limits.joint_jerk[1]", "number", "string"});
    refusal_names(edit(good, jerk + "\n", ""), {"test.toml:19", "motion.time_law", "limits.joint_jerk", "missing"});
    refusal_names(edit(good, "time_law = \"jerk-limited\"", "time_law = \"paper\""),
                  {"test.toml:11", "limits.joint_jerk", "only by motion.time_law"});
    refusal_names(edit(good, "time_law = \"jerk-limited\"", "time_law = \"smooth\""),
                  {"test.toml:20", "motion.time_law", "\"smooth\"", "\"jerk-limited\""});
    refusal_names(edit(good, "time_law = \"jerk-limited\"", "time_law = 3"),
                  {"test.toml:20", "motion.time_law", "string"});
    refusal_names(jerk_task_toml("\ncorner_speed = \"fast\""),
                  {"test.toml:21", "motion.corner_speed", "\"fast\"", "\"variable\""});
    refusal_names(edit(edit(good, jerk + "\n", ""), "time_law = \"jerk-limited\"", "corner_speed = \"variable\""),
                  {"test.toml:19", "motion.corner_speed", "jerk-limited"});
    refusal_names(edit(good, "rule = \"g2\"", "rule = \"tube\""),
                  {"test.toml:22", "corner.rule", "\"g2\"", "\"tube\"", "curvature"});
    // Without a rule the jerk-limited law takes g2.
    const rig::Task task = rig_test::task_from(edit(good, "rule = \"g2\"\n", ""));
    assert_true(task.corner_rule == rig::CornerRule::g2);
}

} // namespace

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(s_curves_match_their_closed_forms),
        cmocka_unit_test(straight_line_takes_its_closed_form_time),
        cmocka_unit_test(paper_task_plans_with_both_corner_speeds),
        cmocka_unit_test(new_fields_refuse_bad_values),
        cmocka_unit_test(random_tasks_meet_every_limit_read_back),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
