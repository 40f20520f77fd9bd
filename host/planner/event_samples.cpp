#include "event_samples.hpp"

#include <algorithm>
#include <cmath>

namespace rig {

namespace {

// The path parameter (arc length along the planned path) where the tool passes waypoint w:
// 0 at the start, the end's at the end, and the middle of a corner's arc (nothing for a
// collinear corner or an exact stop, which have no arc: the vertex itself).
double waypoint_s(const PlannedPath &path, std::size_t w) {
    const std::size_t last = path.waypoints.size() - 1;
    if (w == 0)
        return 0.0;
    double s = 0;
    const std::size_t upto = w == last ? path.pieces.size() : 2 * (w - 1) + 1;
    for (std::size_t i = 0; i < upto; ++i)
        s += path.pieces[i].length;
    if (w < last)
        s += 0.5 * path.pieces[upto].length;
    return s;
}

} // namespace

EventPlacer::EventPlacer(const Task &task, const PlannedPath &path) : task_(task) {
    for (const Task::Event &e : task.events)
        at_.push_back(waypoint_s(path, e.waypoint));
    order_.resize(at_.size());
    for (std::size_t e = 0; e < order_.size(); ++e)
        order_[e] = e;
    std::stable_sort(order_.begin(), order_.end(),
                     [&](std::size_t a, std::size_t b) { return at_[a] < at_[b]; });
    sample_.assign(at_.size(), 0);
}

// s is non-decreasing: an event goes at the first sample at or past its point, or the one
// before it if that is nearer (the earlier on a tie), or at the last (or the one before) if
// none is past it. Samples at rest repeat a point: it takes the first of them.
void EventPlacer::place(std::size_t e) {
    const double at = at_[e];
    std::size_t k = run_;
    if (n_ > 1 && std::fabs(previous_s_ - at) <= std::fabs(s_ - at))
        k = previous_run_;
    sample_[e] = static_cast<std::uint32_t>(k);
}

void EventPlacer::add(double s) {
    previous_s_ = s_;
    previous_run_ = run_;
    if (n_ == 0 || s != s_)
        run_ = n_;
    s_ = s;
    ++n_;
    while (next_ < order_.size() && s >= at_[order_[next_]])
        place(order_[next_++]);
}

std::vector<PlannedEvent> EventPlacer::finish() {
    while (next_ < order_.size() && n_ > 0)
        place(order_[next_++]);
    std::vector<PlannedEvent> out;
    for (std::size_t e = 0; e < task_.events.size(); ++e)
        out.push_back({sample_[e], task_.events[e]});
    return out;
}

} // namespace rig
