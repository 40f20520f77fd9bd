#ifndef STM32F4_USART_H
#define STM32F4_USART_H

/* USART1 (the link to the host) and USART2 (the console), 8N1, no flow control. Both
 * directions are interrupt-driven through rings: a busy main loop loses no received byte, no
 * caller ever waits for the wire, and the main loop may sleep (WFI) between ticks. Each ring
 * has one writer and one reader (the interrupt on one side, the main loop on the other). */

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define RIG_USART_RX_RING 256u /* powers of two */
#define RIG_USART_TX_RING 1024u /* 4 telemetry frames of 6 joints, 5 ms at 2 Mbaud */

typedef struct rig_usart {
    uint32_t base;
    uint8_t *rx; /* RIG_USART_RX_RING bytes, the caller's; NULL: the USART does not receive
                    (the console: 256 B of RAM it would never use) */
    volatile uint32_t rx_head; /* the interrupt writes */
    uint32_t rx_tail;          /* the main loop reads */
    volatile uint32_t rx_overruns; /* bytes lost: the ring was full, or ORE */
    uint8_t tx[RIG_USART_TX_RING];
    volatile uint32_t tx_head; /* the main loop writes */
    volatile uint32_t tx_tail; /* the interrupt reads (or rig_usart_poll_tx) */
    /* QEMU's USART model raises no TXE interrupt, only RXNE: there the main loop moves the
     * bytes itself (rig_usart_poll_tx), which an emulated wire, always empty, takes at once. */
    bool tx_interrupt;
} rig_usart;

extern rig_usart rig_usart_link;    /* USART1 */
extern rig_usart rig_usart_console; /* USART2 */

/* rx_ring: the receive ring, RIG_USART_RX_RING bytes, or NULL for a USART that only sends. */
void rig_usart_init(rig_usart *usart, uint32_t base, uint32_t bus_hz, uint32_t baud,
                    uint8_t *rx_ring, bool tx_interrupt);
/* Queues bytes; returns how many fit (the rest is the caller's to retry or drop). */
size_t rig_usart_write(rig_usart *usart, const uint8_t *bytes, size_t count);
size_t rig_usart_tx_space(const rig_usart *usart);
/* Without the TXE interrupt: moves queued bytes to the wire while TXE is set. Main loop. */
void rig_usart_poll_tx(rig_usart *usart);
/* Whether every queued byte has gone to the wire. */
int rig_usart_tx_idle(const rig_usart *usart);
/* Pops one received byte: 1, or 0 if there is none. Main loop. */
int rig_usart_read(rig_usart *usart, uint8_t *byte);
/* Sends every queued byte and then text, waiting on TXE with a bound and with the
 * interrupt off: for the fatal path only, where interrupts may be masked. Nothing before
 * rig_usart_init. */
void rig_usart_flush_blocking(rig_usart *usart, const char *text);
/* Forgets the queued bytes (the fatal path: its own message matters, the backlog does not). */
void rig_usart_drop_queued(rig_usart *usart);
/* The interrupt of one instance: RXNE into the ring, TXE from it. */
void rig_usart_interrupt(rig_usart *usart);

#endif
