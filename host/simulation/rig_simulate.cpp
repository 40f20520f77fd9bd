// rig-simulate: plays a taught-data file through the firmware's runtime core on the
// simulated servos of a device file, and measures the realized motion against the plan and
// the task's objective path. Writes DIR/simulation.csv, .txt and .json.
// Exit status: 0 the plan played to DONE, 1 the runtime faulted, 2 refused input.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>

#include <CLI/CLI.hpp>

#include "cli_checks.hpp"
#include "closed_loop.hpp"
#include "file_checks.hpp"
#include "plan_player.hpp"
#include "motion_metrics.hpp"
#include "simulation_report.hpp"
#include "task_check.hpp"

static int simulate_main(int argc, char **argv)
{
    CLI::App app{"Simulate a plan on a device's servos and measure the realized motion"};
    std::string task_path, plan_path, device_path, out_dir, label;
    bool accept_plan_limits = false;
    std::string compensator;
    double settle = 0.3;
    app.add_option("--task", task_path, "task file (TOML): the objective path and allowance")->required();
    app.add_option("--plan", plan_path, "taught-data file")->required();
    app.add_option("--device", device_path, "device file (TOML)")->required();
    app.add_option("--out-dir", out_dir, "where to write simulation.csv/.txt/.json")->required();
    app.add_option("--label", label, "name of this run in the reports");
    app.add_option("--compensator", compensator, "override the device file's compensator for every joint")
        ->check(CLI::IsMember({"off", "pole-zero", "preview-inverse"}));
    app.add_flag("--accept-plan-limits", accept_plan_limits,
                 "comparison only: raise the device's acceleration limits to what the plan "
                 "claims, so that a plan a device would refuse (the conventional one) can be "
                 "simulated");
    app.add_option("--settle", settle, "seconds simulated after the last sample")->check(rig::finite_range(0.0, 10.0));
    if (auto status = rig::parse_command_line(app, argc, argv, 2)) return *status;
    // Before the simulation runs: where its results go, and that they overwrite no input.
    const char *names[] = {"simulation.csv", "simulation.txt", "simulation.json"};
    std::string unusable = rig::output_dir_problem(out_dir, "--out-dir");
    if (unusable.empty()) {
        std::vector<std::string> outputs;
        for (const char *name : names) {
            outputs.push_back(out_dir + "/" + name);
            outputs.push_back(out_dir + "/" + name + ".partial");
        }
        unusable = rig::overwrite_problem(outputs, {task_path, plan_path, device_path});
    }
    if (!unusable.empty()) {
        std::fprintf(stderr, "rig-simulate: %s\n", unusable.c_str());
        return 2;
    }

    // load_task: checked, and with [path] gcode the program read (docs/gcode.md).
    rig::Expected<rig::Task> task = rig::load_task(task_path);
    if (!task) {
        std::fprintf(stderr, "rig-simulate: %s\n", task.error().text().c_str());
        return 2;
    }
    std::string error;
    std::optional<rig::DeviceFile> device = rig::load_device_file(device_path, error);
    if (!device) {
        std::fprintf(stderr, "rig-simulate: %s\n", error.c_str());
        return 2;
    }
    rig::TaughtData plan;
    if (!rig::read_taught_data(plan_path, plan, error)) {
        std::fprintf(stderr, "rig-simulate: %s\n", error.c_str());
        return 2;
    }
    if (accept_plan_limits) {
        for (int j = 0; j < device->device.joint_count && j < plan.header.joint_count; j++) {
            double &limit = device->device.joint[j].accel_limit;
            limit = std::max(limit, plan.header.accel_limit[j]);
        }
    }
    std::string mismatch =
        rig::describe_device_mismatch(plan.header, rig::device_expectation(device->device));
    if (plan.joints() != 3) mismatch = "the paper's arm has 3 joints, the plan " + std::to_string(plan.joints());
    if (!mismatch.empty()) {
        std::fprintf(stderr, "rig-simulate: %s does not fit %s: %s\n", plan_path.c_str(),
                     device_path.c_str(), mismatch.c_str());
        return 2;
    }
    std::string bad = rig::check_plan_samples(plan, &device->device);
    if (!bad.empty()) {
        std::fprintf(stderr, "rig-simulate: refused before motion: %s: %s\n", plan_path.c_str(),
                     bad.c_str());
        return 2;
    }
    if (label.empty()) label = plan.header.planner;
    if (!compensator.empty()) label += " (compensator " + compensator + ")";

    std::optional<rig_compensator_mode> mode;
    if (!compensator.empty()) mode = rig::compensator_mode(compensator);
    if (mode) {
        rig::DeviceFile overridden = *device;
        for (int j = 0; j < overridden.device.joint_count; j++) overridden.device.joint[j].compensator = *mode;
        int joint = -1;
        const char *field = nullptr;
        if (rig_device_config_check(&overridden.device, &joint, &field) != 0) {
            std::fprintf(stderr, "rig-simulate: --compensator %s: %s: joint %d: field '%s' is "
                                 "missing or unusable for it\n",
                         compensator.c_str(), device_path.c_str(), joint + 1, field);
            return 2;
        }
    }
    // The task's [servo] is the closed loop the plan's corners were narrowed for: say so when
    // a joint plays with another (the allowance is then promised for a servo not simulated).
    if (task->servo) {
        for (int j = 0; j < device->device.joint_count; j++) {
            const auto &joint = device->device.joint[j];
            const rig_compensator_mode used = mode ? *mode : joint.compensator;
            const bool same = used == RIG_COMPENSATOR_POLE_ZERO && joint.mu1 == task->servo->mu1 &&
                              joint.mu2 == task->servo->mu2;
            if (!same && used != RIG_COMPENSATOR_PREVIEW_INVERSE) {
                std::fprintf(stderr, "rig-simulate: note: the plan's corners are for the servo of "
                                     "%s's [servo] (mu1 %g, mu2 %g 1/s), joint %d plays %s: the "
                                     "realized path may leave the allowance\n",
                             task_path.c_str(), task->servo->mu1, task->servo->mu2, j + 1,
                             used == RIG_COMPENSATOR_OFF ? "without the compensator"
                                                         : "with other compensator poles");
                break;
            }
        }
    }
    rig::SimulationRun run = rig::simulate(plan, *device, settle, mode);
    rig::CartesianTrace trace = rig::trace_cartesian(run, task.value());
    rig::MotionMetrics metrics = rig::measure_motion(run, trace, task.value(), *device);

    std::error_code made;
    std::filesystem::create_directories(out_dir, made);
    if (made) {
        std::fprintf(stderr, "rig-simulate: --out-dir %s: cannot create: %s\n", out_dir.c_str(),
                     made.message().c_str());
        return 2;
    }
    // Each file whole or not at all (write_file_atomically).
    const std::function<void(std::ostream &)> writers[] = {
        [&](std::ostream &out) { rig::write_simulation_csv(out, run, trace); },
        [&](std::ostream &out) { rig::write_metrics_text(out, metrics, label); },
        [&](std::ostream &out) { rig::write_metrics_json(out, metrics, label); }};
    for (std::size_t i = 0; i < 3; i++) {
        if (!rig::write_file_atomically(
                out_dir + "/" + names[i],
                [&](std::ostream &out) {
                    writers[i](out);
                    return static_cast<bool>(out);
                },
                error)) {
            std::fprintf(stderr, "rig-simulate: %s\n", error.c_str());
            return 2;
        }
    }
    rig::write_metrics_text(std::cout, metrics, label);
    return run.final_state == RIG_STATE_DONE ? 0 : 1;
}

int main(int argc, char **argv)
{
    return rig::run_tool("rig-simulate", 2, [&] { return simulate_main(argc, argv); });
}
