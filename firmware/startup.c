/*
 * Vector table and reset handler for the Cortex-M4F of QEMU's mps2-an386.
 *
 * The reset handler enables the FPU first: the core and tables are built with
 * -mfloat-abi=hard, and the first VFP instruction with CP10/CP11 disabled raises a
 * UsageFault that, this early, ends in a silent lock-up. Then .data is copied from its
 * load address and .bss zeroed before main() runs. Nothing here may touch a float.
 */
#include <stdint.h>

#include "watchdog.h"

extern uint32_t __data_start[];
extern uint32_t __data_end[];
extern uint32_t __data_load[];
extern uint32_t __bss_start[];
extern uint32_t __bss_end[];
extern uint32_t __stack_top[];

int main(void);
void reset_handler(void);
void default_handler(void);
void nmi_handler(void);
void hardfault_handler(void);
void systick_handler(void);
void uart0_rx_handler(void);
void uart0_tx_handler(void);

#define CPACR (*(volatile uint32_t *)0xE000ED88u)

void reset_handler(void)
{
    CPACR |= ((uint32_t)0xFu << 20); /* CP10 and CP11: full access */
    __asm volatile("dsb\n\tisb" ::: "memory");
    const uint32_t *src = __data_load;
    for (uint32_t *dst = __data_start; dst < __data_end; dst++) {
        *dst = *src;
        src++;
    }
    for (uint32_t *dst = __bss_start; dst < __bss_end; dst++) {
        *dst = 0u;
    }
    (void)main();
    for (;;) {
        __asm volatile("wfi");
    }
}

/* An unexpected interrupt or a fault: stop here and let the watchdog reset the board, which
 * main() then reports at boot (wdog_reset_reason). */
void default_handler(void)
{
    wdog_note_fault();
    for (;;) {
    }
}

void hardfault_handler(void) __attribute__((alias("default_handler")));

typedef void (*vector_t)(void);

/* 16 system exceptions, then the 32 interrupts of the AN386 image (UART0 RX is IRQ 0, TX IRQ 1). */
__attribute__((section(".vectors"), used)) static const vector_t vectors[16 + 32] = {
    [0] = (vector_t)(uintptr_t)__stack_top,
    [1] = reset_handler,
    [2] = nmi_handler,
    [3] = hardfault_handler,
    [4] = default_handler, /* MemManage */
    [5] = default_handler, /* BusFault */
    [6] = default_handler, /* UsageFault */
    [11] = default_handler, /* SVCall */
    [12] = default_handler, /* DebugMonitor */
    [14] = default_handler, /* PendSV */
    [15] = systick_handler,
    [16] = uart0_rx_handler,
    [16 + 1] = uart0_tx_handler, [16 + 2] = default_handler, [16 + 3] = default_handler,
    [16 + 4] = default_handler, [16 + 5] = default_handler, [16 + 6] = default_handler,
    [16 + 7] = default_handler, [16 + 8] = default_handler, [16 + 9] = default_handler,
    [16 + 10] = default_handler, [16 + 11] = default_handler, [16 + 12] = default_handler,
    [16 + 13] = default_handler, [16 + 14] = default_handler, [16 + 15] = default_handler,
    [16 + 16] = default_handler, [16 + 17] = default_handler, [16 + 18] = default_handler,
    [16 + 19] = default_handler, [16 + 20] = default_handler, [16 + 21] = default_handler,
    [16 + 22] = default_handler, [16 + 23] = default_handler, [16 + 24] = default_handler,
    [16 + 25] = default_handler, [16 + 26] = default_handler, [16 + 27] = default_handler,
    [16 + 28] = default_handler, [16 + 29] = default_handler, [16 + 30] = default_handler,
    [16 + 31] = default_handler,
};
