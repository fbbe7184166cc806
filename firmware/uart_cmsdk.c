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
#define CTRL_TX_INT_EN 0x4u
#define CTRL_RX_INT_EN 0x8u
#define INT_TX 0x1u
#define INT_RX 0x2u

/* Written by the interrupt only (head, lost, counters), read by the loop; tail the reverse. */
static volatile uint16_t ring[UART_RX_RING];
static volatile uint32_t head;
static volatile uint32_t tail;
static volatile bool lost;
static volatile uint32_t rx_bytes;
static volatile uint32_t overruns;

/* Transmit ring: the loop writes head (interrupts off), the TX interrupt moves tail. */
static volatile uint8_t tx_ring[UART_TX_RING];
static volatile uint32_t tx_head;
static volatile uint32_t tx_tail;
static volatile uint32_t tx_dropped;

void uart0_rx_handler(void);
void uart0_tx_handler(void);

void uart_init(void)
{
    head = 0u;
    tail = 0u;
    lost = false;
    tx_head = 0u;
    tx_tail = 0u;
    /* The divider matters to real hardware only: QEMU's model sends and receives as fast as
     * its character backend does (no baud-rate throttling), which is what replay wants. */
    UART_BAUDDIV = BOARD_SYSCLK_HZ / 115200u;
    UART_CTRL = CTRL_TX_EN | CTRL_RX_EN | CTRL_TX_INT_EN | CTRL_RX_INT_EN;
    NVIC_ISER0 = (1u << BOARD_IRQ_UART0_RX) | (1u << BOARD_IRQ_UART0_TX);
}

static void push(uint8_t b)
{
    const uint32_t h = head;
    if ((h - tail) >= UART_RX_RING) {
        lost = true;
        overruns++;
        return;
    }
    /* The gap travels with the first byte after it, out of band: every byte value, NUL
     * included, is the host's. */
    ring[h % UART_RX_RING] = (uint16_t)(lost ? (UART_RX_GAP | b) : b);
    lost = false;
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

bool uart_getc(uint8_t *b, bool *gap)
{
    const uint32_t t = tail;
    if (t == head) {
        return false;
    }
    const uint16_t e = ring[t % UART_RX_RING];
    *b = (uint8_t)e;
    *gap = (e & UART_RX_GAP) != 0u;
    tail = t + 1u;
    return true;
}

bool uart_rx_empty(void)
{
    return tail == head;
}

/* Hands the transmitter what it can take now; with interrupts off or from the TX interrupt. */
static void tx_pump(void)
{
    while ((tx_tail != tx_head) && ((UART_STATE & STATE_TX_FULL) == 0u)) {
        UART_DATA = tx_ring[tx_tail % UART_TX_RING];
        tx_tail = tx_tail + 1u;
    }
}

void uart0_tx_handler(void)
{
    UART_INTCLR = INT_TX;
    tx_pump();
}

size_t uart_tx_room(void)
{
    const uint32_t used = tx_head - tx_tail;
    return UART_TX_RING - (size_t)used;
}

bool uart_tx_idle(void)
{
    return tx_head == tx_tail;
}

bool uart_write(const char *s, size_t n)
{
    board_irq_disable();
    const bool fits = n <= uart_tx_room();
    if (fits) {
        uint32_t h = tx_head;
        for (size_t i = 0; i < n; i++) {
            tx_ring[h % UART_TX_RING] = (uint8_t)s[i];
            h++;
        }
        tx_head = h;
        tx_pump();
    } else {
        tx_dropped++;
    }
    board_irq_enable();
    return fits;
}

bool uart_puts(const char *s)
{
    return uart_write(s, strlen(s));
}

uart_stats_t uart_stats(void)
{
    uart_stats_t st;
    board_irq_disable();
    st.rx_bytes = rx_bytes;
    st.overruns = overruns;
    st.tx_dropped = tx_dropped;
    board_irq_enable();
    return st;
}
