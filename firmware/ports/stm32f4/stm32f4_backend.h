#ifndef STM32F4_BACKEND_H
#define STM32F4_BACKEND_H

/* The HAL back-end of an image, chosen at build time: the generator (stm32f4_generator.c) is
 * one source, and each image links exactly one back-end file that defines these functions
 * (CMakeLists.txt's table of images): stm32f4_backend_sim.c, the simulated servo inside the
 * generator (the emulator test's plant), or stm32f4_backend_can.c, the CANopen master on
 * bxCAN. Another back-end is another file and one more line in that table.
 *
 * Order at boot: rig_backend_init (from the device record, no I/O), the runtime's init with
 * the HAL it gave, the plan check, then rig_backend_start (the bus and the drives, bounded),
 * and only then the runtime's tick. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_device_record.h"
#include "rig_hal.h"

/* What the console calls the back-end ("simulated servo"), and the device records it takes. */
extern const char rig_backend_name[];
extern const rig_record_hal rig_backend_record_hal;

/* Sets the back-end up from a record rig_device_record_decode accepted, after the back-end's
 * own checks of its section (rig_device_record_check_backend's, done here so that the image
 * links no other back-end's), with no I/O: *hal is what the runtime drives. 0, or -1 with
 * *why set (a literal). */
int rig_backend_init(const rig_device_record *record, rig_hal *hal, const char **why);

/* Brings the outputs' side up before the first tick: 0, or -1 with *why (nothing moved, and
 * the generator must not arm). The SysTick interrupt is running (rig_stm32f4_tick_start), the
 * runtime's tick is not; rig_backend_count_tick is called every period. */
int rig_backend_start(const char **why);

/* Called by the SysTick handler every period, whether the runtime ticks or not (it says
 * which): the back-end's clock, and its work in the tick's context before the runtime's first
 * tick (the CANopen master's bring-up, one cycle a period, and then the same cycle, targets
 * held, until the runtime ticks). */
void rig_backend_count_tick(bool runtime_ticking);

/* The outputs' safe state, from a fault handler: bounded, any interrupt state. */
void rig_backend_safe(void);

#endif
