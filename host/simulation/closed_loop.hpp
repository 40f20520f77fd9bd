#pragma once
// The closed loop in one process: the firmware's own runtime core (rig_runtime) ticking
// against the simulated servo HAL (hal/sim), on a virtual clock. Nothing here re-implements
// the runtime or the plant: this only plays the plan and records what happened.

#include <array>
#include <functional>
#include <optional>
#include <vector>

#include "device_file.hpp"
#include "plan_player.hpp"
#include "taught_data_file.hpp"

extern "C" {
#include "rig_sim_hal.h"
}

namespace rig {

using JointValues = std::array<double, RIG_MAX_JOINTS>;

struct TickRecord {
    double t = 0;            // s since the first tick
    rig_state state = RIG_STATE_IDLE;
    rig_fault_reason fault = RIG_FAULT_NONE;
    double plan_position = 0; // tau, in samples
    double rate = 0;          // playback rate, samples per tick
    uint16_t saturated = 0;  // bit j: joint j's command at its bound
    JointValues reference{}; // r, rad
    JointValues compensated{}; // u, rad
    JointValues position{};  // the plant's true theta at this tick, rad
    JointValues velocity_command{}; // w = Kp (u - theta measured), rad/s
    JointValues volts{};     // velocity mode: the voltage sent, V
    uint16_t outputs = 0;      // bit o: the plan's event output o is on (telemetry)
    uint16_t events_fired = 0; // the plan's events fired this tick
};

struct SimulationRun {
    double period = 0;
    int joints = 0;
    rig_output_mode mode = RIG_OUTPUT_VELOCITY;
    std::vector<TickRecord> ticks;
    rig_state final_state = RIG_STATE_IDLE;
    rig_fault fault{};
    std::size_t first_running_tick = 0; // index into ticks
    std::size_t last_sample_tick = 0;   // index of the tick that played the last sample
};

// What a test may do to a run: act before each tick (post requests, inject faults into the
// simulated servo, stop the feed), and start the joints off the plan's first sample.
struct SimulationHooks {
    std::function<void(rig_runtime &, rig_sim &, PlanPlayer &, std::size_t tick)> before_tick;
    std::array<double, RIG_MAX_JOINTS> start_offset{}; // rad, per joint
};

// Plays plan on the device's simulated servos, starting at the plan's first sample, and
// keeps ticking settle_s after the end. A compensator mode, if given, overrides the device's.
SimulationRun simulate(const TaughtData &plan, const DeviceFile &device, double settle_s,
                       std::optional<rig_compensator_mode> compensator,
                       const SimulationHooks &hooks = {});

} // namespace rig
