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
    case RIG_STATE_HOLDING: return "HOLDING";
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
    case RIG_FAULT_ENCODER_FROZEN: return "encoder frozen";
    case RIG_FAULT_BAD_SAMPLE: return "bad plan sample";
    case RIG_FAULT_STOP_OVERRUN: return "controlled stop ran out of samples";
    case RIG_FAULT_DRIVE_ERROR: return "drive error";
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
    case RIG_MISMATCH_STOP_RESERVE: return "stop reserve";
    }
    return "unknown mismatch";
}

const char *rig_stop_category_name(rig_stop_category category)
{
    switch (category) {
    case RIG_STOP_CATEGORY_0: return "0 (safe command at once)";
    case RIG_STOP_CATEGORY_1: return "1 (controlled stop on the path, then the safe command)";
    case RIG_STOP_CATEGORY_2: return "2 (controlled stop on the path, loop kept closed)";
    }
    return "unknown";
}
