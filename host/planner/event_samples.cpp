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

std::vector<PlannedEvent> place_events(const Task &task, const PlannedPath &path,
                                       const SampledTrajectory &samples) {
    std::vector<PlannedEvent> out;
    const std::vector<double> &s = samples.s;
    for (const Task::Event &e : task.events) {
        const double at = waypoint_s(path, e.waypoint);
        // s is non-decreasing: the first sample at or past the point, or the one before it if
        // that is nearer (the earlier on a tie).
        const auto it = std::lower_bound(s.begin(), s.end(), at);
        std::size_t k = it == s.end() ? s.size() - 1 : static_cast<std::size_t>(it - s.begin());
        if (k > 0 && std::fabs(s[k - 1] - at) <= std::fabs(s[k] - at))
            --k;
        // Samples at rest repeat a point: take the first of them.
        while (k > 0 && s[k - 1] == s[k])
            --k;
        out.push_back({static_cast<std::uint32_t>(k), e});
    }
    return out;
}

} // namespace rig
