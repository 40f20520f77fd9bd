#include "stm32f4_watchdog.h"

#include "stm32f4_system_regs.h"

void rig_stm32f4_watchdog_start(uint32_t timeout_ms)
{
    DBGMCU_APB1_FZ |= DBGMCU_APB1_FZ_DBG_IWDG_STOP; /* a debugger's halt is not a hang */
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

rig_reset_cause rig_stm32f4_reset_cause(void)
{
    uint32_t csr = RCC_CSR;
    RCC_CSR |= RCC_CSR_RMVF;
    if (csr & (RCC_CSR_IWDGRSTF | RCC_CSR_WWDGRSTF)) return RIG_RESET_WATCHDOG;
    if (csr & (RCC_CSR_SFTRSTF | RCC_CSR_LPWRRSTF)) return RIG_RESET_SOFTWARE;
    if (csr & (RCC_CSR_PORRSTF | RCC_CSR_BORRSTF | RCC_CSR_PINRSTF)) return RIG_RESET_POWER_ON;
    return RIG_RESET_UNKNOWN;
}

const char *rig_reset_cause_name(rig_reset_cause cause)
{
    switch (cause) {
    case RIG_RESET_POWER_ON: return "power-on or reset pin";
    case RIG_RESET_WATCHDOG: return "the watchdog";
    case RIG_RESET_SOFTWARE: return "software or low-power reset";
    case RIG_RESET_UNKNOWN: return "unknown (no reset flag)";
    }
    return "unknown";
}
