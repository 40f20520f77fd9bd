#pragma once
// Shared by the G-code tests: the robot file of the example cell, a program read onto it,
// and a plan written to disk and read back through the firmware's reader.
// Include this last: cmocka.h defines a fail() macro that would break std::basic_ios.

#include "gcode_task.hpp"
#include "kinematics.hpp"
#include "output.hpp"
#include "path.hpp"
#include "plan.hpp"
#include "task_file.hpp"
#include "taught_data_file.hpp"

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "test_support.hpp" // tests/planner: the paper's task; cmocka, so last

namespace gcode_test {

// The text without its first occurrence of part (which must be there).
inline std::string without(std::string text, const std::string &part) {
    return rig_test::edit(std::move(text), part, "");
}

// The paper's arm (examples/paper_task.toml, as the planner tests have it) without its path,
// allowance and assigned velocity, with a rapid speed for G0, and `extra` after [motion].
inline std::string robot_toml(const std::string &extra = "") {
    std::string toml = rig_test::paper_task_toml();
    toml = without(toml, "[path]\nstart = [0.35, 0.00, 0.10]\n"
                         "corners = [[0.41, 0.10, 0.15], [0.28, -0.10, 0.30]]\n"
                         "end = [0.35, 0.00, 0.35]\n");
    toml = without(toml, "allowance = 0.004\nassigned_velocity = 0.4\n");
    return rig_test::edit(toml, "sample_period = 0.001\n",
                          "sample_period = 0.001\nrapid_velocity = 0.5\n" + extra);
}

inline rig::Task robot() {
    auto r = rig::parse_robot(robot_toml(), "cell.toml");
    if (!r) {
        std::fprintf(stderr, "robot refused: %s\n", r.error().text().c_str());
        fail();
    }
    return r.value();
}

// The program read onto the robot; fails the test with the message if refused.
inline rig::Task task(const std::string &program, const rig::Task &onto = robot()) {
    auto t = rig::task_from_gcode(program, "job.ngc", onto);
    if (!t) {
        std::fprintf(stderr, "refused: %s\n", t.error().text().c_str());
        fail();
    }
    return t.value();
}

// What the device will play: the plan written to DIR/plan.rtd and read back through the
// firmware's own reader (not the planner's samples).
struct Played {
    rig::TaughtData data;
    std::vector<rig::Vec3> q, p; // joint positions and forward(q)
};

inline Played write_and_read_back(const rig::Plan &plan, const std::string &dir) {
    std::filesystem::create_directories(dir);
    auto written = rig::write_outputs(plan, dir);
    if (!written) {
        std::fprintf(stderr, "write: %s\n", written.error().text().c_str());
        fail();
    }
    Played out;
    std::string error;
    if (!rig::read_taught_data(dir + "/plan.rtd", out.data, error)) {
        std::fprintf(stderr, "read back: %s\n", error.c_str());
        fail();
    }
    for (std::size_t k = 0; k < out.data.samples(); ++k) {
        const rig::Vec3 q(out.data.at(k, 0), out.data.at(k, 1), out.data.at(k, 2));
        out.q.push_back(q);
        out.p.push_back(rig::forward(plan.task.arm, q));
    }
    return out;
}

} // namespace gcode_test
