// Property test over random reachable tasks (fixed seed, printed): every plan meets every
// limit on its sampled data, starts and ends at rest at the given points, and progresses
// along the path without going back. The worst case found is printed.
//
// The accelerations are judged twice: by the planner's own measure(), and independently of
// it on what the servo will get: the taught data is written to a file, read back through the
// firmware's C reader (rig_td_reader_feed, in odd-sized chunks), and the second differences
// of the samples read are checked there against the task's limits.

#include "plan.hpp"
#include "random_task.hpp"

#include <array>
#include <cinttypes>
#include <cmath>
#include <random>
#include <vector>
#include "test_support.hpp" // last: see there

using rig::Vec3;
using rig_test::Random;
using rig_test::random_task;
using rig_test::seed;

namespace {

constexpr int task_count = 300;

// Arc length along the objective polyline of p's projection onto the nearer of its segments.
double progress(const rig::PlannedPath &path, const std::vector<double> &segment_start,
                const std::array<int, 2> &near, const Vec3 &p) {
    double best_d = 1e9, best_l = 0;
    for (int seg : near) {
        if (seg < 0)
            continue;
        const Vec3 a = path.waypoints[static_cast<std::size_t>(seg)];
        const Vec3 b = path.waypoints[static_cast<std::size_t>(seg) + 1];
        const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        const double d = (a + t * (b - a) - p).norm();
        if (d < best_d) {
            best_d = d;
            best_l = segment_start[static_cast<std::size_t>(seg)] + t * (b - a).norm();
        }
    }
    return best_l;
}

struct Worst {
    double accel = 0, speed = 0, deviation = 0, endpoint = 0, backstep = 0;
    double file_accel = 0, file_vs_measure = 0; // from the file read back; its gap to measure()
    int accel_task = -1;
    std::string accel_text;
};

void check_plan(const rig::Task &task, const rig::Plan &plan,
                const rig::SampledTrajectory &samples, int index, Worst &worst) {
    const rig::Measures &m = plan.measures;
    const auto &q = samples.q;
    const auto &p = samples.p;
    const double endpoint = std::max((p.front() - task.waypoints.front()).norm(),
                                     (p.back() - task.waypoints.back()).norm());
    std::vector<double> segment_start{0};
    for (std::size_t i = 0; i + 1 < task.waypoints.size(); ++i)
        segment_start.push_back(segment_start.back() + (task.waypoints[i + 1] - task.waypoints[i]).norm());
    double backstep = 0, last = 0;
    for (std::size_t k = 0; k < q.size(); ++k) {
        const double l = progress(plan.path, segment_start, samples.near_segments[k], p[k]);
        if (k > 0) {
            backstep = std::max(backstep, last - l);
            assert_true(samples.s[k] >= samples.s[k - 1]);
        }
        last = l;
    }
    if (m.worst_accel_ratio() > worst.accel) {
        worst.accel = m.worst_accel_ratio();
        worst.accel_task = index;
        char buf[300];
        std::snprintf(buf, sizeof buf,
                      "task %d: %zu waypoints, rho %.3g mm, v_a %.3g m/s, limits %.3g/%.3g/%.3g "
                      "rad/s^2, t_s %.0f ms, %d attempt(s), duration %.3f s",
                      index, task.waypoints.size(), task.allowance * 1e3, task.assigned_velocity,
                      task.accel_limit[0], task.accel_limit[1], task.accel_limit[2],
                      task.sample_period * 1e3, plan.attempts, plan.law.duration);
        worst.accel_text = buf;
    }
    worst.speed = std::max(worst.speed, m.speed_ratio);
    worst.deviation = std::max(worst.deviation, m.deviation_ratio);
    worst.endpoint = std::max(worst.endpoint, endpoint);
    worst.backstep = std::max(worst.backstep, backstep);
    // No repeated sample at the start (the first step is the first t_s of motion); the holds
    // at both ends are checked on the file below.
    if (!(m.meets_limits() && plan.within_allowance() && endpoint < 1e-12 && !(q[0] == q[1]) &&
          backstep < 1e-9)) {
        std::fprintf(stderr, "task %d fails: accel %.9f speed %.9f deviation %.9f endpoint %.3g backstep %.3g\n",
                     index, m.worst_accel_ratio(), m.speed_ratio, m.deviation_ratio, endpoint, backstep);
        fail();
    }
}

// The plan as the servo gets it: written to a file, read back through the C reader.
std::vector<std::array<double, 3>> read_back(const rig::Plan &plan, rig_td_header &header) {
    auto bytes = rig::taught_data_bytes(plan);
    assert_true(static_cast<bool>(bytes));
    const char *path = "test_planner_property.rtd";
    std::FILE *out = std::fopen(path, "wb");
    assert_non_null(out);
    assert_int_equal(std::fwrite(bytes->data(), 1, bytes->size(), out), bytes->size());
    assert_int_equal(std::fclose(out), 0);

    std::FILE *in = std::fopen(path, "rb");
    assert_non_null(in);
    static rig_td_reader reader; // large: not on the stack
    rig_td_reader_init(&reader);
    std::vector<std::array<double, 3>> samples;
    std::uint8_t chunk[997]; // odd, so samples and CRCs straddle the chunks
    std::size_t got;
    while ((got = std::fread(chunk, 1, sizeof chunk, in)) > 0) {
        std::size_t at = 0;
        while (at < got || rig_td_reader_pending(&reader) > 0) {
            std::size_t consumed = 0;
            const rig_td_result r = rig_td_reader_feed(&reader, chunk + at, got - at, &consumed);
            at += consumed;
            if (r < 0) {
                std::fprintf(stderr, "reading the plan back: %s\n", rig_td_result_text(r));
                fail();
            }
            if (r == RIG_TD_SAMPLE)
                samples.push_back({reader.sample[0], reader.sample[1], reader.sample[2]});
            if (r == RIG_TD_NEED_MORE)
                break;
        }
    }
    std::fclose(in);
    assert_int_equal(rig_td_reader_finish(&reader), RIG_TD_COMPLETE);
    header = reader.header;
    return samples;
}

// The limits, on the samples read back: every |q[k+1] - 2 q[k] + q[k-1]| / T^2 within the
// task's qdd_j^max (and within what the header claims), across the holds at both ends as the
// runtime plays them (so from rest and to rest), and the samples the planner measured (made again).
// Returns the worst ratio to the limit.
double check_file(const rig::Task &task, const rig::Plan &plan,
                  const rig::SampledTrajectory &samples, int index, Worst &worst) {
    rig_td_header header;
    const auto file = read_back(plan, header);
    const auto q = rig_test::as_played(file, 1);
    assert_int_equal(header.joint_count, 3);
    assert_int_equal(file.size(), plan.sample_count);
    assert_int_equal(header.sample_count, file.size());
    assert_int_equal(header.period_ns, std::llround(task.sample_period * 1e9));
    const double period = header.period_ns * 1e-9;
    double ratio = 0;
    for (int j = 0; j < 3; ++j) {
        assert_true(header.accel_limit[j] <= task.accel_limit[j]);
        double peak = 0;
        for (std::size_t k = 1; k + 1 < q.size(); ++k)
            peak = std::max(peak, std::fabs(q[k + 1][j] - 2 * q[k][j] + q[k - 1][j]) / (period * period));
        ratio = std::max(ratio, peak / task.accel_limit[j]);
        worst.file_vs_measure = std::max(worst.file_vs_measure,
                                         std::fabs(peak - plan.measures.peak_accel[j]) / task.accel_limit[j]);
        if (peak > header.accel_limit[j]) {
            std::fprintf(stderr, "task %d, joint %d: %.9g rad/s^2 in the file, over its claimed %.9g\n",
                         index, j + 1, peak, header.accel_limit[j]);
            fail();
        }
    }
    for (std::size_t k = 0; k < file.size(); ++k)
        for (int j = 0; j < 3; ++j)
            assert_true(file[k][j] == samples.q[k][j]);
    worst.file_accel = std::max(worst.file_accel, ratio);
    return ratio;
}

// Plans `count` random tasks with `options`; returns how many needed more than one plan.
int plan_random_tasks(const rig::PaperOptions &options, int count) {
    std::printf("seed %" PRIu64 ", %d tasks, initial margin %.3g, knot spacing %.3g mm\n", seed,
                count, options.initial_margin, options.knot_spacing * 1e3);
    Random rnd;
    Worst worst;
    int rejected = 0, replanned = 0;
    for (int i = 0; i < count;) {
        auto task = rig::check_task(random_task(rnd));
        if (!task) {
            ++rejected; // not a reachable task: draw another
            continue;
        }
        auto plan = rig::plan_paper(task.value(), options);
        if (!plan) {
            std::fprintf(stderr, "task %d refused: %s\n", i, plan.error().text().c_str());
            fail();
        }
        replanned += plan->attempts > 1;
        // The plan's samples made again (the planner holds none): the ones it measured.
        const rig::SampledTrajectory samples = rig::samples_of(plan.value()).value();
        check_plan(task.value(), plan.value(), samples, i, worst);
        assert_true(check_file(task.value(), plan.value(), samples, i, worst) <= 1.0);
        ++i;
    }
    std::printf("%d drawn tasks were not reachable and were redrawn; %d needed more than one plan\n",
                rejected, replanned);
    std::printf("worst peak |qdd|/limit %.9f (%s)\n", worst.accel, worst.accel_text.c_str());
    std::printf("read back through the C reader: worst peak |qdd|/limit %.9f; largest gap to "
                "measure() %.3g of the limit\n", worst.file_accel, worst.file_vs_measure);
    std::printf("worst speed/v_a %.12f, deviation/rho %.9f, end-point error %.3g m, backstep %.3g m\n",
                worst.speed, worst.deviation, worst.endpoint, worst.backstep);
    return replanned;
}

void random_tasks_meet_every_limit_on_their_samples(void **) {
    plan_random_tasks(rig::PaperOptions{}, task_count);
}

// The guarantee does not rest on the margin: with none, and knots ten times coarser, some
// plans overshoot between knots; the planner must measure that and re-plan them within limits.
void replanning_brings_overshooting_plans_within_limits(void **) {
    rig::PaperOptions options;
    options.initial_margin = 0.0;
    options.knot_spacing = 5e-3;
    const int replanned = plan_random_tasks(options, 100);
    assert_true(replanned > 0); // the loop was exercised, not only the margin
}

} // namespace

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(random_tasks_meet_every_limit_on_their_samples),
        cmocka_unit_test(replanning_brings_overshooting_plans_within_limits),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
