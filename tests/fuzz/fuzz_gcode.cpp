// libFuzzer target: the G-code front end (docs/gcode.md). Any bytes are read as a program onto
// the example robot and must come back as a Task or as a refusal that names the program, never
// as a crash, a hang or a sanitizer report. A program that reads is planned too while it is
// small (plan_bound.hpp; the planner's own refusals are part of the surface).

#include "gcode_task.hpp"
#include "plan.hpp"
#include "plan_bound.hpp"
#include "task_file.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

namespace {

const rig::Task &robot() {
    static const rig::Task task = [] {
        auto r = rig::parse_robot("[robot]\nmodel = \"rig-default-3r\"\nL1 = 0.10\nL2 = 0.30\n"
                                  "L3 = 0.30\nelbow = \"up\"\njoint_min = [-2.8, -0.5, 0.2]\n"
                                  "joint_max = [2.8, 1.5, 2.8]\n[limits]\n"
                                  "joint_acceleration = [11.8, 11.8, 11.8]\n[motion]\n"
                                  "sample_period = 0.001\nrapid_velocity = 0.5\n",
                                  "cell.toml");
        if (!r)
            std::abort();
        return r.value();
    }();
    return task;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    const std::string text(reinterpret_cast<const char *>(data), size);
    auto task = rig::task_from_gcode(text, "fuzz.ngc", robot());
    if (!task) {
        // A refusal names the program (or, for the robot's fields, the robot file).
        const std::string message = task.error().text();
        if (message.rfind("fuzz.ngc", 0) != 0 && message.rfind("cell.toml", 0) != 0)
            std::abort();
        return 0;
    }
    if (task->waypoints.size() < 2 || task->segment_velocity.size() + 1 != task->waypoints.size() ||
        task->corner_rho.size() + 2 != task->waypoints.size())
        std::abort();
    if (rig::fuzz::small_enough_to_plan(task.value()))
        (void)rig::plan_paper(task.value(), rig::fuzz::bounded_options());
    return 0;
}
