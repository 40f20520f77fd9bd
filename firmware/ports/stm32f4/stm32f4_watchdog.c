#include "stm32f4_watchdog.h"

#include "stm32f4_system_regs.h"

void rig_stm32f4_watchdog_start(uint32_t timeout_ms)
{
    /* Prescaler /32: LSI 32 kHz -> 1 kHz, so RLR counts milliseconds (up to 4095; the LSI
     * varies 17-47 kHz between parts, so the real timeout is 0.7x to 1.9x this). */
    uint32_t reload = timeout_ms > 4095u ? 4095u : (timeout_ms < 1u ? 1u : timeout_ms);
    IWDG_KR = IWDG_KEY_START;
    IWDG_KR = IWDG_KEY_UNLOCK;
    IWDG_PR = 3u; /* /32 */
    IWDG_RLR = reload;
    IWDG_KR = IWDG_KEY_REFRESH;
}

void rig_stm32f4_watchdog_refresh(void)
{
    IWDG_KR = IWDG_KEY_REFRESH;
}

bool rig_stm32f4_watchdog_caused_reset(void)
{
    bool was = (RCC_CSR & RCC_CSR_IWDGRSTF) != 0u;
    RCC_CSR |= RCC_CSR_RMVF;
    return was;
}
