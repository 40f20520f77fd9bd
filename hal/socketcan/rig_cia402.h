#ifndef RIG_CIA402_H
#define RIG_CIA402_H

/* CiA 402 (IEC 61800-7-201) drive state machine: decoding the statusword, choosing the
 * controlword that moves a drive one step toward "operation enabled", and the drive-side
 * transition function the simulator uses. Pure functions, no I/O. */

#include <stdbool.h>
#include <stdint.h>

typedef enum rig_cia402_state {
    RIG_CIA402_NOT_READY = 0,         /* not ready to switch on */
    RIG_CIA402_SWITCH_ON_DISABLED = 1,
    RIG_CIA402_READY_TO_SWITCH_ON = 2,
    RIG_CIA402_SWITCHED_ON = 3,
    RIG_CIA402_OPERATION_ENABLED = 4,
    RIG_CIA402_QUICK_STOP_ACTIVE = 5,
    RIG_CIA402_FAULT_REACTION_ACTIVE = 6,
    RIG_CIA402_FAULT = 7,
    RIG_CIA402_UNKNOWN = 8 /* a bit pattern the standard does not define */
} rig_cia402_state;

/* Statusword bits (0x6041). */
#define RIG_CIA402_SW_READY_TO_SWITCH_ON 0x0001u
#define RIG_CIA402_SW_SWITCHED_ON 0x0002u
#define RIG_CIA402_SW_OPERATION_ENABLED 0x0004u
#define RIG_CIA402_SW_FAULT 0x0008u
#define RIG_CIA402_SW_VOLTAGE_ENABLED 0x0010u
#define RIG_CIA402_SW_QUICK_STOP 0x0020u /* 0: a quick stop is active */
#define RIG_CIA402_SW_SWITCH_ON_DISABLED 0x0040u
#define RIG_CIA402_SW_WARNING 0x0080u
#define RIG_CIA402_SW_REMOTE 0x0200u
#define RIG_CIA402_SW_TARGET_REACHED 0x0400u
#define RIG_CIA402_SW_INTERNAL_LIMIT 0x0800u
/* Operation-mode specific bits in CSP: bit 12 "drive follows the command value" (target
 * followed), bit 13 "following error". */
#define RIG_CIA402_SW_CSP_TARGET_FOLLOWED 0x1000u
#define RIG_CIA402_SW_CSP_FOLLOWING_ERROR 0x2000u

/* Controlword commands (0x6040), bits 0..3 and 7. */
#define RIG_CIA402_CW_DISABLE_VOLTAGE 0x0000u
#define RIG_CIA402_CW_QUICK_STOP 0x0002u
#define RIG_CIA402_CW_SHUTDOWN 0x0006u
#define RIG_CIA402_CW_SWITCH_ON 0x0007u
#define RIG_CIA402_CW_ENABLE_OPERATION 0x000Fu
#define RIG_CIA402_CW_FAULT_RESET 0x0080u /* acts on the rising edge of bit 7 */

rig_cia402_state rig_cia402_decode(uint16_t statusword);

/* The controlword that moves a drive in `state` one step toward operation enabled, given the
 * controlword sent last (a fault reset needs a rising edge of bit 7, so from FAULT this
 * alternates between 0x0000 and 0x0080). In OPERATION_ENABLED it keeps enabling. In
 * FAULT_REACTION_ACTIVE (nothing to do but wait) and UNKNOWN it disables the voltage. */
uint16_t rig_cia402_next_controlword(rig_cia402_state state, uint16_t last_controlword);

/* The drive side: the state a drive goes to on `controlword` (with the previous controlword
 * for the fault-reset edge). Faults are raised by the drive itself, not by this function;
 * FAULT_REACTION_ACTIVE completes to FAULT, and NOT_READY to SWITCH_ON_DISABLED (both are
 * automatic transitions 0/1 and 14 of the standard). */
rig_cia402_state rig_cia402_drive_transition(rig_cia402_state state, uint16_t controlword,
                                             uint16_t last_controlword);

/* The statusword bits 0..6 of a state (the simulator ORs in the others). */
uint16_t rig_cia402_statusword_of(rig_cia402_state state);

const char *rig_cia402_state_name(rig_cia402_state state);

#endif
