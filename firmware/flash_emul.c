/* Flash semantics on a PSRAM region that survives resets: see flash_emul.h. */
#include "flash_emul.h"

#include <stdbool.h>
#include <stdint.h>

#include "board.h"
#include "clock_systick.h"

extern uint8_t __flash_start[];
extern uint8_t __flash_page_size[]; /* linker symbols: their addresses are the values */

#define PAGE_SIZE ((size_t)(uintptr_t)__flash_page_size)
/* The pages, in order: the parameter store's two, the key slot's two, the provisioning page. */
#define PAGES 5u
#define STORE_BASE 0u
#define KEY_SLOT_BASE 2u
#define PROVISION_PAGE 4u
_Static_assert((FLASH_EMUL_PROGRAM_UNIT == 1u) || (FLASH_EMUL_PROGRAM_UNIT == 8u) || (FLASH_EMUL_PROGRAM_UNIT == 16u),
               "the program unit of an STM32F4, L4/G4 or H7 style flash");

/* The erase that is running: its page, when it started, how far it got. */
static struct flash_erase {
    bool running;
    unsigned page;
    uint64_t start_us;
    size_t done;
} er;
/* Each unit's "programmed since its erase" mark (ECC flash takes each unit once). */
#define UNITS_MAX (FLASH_EMUL_PAGE_MAX / FLASH_EMUL_PROGRAM_UNIT)
static bool programmed[PAGES][UNITS_MAX];

#if LANDD_FW_TEST_HOOKS
/* A power cut on request (flash_emul_tear_after): the board resets in the middle of a save. */
static bool tear_armed;
static uint32_t tear_left;

static void byte_op(void)
{
    if (tear_armed) {
        if (tear_left == 0u) {
            board_reset();
        }
        tear_left--;
    }
}

void flash_emul_tear_after(uint32_t ops)
{
    tear_armed = true;
    tear_left = ops;
}
#else
static void byte_op(void)
{
    /* the flight image has no power cut on request */
}
#endif

/* A device's ctx points at its first page here: the store's driver and the key slot's differ
 * only in it. */
#define N_DEVS 3u
static unsigned bases[N_DEVS] = {STORE_BASE, KEY_SLOT_BASE, PROVISION_PAGE};

/* Page p of the device whose ctx is c, or PAGES when p is not one of its pages. */
static unsigned phys(const void *c, unsigned p)
{
    unsigned q = PAGES;
    for (unsigned i = 0u; i < N_DEVS; i++) {
        if (c == (const void *)&bases[i]) {
            unsigned n = 2u;
            if (bases[i] == PROVISION_PAGE) {
                n = 1u;
            }
            q = (p < n) ? (bases[i] + p) : PAGES;
        }
    }
    return q;
}

static const uint8_t *page(void *ctx, unsigned p)
{
    const unsigned q = phys(ctx, p);
    return &__flash_start[((q < PAGES) ? q : 0u) * PAGE_SIZE];
}

static int erase_start(void *ctx, unsigned p)
{
    const unsigned q = phys(ctx, p);
    if ((q >= PAGES) || er.running) {
        return -1;
    }
    er.running = true;
    er.page = q;
    er.start_us = clock_now_us();
    er.done = 0u;
    return 0;
}

/* The page clears at the rate of an erase of FLASH_EMUL_ERASE_US, so a cut in the middle
 * leaves it partly erased. */
static int erase_poll(void *ctx)
{
    (void)ctx;
    if (!er.running) {
        return -1;
    }
    const uint64_t elapsed = clock_now_us() - er.start_us;
    const size_t due = (elapsed >= FLASH_EMUL_ERASE_US) ? PAGE_SIZE
                                                         : (size_t)((elapsed * PAGE_SIZE) / FLASH_EMUL_ERASE_US);
    volatile uint8_t *pg = &__flash_start[er.page * PAGE_SIZE];
    for (; er.done < due; er.done++) {
        byte_op();
        pg[er.done] = 0xFFu;
        programmed[er.page][er.done / FLASH_EMUL_PROGRAM_UNIT] = false;
    }
    if (er.done < PAGE_SIZE) {
        return FLASH_ERASE_BUSY;
    }
    er.running = false;
    return FLASH_ERASE_DONE;
}

static int program(void *ctx, unsigned pg, size_t off, const uint8_t *data, size_t len)
{
    const unsigned p = phys(ctx, pg);
    if ((p >= PAGES) || er.running || (off > PAGE_SIZE) || (len > (PAGE_SIZE - off)) ||
        ((off % FLASH_EMUL_PROGRAM_UNIT) != 0u) || ((len % FLASH_EMUL_PROGRAM_UNIT) != 0u)) {
        return -1;
    }
    for (size_t u = off / FLASH_EMUL_PROGRAM_UNIT; u < ((off + len) / FLASH_EMUL_PROGRAM_UNIT); u++) {
        if (programmed[p][u]) {
            return -1; /* a second write into a unit: ECC flash refuses it */
        }
        programmed[p][u] = true;
    }
    volatile uint8_t *dst = &__flash_start[(p * PAGE_SIZE) + off];
    int rc = 0;
    for (size_t i = 0; i < len; i++) {
        byte_op();
        dst[i] = (uint8_t)(dst[i] & data[i]);
        if (dst[i] != data[i]) {
            rc = -1; /* a bit that was not erased: real flash fails the same way */
        }
    }
    return rc;
}

static void fill(flash_dev_t *dev, unsigned which, void (*wait)(void *ctx))
{
    dev->ctx = &bases[which];
    dev->page_size = (PAGE_SIZE <= FLASH_EMUL_PAGE_MAX) ? PAGE_SIZE : 0u; /* 0: every save refused */
    dev->prog_unit = FLASH_EMUL_PROGRAM_UNIT;
    dev->page = page;
    dev->erase_start = erase_start;
    dev->erase_poll = erase_poll;
    dev->wait = wait;
    dev->program = program;
}

const flash_dev_t *flash_emul_dev(void (*wait)(void *ctx))
{
    static flash_dev_t dev;
    fill(&dev, 0u, wait);
    return &dev;
}

const flash_dev_t *flash_emul_key_dev(void (*wait)(void *ctx))
{
    static flash_dev_t dev;
    fill(&dev, 1u, wait);
    return &dev;
}

const flash_dev_t *flash_emul_provision_dev(void (*wait)(void *ctx))
{
    static flash_dev_t dev;
    fill(&dev, 2u, wait);
    return &dev;
}
