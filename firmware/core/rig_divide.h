#ifndef RIG_DIVIDE_H
#define RIG_DIVIDE_H

/* A 64-bit number divided by a 32-bit one, for the few such divisions the firmware makes
 * outside the tick (a ramp's reciprocal at arm, the SysTick reload, the bring-up's time
 * budget, the console's decimals, the tick cost's mean). The Cortex-M4's UDIV is 32-bit only;
 * written as `/` on uint64_t, GCC calls libgcc's general 64-by-64 division (__udivmoddi4),
 * 700 B of flash, more than the CANopen image's margin: this one is 72 B. */

#include <stdint.h>

/* numerator / divisor, and the remainder in *remainder (if not NULL). divisor must not be 0
 * (the M4's UDIV gives 0 for it, and the result would be silently wrong: every caller divides
 * by a constant or a value its configuration check keeps above 0). */
uint64_t rig_divide_u64(uint64_t numerator, uint32_t divisor, uint32_t *remainder);

#endif
