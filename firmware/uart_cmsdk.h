/*
 * CMSDK APB UART0 of the MPS2 (0x40004000): received bytes go from the RX interrupt into a
 * ring buffer that the main loop drains; transmission polls the TX-full flag.
 *
 * When the ring is full a received byte is lost: counted in overruns, and the next byte
 * that fits is preceded by UART_LOST_MARK so the line it belonged to is dropped whole
 * (slcan.c) rather than parsed with a hole in it. The UART's own RX overrun (a byte that
 * came before the previous one was read) is counted and marked the same way.
 */
#ifndef LANDD_FW_UART_CMSDK_H
#define LANDD_FW_UART_CMSDK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define UART_RX_RING 2048u /* a power of two */
#define UART_LOST_MARK 0x00u /* never part of an SLCAN line */

typedef struct {
    uint32_t rx_bytes;
    uint32_t overruns; /* bytes lost: ring full, or the UART's own overrun */
} uart_stats_t;

void uart_init(void);

/* Next received byte into *b; false when the ring is empty. Main loop only. */
bool uart_getc(uint8_t *b);
bool uart_rx_empty(void);

/* Blocks while the transmitter is full (QEMU empties it at once unless the host stalls). */
void uart_write(const char *s, size_t n);
void uart_puts(const char *s);

uart_stats_t uart_stats(void);

#endif
