#include "stm32f4_clock.h"

#include "stm32f4_system_regs.h"

/* Polls of a ready flag: HSE start-up takes up to 2 ms at most crystals' worst, the PLL lock
 * about 100 us; at 16 MHz HSI a poll is a few cycles, so this bounds each wait to tens of ms. */
#define READY_POLLS 200000u

static int wait_set(volatile uint32_t *reg, uint32_t mask, uint32_t value)
{
    for (uint32_t i = 0; i < READY_POLLS; i++) {
        if ((*reg & mask) == value) return 1;
    }
    return 0;
}

#define HSI_HZ 16000000u

rig_clock rig_stm32f4_clock_init(void)
{
    const rig_clock pll = {RIG_CLOCK_PLL, RIG_STM32_SYSCLK_HZ, RIG_STM32_APB1_HZ,
                           RIG_STM32_APB2_HZ};
    /* From reset the core and both buses run on HSI, undivided. */
    const rig_clock hsi = {RIG_CLOCK_NO_HSE, HSI_HZ, HSI_HZ, HSI_HZ};
    if (RCC_CR == 0u) return (rig_clock){RIG_CLOCK_EMULATED, pll.sysclk_hz, pll.apb1_hz,
                                         pll.apb2_hz};

    RCC_CR |= RCC_CR_HSEON;
    if (!wait_set(&RCC_CR, RCC_CR_HSERDY, RCC_CR_HSERDY)) return hsi;

    /* VCO in = HSE / M = 1 MHz, VCO out = N x 1 MHz = 336 MHz, SYSCLK = VCO / P = 168 MHz,
     * the 48 MHz domain = VCO / Q = 48 MHz (RM0090 section 7.3.2). */
    const uint32_t m = RIG_STM32_HSE_HZ / 1000000u, n = 336u, p_code = 0u /* P = 2 */, q = 7u;
    RCC_PLLCFGR = m | (n << 6) | (p_code << 16) | RCC_PLLCFGR_SRC_HSE | (q << 24);
    RCC_CR |= RCC_CR_PLLON;
    if (!wait_set(&RCC_CR, RCC_CR_PLLRDY, RCC_CR_PLLRDY)) {
        return (rig_clock){RIG_CLOCK_NO_PLL, HSI_HZ, HSI_HZ, HSI_HZ};
    }

    /* 5 wait states at 168 MHz and 2.7-3.6 V (RM0090 table 10), before the switch. */
    FLASH_ACR = FLASH_ACR_LATENCY_5WS | FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN;
    RCC_CFGR = RCC_CFGR_PPRE1_DIV4 | RCC_CFGR_PPRE2_DIV2 | RCC_CFGR_SW_PLL;
    if (!wait_set(&RCC_CFGR, RCC_CFGR_SWS_MASK, RCC_CFGR_SWS_PLL)) {
        /* Still on HSI, with the bus dividers already applied. */
        return (rig_clock){RIG_CLOCK_NO_PLL, HSI_HZ, HSI_HZ / 4u, HSI_HZ / 2u};
    }
    return pll;
}

const char *rig_clock_status_name(rig_clock_status status)
{
    switch (status) {
    case RIG_CLOCK_PLL: return "168 MHz from the HSE crystal";
    case RIG_CLOCK_EMULATED: return "emulated (no RCC model): 168 MHz assumed";
    case RIG_CLOCK_NO_HSE: return "the HSE crystal did not start";
    case RIG_CLOCK_NO_PLL: return "the PLL did not lock";
    }
    return "unknown";
}
