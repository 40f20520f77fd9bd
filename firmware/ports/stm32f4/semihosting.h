#ifndef RIG_SEMIHOSTING_H
#define RIG_SEMIHOSTING_H

/* ARM semihosting (the "Semihosting for AArch32 and AArch64" specification, SYS_WRITE0 0x04
 * and SYS_EXIT_EXTENDED 0x20), used only under an emulator: on a board without a debugger the
 * BKPT would fault. The port calls these only when rig_stm32f4_clock_init found no RCC. */

#include <stdint.h>

void rig_semihosting_write(const char *text);
__attribute__((noreturn)) void rig_semihosting_exit(uint32_t code);

#endif
