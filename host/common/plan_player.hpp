#pragma once
// The part of a port that feeds a plan to the runtime: keeps the sample FIFO topped up, and
// arms and starts the runtime once its feedback is complete. Shared by rig-play (the Linux
// port) and the in-process simulation, so both play a plan the same way.

#include <cstddef>

#include "taught_data_file.hpp"

extern "C" {
#include "rig_runtime.h"
}

namespace rig {

class PlanPlayer {
public:
    explicit PlanPlayer(const TaughtData &plan) : plan_(plan) {}

    // Call before every tick.
    void before_tick(rig_runtime &rt);

    // DONE, STOPPED or FAULT: nothing more will be played.
    static bool ended(const rig_runtime &rt);

private:
    const TaughtData &plan_;
    std::size_t next_sample_ = 0;
    bool arm_attempted_ = false;
};

} // namespace rig
