#pragma once
// A G-code program read as the path of a task (docs/gcode.md): the robot, limits, period,
// corner rule and servo come from the robot file (or the task file naming the program), the
// waypoints, each segment's v_a (F, or motion.rapid_velocity for G0), each corner's rho
// (G64 P, or 0 for G61) and the events (M3/M5, M7/M8/M9, S, T) from the program. The result is
// the same Task the TOML path gives, checked the same way (task_check.hpp).
//
// Everything outside the subset that would change the motion is refused, naming
// file:line, the word and why, before anything is planned.

#include "expected.hpp"
#include "task.hpp"

#include <string>

namespace rig {

// Reads program text (named `program_name` in messages) onto `robot`, a task without a path
// (parse_robot, or a task file with [path] gcode).
Expected<Task> task_from_gcode(const std::string &program_text, const std::string &program_name,
                               Task robot);

// Reads the program file onto the robot file: what `rig-plan job.ngc --robot cell.toml` does.
Expected<Task> load_gcode_task(const std::string &program_path, const std::string &robot_path);

} // namespace rig
