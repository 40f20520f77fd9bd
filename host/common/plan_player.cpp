#include "plan_player.hpp"
#include "sample_problem.hpp"

#include <algorithm>

extern "C" {
#include "rig_playback.h"
#include "rig_sample_check.h"
}

namespace rig {

std::string check_plan_samples(const TaughtData &plan, const rig_device_config *device)
{
    const rig_td_header &h = plan.header;
    double lo[RIG_MAX_JOINTS], hi[RIG_MAX_JOINTS];
    for (int j = 0; device && j < h.joint_count; j++) {
        lo[j] = device->joint[j].position_min;
        hi[j] = device->joint[j].position_max;
    }
    rig_sample_check check;
    rig_sample_check_init(&check, h.joint_count, h.period_ns * 1e-9, h.accel_limit,
                          device ? lo : nullptr, device ? hi : nullptr);
    rig_sample_problem p{};
    rig_sample_verdict verdict = RIG_SAMPLE_OK;
    for (std::size_t k = 0; k < plan.samples() && verdict == RIG_SAMPLE_OK; k++) {
        verdict = rig_sample_check_push(&check, plan.sample(k), &p);
    }
    if (verdict == RIG_SAMPLE_OK) verdict = rig_sample_check_finish(&check, &p);
    if (verdict != RIG_SAMPLE_OK) return describe_sample_problem(p, h.sample_count);
    // The runtime keeps the plan's events in a fixed table (rig_events.h).
    if (plan.events.size() > RIG_EVENT_CAPACITY)
        return "the plan has " + std::to_string(plan.events.size()) +
               " events and the runtime keeps at most " + std::to_string(RIG_EVENT_CAPACITY) +
               " (RIG_EVENT_CAPACITY)";
    return "";
}

uint32_t plan_stop_reserve(const TaughtData &plan, const rig_device_config &device)
{
    // The header's figure, but never less than what the runtime's own playback finds on
    // these samples with this device's limits: a header is trusted only as far as it checks.
    double accel[RIG_MAX_JOINTS];
    for (int j = 0; j < device.joint_count; j++) accel[j] = device.joint[j].accel_limit;
    rig_stop_need need =
        rig_playback_stop_need(plan.positions.data(), plan.header.sample_count,
                               plan.header.joint_count, device.period_ns * 1e-9, accel,
                               RIG_PLAYBACK_GENTLE_STOP);
    return std::max<uint32_t>({need.samples_ahead, plan.header.stop_samples, 1u});
}

void PlanPlayer::before_tick(rig_runtime &rt)
{
    rig_state state = rig_runtime_state(&rt);
    // The events first, once, while the runtime is IDLE (they come before the samples in the
    // file); check_plan_samples has made sure the runtime can hold them.
    if (!events_pushed_ && state == RIG_STATE_IDLE) {
        events_pushed_ = true;
        for (const rig_td_event &e : plan_.events)
            if (rig_runtime_push_event(&rt, &e) != RIG_OK) feed_closed_ = true;
    }
    bool feeding = !ended(rt);
    while (feeding && !feed_closed_ && next_sample_ < std::min(plan_.samples(), feed_limit_) &&
           RIG_SAMPLE_FIFO_CAPACITY - rig_runtime_fifo_space(&rt) < queue_limit_) {
        // A refused sample closes the feed; a running plan stops before it.
        if (rig_runtime_push_sample(&rt, plan_.sample(next_sample_)) != RIG_OK) {
            feed_closed_ = true;
            break;
        }
        next_sample_++;
    }
    // Once only: a refused arm leaves the runtime in FAULT with the reason.
    if (!arm_attempted_ && state == RIG_STATE_IDLE && rig_runtime_has_feedback(&rt)) {
        arm_attempted_ = true;
        if (rig_runtime_arm(&rt, &header_) == RIG_OK) rig_runtime_start(&rt);
    }
}

bool PlanPlayer::ended(const rig_runtime &rt)
{
    rig_state state = rig_runtime_state(&rt);
    return state == RIG_STATE_DONE || state == RIG_STATE_STOPPED || state == RIG_STATE_FAULT;
}

} // namespace rig
