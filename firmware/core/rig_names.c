#include "rig_runtime.h"

const char *rig_state_name(rig_state state)
{
    switch (state) {
    case RIG_STATE_IDLE: return "IDLE";
    case RIG_STATE_ARMED: return "ARMED";
    case RIG_STATE_RUNNING: return "RUNNING";
    case RIG_STATE_STOPPING: return "STOPPING";
    case RIG_STATE_STOPPED: return "STOPPED";
    case RIG_STATE_DONE: return "DONE";
    case RIG_STATE_FAULT: return "FAULT";
    }
    return "UNKNOWN";
}

const char *rig_fault_name(rig_fault_reason reason)
{
    switch (reason) {
    case RIG_FAULT_NONE: return "none";
    case RIG_FAULT_FOLLOWING_ERROR: return "following error";
    case RIG_FAULT_FEEDBACK_STALE: return "feedback missing or stale";
    case RIG_FAULT_SATURATION: return "command saturation sustained";
    case RIG_FAULT_PLAN_MISMATCH: return "plan/device mismatch";
    case RIG_FAULT_PLAN_UNDERRUN: return "plan underrun";
    case RIG_FAULT_POSITION_LIMIT: return "position limit";
    case RIG_FAULT_DRIVE: return "drive fault";
    case RIG_FAULT_HAL: return "HAL error";
    }
    return "unknown fault";
}

const char *rig_mismatch_name(rig_mismatch mismatch)
{
    switch (mismatch) {
    case RIG_MISMATCH_NONE: return "none";
    case RIG_MISMATCH_JOINT_COUNT: return "joint count";
    case RIG_MISMATCH_PERIOD: return "sample period";
    case RIG_MISMATCH_ACCEL_LIMIT: return "acceleration limit";
    case RIG_MISMATCH_ROBOT_MODEL: return "robot model";
    case RIG_MISMATCH_START_POSITION: return "start position";
    case RIG_MISMATCH_NO_FEEDBACK: return "no feedback to compare the start position with";
    }
    return "unknown mismatch";
}
