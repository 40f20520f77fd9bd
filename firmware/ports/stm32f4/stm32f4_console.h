#ifndef STM32F4_CONSOLE_H
#define STM32F4_CONSOLE_H

/* The console: plain text lines on USART2 for a person or a log (boot report, refusals,
 * faults, the final state). The link to the host is USART1. No printf: newlib's would bring
 * the heap and 10 KB of float formatting for a handful of numbers. */

#include <stdbool.h>
#include <stdint.h>

void rig_console_init(uint32_t bus_hz, bool tx_interrupt);
/* Without the TXE interrupt (under QEMU), moves queued text to the wire: the main loop. */
void rig_console_poll(void);
void rig_console_text(const char *text);
void rig_console_u32(uint32_t value);
void rig_console_i32(int32_t value);
void rig_console_hex(uint32_t value);
/* "0x" and eight hex digits into text (11 bytes with the NUL), for paths that cannot queue. */
void rig_console_hex_text(uint32_t value, char text[11]);
/* value with six decimals ("-12.345678"); "nan", "inf" and "-inf" as such. Boot and report
 * paths only: it is double arithmetic. */
void rig_console_decimal(double value);
/* Writes what is queued and then text, waiting on the wire. */
void rig_console_flush_blocking(const char *text);
/* Drops the queued text and writes only text, waiting on the wire: the fatal path, where the
 * backlog (up to 2 KB, 180 ms at 115200 baud) could outlast the watchdog. */
void rig_console_fatal(const char *text);

#endif
