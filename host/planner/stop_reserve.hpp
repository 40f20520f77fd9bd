#pragma once
// What a controlled stop along this plan needs (docs/runtime.md, "Controlled stops"): the
// runtime's own playback (firmware/core/rig_playback.c) stopping at the claimed limits from
// every sample at full speed. The worst case is written into the taught data as stop_samples,
// and the report gives its distance and time.

#include "plan.hpp"

namespace rig {

struct StopReserve {
    std::uint32_t samples_ahead = 0; // what the runtime must have queued beyond the current one
    std::uint32_t ticks = 0;         // time to rest, in periods
    std::uint32_t from_sample = 0;   // where the worst stop starts
    double distance = 0;             // m along the tool path, for that stop
};

// The worst stops at the claimed limits (full: an operator stop) and at the runtime's
// gentlest share of them (RIG_PLAYBACK_GENTLE_STOP, which sets the reserve), from the
// plan's samples streamed once more (an error only if they leave the workspace, which the
// measured samples did not).
struct StopReserves {
    StopReserve full, gentle;
};
Expected<StopReserves> stop_reserves(const Plan &plan);

// Fills plan.stop_* from stop_reserves(plan).
Expected<bool> attach_stop_reserve(Plan &plan);

} // namespace rig
