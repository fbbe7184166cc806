/*
 * Host test of firmware/key_slot.c (the key slot in its own two flash pages, and its
 * provisioning page) on a fake flash that loses power after any number of byte operations,
 * at each program granularity (1, 8, 16 bytes):
 *   - provisioning and rotation cut at every point leave the slot's old key or the new one,
 *     whole (never a mix, never none), and the next boot finishes the job;
 *   - the secured outputs' freshness reserve, saved ahead through param_secure into the
 *     slot, cut at every point of a reserve's save: across the cut and the reboot no
 *     freshness value is sent twice, and the key is still there;
 *   - the provisioning rules of landd --provision-key: the same key keeps the higher
 *     counters, another key under the slot's key ID is refused, a damaged blob is ignored.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "flash_store.h"
#include "key_slot.h"
#include "param_secure.h"

#define PAGE 256u
#define N_PAGES 3u /* the slot's two, the provisioning page */
#define PROV 2u
#define SENT_MAX 4096u

#define FAKE_PAGE PAGE
#define FAKE_PAGES N_PAGES
#define FAKE_ERASE_PER_POLL 64u
#include "fake_flash.h"

static fake_t fake;
static fake_part_t slot_part = {&fake, 0u, 2u, 1u};
static fake_part_t prov_part = {&fake, PROV, 1u, 1u};
static flash_dev_t slot_dev;
static flash_dev_t prov_dev;

/* Power back on: what a reset keeps is the flash; an erase in progress is gone. */
static void reboot(void)
{
    fake.budget = -1;
    fake.erasing = -1;
    memset(fake.programmed, 0, sizeof(fake.programmed)); /* the driver's marks start afresh */
}

static int setup(void **state)
{
    (void)state;
    fake_reset(&fake);
    memset(fake.mem, 0, sizeof(fake.mem)); /* QEMU's PSRAM at start */
    fake_dev_init(&slot_dev, &slot_part, unit, false);
    fake_dev_init(&prov_dev, &prov_part, unit, false);
    return 0;
}

static param_secure_slot_t make_slot(uint8_t key_seed, uint8_t key_id, uint32_t rx, uint32_t tx, uint8_t n_out,
                                     uint32_t out0)
{
    param_secure_slot_t s;
    memset(&s, 0, sizeof(s));
    s.have_key = true;
    s.key_id = key_id;
    for (unsigned i = 0; i < LANDD_AES_KEY_LEN; i++) {
        s.key[i] = (uint8_t)(key_seed + (i * 13u));
    }
    s.rx_last = rx;
    s.tx_reserved = tx;
    s.n_out = n_out;
    for (unsigned i = 0; i < n_out; i++) {
        s.out_reserved[i] = out0 + i;
    }
    return s;
}

static void put_slot(const param_secure_slot_t *s)
{
    uint8_t blob[PARAM_SECURE_BLOB_MAX];
    param_secure_encode(s, blob);
    assert_int_equal(key_slot_save(&slot_dev, blob, param_secure_blob_len(s)), 0);
}

/* A programmer writing a key store blob on the provisioning page (raw bytes, no format). */
static void put_prov(const param_secure_slot_t *s)
{
    memset(fake.mem[PROV], 0xFF, PAGE);
    param_secure_encode(s, fake.mem[PROV]);
}

/* The slot as it loads; false when it holds nothing usable. */
static bool get_slot(param_secure_slot_t *s)
{
    uint8_t blob[PARAM_SECURE_BLOB_MAX];
    const long n = key_slot_load(&slot_dev, blob, sizeof(blob));
    return (n > 0) && param_secure_decode(blob, (size_t)n, s);
}

static bool same_slot(const param_secure_slot_t *a, const param_secure_slot_t *b)
{
    uint8_t x[PARAM_SECURE_BLOB_MAX], y[PARAM_SECURE_BLOB_MAX];
    param_secure_encode(a, x);
    param_secure_encode(b, y);
    return (param_secure_blob_len(a) == param_secure_blob_len(b)) && (memcmp(x, y, param_secure_blob_len(a)) == 0);
}

static bool prov_erased(void)
{
    for (size_t i = 0; i < PAGE; i++) {
        if (fake.mem[PROV][i] != 0xFFu) {
            return false;
        }
    }
    return true;
}

static void test_provision_into_an_empty_slot_then_again(void **state)
{
    (void)state;
    const param_secure_slot_t a = make_slot(1, 1, 0, 0, 0, 0);
    param_secure_slot_t got;
    uint8_t id = 0;
    assert_false(get_slot(&got));
    put_prov(&a);
    assert_int_equal(key_slot_provision(&slot_dev, &prov_dev, &id), KEY_SLOT_PROV_TAKEN);
    assert_int_equal(id, 1);
    assert_true(get_slot(&got) && same_slot(&got, &a));
    assert_true(prov_erased()); /* the key lives in the slot only */
    /* Nothing on the page: nothing done, nothing written. */
    const long before = fake.ops;
    assert_int_equal(key_slot_provision(&slot_dev, &prov_dev, &id), KEY_SLOT_PROV_NONE);
    assert_int_equal(fake.ops, before);
    /* The same blob written again (QEMU's loader does at every reset): the slot not written. */
    reboot();
    put_prov(&a);
    uint8_t slot_pages[2][PAGE];
    memcpy(slot_pages, fake.mem, sizeof(slot_pages));
    assert_int_equal(key_slot_provision(&slot_dev, &prov_dev, &id), KEY_SLOT_PROV_SAME);
    assert_memory_equal(slot_pages, fake.mem, sizeof(slot_pages));
    assert_true(prov_erased());
}

static void test_provisioning_rules(void **state)
{
    (void)state;
    uint8_t id = 0;
    param_secure_slot_t got;
    const param_secure_slot_t held = make_slot(1, 1, 40, 128, 2, 640);
    put_slot(&held);
    /* The same key from an old blob (counters 0): the slot's counters stay. */
    param_secure_slot_t old = make_slot(1, 1, 0, 0, 0, 0);
    put_prov(&old);
    assert_int_equal(key_slot_provision(&slot_dev, &prov_dev, &id), KEY_SLOT_PROV_SAME);
    assert_true(get_slot(&got) && same_slot(&got, &held));
    /* The same key with one counter higher: each counter the higher of both. */
    param_secure_slot_t ahead = make_slot(1, 1, 50, 64, 2, 100);
    ahead.out_reserved[1] = 9000;
    put_prov(&ahead);
    assert_int_equal(key_slot_provision(&slot_dev, &prov_dev, &id), KEY_SLOT_PROV_TAKEN);
    assert_true(get_slot(&got));
    assert_int_equal(got.rx_last, 50);
    assert_int_equal(got.tx_reserved, 128);
    assert_int_equal(got.out_reserved[0], 640);
    assert_int_equal(got.out_reserved[1], 9000);
    const param_secure_slot_t merged = got;
    /* Another key under the key ID held: refused, the slot kept, the page consumed. */
    const param_secure_slot_t other = make_slot(7, 1, 0, 0, 0, 0);
    put_prov(&other);
    assert_int_equal(key_slot_provision(&slot_dev, &prov_dev, &id), KEY_SLOT_PROV_REFUSED);
    assert_int_equal(id, 1);
    assert_true(get_slot(&got) && same_slot(&got, &merged));
    assert_true(prov_erased());
    /* Rotation: a new key under a new key ID replaces the slot, its counters from 0. */
    const param_secure_slot_t rotated = make_slot(7, 2, 0, 0, 0, 0);
    put_prov(&rotated);
    assert_int_equal(key_slot_provision(&slot_dev, &prov_dev, &id), KEY_SLOT_PROV_TAKEN);
    assert_int_equal(id, 2);
    assert_true(get_slot(&got) && same_slot(&got, &rotated));
    /* A damaged blob (one bit): ignored, the slot as it was. */
    const param_secure_slot_t third = make_slot(9, 3, 0, 0, 0, 0);
    put_prov(&third);
    fake.mem[PROV][10] ^= 0x01u;
    assert_int_equal(key_slot_provision(&slot_dev, &prov_dev, &id), KEY_SLOT_PROV_NONE);
    assert_true(get_slot(&got) && same_slot(&got, &rotated));
}

static void test_key_slot_save_refuses_what_is_not_a_key_store_blob(void **state)
{
    (void)state;
    uint8_t junk[PARAM_SECURE_BLOB_LEN];
    memset(junk, 0x5A, sizeof(junk));
    const param_secure_slot_t a = make_slot(1, 1, 0, 0, 0, 0);
    put_slot(&a);
    assert_int_equal(key_slot_save(&slot_dev, junk, sizeof(junk)), -1);
    param_secure_slot_t got;
    assert_true(get_slot(&got) && same_slot(&got, &a));
}

/* Provisioning (from `before`, NULL: an empty slot) cut after every number of byte
 * operations: right after the cut the slot holds `before` or `prov` whole, never nothing
 * once it held a key, and the next boot's provisioning ends with `want`. */
static void torn_provisioning(const param_secure_slot_t *before, const param_secure_slot_t *prov,
                              const param_secure_slot_t *want)
{
    long total = -1;
    for (long cut = 0;; cut++) {
        setup(NULL);
        if (before != NULL) {
            put_slot(before);
            reboot();
        }
        put_prov(prov);
        fake.ops = 0;
        fake.budget = cut;
        uint8_t id = 0;
        const key_slot_prov_t r = key_slot_provision(&slot_dev, &prov_dev, &id);
        const bool uncut = fake.budget != 0;
        reboot();
        param_secure_slot_t got;
        const bool have = get_slot(&got);
        if (before != NULL) {
            assert_true(have); /* never none: the old key at least */
        }
        if (have) {
            assert_true(same_slot(&got, want) || ((before != NULL) && same_slot(&got, before)));
        }
        /* The next boot: provisioning again finishes the job, and the page is not taken again
         * (a cut erase leaves it neither erased nor a blob). */
        (void)key_slot_provision(&slot_dev, &prov_dev, &id);
        assert_true(get_slot(&got) && same_slot(&got, want));
        assert_int_equal(key_slot_provision(&slot_dev, &prov_dev, &id), KEY_SLOT_PROV_NONE);
        if (uncut) {
            assert_int_equal(r, KEY_SLOT_PROV_TAKEN);
            total = cut;
            break;
        }
    }
    assert_true(total > (long)(2u * PAGE)); /* the cuts reached both erases and the programming */
}

static void test_torn_first_provisioning(void **state)
{
    (void)state;
    const param_secure_slot_t a = make_slot(1, 1, 0, 0, 0, 0);
    torn_provisioning(NULL, &a, &a);
}

static void test_torn_rotation(void **state)
{
    (void)state;
    const param_secure_slot_t a = make_slot(1, 1, 33, 192, 2, 4096);
    const param_secure_slot_t b = make_slot(2, 2, 0, 0, 0, 0);
    torn_provisioning(&a, &b, &b);
}

static void test_torn_rotation_over_two_copies(void **state)
{
    (void)state;
    long total = -1;
    const param_secure_slot_t a1 = make_slot(1, 1, 1, 64, 1, 64);
    const param_secure_slot_t a2 = make_slot(1, 1, 2, 64, 1, 128);
    const param_secure_slot_t b = make_slot(2, 2, 0, 0, 1, 0);
    for (long cut = 0; total < 0; cut++) {
        setup(NULL);
        put_slot(&a1);
        put_slot(&a2);
        reboot();
        put_prov(&b);
        fake.budget = cut;
        uint8_t id = 0;
        (void)key_slot_provision(&slot_dev, &prov_dev, &id);
        const bool uncut = fake.budget != 0;
        reboot();
        param_secure_slot_t got;
        assert_true(get_slot(&got));
        /* the newest old copy or the new key: never the older copy (its counters are behind) */
        assert_true(same_slot(&got, &a2) || same_slot(&got, &b));
        total = uncut ? cut : -1;
    }
}

/* The secured outputs' reserves through param_secure, the way the firmware's port keeps them. */
static const param_secure_out_t outs[1] = {{0x180u, {0x18Au, 1u, 3u, 4u, 65535u}, false, 8u}};
static const param_secure_config_t cfg = {0x1A0u, 0x1A1u, {0x1A2u, 1u, 2u, 5u, 1024u}, {0x1A3u, 1u, 2u, 5u, 1024u},
                                          outs, 1u};

static long port_load(void *ctx, uint8_t *buf, size_t cap)
{
    (void)ctx;
    return key_slot_load(&slot_dev, buf, cap);
}

static int port_save(void *ctx, const uint8_t *blob, size_t len)
{
    (void)ctx;
    return key_slot_save(&slot_dev, blob, len);
}

static const param_secure_port_t port = {NULL, port_load, port_save};

/* Signs one land_state: the freshness value it went out with, 0 when it went out bare. */
static uint32_t sign_one(param_secure_t *s)
{
    node_frame_t f, auth;
    memset(&f, 0, sizeof(f));
    f.id = 0x180u;
    f.len = 8u;
    const param_secure_out_verdict_t v = param_secure_sign_output(s, &f, &auth);
    if (v != PARAM_SECURE_OUT_FOLLOWED) {
        assert_int_equal(v, PARAM_SECURE_OUT_UNSIGNED);
        return 0u;
    }
    uint32_t fv = 0;
    for (unsigned i = 0; i < 3u; i++) {
        fv |= (uint32_t)auth.data[1u + i] << (8u * i);
    }
    return fv;
}

static void test_torn_reserve_never_reuses_a_freshness_value(void **state)
{
    (void)state;
    static param_secure_t sec, sec0; /* large */
    static fake_t fake0;
    static uint32_t sent[SENT_MAX];
    const param_secure_slot_t a = make_slot(1, 1, 0, 0, 0, 0); /* as provisioned: no reserve yet */
    put_slot(&a);
    reboot();
    assert_true(param_secure_init(&sec0, &cfg, &port, NULL));
    /* Two blocks out: the next value's reserve is saved over a slot that holds one. */
    size_t n0 = 0;
    for (unsigned i = 0; i < (2u * PARAM_SECURE_TX_BLOCK); i++) {
        sent[n0++] = sign_one(&sec0);
    }
    fake0 = fake;
    long cuts_done = 0;
    for (long cut = 0;; cut++) {
        fake = fake0;
        sec = sec0;
        size_t n = n0;
        /* The power goes during the save of the reserve ahead, which this value needs. */
        fake.budget = cut;
        const uint32_t fv = sign_one(&sec);
        const bool cut_hit = fake.budget == 0;
        if (fv != 0u) {
            sent[n++] = fv;
        }
        reboot();
        /* After the reset: the key is there, and the values go on, none sent before. */
        assert_true(param_secure_init(&sec, &cfg, &port, NULL));
        for (unsigned i = 0; i < 3u; i++) {
            sent[n++] = sign_one(&sec);
        }
        for (size_t i = 0; i < n; i++) {
            assert_int_not_equal(sent[i], 0u); /* signed, every one after the reboot: the slot is whole */
            if (i > 0u) {
                assert_true(sent[i] > sent[i - 1u]);
            }
        }
        if (!cut_hit) {
            break; /* the save ran to its end: every cut point was tried */
        }
        cuts_done++;
    }
    assert_true(cuts_done > (long)PAGE); /* the cuts went through the erase and the programming */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_provision_into_an_empty_slot_then_again, setup),
        cmocka_unit_test_setup(test_provisioning_rules, setup),
        cmocka_unit_test_setup(test_key_slot_save_refuses_what_is_not_a_key_store_blob, setup),
        cmocka_unit_test_setup(test_torn_first_provisioning, setup),
        cmocka_unit_test_setup(test_torn_rotation, setup),
        cmocka_unit_test_setup(test_torn_rotation_over_two_copies, setup),
        cmocka_unit_test_setup(test_torn_reserve_never_reuses_a_freshness_value, setup),
    };
    return FAKE_RUN_EACH_UNIT(tests);
}
