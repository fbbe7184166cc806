/*
 * A fake flash for the host tests of the firmware's stores (test_flash_store.c,
 * test_key_slot.c), with the rules of real flash: erase to 0xFF, programming only clears
 * bits, whole aligned program units each written once after their erase (ECC flash refuses
 * a second write), nothing programmed while an erase runs, and an erase that clears a part of
 * the page per poll, as a long sector erase does. The power goes after `budget` byte
 * operations (< 0: never), so a test can cut a save at every single point.
 *
 * The pages are split into parts, each one flash_dev_t (fake_dev_init): a store's two pages,
 * a provisioning page. The including test defines FAKE_PAGE (bytes a page), FAKE_PAGES and
 * FAKE_ERASE_PER_POLL before including this; it is a test rig, so its functions are static.
 */
#ifndef LANDD_TESTS_FAKE_FLASH_H
#define LANDD_TESTS_FAKE_FLASH_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "flash_store.h"

#if !defined(FAKE_PAGE) || !defined(FAKE_PAGES) || !defined(FAKE_ERASE_PER_POLL)
#error "define FAKE_PAGE, FAKE_PAGES and FAKE_ERASE_PER_POLL before including fake_flash.h"
#endif

typedef struct {
    uint8_t mem[FAKE_PAGES][FAKE_PAGE];
    bool programmed[FAKE_PAGES][FAKE_PAGE]; /* per unit (its first byte): programmed since its erase */
    long budget;     /* byte operations left before the power goes; < 0: no limit */
    long ops;        /* byte operations done */
    int erasing;     /* the page being erased, -1: none */
    size_t erased;
    unsigned waits;  /* wait hook calls: where the port kicks its watchdog */
} fake_t;

/* Pages base .. base + n - 1 of f, as one device's pages 0 .. n - 1, programmed in units. */
typedef struct {
    fake_t *f;
    unsigned base;
    unsigned n;
    size_t unit;
} fake_part_t;

/* The program granularity of this run of the tests (FAKE_RUN_EACH_UNIT sets it). */
static size_t unit;

static int fake_group_unit_1(void **state)
{
    (void)state;
    unit = 1u;
    return 0;
}

static int fake_group_unit_8(void **state)
{
    (void)state;
    unit = 8u;
    return 0;
}

static int fake_group_unit_16(void **state)
{
    (void)state;
    unit = 16u;
    return 0;
}

/* The tests once at each program granularity a port's flash may have: STM32F4 style (a
 * byte), L4/G4 (a double word), H7 (a flash word); the number that failed. */
#define FAKE_RUN_EACH_UNIT(tests)                                                      \
    (cmocka_run_group_tests_name("unit 1", (tests), fake_group_unit_1, NULL) +          \
     cmocka_run_group_tests_name("unit 8", (tests), fake_group_unit_8, NULL) +          \
     cmocka_run_group_tests_name("unit 16", (tests), fake_group_unit_16, NULL))

/* Everything erased, no cut, no erase running. */
static void fake_reset(fake_t *f)
{
    memset(f, 0, sizeof(*f));
    memset(f->mem, 0xFF, sizeof(f->mem));
    f->budget = -1;
    f->erasing = -1;
}

static bool fake_spend(fake_t *f)
{
    if (f->budget == 0) {
        return false;
    }
    if (f->budget > 0) {
        f->budget--;
    }
    f->ops++;
    return true;
}

static unsigned fake_phys(const fake_part_t *pt, unsigned p)
{
    assert_true(p < pt->n);
    return pt->base + p;
}

static const uint8_t *fake_page(void *ctx, unsigned p)
{
    const fake_part_t *pt = ctx;
    return pt->f->mem[fake_phys(pt, p)];
}

static int fake_erase_start(void *ctx, unsigned p)
{
    const fake_part_t *pt = ctx;
    assert_int_equal(pt->f->erasing, -1);
    pt->f->erasing = (int)fake_phys(pt, p);
    pt->f->erased = 0;
    return 0;
}

/* Erases byte by byte, a part per poll, so a cut erase leaves a page partly erased. */
static int fake_erase_poll(void *ctx)
{
    fake_t *f = ((const fake_part_t *)ctx)->f;
    assert_int_not_equal(f->erasing, -1);
    const unsigned p = (unsigned)f->erasing;
    for (size_t k = 0; (k < FAKE_ERASE_PER_POLL) && (f->erased < FAKE_PAGE); k++) {
        if (!fake_spend(f)) {
            f->erasing = -1;
            return -1;
        }
        f->mem[p][f->erased] = 0xFF;
        f->programmed[p][f->erased] = false;
        f->erased++;
    }
    if (f->erased < FAKE_PAGE) {
        return FLASH_ERASE_BUSY;
    }
    f->erasing = -1;
    return FLASH_ERASE_DONE;
}

static void fake_wait(void *ctx)
{
    ((const fake_part_t *)ctx)->f->waits++;
}

static int fake_program(void *ctx, unsigned pg, size_t off, const uint8_t *data, size_t len)
{
    const fake_part_t *pt = ctx;
    fake_t *f = pt->f;
    const unsigned p = fake_phys(pt, pg);
    assert_int_equal(f->erasing, -1);
    assert_true(off + len <= FAKE_PAGE);
    assert_int_equal(off % pt->unit, 0);
    assert_int_equal(len % pt->unit, 0);
    for (size_t u = off; u < off + len; u += pt->unit) {
        assert_false(f->programmed[p][u]);
        f->programmed[p][u] = true;
    }
    for (size_t i = 0; i < len; i++) {
        if (!fake_spend(f)) {
            return -1;
        }
        f->mem[p][off + i] &= data[i];
    }
    return 0;
}

/* d as the device of part pt, programmed in units of `unit`; with_wait: its wait hook counts. */
static void fake_dev_init(flash_dev_t *d, fake_part_t *pt, size_t unit, bool with_wait)
{
    pt->unit = unit;
    d->ctx = pt;
    d->page_size = FAKE_PAGE;
    d->prog_unit = unit;
    d->page = fake_page;
    d->erase_start = fake_erase_start;
    d->erase_poll = fake_erase_poll;
    d->wait = with_wait ? fake_wait : NULL;
    d->program = fake_program;
}

#endif
