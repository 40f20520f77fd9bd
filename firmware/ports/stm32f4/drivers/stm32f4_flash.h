#ifndef STM32F4_FLASH_H
#define STM32F4_FLASH_H

/* Erasing and programming the F405's flash (RM0090 section 3.6), for the plan partition the
 * serial link uploads into (rig_link_plan.h's store). Sector erase (3.6.3, PSIZE x32: the
 * board's supply is above 2.7 V), byte programming (3.6.4, PSIZE x8: any chunk boundary),
 * stale error flags cleared first, every wait bounded, the caches reset and every byte read
 * back. While the flash erases, code fetched from it stalls: the tick stalls too (1-2 s per
 * 128 KB sector), so the link refuses uploads during motion, a cell uploads with the drives
 * disabled, and the port lengthens the watchdog around each erase (docs/firmware.md).
 * QEMU's netduinoplus2 ignores programming: the read-back then fails, and the upload is
 * refused, which is what the emulator test sees. tests/stm32/flash_model.c models the rest. */

#include <stdint.h>

#include "stm32f4_regs.h"

typedef struct stm32f4_flash {
    stm32f4_flash_regs *regs;
    volatile uint8_t *memory; /* where address 0x08000000 appears: itself on the part */
    uint32_t wait_polls;      /* bound on each BSY wait; 0: the default */
    void (*on_wait)(void *user); /* called at every poll (a host test steps its model) */
    void *user;
} stm32f4_flash;

typedef enum stm32f4_flash_result {
    STM32F4_FLASH_OK = 0,
    STM32F4_FLASH_ERR_LOCKED = -1,   /* the unlock sequence did not clear LOCK */
    STM32F4_FLASH_ERR_TIMEOUT = -2,  /* BSY did not clear within the bound */
    STM32F4_FLASH_ERR_STATUS = -3,   /* SR reported an error (see the flags in *status) */
    STM32F4_FLASH_ERR_VERIFY = -4,   /* a byte reads back other than written (or erased) */
    STM32F4_FLASH_ERR_ARGUMENT = -5  /* not a sector or an address of this part */
} stm32f4_flash_result;

/* The sector holding address, or -1 (sectors 0-3 16 KB, 4 64 KB, 5-11 128 KB). */
int stm32f4_flash_sector_of(uint32_t address);
uint32_t stm32f4_flash_sector_address(unsigned sector);

/* Erases one sector and checks that it reads 0xFF. *status gets SR's error flags. */
stm32f4_flash_result stm32f4_flash_erase_sector(stm32f4_flash *flash, unsigned sector,
                                                uint32_t *status);
/* Programs size bytes at address (erased beforehand) and reads them back. */
stm32f4_flash_result stm32f4_flash_program(stm32f4_flash *flash, uint32_t address,
                                           const uint8_t *data, uint32_t size, uint32_t *status);

#endif
