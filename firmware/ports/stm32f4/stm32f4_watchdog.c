#include "stm32f4_watchdog.h"

#include "stm32f4_system_regs.h"

void rig_stm32f4_watchdog_start(uint32_t timeout_ms)
{
    DBGMCU_APB1_FZ |= DBGMCU_APB1_FZ_DBG_IWDG_STOP; /* a debugger's halt is not a hang */
    /* Prescaler /32: LSI 32 kHz -> 1 kHz, RLR in milliseconds up to 4095; beyond, /256: 8 ms
     * a count, up to 32 s (the LSI varies 17-47 kHz between parts, so the real timeout is 0.7x
     * to 1.9x this). Calling it again, running, changes the timeout (the flash erase does). */
    uint32_t prescaler = 3u, ms = timeout_ms < 1u ? 1u : timeout_ms;
    uint32_t reload = ms;
    if (ms > 4095u) {
        prescaler = 6u; /* /256 */
        reload = ms / 8u > 4095u ? 4095u : ms / 8u;
    }
    IWDG_KR = IWDG_KEY_START;
    /* PR and RLR take a write only once the last one has reached the LSI domain (RM0090
     * 21.4.4: SR.PVU, SR.RVU); bounded, since QEMU reads 0 there anyway. */
    for (uint32_t i = 0; i < 100000u && (IWDG_SR & 3u); i++) {
    }
    IWDG_KR = IWDG_KEY_UNLOCK;
    IWDG_PR = prescaler;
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
