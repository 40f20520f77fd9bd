// Planner benchmark: how long the paper task and a long path (hundreds of corners) take to
// plan, stage by stage. Prints figures; not a test (no pass/fail on time).
#include "plan.hpp"
#include "task_check.hpp"
#include "task_file.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

rig::Task paper_task() {
    rig::Task t;
    t.file = "paper";
    t.robot_model = "rig-default-3r";
    t.arm.joint_min = {-2.8, -0.5, 0.2};
    t.arm.joint_max = {2.8, 1.5, 2.8};
    t.waypoints = {{0.35, 0.00, 0.10}, {0.41, 0.10, 0.15}, {0.28, -0.10, 0.30}, {0.35, 0.00, 0.35}};
    t.waypoint_names = {"path.start", "path.corners[0]", "path.corners[1]", "path.end"};
    t.accel_limit = {11.8, 11.8, 11.8};
    t.allowance = 0.004;
    t.assigned_velocity = 0.4;
    t.sample_period = 0.001;
    return t;
}

// A zig-zag of `corners` corners over the front of the workspace.
rig::Task long_task(int corners) {
    rig::Task t = paper_task();
    t.file = "zigzag";
    t.waypoints.clear();
    t.waypoint_names.clear();
    for (int i = 0; i < corners + 2; ++i) {
        const double a = -0.6 + 1.2 * i / (corners + 1);
        const double r = i % 2 ? 0.40 : 0.33;
        const double z = 0.15 + 0.1 * std::sin(i * 0.37);
        t.waypoints.push_back({r * std::cos(a), r * std::sin(a), z});
        t.waypoint_names.push_back("w" + std::to_string(i));
    }
    t.corner_fit = rig::CornerFit::shrink;
    return t;
}

void bench(const char *name, const rig::Task &raw, int repeats) {
    auto task = rig::check_task(raw);
    if (!task) {
        std::printf("%s: refused: %s\n", name, task.error().text().c_str());
        return;
    }
    double best = 1e9, best_conv = 1e9;
    rig::Expected<rig::Plan> plan = rig::Error{};
    for (int i = 0; i < repeats; ++i) {
        const auto t0 = Clock::now();
        plan = rig::plan_paper(task.value());
        best = std::min(best, seconds_since(t0));
        const auto t1 = Clock::now();
        auto conv = rig::plan_conventional(task.value());
        best_conv = std::min(best_conv, seconds_since(t1));
    }
    if (!plan) {
        std::printf("%s: %s\n", name, plan.error().text().c_str());
        return;
    }
    std::printf("%-22s %4zu corners, path %.3f m, %7zu samples, duration %8.3f s: paper %.4f s "
                "(%d plan(s)), conventional %.4f s\n",
                name, plan->path.corners.size(), plan->path.length(), plan->sample_count,
                plan->law.duration, best, plan->attempts, best_conv);
}

} // namespace

int main() {
    std::printf("rig planner benchmark (best of a few runs; build type matters: use Release)\n");
    bench("paper task", paper_task(), 5);
    bench("zig-zag, 100 corners", long_task(100), 2);
    bench("zig-zag, 500 corners", long_task(500), 1);
    return 0;
}
