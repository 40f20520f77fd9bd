#include "stm32f4_console.h"

#include <math.h>
#include <string.h>

#include "rig_divide.h"
#include "stm32f4_system_regs.h"
#include "stm32f4_usart.h"

#define CONSOLE_BAUD 115200u

void rig_console_init(uint32_t bus_hz, bool tx_interrupt)
{
    rig_usart_init(&rig_usart_console, USART2_BASE, bus_hz, CONSOLE_BAUD, NULL, tx_interrupt);
}

void rig_console_poll(void)
{
    rig_usart_poll_tx(&rig_usart_console);
}

void rig_console_text(const char *text)
{
    /* A full ring drops the rest of the text: the console never holds up the generator. */
    (void)rig_usart_write(&rig_usart_console, (const uint8_t *)text, strlen(text));
}

void rig_console_u32(uint32_t value)
{
    char digits[11];
    int n = 0;
    do {
        digits[n++] = (char)('0' + value % 10u);
        value /= 10u;
    } while (value != 0u);
    char text[12];
    for (int i = 0; i < n; i++) text[i] = digits[n - 1 - i];
    text[n] = '\0';
    rig_console_text(text);
}

void rig_console_i32(int32_t value)
{
    if (value < 0) rig_console_text("-");
    rig_console_u32(value < 0 ? 0u - (uint32_t)value : (uint32_t)value);
}

void rig_console_hex_text(uint32_t value, char text[11])
{
    text[0] = '0';
    text[1] = 'x';
    for (int i = 0; i < 8; i++) text[2 + i] = "0123456789abcdef"[(value >> (28 - 4 * i)) & 0xFu];
    text[10] = '\0';
}

void rig_console_hex(uint32_t value)
{
    char text[11];
    rig_console_hex_text(value, text);
    rig_console_text(text);
}

void rig_console_decimal(double value)
{
    if (isnan(value)) {
        rig_console_text("nan");
        return;
    }
    if (value < 0.0) rig_console_text("-");
    value = fabs(value);
    if (value >= 4294967295.0) {
        rig_console_text("inf");
        return;
    }
    uint32_t fraction;
    uint64_t whole = rig_divide_u64((uint64_t)(value * 1e6 + 0.5), 1000000u, &fraction);
    rig_console_u32((uint32_t)whole);
    char text[8] = ".000000";
    for (int i = 6; i >= 1; i--) {
        text[i] = (char)('0' + fraction % 10u);
        fraction /= 10u;
    }
    rig_console_text(text);
}

void rig_console_flush_blocking(const char *text)
{
    rig_usart_flush_blocking(&rig_usart_console, text);
}

void rig_console_fatal(const char *text)
{
    rig_usart_drop_queued(&rig_usart_console);
    rig_usart_flush_blocking(&rig_usart_console, text);
}
