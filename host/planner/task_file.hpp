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

} // namespace rig
