/*
 * What the firmware's startup (firmware/startup.c, its vector table) names besides main,
 * for the bench images that link it without the firmware's drivers: none of these
 * interrupts is enabled in a bench image, so each one, and any fault (the startup's
 * default handler calls wdog_note_fault), reports itself over semihosting and ends the
 * run with status 1 instead of waiting for a watchdog that is not running.
 * Built with -DBENCH_FW_EMPTY for the empty firmware (bench/m4/size_main.c LEVEL 0 on the
 * firmware's startup alone), where each only stops.
 */
#include "semihost.h"
#include "watchdog.h"

void nmi_handler(void);
void systick_handler(void);
void uart0_rx_handler(void);
void uart0_tx_handler(void);

__attribute__((noreturn)) static void bench_fault(const char *what)
{
#if defined(BENCH_FW_EMPTY) /* the empty firmware the firmware row subtracts: no semihosting either */
    (void)what;
    for (;;) {
    }
#endif
    sh_write0("m4: ");
    sh_write0(what);
    sh_write0("\n");
    sh_exit(1);
}

void wdog_note_fault(void)
{
    bench_fault("fault or unexpected exception");
}

void nmi_handler(void)
{
    bench_fault("NMI");
}

void systick_handler(void)
{
    bench_fault("SysTick interrupt");
}

void uart0_rx_handler(void)
{
    bench_fault("UART0 interrupt");
}

/* The firmware's TX ring drains on this interrupt (firmware/uart_cmsdk.c); the bench has no UART. */
void uart0_tx_handler(void)
{
    bench_fault("UART0 TX interrupt");
}
