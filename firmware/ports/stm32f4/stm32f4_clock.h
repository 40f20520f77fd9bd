#ifndef STM32F4_CLOCK_H
#define STM32F4_CLOCK_H

/* The clock tree: 168 MHz SYSCLK from the HSE crystal through the main PLL, APB1 at 42 MHz,
 * APB2 at 84 MHz (RM0090 section 6.2). */

#include <stdint.h>

#ifndef RIG_STM32_HSE_HZ
#define RIG_STM32_HSE_HZ 8000000u /* the board's crystal; PLLM divides it to 1 MHz */
#endif
#define RIG_STM32_SYSCLK_HZ 168000000u
#define RIG_STM32_APB1_HZ 42000000u
#define RIG_STM32_APB2_HZ 84000000u

typedef enum rig_clock_status {
    RIG_CLOCK_PLL = 0,      /* 168 MHz from the crystal */
    /* RCC reads as zero: no silicon has that (HSION and HSIRDY are set from reset), so this is
     * an emulator that does not model the RCC (QEMU's netduinoplus2). Its core and SysTick run
     * at 168 MHz whatever the RCC says. */
    RIG_CLOCK_EMULATED = 1,
    RIG_CLOCK_NO_HSE = -1,  /* the crystal did not start within the bound: still on HSI */
    RIG_CLOCK_NO_PLL = -2   /* the PLL did not lock within the bound: still on HSI */
} rig_clock_status;

typedef struct rig_clock {
    rig_clock_status status;
    /* What the buses really run at, so that a failed start still gets a readable console. */
    uint32_t sysclk_hz, apb1_hz, apb2_hz;
} rig_clock;

/* Sets the clock tree up, each wait bounded. Only RIG_CLOCK_PLL and RIG_CLOCK_EMULATED leave
 * the core at RIG_STM32_SYSCLK_HZ; with the others the tick would not have the plan's period,
 * and the generator refuses to run. */
rig_clock rig_stm32f4_clock_init(void);
const char *rig_clock_status_name(rig_clock_status status);

#endif
