#pragma once
// Shared by the planner tests: CMocka from C++, and the paper's task as TOML text.

// Include this last: cmocka.h defines a fail() macro that would break std::basic_ios.

#include "arc_speed.hpp"
#include "output.hpp"
#include "plan.hpp"
#include "task_check.hpp"
#include "task_file.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

extern "C" {
#include "rig_taught_data.h"
}

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

extern "C" {
#include <cmocka.h>
}

namespace rig_test {

// The paper's test task with rig's default geometry (examples/paper_task.toml).
inline std::string paper_task_toml(const std::string &corner_rule = "tube") {
    return "[robot]\n"
           "model = \"rig-default-3r\"\n"
           "L1 = 0.10\n"
           "L2 = 0.30\n"
           "L3 = 0.30\n"
           "elbow = \"up\"\n"
           "joint_min = [-2.8, -0.5, 0.2]\n"
           "joint_max = [2.8, 1.5, 2.8]\n"
           "[limits]\n"
           "joint_acceleration = [11.8, 11.8, 11.8]\n"
           "[path]\n"
           "start = [0.35, 0.00, 0.10]\n"
           "corners = [[0.41, 0.10, 0.15], [0.28, -0.10, 0.30]]\n"
           "end = [0.35, 0.00, 0.35]\n"
           "[motion]\n"
           "allowance = 0.004\n"
           "assigned_velocity = 0.4\n"
           "sample_period = 0.001\n"
           "[corner]\n"
           "rule = \"" + corner_rule + "\"\n";
}

// Parses and checks TOML text; fails the test with the message if refused.
inline rig::Task task_from(const std::string &toml) {
    auto parsed = rig::parse_task(toml, "test.toml");
    if (!parsed) {
        std::fprintf(stderr, "refused: %s\n", parsed.error().text().c_str());
        fail();
    }
    auto checked = rig::check_task(parsed.value());
    if (!checked) {
        std::fprintf(stderr, "refused: %s\n", checked.error().text().c_str());
        fail();
    }
    return checked.value();
}

// The samples as the runtime plays them: held at the first before it starts and at the last
// after it ends (firmware/core/rig_sample_check.h), `hold` copies each side, so a test's
// differences over the result include the start and the end at rest.
template <class Sample>
std::vector<Sample> as_played(const std::vector<Sample> &q, std::size_t hold = 3) {
    std::vector<Sample> out(hold, q.front());
    out.insert(out.end(), q.begin(), q.end());
    out.insert(out.end(), hold, q.back());
    return out;
}

// Replaces the first occurrence of `from` in text (the test's edit to a good task).
inline std::string edit(std::string text, const std::string &from, const std::string &to) {
    const auto at = text.find(from);
    if (at == std::string::npos) {
        std::fprintf(stderr, "edit: '%s' not in the task\n", from.c_str());
        fail();
    }
    return text.replace(at, from.size(), to);
}

} // namespace rig_test
