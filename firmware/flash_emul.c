/* Flash semantics on a PSRAM region that survives resets: see flash_emul.h. */
#include "flash_emul.h"

#include <stdbool.h>
#include <stdint.h>

#include "board.h"

extern uint8_t __flash_start[];
extern uint8_t __flash_page_size[]; /* linker symbols: their addresses are the values */

#define PAGE_SIZE ((size_t)(uintptr_t)__flash_page_size)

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

static const uint8_t *page(void *ctx, unsigned p)
{
    (void)ctx;
    return __flash_start + (p * PAGE_SIZE);
}

static int erase(void *ctx, unsigned p)
{
    (void)ctx;
    volatile uint8_t *pg = __flash_start + (p * PAGE_SIZE);
    for (size_t i = 0; i < PAGE_SIZE; i++) {
        byte_op();
        pg[i] = 0xFFu;
    }
    return 0;
}

static int program(void *ctx, unsigned p, size_t off, const uint8_t *data, size_t len)
{
    (void)ctx;
    if ((off > PAGE_SIZE) || (len > (PAGE_SIZE - off))) {
        return -1;
    }
    volatile uint8_t *dst = __flash_start + (p * PAGE_SIZE) + off;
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

static flash_dev_t dev;

const flash_dev_t *flash_emul_dev(void)
{
    dev.ctx = NULL;
    dev.page_size = PAGE_SIZE;
    dev.page = page;
    dev.erase = erase;
    dev.program = program;
    return &dev;
}
