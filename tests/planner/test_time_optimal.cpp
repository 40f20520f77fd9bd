// The time-optimal time law (time_law_optimal.hpp, task file motion.time_law):
// - known answers: a joint-space line, where the optimum is bang-bang with a velocity cap in
//   closed form;
// - a property test over random tasks, judged on the taught data read back through the
//   firmware's reader, not on the planner's own measure();
// - never slower than the paper's law on the same path;
// - refusals of the new key.

#include "random_task.hpp"
#include "time_law_optimal.hpp"

#include <cinttypes>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <unistd.h>
#include "test_support.hpp" // last: see there

using rig::Vec3;

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// ---- Known answers --------------------------------------------------------------------

// A straight line in joint space, q(s) = q0 + dir s: q' = dir, q'' = 0. Joint j's
// acceleration is dir_j sdd and its velocity dir_j sd, so the fastest motion from rest to rest
// accelerates at a = min_j a_j / |dir_j| up to v = min(v_cap, min_j qd_j / |dir_j|), cruises,
// and brakes at a: T = L / v + v / a, or 2 sqrt(L / a) when the line is too short to reach v.
double bang_bang_time(double length, double a, double v) {
    return length >= v * v / a ? length / v + v / a : 2.0 * std::sqrt(length / a);
}

struct JointLine {
    Vec3 dir;
    Vec3 accel, velocity;
    double speed_cap;
    double a() const {
        double best = inf;
        for (int j = 0; j < 3; ++j)
            if (dir[j] != 0.0)
                best = std::min(best, accel[j] / std::fabs(dir[j]));
        return best;
    }
    double v() const {
        double best = speed_cap;
        for (int j = 0; j < 3; ++j)
            if (dir[j] != 0.0)
                best = std::min(best, velocity[j] / std::fabs(dir[j]));
        return best;
    }
};

double solve_joint_line(const JointLine &line, const std::vector<rig::PhasePiece> &pieces) {
    const rig::PhaseDerivatives derivatives = [&](std::size_t, double) {
        return rig::Expected<rig::PathDerivatives>(rig::PathDerivatives{line.dir, Vec3::Zero()});
    };
    auto law = rig::phase_plane_time_law(pieces, derivatives, line.accel, line.velocity);
    if (!law) {
        std::fprintf(stderr, "refused: %s\n", law.error().text().c_str());
        fail();
    }
    return law->duration;
}

rig::PhasePiece piece(int index, double length, double speed_cap) {
    rig::PhasePiece p;
    p.piece = index;
    p.length = length;
    p.speed_limit = speed_cap;
    return p;
}

void joint_line_matches_the_closed_form_optimum(void **) {
    struct Case {
        const char *what;
        JointLine line;
        double length;
    };
    const Vec3 dir = Vec3{0.3, -0.8, 0.52}.normalized();
    const Case cases[] = {
        {"trapezoid, the speed cap binds", {dir, {11.8, 11.8, 11.8}, {inf, inf, inf}, 0.4}, 0.25},
        {"trapezoid, joint 2's velocity limit binds", {dir, {11.8, 5, 20}, {1, 0.2, 1}, 0.4}, 0.25},
        {"triangle, too short to reach the cap", {dir, {2, 3, 4}, {inf, inf, inf}, 1.0}, 0.02},
        {"single joint", {{0, 0, 1}, {1, 1, 3}, {1, 1, 0.5}, 10.0}, 1.2},
    };
    for (const Case &c : cases) {
        const double exact = bang_bang_time(c.length, c.line.a(), c.line.v());
        const double got = solve_joint_line(c.line, {piece(0, c.length, c.line.speed_cap)});
        // The switch from accelerating to braking falls inside a grid interval, whose
        // constant u is a hair slower than the corner of the bang-bang profile.
        std::printf("%s: closed form %.9f s, time law %.9f s, ratio %.3g\n", c.what, exact, got,
                    got / exact - 1.0);
        assert_true(got >= exact * (1.0 - 1e-12));
        assert_true(got <= exact * (1.0 + 2e-6));
    }
}

// The same line cut into pieces gives the same time (junctions cost nothing where nothing
// jumps); an exact stop between them gives the two motions' times plus the dwell.
void joint_line_pieces_and_exact_stops(void **) {
    const JointLine line{Vec3{1, 2, 2} / 3.0, {11.8, 11.8, 11.8}, {inf, 0.3, inf}, 0.5};
    const double whole = bang_bang_time(0.3, line.a(), line.v());
    const double cut = solve_joint_line(line, {piece(0, 0.1, 0.5), piece(1, 0.013, 0.5),
                                               piece(2, 0.187, 0.5)});
    std::printf("whole %.9f s, in three pieces %.9f s\n", whole, cut);
    assert_true(std::fabs(cut / whole - 1.0) < 2e-6);

    std::vector<rig::PhasePiece> stopped{piece(0, 0.1, 0.5), piece(2, 0.2, 0.5)};
    stopped[0].rest_at_end = true;
    stopped[0].dwell_at_end = 0.25;
    const double expected = bang_bang_time(0.1, line.a(), line.v()) +
                            bang_bang_time(0.2, line.a(), line.v()) + 0.25;
    const double got = solve_joint_line(line, stopped);
    std::printf("with an exact stop: closed form %.9f s, time law %.9f s\n", expected, got);
    assert_true(got >= expected * (1.0 - 1e-12) && got <= expected * (1.0 + 2e-6));
}

// ---- Random tasks ---------------------------------------------------------------------

constexpr std::uint64_t seed = 20261215;
using rig_test::Random;

// A reachable-looking polyline with random limits (joint velocity limits in half of them);
// one task in three changes its speed and allowance along the path (as a program's F and
// G64 P / G61 do), with some exact stops.
rig::Task shaped_task(Random &rnd) {
    rig_test::TaskShape shape;
    shape.max_waypoints = 10;
    shape.random_start = true;
    shape.random_rule = false;
    rig::Task t = rig_test::random_task(rnd, shape);
    const int n = static_cast<int>(t.waypoints.size());
    if (rnd.integer(0, 1) == 0) // joint velocity limits for half of them, often binding
        for (int j = 0; j < 3; ++j)
            t.velocity_limit[j] = rnd.log_uniform(0.1, 3.0);
    if (rnd.integer(0, 2) == 0) {
        double v_max = 0, rho_max = 0;
        for (int i = 0; i + 1 < n; ++i) {
            t.segment_velocity.push_back(rnd.log_uniform(0.05, 1.0));
            v_max = std::max(v_max, t.segment_velocity.back());
        }
        for (int c = 0; c + 2 < n; ++c) {
            t.corner_rho.push_back(rnd.integer(0, 4) == 0 ? 0.0 : rnd.uniform(0.5e-3, 10e-3));
            rho_max = std::max(rho_max, t.corner_rho.back());
        }
        t.assigned_velocity = v_max;
        t.allowance = rho_max > 0 ? rho_max : 1e-3;
    }
    return t;
}

// The next reachable random task, checked.
rig::Task next_task(Random &rnd) {
    for (;;)
        if (auto task = rig::check_task(shaped_task(rnd)))
            return task.value();
}

double distance_to_polyline(const std::vector<Vec3> &w, const Vec3 &p) {
    double best = inf;
    for (std::size_t i = 0; i + 1 < w.size(); ++i) {
        const Vec3 ab = w[i + 1] - w[i];
        const double t = std::clamp((p - w[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        best = std::min(best, (w[i] + t * ab - p).norm());
    }
    return best;
}

struct Judged {
    double accel = 0, velocity = 0, speed = 0, deviation = 0, endpoint = 0;
    std::size_t samples = 0;
};

// Writes the plan's files, reads plan.rtd back through the firmware's reader and measures the
// samples there: second differences against the limits the file claims (the task's), first
// differences against the task's joint velocity limits, speed
// from forward kinematics against the highest v_a, distance to the objective polyline
// against the largest rho, and the end points.
Judged judge_written_plan(const rig::Task &task, const rig::Plan &plan, const std::string &dir) {
    std::filesystem::create_directories(dir);
    auto written = rig::write_outputs(plan, dir);
    if (!written) {
        std::fprintf(stderr, "write: %s\n", written.error().text().c_str());
        fail();
    }
    std::ifstream in(dir + "/plan.rtd", std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
    rig_td_reader reader;
    rig_td_reader_init(&reader);
    std::vector<Vec3> q;
    double period = 0;
    Vec3 claimed{0, 0, 0};
    const uint8_t *data = bytes.data();
    std::size_t left = bytes.size();
    while (left > 0) {
        std::size_t used = 0;
        const rig_td_result r = rig_td_reader_feed(&reader, data, left, &used);
        data += used;
        left -= used;
        assert_true(r >= 0);
        if (r == RIG_TD_HEADER) {
            period = reader.header.period_ns * 1e-9;
            claimed = {reader.header.accel_limit[0], reader.header.accel_limit[1],
                       reader.header.accel_limit[2]};
            assert_string_equal(reader.header.planner, "rig-plan/time-optimal");
        }
        if (r == RIG_TD_SAMPLE)
            q.push_back({reader.sample[0], reader.sample[1], reader.sample[2]});
    }
    assert_int_equal(rig_td_reader_finish(&reader), RIG_TD_COMPLETE);
    assert_true(claimed == task.accel_limit);
    Judged j;
    j.samples = q.size();
    for (std::size_t k = 1; k + 1 < q.size(); ++k)
        j.accel = std::max(j.accel, ((q[k + 1] - 2.0 * q[k] + q[k - 1]).cwiseAbs() /
                                     (period * period)).cwiseQuotient(claimed).maxCoeff());
    for (std::size_t k = 1; k < q.size(); ++k)
        j.velocity = std::max(j.velocity, ((q[k] - q[k - 1]).cwiseAbs() / period)
                                              .cwiseQuotient(task.velocity_limit).maxCoeff());
    std::vector<Vec3> p;
    for (const Vec3 &qk : q)
        p.push_back(rig::forward(task.arm, qk));
    for (std::size_t k = 1; k < p.size(); ++k)
        j.speed = std::max(j.speed, (p[k] - p[k - 1]).norm() / period / task.assigned_velocity);
    for (const Vec3 &pk : p)
        j.deviation = std::max(j.deviation, distance_to_polyline(task.waypoints, pk) / task.allowance);
    j.endpoint = std::max((p.front() - task.waypoints.front()).norm(),
                          (p.back() - task.waypoints.back()).norm());
    return j;
}

void random_tasks_meet_every_limit_on_the_written_samples(void **) {
    constexpr int count = 200;
    std::printf("seed %" PRIu64 ", %d tasks\n", seed, count);
    Random rnd;
    rnd.engine.seed(seed);
    const std::string dir = (std::filesystem::temp_directory_path() /
                             ("rig-topt-" + std::to_string(::getpid()))).string();
    Judged worst;
    int replanned = 0, with_stops = 0;
    for (int i = 0; i < count; ++i) {
        rig::Task task = next_task(rnd);
        task.time_law = rig::TimeLawKind::time_optimal;
        auto plan = rig::plan_paper(task);
        if (!plan) {
            std::fprintf(stderr, "task %d refused: %s\n", i, plan.error().text().c_str());
            fail();
        }
        replanned += plan->attempts > 1;
        for (const rig::Corner &c : plan->path.corners)
            with_stops += c.exact_stop;
        const Judged j = judge_written_plan(task, plan.value(), dir);
        // The planner's own measure must agree that the plan is within its limits (per
        // segment and per corner, which the judge above bounds by the largest).
        if (!(j.accel <= 1.0 && j.velocity <= 1.0 && j.speed <= 1.0 && j.deviation <= 1.0 &&
              j.endpoint < 1e-12 && plan->measures.meets_limits() && plan->within_allowance())) {
            std::fprintf(stderr, "task %d: accel %.9f velocity %.9f speed %.12f deviation %.9f "
                                 "endpoint %.3g\n",
                         i, j.accel, j.velocity, j.speed, j.deviation, j.endpoint);
            fail();
        }
        worst.accel = std::max(worst.accel, j.accel);
        worst.velocity = std::max(worst.velocity, j.velocity);
        worst.speed = std::max(worst.speed, j.speed);
        worst.deviation = std::max(worst.deviation, j.deviation);
        worst.endpoint = std::max(worst.endpoint, j.endpoint);
    }
    std::filesystem::remove_all(dir);
    std::printf("read back from plan.rtd: worst |qdd|/limit %.9f, |qd|/limit %.9f, speed/v_a "
                "%.12f, deviation/rho %.9f, end-point error %.3g m; %d exact stops; %d tasks "
                "re-planned\n",
                worst.accel, worst.velocity, worst.speed, worst.deviation, worst.endpoint,
                with_stops, replanned);
    // The law plans with limits x 0.999 and meets them between its grid points too, so the
    // samples come close to the limits but not over them.
    assert_true(worst.accel > 0.998);
    assert_true(worst.velocity > 0.99); // the velocity limits bound some of the tasks
}

void time_optimal_is_never_slower_than_the_paper_law(void **) {
    constexpr int count = 100;
    Random rnd;
    rnd.engine.seed(seed);
    double worst = 0, best = inf, sum = 0;
    for (int i = 0; i < count; ++i) {
        rig::Task task = next_task(rnd);
        auto paper = rig::plan_paper(task);
        task.time_law = rig::TimeLawKind::time_optimal;
        auto optimal = rig::plan_paper(task);
        assert_true(paper.ok() && optimal.ok());
        const double ratio = optimal->law.duration / paper->law.duration;
        if (ratio > 1.0) {
            std::fprintf(stderr, "task %d: time-optimal %.9f s, paper %.9f s\n", i,
                         optimal->law.duration, paper->law.duration);
            fail();
        }
        worst = std::max(worst, ratio);
        best = std::min(best, ratio);
        sum += ratio;
    }
    std::printf("%d tasks: time-optimal / paper duration from %.4f to %.6f, mean %.4f\n", count,
                best, worst, sum / count);
}

// ---- The task file key ----------------------------------------------------------------

void time_law_key_is_read_and_refused_when_bad(void **) {
    const std::string good = rig_test::paper_task_toml();
    const std::string at = "sample_period = 0.001\n";
    const rig::Task paper = rig_test::task_from(good);
    assert_true(paper.time_law == rig::TimeLawKind::paper);
    const rig::Task optimal =
        rig_test::task_from(rig_test::edit(good, at, at + "time_law = \"time-optimal\"\n"));
    assert_true(optimal.time_law == rig::TimeLawKind::time_optimal);
    assert_true(rig_test::task_from(rig_test::edit(good, at, at + "time_law = \"paper\"\n"))
                    .time_law == rig::TimeLawKind::paper);
    struct Bad {
        const char *value, *message;
    };
    const Bad bad[] = {
        {"\"fastest\"", "must be \"paper\", \"time-optimal\" or \"jerk-limited\", found \"fastest\""},
        {"\"\"", "must be \"paper\", \"time-optimal\" or \"jerk-limited\", found \"\""},
        {"1", "must be a string, found a number"},
        {"nan", "must be a string, found a number"},
        {"true", "must be a string, found a boolean"},
    };
    // The line the key is put on: the one after sample_period.
    const std::string before = good.substr(0, good.find(at) + at.size());
    const int line = 1 + static_cast<int>(std::count(before.begin(), before.end(), '\n'));
    const std::string prefix = "test.toml:" + std::to_string(line) + ": motion.time_law: ";
    for (const Bad &b : bad) {
        auto parsed = rig::parse_task(rig_test::edit(good, at, at + "time_law = " + b.value + "\n"),
                                      "test.toml");
        assert_false(parsed.ok());
        const std::string text = parsed.error().text();
        std::printf("%s\n", text.c_str());
        assert_true(text.rfind(prefix, 0) == 0);
        assert_true(text.find(b.message) != std::string::npos);
    }
}

} // namespace

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(joint_line_matches_the_closed_form_optimum),
        cmocka_unit_test(joint_line_pieces_and_exact_stops),
        cmocka_unit_test(time_law_key_is_read_and_refused_when_bad),
        cmocka_unit_test(time_optimal_is_never_slower_than_the_paper_law),
        cmocka_unit_test(random_tasks_meet_every_limit_on_the_written_samples),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
