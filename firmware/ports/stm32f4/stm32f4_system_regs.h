#ifndef STM32F4_SYSTEM_REGS_H
#define STM32F4_SYSTEM_REGS_H

/* The core and system registers the port itself uses, at their addresses: the Cortex-M4 system
 * control block, SysTick and NVIC (ARM DDI 0403, B3.2-B3.4), and from RM0090 the RCC (section
 * 7.3), the flash interface (3.9), GPIOA (8.4), USART1 (30.6) and the IWDG (21.4). Only the
 * bits the port uses are named. The peripheral drivers (drivers/) have their own. */

#include <stdint.h>

#define RIG_REG(address) (*(volatile uint32_t *)(address))

/* System control block. */
#define SCB_VTOR RIG_REG(0xE000ED08u)
#define SCB_AIRCR RIG_REG(0xE000ED0Cu)
#define SCB_SHPR3 RIG_REG(0xE000ED20u)  /* PRI_15 (SysTick) in bits 31:24 */
#define SCB_SHCSR RIG_REG(0xE000ED24u)
#define SCB_CFSR RIG_REG(0xE000ED28u)
#define SCB_HFSR RIG_REG(0xE000ED2Cu)
#define SCB_AIRCR_VECTKEY (0x05FAu << 16)
#define SCB_AIRCR_SYSRESETREQ (1u << 2)
#define SCB_SHCSR_FAULTS_ENABLE ((1u << 16) | (1u << 17) | (1u << 18)) /* Mem, Bus, Usage */

/* SysTick. */
#define SYST_CSR RIG_REG(0xE000E010u)
#define SYST_RVR RIG_REG(0xE000E014u)
#define SYST_CVR RIG_REG(0xE000E018u)
#define SYST_CSR_ENABLE (1u << 0)
#define SYST_CSR_TICKINT (1u << 1)
#define SYST_CSR_CLKSOURCE_CORE (1u << 2)
#define SYST_RVR_MAX 0x00FFFFFFu

/* NVIC. */
#define NVIC_ISER(n) RIG_REG(0xE000E100u + 4u * (n))
#define NVIC_ICER(n) RIG_REG(0xE000E180u + 4u * (n))
#define NVIC_IPR_BYTE(irq) (*(volatile uint8_t *)(0xE000E400u + (irq)))

/* RCC. */
#define RCC_CR RIG_REG(0x40023800u)
#define RCC_PLLCFGR RIG_REG(0x40023804u)
#define RCC_CFGR RIG_REG(0x40023808u)
#define RCC_AHB1ENR RIG_REG(0x40023830u)
#define RCC_APB1ENR RIG_REG(0x40023840u)
#define RCC_APB2ENR RIG_REG(0x40023844u)
#define RCC_CSR RIG_REG(0x40023874u)
#define RCC_CR_HSION (1u << 0)
#define RCC_CR_HSIRDY (1u << 1)
#define RCC_CR_HSEON (1u << 16)
#define RCC_CR_HSERDY (1u << 17)
#define RCC_CR_PLLON (1u << 24)
#define RCC_CR_PLLRDY (1u << 25)
#define RCC_PLLCFGR_SRC_HSE (1u << 22)
#define RCC_CFGR_SW_PLL 2u
#define RCC_CFGR_SWS_MASK (3u << 2)
#define RCC_CFGR_SWS_PLL (2u << 2)
#define RCC_CFGR_PPRE1_DIV4 (5u << 10)
#define RCC_CFGR_PPRE2_DIV2 (4u << 13)
#define RCC_AHB1ENR_GPIOAEN (1u << 0)
#define RCC_APB2ENR_USART1EN (1u << 4)
#define RCC_APB1ENR_USART2EN (1u << 17)
#define RCC_CSR_RMVF (1u << 24)
#define RCC_CSR_BORRSTF (1u << 25)
#define RCC_CSR_PINRSTF (1u << 26)
#define RCC_CSR_PORRSTF (1u << 27)
#define RCC_CSR_SFTRSTF (1u << 28)
#define RCC_CSR_IWDGRSTF (1u << 29)
#define RCC_CSR_WWDGRSTF (1u << 30)
#define RCC_CSR_LPWRRSTF (1u << 31)

/* Flash interface. */
#define FLASH_ACR RIG_REG(0x40023C00u)
#define FLASH_ACR_LATENCY_5WS 5u
#define FLASH_ACR_PRFTEN (1u << 8)
#define FLASH_ACR_ICEN (1u << 9)
#define FLASH_ACR_DCEN (1u << 10)

/* GPIOA: PA2/PA3 = USART2 TX/RX, PA9/PA10 = USART1 TX/RX, all alternate function 7
 * (datasheet DS8626, table 9). */
#define GPIOA_MODER RIG_REG(0x40020000u)
#define GPIOA_AFRL RIG_REG(0x40020020u)
#define GPIOA_AFRH RIG_REG(0x40020024u)

/* USART1 (APB2, the link) and USART2 (APB1, the console): the same register block. */
#define USART1_BASE 0x40011000u
#define USART2_BASE 0x40004400u
#define USART_SR(base) RIG_REG((base) + 0x00u)
#define USART_DR(base) RIG_REG((base) + 0x04u)
#define USART_BRR(base) RIG_REG((base) + 0x08u)
#define USART_CR1(base) RIG_REG((base) + 0x0Cu)
#define USART_SR_ORE (1u << 3)
#define USART_SR_RXNE (1u << 5)
#define USART_SR_TXE (1u << 7)
#define USART_CR1_RE (1u << 2)
#define USART_CR1_TE (1u << 3)
#define USART_CR1_RXNEIE (1u << 5)
#define USART_CR1_TXEIE (1u << 7)
#define USART_CR1_UE (1u << 13)
#define USART1_IRQ 37u
#define USART2_IRQ 38u
/* CAN1's interrupt lines (RM0090 section 12.2, table 61): TX mailbox empty, FIFO0, FIFO1. */
#define CAN1_TX_IRQ 19u
#define CAN1_RX1_IRQ 21u

/* TIM2, a 32-bit timer, free-running as the tick's cost meter (RM0090 section 18.4). */
#define TIM2_CR1 RIG_REG(0x40000000u)
#define TIM2_EGR RIG_REG(0x40000014u)
#define TIM2_CNT RIG_REG(0x40000024u)
#define TIM2_PSC RIG_REG(0x40000028u)
#define TIM2_ARR RIG_REG(0x4000002Cu)
#define TIM_CR1_CEN (1u << 0)
#define RCC_APB1ENR_TIM2EN (1u << 0)

/* Debug MCU: freeze the IWDG while a debugger halts the core (RM0090 section 38.16.4). */
#define DBGMCU_APB1_FZ RIG_REG(0xE0042008u)
#define DBGMCU_APB1_FZ_DBG_IWDG_STOP (1u << 12)

/* Independent watchdog. */
#define IWDG_KR RIG_REG(0x40003000u)
#define IWDG_PR RIG_REG(0x40003004u)
#define IWDG_RLR RIG_REG(0x40003008u)
#define IWDG_SR RIG_REG(0x4000300Cu)
#define IWDG_KEY_REFRESH 0xAAAAu
#define IWDG_KEY_UNLOCK 0x5555u
#define IWDG_KEY_START 0xCCCCu

#endif
