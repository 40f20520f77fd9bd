#ifndef FLASH_MODEL_H
#define FLASH_MODEL_H

/* A register model of the flash interface (RM0090 section 3) for host tests; QEMU's
 * netduinoplus2 ignores flash programming. What the driver relies on:
 *   - CR is locked from reset; KEY1 then KEY2 in KEYR unlocks it, anything else locks it until
 *     reset (3.5.1);
 *   - with SER and STRT, the sector SNB erases to 0xFF, BSY set meanwhile (3.6.3);
 *   - with PG, each byte written to the array programs it: bits can only go from 1 to 0
 *     (3.6.4); a write without PG sets PGSERR and changes nothing;
 *   - erasing a write-protected sector sets WRPERR and erases nothing (3.9.4).
 * Error flags stay set once raised: the model cannot tell the driver's write-1-to-clear from
 * a read, so the driver's clearing of stale flags is not tested here.
 * The driver writes bytes into `array` (as into the memory-mapped flash); flash_model_step
 * (the on_wait hook) applies them to the cells by these rules and makes `array` show the
 * cells again, as a read of the real part would. */

#include <stdbool.h>
#include <stdint.h>

#include "stm32f4_regs.h"

#define FLASH_MODEL_SIZE 0x00100000u

typedef struct flash_model {
    stm32f4_flash_regs regs;
    uint8_t array[FLASH_MODEL_SIZE]; /* what the driver reads and writes */
    uint8_t cells[FLASH_MODEL_SIZE]; /* what the flash holds */
    unsigned busy_steps;             /* BSY for this many more steps */
    uint32_t key_state;              /* 0: locked, 1: KEY1 seen, 2: unlocked */
    bool locked_out;                 /* a wrong key: locked until reset */
    bool ignore_programming;         /* behave as QEMU does: writes change nothing */
    uint32_t write_protected;        /* bit s: sector s is write-protected (WRPERR, 3.9.4) */
    uint32_t watch_from, watch_to;   /* the bytes a step compares (a whole 1 MB scan per
                                        programmed byte would be slow): offsets from the base */
    unsigned erases, programmed;     /* counters for the tests */
} flash_model;

void flash_model_reset(flash_model *m);
void flash_model_step(flash_model *m);
void flash_model_on_wait(void *user);

#endif
