#include "rig_cia402.h"

rig_cia402_state rig_cia402_decode(uint16_t statusword)
{
    /* The masks of CiA 402 table 30: bit 5 (quick stop) matters only in some states. */
    uint16_t s = statusword;
    if ((s & 0x004Fu) == 0x0000u) {
        return RIG_CIA402_NOT_READY;
    }
    if ((s & 0x004Fu) == 0x0040u) {
        return RIG_CIA402_SWITCH_ON_DISABLED;
    }
    if ((s & 0x006Fu) == 0x0021u) {
        return RIG_CIA402_READY_TO_SWITCH_ON;
    }
    if ((s & 0x006Fu) == 0x0023u) {
        return RIG_CIA402_SWITCHED_ON;
    }
    if ((s & 0x006Fu) == 0x0027u) {
        return RIG_CIA402_OPERATION_ENABLED;
    }
    if ((s & 0x006Fu) == 0x0007u) {
        return RIG_CIA402_QUICK_STOP_ACTIVE;
    }
    if ((s & 0x004Fu) == 0x000Fu) {
        return RIG_CIA402_FAULT_REACTION_ACTIVE;
    }
    if ((s & 0x004Fu) == 0x0008u) {
        return RIG_CIA402_FAULT;
    }
    return RIG_CIA402_UNKNOWN;
}

uint16_t rig_cia402_next_controlword(rig_cia402_state state, uint16_t last_controlword)
{
    switch (state) {
    case RIG_CIA402_FAULT:
        /* A rising edge of bit 7: first make sure it was low. */
        return (last_controlword & RIG_CIA402_CW_FAULT_RESET) ? RIG_CIA402_CW_DISABLE_VOLTAGE
                                                               : RIG_CIA402_CW_FAULT_RESET;
    case RIG_CIA402_NOT_READY:
    case RIG_CIA402_SWITCH_ON_DISABLED:
        return RIG_CIA402_CW_SHUTDOWN;
    case RIG_CIA402_READY_TO_SWITCH_ON:
        return RIG_CIA402_CW_SWITCH_ON;
    case RIG_CIA402_SWITCHED_ON:
    case RIG_CIA402_OPERATION_ENABLED:
        return RIG_CIA402_CW_ENABLE_OPERATION;
    case RIG_CIA402_QUICK_STOP_ACTIVE:
        /* Quick stop again, until the drive leaves it by itself (0x605A = 2: switch on
         * disabled at a standstill): disable voltage there (transition 12) would turn the
         * power stage off in the middle of the ramp, enable operation (16) abandon it. */
        return RIG_CIA402_CW_QUICK_STOP;
    case RIG_CIA402_FAULT_REACTION_ACTIVE:
    case RIG_CIA402_UNKNOWN:
    default:
        return RIG_CIA402_CW_DISABLE_VOLTAGE;
    }
}

/* The command bits of a controlword, per CiA 402 table 28. */
typedef enum command {
    CMD_NONE,
    CMD_SHUTDOWN,
    CMD_SWITCH_ON,
    CMD_ENABLE,      /* switch on + enable operation */
    CMD_DISABLE_VOLTAGE,
    CMD_QUICK_STOP,
    CMD_DISABLE_OPERATION
} command;

static command decode_command(uint16_t cw)
{
    if ((cw & 0x0002u) == 0) {
        return CMD_DISABLE_VOLTAGE; /* xxxx xx0x */
    }
    if ((cw & 0x0006u) == 0x0002u) {
        return CMD_QUICK_STOP; /* xxxx x01x */
    }
    if ((cw & 0x000Fu) == 0x0006u || (cw & 0x000Fu) == 0x000Eu) {
        return CMD_SHUTDOWN; /* xxxx x110 */
    }
    if ((cw & 0x000Fu) == 0x0007u) {
        return CMD_SWITCH_ON; /* also "disable operation" from operation enabled */
    }
    if ((cw & 0x000Fu) == 0x000Fu) {
        return CMD_ENABLE;
    }
    return CMD_NONE;
}

rig_cia402_state rig_cia402_drive_transition(rig_cia402_state state, uint16_t controlword,
                                             uint16_t last_controlword)
{
    command c = decode_command(controlword);
    switch (state) {
    case RIG_CIA402_NOT_READY:
        return RIG_CIA402_SWITCH_ON_DISABLED; /* transition 1, automatic */
    case RIG_CIA402_SWITCH_ON_DISABLED:
        return c == CMD_SHUTDOWN ? RIG_CIA402_READY_TO_SWITCH_ON : state; /* 2 */
    case RIG_CIA402_READY_TO_SWITCH_ON:
        if (c == CMD_SWITCH_ON) {
            return RIG_CIA402_SWITCHED_ON; /* 3 */
        }
        if (c == CMD_ENABLE) {
            return RIG_CIA402_OPERATION_ENABLED; /* 3 + 4, as many drives allow */
        }
        if (c == CMD_DISABLE_VOLTAGE || c == CMD_QUICK_STOP) {
            return RIG_CIA402_SWITCH_ON_DISABLED; /* 7 */
        }
        return state;
    case RIG_CIA402_SWITCHED_ON:
        if (c == CMD_ENABLE) {
            return RIG_CIA402_OPERATION_ENABLED; /* 4 */
        }
        if (c == CMD_SHUTDOWN) {
            return RIG_CIA402_READY_TO_SWITCH_ON; /* 6 */
        }
        if (c == CMD_DISABLE_VOLTAGE || c == CMD_QUICK_STOP) {
            return RIG_CIA402_SWITCH_ON_DISABLED; /* 10 */
        }
        return state;
    case RIG_CIA402_OPERATION_ENABLED:
        if (c == CMD_SWITCH_ON) {
            return RIG_CIA402_SWITCHED_ON; /* 5: disable operation */
        }
        if (c == CMD_SHUTDOWN) {
            return RIG_CIA402_READY_TO_SWITCH_ON; /* 8 */
        }
        if (c == CMD_QUICK_STOP) {
            return RIG_CIA402_QUICK_STOP_ACTIVE; /* 11 */
        }
        if (c == CMD_DISABLE_VOLTAGE) {
            return RIG_CIA402_SWITCH_ON_DISABLED; /* 9 */
        }
        return state;
    case RIG_CIA402_QUICK_STOP_ACTIVE:
        if (c == CMD_DISABLE_VOLTAGE) {
            return RIG_CIA402_SWITCH_ON_DISABLED; /* 12 */
        }
        if (c == CMD_ENABLE) {
            return RIG_CIA402_OPERATION_ENABLED; /* 16 */
        }
        return state;
    case RIG_CIA402_FAULT_REACTION_ACTIVE:
        return RIG_CIA402_FAULT; /* 14, automatic */
    case RIG_CIA402_FAULT:
        if ((controlword & RIG_CIA402_CW_FAULT_RESET) &&
            !(last_controlword & RIG_CIA402_CW_FAULT_RESET)) {
            return RIG_CIA402_SWITCH_ON_DISABLED; /* 15: the rising edge */
        }
        return state;
    case RIG_CIA402_UNKNOWN:
    default:
        return RIG_CIA402_NOT_READY;
    }
}

uint16_t rig_cia402_statusword_of(rig_cia402_state state)
{
    switch (state) {
    case RIG_CIA402_NOT_READY:
        return 0x0000u;
    case RIG_CIA402_SWITCH_ON_DISABLED:
        return 0x0040u;
    case RIG_CIA402_READY_TO_SWITCH_ON:
        return 0x0021u;
    case RIG_CIA402_SWITCHED_ON:
        return 0x0023u;
    case RIG_CIA402_OPERATION_ENABLED:
        return 0x0027u;
    case RIG_CIA402_QUICK_STOP_ACTIVE:
        return 0x0007u;
    case RIG_CIA402_FAULT_REACTION_ACTIVE:
        return 0x000Fu;
    case RIG_CIA402_FAULT:
        return 0x0008u;
    case RIG_CIA402_UNKNOWN:
    default:
        return 0x0000u;
    }
}

const char *rig_cia402_state_name(rig_cia402_state state)
{
    switch (state) {
    case RIG_CIA402_NOT_READY:
        return "not ready to switch on";
    case RIG_CIA402_SWITCH_ON_DISABLED:
        return "switch on disabled";
    case RIG_CIA402_READY_TO_SWITCH_ON:
        return "ready to switch on";
    case RIG_CIA402_SWITCHED_ON:
        return "switched on";
    case RIG_CIA402_OPERATION_ENABLED:
        return "operation enabled";
    case RIG_CIA402_QUICK_STOP_ACTIVE:
        return "quick stop active";
    case RIG_CIA402_FAULT_REACTION_ACTIVE:
        return "fault reaction active";
    case RIG_CIA402_FAULT:
        return "fault";
    case RIG_CIA402_UNKNOWN:
    default:
        return "unknown";
    }
}
