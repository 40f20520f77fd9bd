#include "plan_player.hpp"

namespace rig {

void PlanPlayer::before_tick(rig_runtime &rt)
{
    bool playing = rt.state == RIG_STATE_IDLE || rt.state == RIG_STATE_ARMED ||
                   rt.state == RIG_STATE_RUNNING;
    while (playing && next_sample_ < plan_.samples() && rig_runtime_fifo_space(&rt) > 0) {
        rig_runtime_push_sample(&rt, plan_.sample(next_sample_));
        next_sample_++;
    }
    // Once only: a refused arm leaves the runtime in FAULT with the reason.
    if (!arm_attempted_ && rt.state == RIG_STATE_IDLE && rt.have_feedback) {
        arm_attempted_ = true;
        if (rig_runtime_arm(&rt, &plan_.header) == RIG_OK) rig_runtime_start(&rt);
    }
}

bool PlanPlayer::ended(const rig_runtime &rt)
{
    return rt.state == RIG_STATE_DONE || rt.state == RIG_STATE_STOPPED ||
           rt.state == RIG_STATE_FAULT;
}

} // namespace rig
