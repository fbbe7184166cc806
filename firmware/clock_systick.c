/* SysTick as a 64-bit microsecond clock: see clock_systick.h. */
#include "clock_systick.h"

#include "board.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SCB_ICSR (*(volatile uint32_t *)0xE000ED04u)
#define CSR_ENABLE 0x1u
#define CSR_TICKINT 0x2u
#define CSR_CLKSOURCE 0x4u /* processor clock */
#define ICSR_PENDSTSET (1u << 26)

#define TICKS_PER_US (BOARD_SYSCLK_HZ / 1000000u)
#define PERIOD_US 1000u
#define RELOAD ((PERIOD_US * TICKS_PER_US) - 1u)

static volatile uint64_t base_us; /* time at the latest reload */

void systick_handler(void);

void clock_init(void)
{
    base_us = 0u;
    SYST_RVR = RELOAD;
    SYST_CVR = 0u;
    SYST_CSR = CSR_ENABLE | CSR_TICKINT | CSR_CLKSOURCE;
}

void systick_handler(void)
{
    base_us = base_us + PERIOD_US;
}

uint64_t clock_now_us(void)
{
    /* With interrupts off, a reload that happened after the handler last ran shows as a
     * pending SysTick: count its period here, reading the counter after the flag so that
     * the pair is consistent (the counter counts down from RELOAD). */
    uint32_t primask;
    __asm volatile("mrs %0, primask" : "=r"(primask));
    board_irq_disable();
    uint64_t base = base_us;
    uint32_t cvr = SYST_CVR;
    if ((SCB_ICSR & ICSR_PENDSTSET) != 0u) {
        cvr = SYST_CVR;
        base += PERIOD_US;
    }
    if (primask == 0u) {
        board_irq_enable(); /* as the caller had it: the loop calls this with interrupts on or off */
    }
    return base + ((RELOAD - cvr) / TICKS_PER_US);
}
