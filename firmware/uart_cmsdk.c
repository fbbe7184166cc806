/* CMSDK APB UART0 driver: see uart_cmsdk.h. Register layout: CMSDK TRM (DDI0479), APB UART. */
#include "uart_cmsdk.h"

#include <string.h>

#include "board.h"

#define UART_BASE 0x40004000u
#define UART_DATA (*(volatile uint32_t *)(UART_BASE + 0x00u))
#define UART_STATE (*(volatile uint32_t *)(UART_BASE + 0x04u))
#define UART_CTRL (*(volatile uint32_t *)(UART_BASE + 0x08u))
#define UART_INTCLR (*(volatile uint32_t *)(UART_BASE + 0x0Cu))
#define UART_BAUDDIV (*(volatile uint32_t *)(UART_BASE + 0x10u))

#define STATE_TX_FULL 0x1u
#define STATE_RX_FULL 0x2u
#define STATE_RX_OVERRUN 0x8u
#define CTRL_TX_EN 0x1u
#define CTRL_RX_EN 0x2u
#define CTRL_RX_INT_EN 0x8u
#define INT_RX 0x2u

/* Written by the interrupt only (head, lost, counters), read by the loop; tail the reverse. */
static volatile uint8_t ring[UART_RX_RING];
static volatile uint32_t head, tail;
static volatile bool lost;
static volatile uint32_t rx_bytes, overruns;

void uart0_rx_handler(void);

void uart_init(void)
{
    head = tail = 0u;
    lost = false;
    /* The divider matters to real hardware only: QEMU's model sends and receives as fast as
     * its character backend does (no baud-rate throttling), which is what replay wants. */
    UART_BAUDDIV = BOARD_SYSCLK_HZ / 115200u;
    UART_CTRL = CTRL_TX_EN | CTRL_RX_EN | CTRL_RX_INT_EN;
    NVIC_ISER0 = 1u << BOARD_IRQ_UART0_RX;
}

static void push(uint8_t b)
{
    const uint32_t h = head;
    if ((h - tail) >= UART_RX_RING) {
        lost = true;
        overruns++;
        return;
    }
    if (lost) {
        if ((h + 1u - tail) >= UART_RX_RING) {
            overruns++; /* no room for the mark and the byte: this one is lost as well */
            return;
        }
        ring[h % UART_RX_RING] = UART_LOST_MARK;
        ring[(h + 1u) % UART_RX_RING] = b;
        head = h + 2u;
        lost = false;
        return;
    }
    ring[h % UART_RX_RING] = b;
    head = h + 1u;
}

void uart0_rx_handler(void)
{
    UART_INTCLR = INT_RX;
    if ((UART_STATE & STATE_RX_OVERRUN) != 0u) {
        UART_STATE = STATE_RX_OVERRUN; /* write one to clear */
        overruns++;
        lost = true;
    }
    while ((UART_STATE & STATE_RX_FULL) != 0u) {
        push((uint8_t)UART_DATA);
        rx_bytes++;
    }
}

bool uart_getc(uint8_t *b)
{
    const uint32_t t = tail;
    if (t == head) {
        return false;
    }
    *b = ring[t % UART_RX_RING];
    tail = t + 1u;
    return true;
}

bool uart_rx_empty(void)
{
    return tail == head;
}

void uart_write(const char *s, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        while ((UART_STATE & STATE_TX_FULL) != 0u) {
        }
        UART_DATA = (uint8_t)s[i];
    }
}

void uart_puts(const char *s)
{
    uart_write(s, strlen(s));
}

uart_stats_t uart_stats(void)
{
    uart_stats_t st;
    board_irq_disable();
    st.rx_bytes = rx_bytes;
    st.overruns = overruns;
    board_irq_enable();
    return st;
}
