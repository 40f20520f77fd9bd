#ifndef STM32F4_PORT_H
#define STM32F4_PORT_H

/* The STM32F4 port's entry points that the vector table names, and its last resort. */

#include <stdint.h>

/* SysTick: one rig_runtime_tick per period (stm32f4_generator.c). */
void rig_port_tick_handler(void);
/* USART1 (the link) and USART2 (the console) interrupts (stm32f4_usart.c). */
void rig_port_usart1_handler(void);
void rig_port_usart2_handler(void);
/* CAN1 TX, RX0 and RX1 (stm32f4_backend_can.c; weak, unexpected, in other images). */
void rig_port_can1_handler(void);

/* Puts every output in its safe state, reports what happened on the console, and ends:
 * through semihosting under an emulator, else by waiting for the watchdog's reset. Safe to call
 * from any handler, with interrupts in any state. */
__attribute__((noreturn)) void rig_port_fatal(const char *what, uint32_t detail);

#endif
