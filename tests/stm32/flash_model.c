#include "flash_model.h"

#include <string.h>

#include "stm32f4_flash.h"

void flash_model_reset(flash_model *m)
{
    memset(&m->regs, 0, sizeof m->regs);
    m->regs.CR = STM32F4_FLASH_CR_LOCK;
    memset(m->cells, 0xFF, sizeof m->cells);
    memcpy(m->array, m->cells, sizeof m->array);
    m->busy_steps = 0;
    m->key_state = 0;
    m->locked_out = false;
    m->erases = m->programmed = 0;
    m->ignore_programming = false;
    m->write_protected = 0;
    m->watch_from = 0;
    m->watch_to = FLASH_MODEL_SIZE;
}

static void take_keys(flash_model *m)
{
    uint32_t key = m->regs.KEYR;
    if (key == 0u) return;
    m->regs.KEYR = 0u; /* write-only: it reads 0 */
    if (m->locked_out) return;
    if (m->key_state == 0u && key == STM32F4_FLASH_KEY1) {
        m->key_state = 1u;
    } else if (m->key_state == 1u && key == STM32F4_FLASH_KEY2) {
        m->key_state = 2u;
        m->regs.CR &= ~STM32F4_FLASH_CR_LOCK;
    } else {
        m->locked_out = true;
    }
}

void flash_model_step(flash_model *m)
{
    /* Setting LOCK (the driver's lock) takes the unlocked state back. */
    if (m->key_state == 2u && (m->regs.CR & STM32F4_FLASH_CR_LOCK)) m->key_state = 0u;
    take_keys(m);
    if (m->busy_steps > 0u) {
        if (--m->busy_steps == 0u) {
            m->regs.SR &= ~STM32F4_FLASH_SR_BSY;
            m->regs.SR |= STM32F4_FLASH_SR_EOP;
        }
        return;
    }
    uint32_t cr = m->regs.CR;
    bool unlocked = !(cr & STM32F4_FLASH_CR_LOCK);
    if (unlocked && (cr & STM32F4_FLASH_CR_SER) && (cr & STM32F4_FLASH_CR_STRT)) {
        unsigned sector = (cr >> STM32F4_FLASH_CR_SNB_SHIFT) & 0xFu;
        uint32_t base = stm32f4_flash_sector_address(sector) - STM32F4_FLASH_MEMORY_BASE;
        uint32_t size = sector < 4u ? 0x4000u : (sector == 4u ? 0x10000u : 0x20000u);
        if (m->write_protected & (1u << sector)) {
            m->regs.SR |= STM32F4_FLASH_SR_WRPERR;
        } else if (!m->ignore_programming) {
            memset(m->cells + base, 0xFF, size);
        }
        memcpy(m->array + base, m->cells + base, size);
        m->regs.CR &= ~STM32F4_FLASH_CR_STRT;
        m->regs.SR |= STM32F4_FLASH_SR_BSY;
        m->busy_steps = 3u;
        m->erases++;
    }
    for (uint32_t i = m->watch_from; i < m->watch_to; i++) {
        if (m->array[i] == m->cells[i]) continue;
        if (unlocked && (cr & STM32F4_FLASH_CR_PG)) {
            if (!m->ignore_programming) m->cells[i] &= m->array[i];
            m->regs.SR |= STM32F4_FLASH_SR_BSY;
            m->busy_steps = 1u;
            m->programmed++;
        } else {
            m->regs.SR |= STM32F4_FLASH_SR_PGSERR;
        }
    }
    memcpy(m->array + m->watch_from, m->cells + m->watch_from, m->watch_to - m->watch_from);
}

void flash_model_on_wait(void *user)
{
    flash_model_step((flash_model *)user);
}
