#pragma once
// Where a task's events (a program's M3/M5, M7/M8/M9, S, T: Task::events) happen in the
// taught data: the sample at which the tool is nearest the event's waypoint along the planned
// path. At a rounded corner that is the arc's midpoint (its apex, the point nearest the
// vertex); at an exact stop, the start and the end, the first sample at the point.

#include "path.hpp"
#include "sampling.hpp"
#include "task.hpp"

#include <cstdint>
#include <vector>

namespace rig {

struct PlannedEvent {
    std::uint32_t sample = 0; // fires when playback reaches this sample
    Task::Event event;
};

std::vector<PlannedEvent> place_events(const Task &task, const PlannedPath &path,
                                       const SampledTrajectory &samples);

} // namespace rig
