/* SysTick as a 64-bit microsecond clock: see clock_systick.h. */
#include "clock_systick.h"

#include "board.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define CSR_ENABLE 0x1u
#define CSR_TICKINT 0x2u
#define CSR_CLKSOURCE 0x4u /* processor clock */

#define TICKS_PER_US (BOARD_SYSCLK_HZ / 1000000u)
#define PERIOD_US 1000u
#define RELOAD ((PERIOD_US * TICKS_PER_US) - 1u)

/* The time itself comes from the CMSDK APB timer 0 (0x40000000, on the APB clock, the same
 * 25 MHz), free-running down from 0xFFFFFFFF: counting SysTick interrupts lost time in
 * QEMU, where a late timer callback (the host busy, the UART streaming) merges periods:
 * the guest's clock ran 8 % slow idle and 20 % slow under a flight's 460 frames a second
 * (tests/firmware/test_live.py). A counter read on every call has no interrupt to miss; it
 * wraps every 171 s, and the loop reads it at least every millisecond. */
#define TIMER0_CTRL (*(volatile uint32_t *)0x40000000u)
#define TIMER0_VALUE (*(volatile uint32_t *)0x40000004u)
#define TIMER0_RELOAD (*(volatile uint32_t *)0x40000008u)
#define TIMER_EN 0x1u

static uint32_t last_raw;   /* TIMER0_VALUE at the previous call */
static uint64_t elapsed;    /* timer ticks since clock_init */

void systick_handler(void);

void clock_init(void)
{
    TIMER0_CTRL = 0u;
    TIMER0_RELOAD = 0xFFFFFFFFu;
    TIMER0_VALUE = 0xFFFFFFFFu;
    TIMER0_CTRL = TIMER_EN;
    last_raw = TIMER0_VALUE;
    elapsed = 0u;
    SYST_RVR = RELOAD;
    SYST_CVR = 0u;
    SYST_CSR = CSR_ENABLE | CSR_TICKINT | CSR_CLKSOURCE;
}

void systick_handler(void)
{
    /* Only wakes the loop (WFI returns). */
}

uint64_t clock_now_us(void)
{
    uint32_t primask;
    __asm volatile("mrs %0, primask" : "=r"(primask));
    board_irq_disable();
    const uint32_t raw = TIMER0_VALUE;
    elapsed += (uint64_t)(uint32_t)(last_raw - raw); /* counts down; modulo 2^32 across a wrap */
    last_raw = raw;
    const uint64_t us = elapsed / TICKS_PER_US;
    if (primask == 0u) {
        board_irq_enable(); /* as the caller had it: the loop calls this with interrupts on or off */
    }
    return us;
}
