#include "stm32f4_flash.h"

#include <stddef.h>

#define FLASH_SIZE 0x00100000u /* 1 MB */
#define DEFAULT_WAIT_POLLS 400000000u /* a 128 KB sector erase takes up to 2 s (datasheet) */

int stm32f4_flash_sector_of(uint32_t address)
{
    if (address < STM32F4_FLASH_MEMORY_BASE || address >= STM32F4_FLASH_MEMORY_BASE + FLASH_SIZE) {
        return -1;
    }
    uint32_t offset = address - STM32F4_FLASH_MEMORY_BASE;
    if (offset < 0x10000u) return (int)(offset / 0x4000u);
    if (offset < 0x20000u) return 4;
    return 5 + (int)((offset - 0x20000u) / 0x20000u);
}

uint32_t stm32f4_flash_sector_address(unsigned sector)
{
    if (sector < 4u) return STM32F4_FLASH_MEMORY_BASE + sector * 0x4000u;
    if (sector == 4u) return STM32F4_FLASH_MEMORY_BASE + 0x10000u;
    return STM32F4_FLASH_MEMORY_BASE + 0x20000u + (sector - 5u) * 0x20000u;
}

static uint32_t sector_size(unsigned sector)
{
    return sector < 4u ? 0x4000u : (sector == 4u ? 0x10000u : 0x20000u);
}

static stm32f4_flash_result wait_idle(stm32f4_flash *f, uint32_t *status)
{
    uint32_t polls = f->wait_polls ? f->wait_polls : DEFAULT_WAIT_POLLS;
    for (uint32_t i = 0; i < polls; i++) {
        if (f->on_wait) f->on_wait(f->user);
        uint32_t sr = f->regs->SR;
        if (!(sr & STM32F4_FLASH_SR_BSY)) {
            *status = sr & STM32F4_FLASH_SR_ERRORS;
            if (*status) {
                f->regs->SR = *status; /* the error flags clear by writing 1 (3.9.4) */
                return STM32F4_FLASH_ERR_STATUS;
            }
            return STM32F4_FLASH_OK;
        }
    }
    *status = 0u;
    return STM32F4_FLASH_ERR_TIMEOUT;
}

/* The part acts on a key write at once; a register model needs a step for it. */
static void settle(stm32f4_flash *f)
{
    if (f->on_wait) f->on_wait(f->user);
}

/* KEY1 then KEY2 clears LOCK (3.5.1); a wrong sequence locks CR until reset. */
static stm32f4_flash_result unlock(stm32f4_flash *f)
{
    if (f->regs->CR & STM32F4_FLASH_CR_LOCK) {
        f->regs->KEYR = STM32F4_FLASH_KEY1;
        settle(f);
        f->regs->KEYR = STM32F4_FLASH_KEY2;
        settle(f);
    }
    return (f->regs->CR & STM32F4_FLASH_CR_LOCK) ? STM32F4_FLASH_ERR_LOCKED : STM32F4_FLASH_OK;
}

static void lock(stm32f4_flash *f)
{
    /* Not while BSY (a timed-out operation): CR may not be written then (3.9.7). */
    if (!(f->regs->SR & STM32F4_FLASH_SR_BSY)) f->regs->CR = STM32F4_FLASH_CR_LOCK;
}

/* Error flags left from before (a part may come up with PGSERR set) would fail this
 * operation: they clear by writing 1 (3.9.4). */
static void clear_stale_errors(stm32f4_flash *f)
{
    uint32_t stale = f->regs->SR & STM32F4_FLASH_SR_ERRORS;
    if (stale) f->regs->SR = stale;
}

/* The caches may hold lines from before an erase or a program: reset them before reading
 * back (with the caches off while they reset, 3.5.2). */
static void reset_caches(stm32f4_flash *f)
{
    uint32_t acr = f->regs->ACR;
    uint32_t on = acr & (STM32F4_FLASH_ACR_ICEN | STM32F4_FLASH_ACR_DCEN);
    if (!on) return;
    f->regs->ACR = acr & ~on;
    f->regs->ACR = (acr & ~on) | STM32F4_FLASH_ACR_ICRST | STM32F4_FLASH_ACR_DCRST;
    f->regs->ACR = acr & ~on;
    f->regs->ACR = acr;
}

stm32f4_flash_result stm32f4_flash_erase_sector(stm32f4_flash *f, unsigned sector,
                                                uint32_t *status)
{
    *status = 0u;
    if (sector > 11u) return STM32F4_FLASH_ERR_ARGUMENT;
    stm32f4_flash_result r = wait_idle(f, status);
    if (r == STM32F4_FLASH_ERR_STATUS) r = STM32F4_FLASH_OK; /* stale, cleared below */
    clear_stale_errors(f);
    if (r == STM32F4_FLASH_OK) r = unlock(f);
    if (r != STM32F4_FLASH_OK) return r;
    /* x32: the supply is 2.7-3.6 V on the board (RM0090 table 6); a 128 KB sector then takes
     * 1-2 s (datasheet DS8626, t_ERASE128KB), twice that at x8. */
    f->regs->CR = STM32F4_FLASH_CR_SER | (sector << STM32F4_FLASH_CR_SNB_SHIFT) |
                  STM32F4_FLASH_CR_PSIZE_X32;
    f->regs->CR |= STM32F4_FLASH_CR_STRT;
    r = wait_idle(f, status);
    lock(f);
    reset_caches(f);
    if (r != STM32F4_FLASH_OK) return r;
    uint32_t base = stm32f4_flash_sector_address(sector) - STM32F4_FLASH_MEMORY_BASE;
    for (uint32_t i = 0; i < sector_size(sector); i++) {
        if (f->memory[base + i] != 0xFFu) return STM32F4_FLASH_ERR_VERIFY;
    }
    return STM32F4_FLASH_OK;
}

stm32f4_flash_result stm32f4_flash_program(stm32f4_flash *f, uint32_t address,
                                           const uint8_t *data, uint32_t size, uint32_t *status)
{
    *status = 0u;
    if (size == 0u) return STM32F4_FLASH_OK;
    if (stm32f4_flash_sector_of(address) < 0 || stm32f4_flash_sector_of(address + size - 1u) < 0) {
        return STM32F4_FLASH_ERR_ARGUMENT;
    }
    stm32f4_flash_result r = wait_idle(f, status);
    if (r == STM32F4_FLASH_ERR_STATUS) r = STM32F4_FLASH_OK; /* stale, cleared below */
    clear_stale_errors(f);
    if (r == STM32F4_FLASH_OK) r = unlock(f);
    if (r != STM32F4_FLASH_OK) return r;
    f->regs->CR = STM32F4_FLASH_CR_PG | STM32F4_FLASH_CR_PSIZE_X8;
    uint32_t offset = address - STM32F4_FLASH_MEMORY_BASE;
    for (uint32_t i = 0; i < size && r == STM32F4_FLASH_OK; i++) {
        f->memory[offset + i] = data[i];
        r = wait_idle(f, status);
    }
    lock(f);
    reset_caches(f);
    if (r != STM32F4_FLASH_OK) return r;
    for (uint32_t i = 0; i < size; i++) {
        if (f->memory[offset + i] != data[i]) return STM32F4_FLASH_ERR_VERIFY;
    }
    return STM32F4_FLASH_OK;
}
