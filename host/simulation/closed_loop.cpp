#include "closed_loop.hpp"

#include <memory>

#include "plan_player.hpp"

extern "C" {
#include "rig_sim_hal.h"
}

namespace rig {

namespace {

TickRecord record_tick(rig_runtime &rt, const rig_sim &sim, double t)
{
    rig_telemetry_record rec;
    TickRecord out;
    out.t = t;
    out.state = rig_runtime_state(&rt);
    out.fault = rig_runtime_fault(&rt)->reason;
    const rig_device_config &config = *rig_runtime_config(&rt);
    // The runtime's own record of the tick just run; the ring is drained every tick.
    while (rig_runtime_pop_telemetry(&rt, &rec)) {
        out.saturated = rec.saturated_mask;
        out.plan_position = rig_telemetry_plan_position(&rec);
        out.rate = rec.rate;
        out.outputs = rec.outputs;
        out.events_fired = rec.events_fired;
        for (int j = 0; j < config.joint_count; j++) {
            out.reference[j] = rig_pos_to_rad(rec.reference[j]);
            out.compensated[j] = rig_pos_to_rad(rec.compensated[j]);
            const rig_joint_config &c = config.joint[j];
            double command = rig_telemetry_command(&rec, j);
            out.velocity_command[j] =
                config.mode == RIG_OUTPUT_VELOCITY
                    ? command / c.volts_per_rad_s
                    : c.kp * rig_pos_to_rad(rec.compensated[j] - rec.feedback[j]);
            out.volts[j] = config.mode == RIG_OUTPUT_VELOCITY ? command : 0.0;
        }
    }
    for (int j = 0; j < config.joint_count; j++) out.position[j] = rig_sim_position(&sim, j);
    return out;
}

} // namespace

SimulationRun simulate(const TaughtData &plan, const DeviceFile &device, double settle_s,
                       std::optional<rig_compensator_mode> compensator,
                       const SimulationHooks &hooks)
{
    DeviceFile file = device;
    if (compensator) {
        for (int j = 0; j < file.device.joint_count; j++) file.device.joint[j].compensator = *compensator;
    }
    std::array<double, RIG_MAX_JOINTS> start{};
    for (std::size_t j = 0; j < plan.joints(); j++) start[j] = plan.sample(0)[j] + hooks.start_offset[j];
    rig_sim_config config = make_sim_config(file, start.data());
    auto sim = std::make_unique<rig_sim>();
    auto rt = std::make_unique<rig_runtime>();
    SimulationRun run;
    run.period = file.device.period_ns * 1e-9;
    run.joints = file.device.joint_count;
    run.mode = file.device.mode;
    if (rig_sim_init(sim.get(), &config, nullptr) != 0 ||
        rig_runtime_init(rt.get(), &file.device, rig_sim_hal(sim.get())) != RIG_OK) {
        run.final_state = RIG_STATE_FAULT;
        return run;
    }
    rig_td_header header = plan.header;
    header.stop_samples = plan_stop_reserve(plan, file.device);
    PlanPlayer player(plan, header);
    std::size_t settle_ticks = static_cast<std::size_t>(settle_s / run.period + 0.5);
    std::size_t after_end = 0;
    bool running_seen = false;
    run.ticks.reserve(plan.samples() + settle_ticks + 8);
    // Bounded: a plan plays one sample per tick; a few ticks more to arm and settle a stop.
    std::size_t bound = plan.samples() + settle_ticks + static_cast<std::size_t>(2.0 / run.period);
    for (std::size_t k = 0; k < bound; k++) {
        if (hooks.before_tick) hooks.before_tick(*rt, *sim, player, k);
        player.before_tick(*rt);
        rig_runtime_tick(rt.get());
        run.ticks.push_back(record_tick(*rt, *sim, static_cast<double>(k) * run.period));
        if (!running_seen && rig_runtime_state(rt.get()) == RIG_STATE_RUNNING) {
            running_seen = true;
            run.first_running_tick = run.ticks.size() - 1;
        }
        if (PlanPlayer::ended(*rt)) {
            if (after_end == 0) run.last_sample_tick = run.ticks.size() - 1;
            if (++after_end > settle_ticks) break;
        }
    }
    run.final_state = rig_runtime_state(rt.get());
    run.fault = *rig_runtime_fault(rt.get());
    return run;
}

} // namespace rig
