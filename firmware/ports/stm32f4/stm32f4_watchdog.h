#ifndef STM32F4_WATCHDOG_H
#define STM32F4_WATCHDOG_H

/* The independent watchdog (RM0090 section 21), clocked by the 32 kHz LSI. The main loop
 * refreshes it only when the tick has run since the last refresh, so a dead tick and a hung
 * main loop both end in a reset, whose state is safe by hardware (docs/firmware.md). Once
 * started it cannot be stopped. QEMU models no IWDG: the writes do nothing there. */

#include <stdbool.h>
#include <stdint.h>

void rig_stm32f4_watchdog_start(uint32_t timeout_ms);
void rig_stm32f4_watchdog_refresh(void);
typedef enum rig_reset_cause {
    RIG_RESET_POWER_ON = 0, /* power-on, brown-out or the reset pin: a person or the cell */
    RIG_RESET_WATCHDOG = 1, /* IWDG or WWDG: the tick or the main loop died */
    RIG_RESET_SOFTWARE = 2, /* SYSRESETREQ, or a low-power reset */
    RIG_RESET_UNKNOWN = 3   /* no flag (an emulator without an RCC model reads none) */
} rig_reset_cause;

/* Why the part last reset, from RCC_CSR (RM0090 section 7.3.21); clears the flags. */
rig_reset_cause rig_stm32f4_reset_cause(void);
const char *rig_reset_cause_name(rig_reset_cause cause);

#endif
