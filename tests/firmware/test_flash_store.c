/*
 * Host test of firmware/flash_store.c on a fake flash with flash rules (erase to 0xFF,
 * programming only clears bits) that can lose power after any number of byte operations:
 * a save cut at every single point leaves a store that loads as the old blob or the new
 * one, never anything else, and never nothing once something was saved; at each program
 * granularity the store supports (1, 8, 16 bytes), with an erase that takes many polls.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "flash_store.h"

#define PAGE 512u
/* Bytes an erase clears per poll: a page takes several polls, as a long sector erase does. */
#define ERASE_PER_POLL 100u
#define ERASE_POLLS_MIN ((PAGE + ERASE_PER_POLL - 1u) / ERASE_PER_POLL)

#define FAKE_PAGE PAGE
#define FAKE_PAGES 2u
#define FAKE_ERASE_PER_POLL ERASE_PER_POLL
#include "fake_flash.h"

static fake_t fake;
static fake_part_t part = {&fake, 0u, 2u, 1u};
static flash_dev_t dev;

static int setup(void **state)
{
    (void)state;
    fake_reset(&fake);
    fake_dev_init(&dev, &part, unit, true);
    return 0;
}

static void blob(uint8_t *b, size_t n, uint8_t seed)
{
    for (size_t i = 0; i < n; i++) {
        b[i] = (uint8_t)(seed + (i * 7u));
    }
}

static long load(uint8_t *buf)
{
    return flash_store_load(&dev, buf, PAGE);
}

static void test_erased_and_zeroed_flash_hold_nothing(void **state)
{
    (void)state;
    uint8_t buf[PAGE];
    assert_int_equal(load(buf), 0);
    memset(fake.mem, 0, sizeof(fake.mem)); /* QEMU's PSRAM at start */
    assert_int_equal(load(buf), 0);
}

static void test_save_then_load(void **state)
{
    (void)state;
    uint8_t a[100], buf[PAGE];
    blob(a, sizeof(a), 1);
    memset(fake.mem, 0, sizeof(fake.mem)); /* a save erases first: no formatting needed */
    memset(fake.programmed, 1, sizeof(fake.programmed));
    assert_int_equal(flash_store_save(&dev, a, sizeof(a)), 0);
    assert_int_equal(load(buf), sizeof(a));
    assert_memory_equal(buf, a, sizeof(a));
}

static void test_newest_wins_and_pages_alternate(void **state)
{
    (void)state;
    uint8_t b[64], buf[PAGE];
    for (unsigned k = 0; k < 7u; k++) {
        blob(b, sizeof(b) - k, (uint8_t)(10u + k));
        assert_int_equal(flash_store_save(&dev, b, sizeof(b) - k), 0);
        assert_int_equal(load(buf), sizeof(b) - k);
        assert_memory_equal(buf, b, sizeof(b) - k);
    }
    /* Both pages hold a copy now: the older one is one save behind. */
    assert_int_not_equal(memcmp(fake.mem[0], fake.mem[1], flash_store_blob_offset(&dev)), 0);
}

static void test_too_big_refused_old_kept(void **state)
{
    (void)state;
    uint8_t a[32], big[PAGE], buf[PAGE];
    blob(a, sizeof(a), 3);
    assert_int_equal(flash_store_save(&dev, a, sizeof(a)), 0);
    assert_int_equal(flash_store_save(&dev, big, flash_store_capacity(&dev) + 1u), -1);
    assert_int_equal(load(buf), sizeof(a));
    assert_memory_equal(buf, a, sizeof(a));
    assert_int_equal(flash_store_load(&dev, buf, sizeof(a) - 1u), -1); /* the caller's buffer */
}

static void test_damaged_newest_falls_back(void **state)
{
    (void)state;
    uint8_t a[40], b[40], buf[PAGE];
    blob(a, sizeof(a), 5);
    blob(b, sizeof(b), 6);
    assert_int_equal(flash_store_save(&dev, a, sizeof(a)), 0); /* page 0 */
    assert_int_equal(flash_store_save(&dev, b, sizeof(b)), 0); /* page 1 */
    fake.mem[1][flash_store_blob_offset(&dev) + 3u] ^= 0x10u;             /* one bit of b */
    assert_int_equal(load(buf), sizeof(a));
    assert_memory_equal(buf, a, sizeof(a));
}

/* Saves new over the store as it is in fake, cut after every possible number of byte
 * operations; after each cut the store must load as old (old_len, or nothing when
 * old_len is 0) or as new, whole. Returns how many cuts loaded the old one. */
static unsigned every_cut(const uint8_t *old, size_t old_len, const uint8_t *new, size_t new_len)
{
    fake_t before = fake;
    fake.budget = -1;
    fake.ops = 0;
    assert_int_equal(flash_store_save(&dev, new, new_len), 0);
    const long total = fake.ops;
    unsigned olds = 0;
    uint8_t buf[PAGE];
    for (long cut = 0; cut <= total; cut++) {
        fake = before;
        fake.budget = cut;
        fake.ops = 0;
        fake.erasing = -1; /* the power came back: no erase is running */
        const int rc = flash_store_save(&dev, new, new_len);
        assert_int_equal(rc, (cut == total) ? 0 : -1);
        fake.budget = -1;
        const long n = load(buf);
        if ((n == (long)new_len) && (memcmp(buf, new, new_len) == 0)) {
            continue; /* the new one, whole */
        }
        assert_true(cut < total); /* a save that returned 0 is in */
        if (old_len == 0u) {
            assert_int_equal(n, 0);
        } else {
            assert_int_equal(n, (long)old_len);
            assert_memory_equal(buf, old, old_len);
        }
        olds++;
    }
    fake = before;
    return olds;
}

static void test_torn_first_save(void **state)
{
    (void)state;
    uint8_t a[50];
    blob(a, sizeof(a), 7);
    /* Every cut before the last byte leaves nothing; the cut after the last one, the blob. */
    const unsigned olds = every_cut(NULL, 0, a, sizeof(a));
    assert_true(olds > PAGE); /* the erase alone is PAGE operations: all of them cut to "nothing" */
}

static void test_torn_save_over_one_copy(void **state)
{
    (void)state;
    uint8_t a[50], b[60];
    blob(a, sizeof(a), 8);
    blob(b, sizeof(b), 9);
    assert_int_equal(flash_store_save(&dev, a, sizeof(a)), 0);
    assert_true(every_cut(a, sizeof(a), b, sizeof(b)) > 0u);
}

static void test_torn_save_over_two_copies(void **state)
{
    (void)state;
    uint8_t a[50], b[60], c[70];
    blob(a, sizeof(a), 1);
    blob(b, sizeof(b), 2);
    blob(c, sizeof(c), 3);
    assert_int_equal(flash_store_save(&dev, a, sizeof(a)), 0);
    assert_int_equal(flash_store_save(&dev, b, sizeof(b)), 0);
    /* The save of c erases a's page: b stays the store until c is whole. */
    assert_true(every_cut(b, sizeof(b), c, sizeof(c)) > 0u);
}

static void test_torn_save_same_length(void **state)
{
    (void)state;
    uint8_t a[50], b[50];
    blob(a, sizeof(a), 4);
    blob(b, sizeof(b), 5);
    assert_int_equal(flash_store_save(&dev, a, sizeof(a)), 0);
    assert_true(every_cut(a, sizeof(a), b, sizeof(b)) > 0u);
}

/* A long erase is polled, the wait hook (the port's watchdog kick) called between polls,
 * and nothing is programmed before it is done (fake_program checks). */
static void test_long_erase_serves_the_wait_hook(void **state)
{
    (void)state;
    uint8_t a[30], buf[PAGE];
    blob(a, sizeof(a), 2);
    assert_int_equal(flash_store_save(&dev, a, sizeof(a)), 0);
    assert_int_equal(fake.waits, ERASE_POLLS_MIN - 1u);
    dev.wait = NULL; /* no hook: the save still works */
    assert_int_equal(flash_store_save(&dev, a, sizeof(a)), 0);
    assert_int_equal(load(buf), sizeof(a));
}

/* Each field on a unit of its own: the layout at this run's granularity. */
static void test_layout_follows_the_unit(void **state)
{
    (void)state;
    const size_t expect = (unit == 1u) ? 16u : (unit == 8u) ? 24u : 32u;
    assert_int_equal(flash_store_blob_offset(&dev), expect);
    assert_int_equal(flash_store_capacity(&dev), PAGE - expect);
}

static void test_unsupported_unit_refused(void **state)
{
    (void)state;
    uint8_t a[8] = {0};
    const size_t bad[] = {0u, 3u, 32u};
    for (size_t i = 0; i < (sizeof(bad) / sizeof(bad[0])); i++) {
        dev.prog_unit = bad[i];
        assert_int_equal(flash_store_save(&dev, a, sizeof(a)), -1);
        assert_int_equal(flash_store_capacity(&dev), 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_erased_and_zeroed_flash_hold_nothing, setup),
        cmocka_unit_test_setup(test_save_then_load, setup),
        cmocka_unit_test_setup(test_newest_wins_and_pages_alternate, setup),
        cmocka_unit_test_setup(test_too_big_refused_old_kept, setup),
        cmocka_unit_test_setup(test_damaged_newest_falls_back, setup),
        cmocka_unit_test_setup(test_torn_first_save, setup),
        cmocka_unit_test_setup(test_torn_save_over_one_copy, setup),
        cmocka_unit_test_setup(test_torn_save_over_two_copies, setup),
        cmocka_unit_test_setup(test_torn_save_same_length, setup),
        cmocka_unit_test_setup(test_long_erase_serves_the_wait_hook, setup),
        cmocka_unit_test_setup(test_layout_follows_the_unit, setup),
        cmocka_unit_test_setup(test_unsupported_unit_refused, setup),
    };
    return FAKE_RUN_EACH_UNIT(tests);
}
