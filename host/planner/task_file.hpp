#pragma once
// Reading a task file (TOML, docs/task-file.md) into a Task. Stage 0 of the planner.
// Every field is checked for presence, type, finiteness and sign here; the geometric checks
// (reach, singularities, corners) are in task_check.hpp.

#include "expected.hpp"
#include "task.hpp"

#include <string>

namespace rig {

// Parses TOML text; name is used in messages (usually the file's path).
Expected<Task> parse_task(const std::string &text, const std::string &name);
// Reads and parses a file.
Expected<Task> read_task_file(const std::string &path);

// A robot file: a task file without [path] (the path comes from a G-code program beside it,
// docs/gcode.md), in which motion.allowance and motion.assigned_velocity are optional.
Expected<Task> parse_robot(const std::string &text, const std::string &name);
Expected<Task> read_robot_file(const std::string &path);

// A whole file as text; `what` names it in the refusal ("task file").
Expected<std::string> read_text_file(const std::string &path, const char *what);

} // namespace rig
