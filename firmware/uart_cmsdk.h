/*
 * CMSDK APB UART0 of the MPS2 (0x40004000): received bytes go from the RX interrupt into a
 * ring buffer that the main loop drains; what is written goes into a transmit ring that the
 * TX interrupt drains, so that writing never waits for the host: a host that stops reading
 * fills the ring, and what does not fit is refused whole (uart_write false, counted in
 * tx_dropped) instead of stalling the loop until the watchdog resets the board.
 *
 * When the ring is full a received byte is lost: counted in overruns, and the next byte
 * that fits carries a gap mark beside it (not a byte value: every value, NUL included, is
 * the host's), so the line it belonged to is dropped whole (slcan_rx_lost) rather than
 * parsed with a hole in it. The UART's own RX overrun (a byte that
 * came before the previous one was read) is counted and marked the same way.
 */
#ifndef LANDD_FW_UART_CMSDK_H
#define LANDD_FW_UART_CMSDK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define UART_RX_RING 2048u /* a power of two */
#define UART_RX_GAP 0x100u /* in a ring entry: bytes were lost just before this one */
#define UART_TX_RING 4096u /* a power of two; room for a replay pass's output (main.c) */

typedef struct {
    uint32_t rx_bytes;
    uint32_t overruns; /* bytes lost: ring full, or the UART's own overrun */
    uint32_t tx_dropped; /* writes refused whole: the transmit ring had no room */
} uart_stats_t;

void uart_init(void);

/* Next received byte into *b, *gap when bytes were lost just before it; false when the ring
 * is empty. Main loop only. */
bool uart_getc(uint8_t *b, bool *gap);
bool uart_rx_empty(void);

/* Queues s[0, n) whole, or nothing when the transmit ring lacks room (false, counted). */
bool uart_write(const char *s, size_t n);
bool uart_puts(const char *s);
size_t uart_tx_room(void);
bool uart_tx_idle(void); /* everything written has gone to the transmitter */

uart_stats_t uart_stats(void);

#endif
