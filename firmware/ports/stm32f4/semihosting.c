#include "semihosting.h"

static uint32_t call(uint32_t operation, const void *argument)
{
    register uint32_t r0 __asm("r0") = operation;
    register const void *r1 __asm("r1") = argument;
    __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void rig_semihosting_write(const char *text)
{
    (void)call(0x04u, text);
}

void rig_semihosting_exit(uint32_t code)
{
    const uint32_t block[2] = {0x20026u /* ADP_Stopped_ApplicationExit */, code};
    (void)call(0x20u, block);
    for (;;) {
    }
}
