#include "stm32f4_usart.h"

#include "stm32f4_port.h"
#include "stm32f4_system_regs.h"

rig_usart rig_usart_link;
rig_usart rig_usart_console;

/* PA pin as alternate function 7 (USART1/2). */
static void pin_af7(uint32_t pin)
{
    GPIOA_MODER = (GPIOA_MODER & ~(3u << (2u * pin))) | (2u << (2u * pin));
    if (pin < 8u) {
        GPIOA_AFRL = (GPIOA_AFRL & ~(0xFu << (4u * pin))) | (7u << (4u * pin));
    } else {
        GPIOA_AFRH = (GPIOA_AFRH & ~(0xFu << (4u * (pin - 8u)))) | (7u << (4u * (pin - 8u)));
    }
}

void rig_usart_init(rig_usart *usart, uint32_t base, uint32_t bus_hz, uint32_t baud,
                    uint8_t *rx_ring, bool tx_interrupt)
{
    usart->base = base;
    usart->rx = rx_ring;
    usart->tx_interrupt = tx_interrupt;
    usart->rx_head = usart->rx_tail = 0u;
    usart->rx_overruns = 0u;
    usart->tx_head = usart->tx_tail = 0u;
    RCC_AHB1ENR |= RCC_AHB1ENR_GPIOAEN;
    if (base == USART1_BASE) {
        RCC_APB2ENR |= RCC_APB2ENR_USART1EN;
        pin_af7(9u);
        pin_af7(10u);
    } else {
        RCC_APB1ENR |= RCC_APB1ENR_USART2EN;
        pin_af7(2u);
        pin_af7(3u);
    }
    /* Oversampling by 16: BRR = bus / baud, rounded, holds mantissa and fraction in one
     * (RM0090 section 30.3.4). */
    USART_BRR(base) = (bus_hz + baud / 2u) / baud;
    uint32_t cr1 = USART_CR1_UE | USART_CR1_TE;
    if (rx_ring != NULL) cr1 |= USART_CR1_RE | USART_CR1_RXNEIE;
    USART_CR1(base) = cr1;
    uint32_t irq = base == USART1_BASE ? USART1_IRQ : USART2_IRQ;
    NVIC_IPR_BYTE(irq) = 0x80u; /* below the tick (0x40): the tick is never late */
    NVIC_ISER(irq / 32u) = 1u << (irq % 32u);
}

size_t rig_usart_tx_space(const rig_usart *usart)
{
    return RIG_USART_TX_RING - (usart->tx_head - usart->tx_tail);
}

size_t rig_usart_write(rig_usart *usart, const uint8_t *bytes, size_t count)
{
    if (usart->base == 0u) return 0u;
    size_t space = rig_usart_tx_space(usart);
    if (count > space) count = space;
    uint32_t head = usart->tx_head;
    for (size_t i = 0; i < count; i++) {
        usart->tx[head++ & (RIG_USART_TX_RING - 1u)] = bytes[i];
    }
    __asm volatile("dmb" ::: "memory"); /* the bytes land before the index moves */
    usart->tx_head = head;
    /* The interrupt clears TXEIE when the ring runs dry; setting it again here is harmless
     * even if the interrupt cleared it in between (it then finds the new bytes). */
    if (usart->tx_interrupt) USART_CR1(usart->base) |= USART_CR1_TXEIE;
    return count;
}

void rig_usart_poll_tx(rig_usart *usart)
{
    if (usart->tx_interrupt || usart->base == 0u) return;
    while (usart->tx_tail != usart->tx_head && (USART_SR(usart->base) & USART_SR_TXE)) {
        USART_DR(usart->base) = usart->tx[usart->tx_tail & (RIG_USART_TX_RING - 1u)];
        usart->tx_tail = usart->tx_tail + 1u;
    }
}

int rig_usart_tx_idle(const rig_usart *usart)
{
    return usart->tx_tail == usart->tx_head;
}

int rig_usart_read(rig_usart *usart, uint8_t *byte)
{
    if (usart->rx == NULL || usart->rx_tail == usart->rx_head) return 0;
    *byte = usart->rx[usart->rx_tail & (RIG_USART_RX_RING - 1u)];
    __asm volatile("dmb" ::: "memory"); /* the byte is read before the slot is given back */
    usart->rx_tail++;
    return 1;
}

void rig_usart_interrupt(rig_usart *u)
{
    uint32_t sr = USART_SR(u->base);
    if (u->rx != NULL && (sr & (USART_SR_RXNE | USART_SR_ORE))) {
        /* Reading DR clears RXNE, and ORE after the SR read (RM0090 section 30.6.1). */
        uint8_t byte = (uint8_t)USART_DR(u->base);
        if (sr & USART_SR_ORE) u->rx_overruns++;
        if (u->rx_head - u->rx_tail < RIG_USART_RX_RING) {
            u->rx[u->rx_head & (RIG_USART_RX_RING - 1u)] = byte;
            __asm volatile("dmb" ::: "memory"); /* the byte lands before the index moves */
            u->rx_head++;
        } else {
            u->rx_overruns++;
        }
    }
    if ((sr & USART_SR_TXE) && (USART_CR1(u->base) & USART_CR1_TXEIE)) {
        if (u->tx_tail != u->tx_head) {
            USART_DR(u->base) = u->tx[u->tx_tail & (RIG_USART_TX_RING - 1u)];
            u->tx_tail = u->tx_tail + 1u;
        } else {
            USART_CR1(u->base) &= ~USART_CR1_TXEIE;
        }
    }
}

void rig_port_usart1_handler(void)
{
    rig_usart_interrupt(&rig_usart_link);
}

void rig_port_usart2_handler(void)
{
    rig_usart_interrupt(&rig_usart_console);
}

#define TXE_POLLS 100000u /* at 115200 baud a byte takes 87 us: far longer than any wait here */

static void put_blocking(rig_usart *usart, uint8_t byte)
{
    for (uint32_t i = 0; i < TXE_POLLS && !(USART_SR(usart->base) & USART_SR_TXE); i++) {
    }
    USART_DR(usart->base) = byte;
}

void rig_usart_flush_blocking(rig_usart *usart, const char *text)
{
    if (usart->base == 0u) return; /* a fault before the console was set up */
    USART_CR1(usart->base) &= ~USART_CR1_TXEIE;
    while (usart->tx_tail != usart->tx_head) {
        put_blocking(usart, usart->tx[usart->tx_tail & (RIG_USART_TX_RING - 1u)]);
        usart->tx_tail = usart->tx_tail + 1u;
    }
    for (const char *c = text; *c; c++) put_blocking(usart, (uint8_t)*c);
}

void rig_usart_drop_queued(rig_usart *usart)
{
    usart->tx_tail = usart->tx_head;
}
