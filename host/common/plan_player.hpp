#pragma once
// The part of a port that feeds a plan to the runtime: checks the whole plan before anything
// moves, keeps the sample FIFO topped up, and arms and starts the runtime once its feedback
// is complete. Shared by rig-play (the Linux port) and the in-process simulation, so both
// play a plan the same way.

#include <cstddef>
#include <cstdint>
#include <string>

#include "taught_data_file.hpp"

extern "C" {
#include "rig_runtime.h"
}

namespace rig {

// Every sample against the header's claimed acceleration limits (and, given a device, its
// position ranges), rest at both ends. "" if the plan passes, else one sentence naming the
// sample, the joint, the value and the limit.
std::string check_plan_samples(const TaughtData &plan, const rig_device_config *device);

// The samples a controlled stop needs ahead: the larger of the plan's header (0 in a version
// 1 file, which does not carry it) and what the runtime's own playback computes on the
// samples with the device's limits.
uint32_t plan_stop_reserve(const TaughtData &plan, const rig_device_config &device);

class PlanPlayer {
public:
    // header is the plan's, with stop_samples filled (plan_stop_reserve).
    PlanPlayer(const TaughtData &plan, const rig_td_header &header)
        : plan_(plan), header_(header) {}

    // Call before every tick.
    void before_tick(rig_runtime &rt);

    // The port stops feeding after this many samples (a test of a port that falls behind).
    void limit_feed(std::size_t samples) { feed_limit_ = samples; }
    // Keep at most this many samples queued (a port that streams the plan as it plays, as a
    // device fed over a link does), instead of filling the FIFO.
    void limit_queue(std::uint32_t samples) { queue_limit_ = samples; }

    // DONE, STOPPED or FAULT: nothing more will be played.
    static bool ended(const rig_runtime &rt);

private:
    const TaughtData &plan_;
    rig_td_header header_;
    std::size_t next_sample_ = 0;
    bool arm_attempted_ = false;
    bool events_pushed_ = false;
    bool feed_closed_ = false;
    std::size_t feed_limit_ = SIZE_MAX;
    std::uint32_t queue_limit_ = RIG_SAMPLE_FIFO_CAPACITY;
};

} // namespace rig
