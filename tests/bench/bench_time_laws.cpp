// Time-law benchmark: the paper task and random tasks planned under each time law, measured
// on their samples, against the exact optimum on the same rounded path. Prints one CSV line
// per task; tests/bench/time_law_table.py runs it, runs stock python toppra on the same
// paths, and makes the table of docs/planner.md. Figures, not a test.
//
//   bench_time_laws [--tasks N] [--export DIR]
//
// "Optimum": the time-optimal law on the same path at the task's full limits (no margin) on a
// grid 5x finer (0.02 mm, arcs 0.002 mm); "optimum_coarse" the same at 0.05 mm, to show it
// has converged. --export writes DIR/task_NNN.txt per task: the limits, the
// waypoints and the joint positions every 0.1 mm along the rounded path (for toppra).

#include "plan.hpp"
#include "random_task.hpp"
#include "task_check.hpp"
#include "time_law_optimal.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

namespace {

using Clock = std::chrono::steady_clock;
using rig::Vec3;

// examples/paper_task.toml without its [servo] model: the plan itself, as the issue measured.
rig::Task paper_task() {
    auto task = rig::load_task(RIG_EXAMPLES_DIR "/paper_task.toml");
    if (!task) {
        std::fprintf(stderr, "%s\n", task.error().text().c_str());
        std::exit(1);
    }
    task->servo.reset();
    return task.value();
}

// Random tasks: the planner tests' one generator (tests/planner/random_task.hpp: rho 0.5-10 mm,
// v_a 0.05-1 m/s, limits 2-40 rad/s^2, t_s 1/2/4 ms, 3-12 waypoints, fit = "shrink"), from a
// random start point, tube corners, on the paper task's arm. Each also gets joint jerk limits
// for the jerk-limited law, log-uniform 20-2000 rad/s^3 as test_jerk_law.cpp draws them, from a
// second stream, so that the tasks are the same with or without that law.
struct RandomTasks {
    rig_test::Random random;
    rig_test::Random jerk_random{std::mt19937_64{rig_test::seed + 1}};
    const rig::Task base = paper_task();
    rig::Task next(rig::Vec3 &jerk) {
        rig_test::TaskShape shape;
        shape.random_start = true;
        shape.random_rule = false;
        for (;;) {
            const rig::Task drawn = rig_test::random_task(random, shape);
            rig::Task t = base;
            t.file = "random";
            t.arm.joint_min = drawn.arm.joint_min;
            t.waypoints = drawn.waypoints;
            t.waypoint_names = drawn.waypoint_names;
            t.allowance = drawn.allowance;
            t.assigned_velocity = drawn.assigned_velocity;
            t.accel_limit = drawn.accel_limit;
            t.sample_period = drawn.sample_period;
            t.corner_fit = drawn.corner_fit;
            if (auto checked = rig::check_task(t)) {
                for (int j = 0; j < 3; ++j)
                    jerk[j] = jerk_random.log_uniform(20.0, 2000.0);
                return checked.value();
            }
        }
    }
};

// Peak |third difference| / t_s^3 over the joints, rad/s^3.
double peak_jerk(const rig::SampledTrajectory &x) {
    double peak = 0;
    const double t3 = x.period * x.period * x.period;
    for (std::size_t k = 1; k + 2 < x.q.size(); ++k)
        peak = std::max(peak, ((x.q[k + 2] - 3.0 * x.q[k + 1] + 3.0 * x.q[k] - x.q[k - 1]).cwiseAbs() / t3)
                                  .maxCoeff());
    return peak;
}

struct Result {
    bool ok = false;
    double duration = 0, accel = 0, jerk = 0, speed = 0, deviation = 0, seconds = 0;
    int attempts = 0;
    rig::Plan plan;
};

// The jerk-limited law's task: G2 corners (which it needs), the jerk limits, and the corner
// speed left free (corner_speed = "variable"), as the time-optimal law's is.
rig::Task jerk_task(rig::Task task, const rig::Vec3 &jerk) {
    task.corner_rule = rig::CornerRule::g2;
    task.jerk_limit = jerk;
    task.constant_corner_speed = false;
    return task;
}

Result plan_with(rig::Task task, rig::TimeLawKind law) {
    task.time_law = law;
    Result r;
    const auto t0 = Clock::now();
    auto plan = rig::plan_paper(task);
    r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    if (!plan) {
        std::fprintf(stderr, "%s: refused: %s\n", task.file.c_str(), plan.error().text().c_str());
        return r;
    }
    r.ok = true;
    r.duration = plan->law.duration;
    r.accel = plan->measures.worst_accel_ratio();
    r.jerk = peak_jerk(rig::samples_of(plan.value()).value());
    r.speed = plan->measures.speed_ratio;
    r.deviation = plan->measures.deviation_ratio;
    r.attempts = plan->attempts;
    r.plan = std::move(plan.value());
    return r;
}

// The optimum on the plan's path at the task's own limits, on a fine grid.
double optimum(const rig::Task &task, const rig::PlannedPath &path, double spacing) {
    rig::TimeLawLimits limits;
    limits.accel_limit = task.accel_limit;
    limits.speed_limit = task.assigned_velocity;
    rig::PhaseGrid grid;
    grid.spacing = spacing;
    grid.curved_spacing = spacing / 10;
    auto law = rig::optimal_time_law(task.arm, path, limits, grid);
    return law ? law->duration : NAN;
}

// The rounded path as toppra gets it: joint positions every ~0.1 mm of path, each piece's
// end points included (so every junction is a grid point), and the path parameter.
void export_path(const rig::Task &task, const rig::PlannedPath &path, const std::string &file) {
    FILE *f = std::fopen(file.c_str(), "w");
    if (!f)
        return;
    std::fprintf(f, "arm %.17g %.17g %.17g\n", task.arm.L1, task.arm.L2, task.arm.L3);
    std::fprintf(f, "accel %.17g %.17g %.17g\n", task.accel_limit[0], task.accel_limit[1],
                 task.accel_limit[2]);
    std::fprintf(f, "speed %.17g\nperiod %.17g\nallowance %.17g\n", task.assigned_velocity,
                 task.sample_period, task.allowance);
    for (const Vec3 &w : task.waypoints)
        std::fprintf(f, "waypoint %.17g %.17g %.17g\n", w[0], w[1], w[2]);
    double offset = 0;
    Vec3 last_q{0, 0, 0};
    bool first = true;
    for (const rig::Piece &piece : path.pieces) {
        if (piece.length < 1e-6) { // a near-collinear corner's arc: below the spline's resolution
            offset += piece.length;
            continue;
        }
        const int n = std::max(8, static_cast<int>(std::ceil(piece.length / 1e-4)));
        for (int i = first ? 0 : 1; i <= n; ++i) {
            const double s = piece.length * i / n;
            const rig::IkResult ik = rig::inverse(task.arm, rig::piece_point(path, piece, s));
            const Vec3 q = first ? ik.q : rig::unwrap_near(ik.q, last_q);
            std::fprintf(f, "q %.17g %.17g %.17g %.17g\n", offset + s, q[0], q[1], q[2]);
            last_q = q;
            first = false;
        }
        offset += piece.length;
    }
    std::fclose(f);
}

void print_result(const char *law, const Result &r, double opt) {
    std::printf(",%s_duration=%.9g,%s_ratio_to_optimum=%.9g,%s_accel=%.9g,%s_jerk=%.6g,"
                "%s_speed=%.12g,%s_deviation=%.9g,%s_attempts=%d,%s_seconds=%.6g",
                law, r.duration, law, r.duration / opt, law, r.accel, law, r.jerk, law, r.speed,
                law, r.deviation, law, r.attempts, law, r.seconds);
}

} // namespace

int main(int argc, char **argv) {
    int tasks = 100, converge = -2;
    std::string export_dir;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--tasks"))
            tasks = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--converge"))
            converge = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--export"))
            export_dir = argv[i + 1];
    }
    RandomTasks random;
    for (int i = -1; i < tasks; ++i) {
        rig::Vec3 jerk{300, 300, 300}; // the paper task's, as in test_jerk_law.cpp
        const rig::Task task = i < 0 ? random.base : random.next(jerk);
        const Result paper = plan_with(task, rig::TimeLawKind::paper);
        const Result optimal = plan_with(task, rig::TimeLawKind::time_optimal);
        if (!paper.ok || !optimal.ok)
            continue;
        const rig::Task jerk_limited = jerk_task(task, jerk);
        const Result jerk_plan = plan_with(jerk_limited, rig::TimeLawKind::jerk_limited);
        if (i == converge) { // the optimum on ever finer grids, and the minimum-interval effect
            for (const double h : {0.4e-3, 0.2e-3, 0.1e-3, 0.05e-3, 0.02e-3, 0.01e-3, 0.005e-3})
                std::printf("%s spacing %.3g mm: optimum %.9f s\n", task.file.c_str(), h * 1e3,
                            optimum(task, optimal.plan.path, h));
            for (const rig::Piece &p : optimal.plan.path.pieces)
                std::printf("piece %s length %.6g mm\n", p.is_arc ? "arc" : "line", p.length * 1e3);
            return 0;
        }
        const auto t0 = Clock::now();
        const double opt = optimum(task, optimal.plan.path, 0.02e-3);
        const double opt_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        const double coarse = optimum(task, optimal.plan.path, 0.05e-3);
        const std::string name = i < 0 ? "paper" : "random_" + std::to_string(i);
        std::printf("task=%s,corners=%zu,length=%.6g,period=%.6g,optimum=%.9g,optimum_coarse=%.9g,"
                    "optimum_seconds=%.6g",
                    name.c_str(), task.waypoints.size() - 2, optimal.plan.path.length(),
                    task.sample_period, opt, coarse, opt_seconds);
        print_result("paper", paper, opt);
        print_result("optimal", optimal, opt);
        // The jerk-limited law on its own (G2) path, against the optimum there (accelerations
        // only: a lower bound no jerk-limited law reaches), and its jerk against its limits.
        if (jerk_plan.ok) {
            const double jerk_opt = optimum(jerk_limited, jerk_plan.plan.path, 0.02e-3);
            print_result("jerk", jerk_plan, jerk_opt);
            std::printf(",jerk_jerk_ratio=%.9g",
                        jerk_plan.plan.measures.jerk_ratio.maxCoeff());
        } else {
            std::printf(",jerk_refused=1");
        }
        std::printf("\n");
        std::fflush(stdout);
        if (!export_dir.empty())
            export_path(task, optimal.plan.path, export_dir + "/" + name + ".txt");
    }
    return 0;
}
