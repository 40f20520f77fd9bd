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
/* Whether the last reset was the watchdog's (and forgets it). */
bool rig_stm32f4_watchdog_caused_reset(void);

#endif
