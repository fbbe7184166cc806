/* CMSDK APB watchdog and the reset record: see watchdog.h. */
#include "watchdog.h"

#include "board.h"

#define WDOG_BASE 0x40008000u
#define WDOG_LOAD (*(volatile uint32_t *)(WDOG_BASE + 0x000u))
#define WDOG_CTRL (*(volatile uint32_t *)(WDOG_BASE + 0x008u))
#define WDOG_INTCLR (*(volatile uint32_t *)(WDOG_BASE + 0x00Cu))
#define WDOG_LOCK (*(volatile uint32_t *)(WDOG_BASE + 0xC00u))
#define WDOG_UNLOCK_KEY 0x1ACCE551u
#define WDOG_CTRL_INTEN 0x1u
#define WDOG_CTRL_RESEN 0x2u

/* The no-init block: a magic that says the rest is meaningful, the pending record, boots. */
#define NOINIT_MAGIC 0x4C444E49u /* "LDNI" */
typedef struct {
    uint32_t magic;
    uint32_t record; /* wdog_reset_t the next boot reports; SOFT when nothing happened */
    uint32_t boots;
} noinit_t;

extern uint32_t __noinit_start[];
#define NOINIT ((volatile noinit_t *)__noinit_start)

void nmi_handler(void);

wdog_reset_t wdog_reset_reason(void)
{
    wdog_reset_t r;
    if (NOINIT->magic != NOINIT_MAGIC) {
        r = WDOG_RESET_POWER_ON;
        NOINIT->magic = NOINIT_MAGIC;
        NOINIT->boots = 0u;
    } else {
        r = (wdog_reset_t)NOINIT->record;
    }
    NOINIT->record = (uint32_t)WDOG_RESET_SOFT;
    NOINIT->boots = NOINIT->boots + 1u;
    return r;
}

uint32_t wdog_boot_count(void)
{
    return NOINIT->boots;
}

const char *wdog_reset_name(wdog_reset_t r)
{
    switch (r) {
    case WDOG_RESET_POWER_ON:
        return "power-on";
    case WDOG_RESET_SOFT:
        return "reset";
    case WDOG_RESET_WATCHDOG:
        return "watchdog";
    case WDOG_RESET_FAULT:
        return "fault";
    default:
        return "?";
    }
}

void wdog_start(uint32_t timeout_us)
{
    WDOG_LOCK = WDOG_UNLOCK_KEY;
    WDOG_LOAD = timeout_us * (BOARD_SYSCLK_HZ / 1000000u);
    WDOG_CTRL = WDOG_CTRL_INTEN | WDOG_CTRL_RESEN;
    WDOG_LOCK = 0u;
}

void wdog_kick(void)
{
    /* Writing INTCLR clears the interrupt and reloads the counter. */
    WDOG_LOCK = WDOG_UNLOCK_KEY;
    WDOG_INTCLR = 1u;
    WDOG_LOCK = 0u;
}

void wdog_note_fault(void)
{
    NOINIT->record = (uint32_t)WDOG_RESET_FAULT;
}

/* The watchdog's first expiry: the loop has not kicked it for a whole period. Record it and
 * wait for the second expiry's reset (not cleared here, on purpose). */
void nmi_handler(void)
{
    if (NOINIT->record != (uint32_t)WDOG_RESET_FAULT) {
        NOINIT->record = (uint32_t)WDOG_RESET_WATCHDOG;
    }
    for (;;) {
        board_wait_for_interrupt(); /* nothing preempts the NMI: this sleeps until the reset */
    }
}
