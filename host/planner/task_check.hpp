#pragma once
// The geometric checks of a task read from its file: the waypoints and the straight segments
// between them must be reachable, away from singularities and inside the joint limits; no
// two consecutive waypoints may coincide; no corner may fold the path back on itself.
// Corner fitting is checked when the path is built (path.hpp).

#include "expected.hpp"
#include "task.hpp"

namespace rig {

// Consecutive waypoints closer than this are duplicates, m.
constexpr double duplicate_distance = 1e-6;

Expected<Task> check_task(Task task);

// read_task_file followed by check_task.
Expected<Task> load_task(const std::string &path);

} // namespace rig
