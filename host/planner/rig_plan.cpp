// rig-plan: plans a task file into taught data, a CSV of the samples and a report.
//   rig-plan TASK.toml [--method paper|conventional] [--out-dir DIR]
//   rig-plan PROGRAM.ngc --robot ROBOT.toml [...]   (the path from G-code, docs/gcode.md)
// Exit status: 0 planned and written; 1 refused (bad task or a plan that cannot meet its
// limits), nothing written; 2 the plan was written but leaves the allowance or the limits
// (the conventional method, or the paper-printed corner rule), which the report shows.

#include "cli_checks.hpp"
#include "file_checks.hpp" // host/common
#include "gcode_task.hpp"
#include "output.hpp"
#include "plan.hpp"
#include "task_check.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>

static int run(int argc, char **argv) {
    CLI::App app{"rig-plan: plans a task (or a G-code program) into taught data within the "
                 "allowance, the assigned velocity and the joint acceleration limits"};
    std::string task_path, robot_path, method = "paper", out_dir = ".";
    app.add_option("task", task_path, "task file (TOML, docs/task-file.md), or a G-code "
                                      "program with --robot (docs/gcode.md)")->required();
    app.add_option("--robot", robot_path, "robot file (TOML without [path]): the task is the "
                                          "G-code program given as the first argument");
    app.add_option("--method", method, "paper (default) or conventional")
        ->check(CLI::IsMember({"paper", "conventional"}));
    app.add_option("--out-dir", out_dir, "directory for plan.rtd, plan.csv, report.txt, "
                                         "report.json (created if missing)");
    std::uint64_t max_samples = 0;
    app.add_option("--max-samples", max_samples,
                   "refuse, before sampling, a plan of more samples than this (default: only "
                   "the taught-data format's cap, 2^26)");
    if (auto status = rig::parse_command_line(app, argc, argv, 1)) return *status;
    // The output directory and the inputs are checked before any work (file_checks.hpp).
    std::string unusable = rig::output_dir_problem(out_dir, "--out-dir");
    if (unusable.empty()) {
        std::vector<std::string> outputs;
        for (const char *name : {"plan.rtd", "plan.csv", "report.txt", "report.json"})
            for (const char *suffix : {"", ".partial"})
                outputs.push_back(out_dir + "/" + name + suffix);
        unusable = rig::overwrite_problem(outputs, {task_path, robot_path});
    }
    if (!unusable.empty()) {
        std::cerr << "rig-plan: refused: " << unusable << "\n";
        return 1;
    }

    auto task = robot_path.empty() ? rig::load_task(task_path)
                                   : rig::load_gcode_task(task_path, robot_path);
    if (!task) {
        std::cerr << "rig-plan: refused: " << task.error().text() << "\n";
        return 1;
    }
    // Stage lines on stderr, only once the plan has taken a second: a short plan prints none.
    const auto started = std::chrono::steady_clock::now();
    const auto progress = [&](const std::string &stage) {
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        if (elapsed >= 1.0)
            std::fprintf(stderr, "rig-plan: %.1f s: %s done\n", elapsed, stage.c_str());
    };
    rig::PaperOptions options;
    options.max_samples = max_samples;
    options.progress = progress;
    auto plan = method == "paper" ? rig::plan_paper(task.value(), options)
                                  : rig::plan_conventional(task.value(), max_samples);
    if (!plan) {
        std::cerr << "rig-plan: refused: " << plan.error().text() << "\n";
        return 1;
    }
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (auto written = rig::write_outputs(plan.value(), out_dir); !written) {
        std::cerr << "rig-plan: " << written.error().text() << "\n";
        return 1;
    }
    progress("writing " + out_dir + "/plan.rtd, plan.csv, report.txt, report.json");
    std::cout << rig::report_text(plan.value());
    // One line however many corners: the report lists them all.
    if (const std::string shrunk = rig::shrunk_corners_line(plan.value(), 5); !shrunk.empty())
        std::cerr << "rig-plan: warning: " << shrunk << "\n";
    if (!plan->measures.meets_limits() || !plan->within_allowance()) {
        std::cerr << "rig-plan: warning: this plan breaks its limits or its allowance (see the "
                     "report)\n";
        return 2;
    }
    return 0;
}

int main(int argc, char **argv) {
    return rig::run_tool("rig-plan", 1, [&] { return run(argc, argv); });
}
