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

// place_events on samples fed one at a time, in order (their path parameters s, which never
// decrease), in memory O(events).
class EventPlacer {
public:
    EventPlacer(const Task &task, const PlannedPath &path);
    void add(double s);
    std::vector<PlannedEvent> finish();

private:
    void place(std::size_t e); // event e at the sample just added, or the one before it
    const Task &task_;
    std::vector<double> at_;          // each event's path parameter
    std::vector<std::size_t> order_;  // the events by at_
    std::size_t next_ = 0;            // into order_: the first not placed yet
    std::vector<std::uint32_t> sample_;
    std::size_t n_ = 0;               // samples added
    double s_ = 0, previous_s_ = 0;   // of the last sample and the one before it
    std::size_t run_ = 0, previous_run_ = 0; // the first sample of each's run of equal s
};

} // namespace rig
