/* AES-128 (FIPS-197) and AES-128-CMAC (RFC 4493) of runtime/core/landd_cmac.c against the
 * standards' own test vectors; the truncated verification; the hardware port hook. The
 * comparison with the `cryptography` package on random inputs is tests/secoc/. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "landd_cmac.h"

static void hex(const char *s, uint8_t *out, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        unsigned v = 0;
        assert_int_equal(sscanf(&s[2u * i], "%2x", &v), 1);
        out[i] = (uint8_t)v;
    }
}

static const char RFC_KEY[] = "2b7e151628aed2a6abf7158809cf4f3c";
static const char RFC_MSG[] = "6bc1bee22e409f96e93d7e117393172aae2d8a571e03ac9c9eb76fac45af8e51"
                              "30c81c46a35ce411e5fbc1191a0a52eff69f2445df4f9b17ad2b417be66c3710";

static void aes_fips197_vectors(void **state)
{
    (void)state;
    static const char *const cases[][3] = {
        /* Appendix C.1 */
        {"000102030405060708090a0b0c0d0e0f", "00112233445566778899aabbccddeeff", "69c4e0d86a7b0430d8cdb78070b4c55a"},
        /* Appendix B */
        {"2b7e151628aed2a6abf7158809cf4f3c", "3243f6a8885a308d313198a2e0370734", "3925841d02dc09fbdc118597196a0b32"},
    };
    for (size_t c = 0; c < sizeof(cases) / sizeof(cases[0]); c++) {
        uint8_t key[16], in[16], want[16], got[16];
        hex(cases[c][0], key, 16);
        hex(cases[c][1], in, 16);
        hex(cases[c][2], want, 16);
        landd_aes128_t a;
        landd_aes128_expand(&a, key);
        landd_aes128_encrypt(&a, in, got);
        assert_memory_equal(got, want, 16);
    }
}

static void aes_key_schedule_last_round_key(void **state)
{
    (void)state;
    /* FIPS-197 Appendix A.1: w[40..43] of key 2b7e1516... */
    uint8_t key[16], want[16];
    hex(RFC_KEY, key, 16);
    hex("d014f9a8c9ee2589e13f0cc8b6630ca6", want, 16);
    landd_aes128_t a;
    landd_aes128_expand(&a, key);
    assert_memory_equal(&a.rk[160], want, 16);
}

static void cmac_rfc4493_subkeys(void **state)
{
    (void)state;
    uint8_t key[16], k1[16], k2[16];
    hex(RFC_KEY, key, 16);
    hex("fbeed618357133667c85e08f7236a8de", k1, 16);
    hex("f7ddac306ae266ccf90bc11ee46d513b", k2, 16);
    landd_cmac_key_t k;
    assert_true(landd_cmac_init(&k, key, NULL));
    assert_memory_equal(k.k1, k1, 16);
    assert_memory_equal(k.k2, k2, 16);
}

static void cmac_rfc4493_examples(void **state)
{
    (void)state;
    static const struct {
        size_t len;
        const char *mac;
    } ex[] = {
        {0u, "bb1d6929e95937287fa37d129b756746"},
        {16u, "070a16b46b4d4144f79bdd9dd04a287c"},
        {40u, "dfa66747de9ae63030ca32611497c827"},
        {64u, "51f0bebf7e3b9d92fc49741779363cfe"},
    };
    uint8_t key[16], msg[64];
    hex(RFC_KEY, key, 16);
    hex(RFC_MSG, msg, 64);
    landd_cmac_key_t k;
    assert_true(landd_cmac_init(&k, key, NULL));
    for (size_t i = 0; i < sizeof(ex) / sizeof(ex[0]); i++) {
        uint8_t want[16], got[16];
        hex(ex[i].mac, want, 16);
        landd_cmac(&k, msg, ex[i].len, got);
        assert_memory_equal(got, want, 16);
        assert_true(landd_cmac_verify(&k, msg, ex[i].len, want, 16));
        assert_true(landd_cmac_verify(&k, msg, ex[i].len, want, 4)); /* truncated: the leading bytes */
    }
}

static void verify_refuses_any_changed_bit_and_bad_lengths(void **state)
{
    (void)state;
    uint8_t key[16], msg[64], mac[16];
    hex(RFC_KEY, key, 16);
    hex(RFC_MSG, msg, 64);
    landd_cmac_key_t k;
    assert_true(landd_cmac_init(&k, key, NULL));
    landd_cmac(&k, msg, 40, mac);
    for (unsigned bit = 0; bit < 6u * 8u; bit++) { /* a 48-bit tag */
        mac[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
        assert_false(landd_cmac_verify(&k, msg, 40, mac, 6));
        mac[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
    }
    for (unsigned bit = 0; bit < 40u * 8u; bit++) {
        msg[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
        assert_false(landd_cmac_verify(&k, msg, 40, mac, 6));
        msg[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
    }
    assert_false(landd_cmac_verify(&k, msg, 39, mac, 6)); /* another length: another message */
    assert_false(landd_cmac_verify(&k, msg, 40, mac, 0));
    assert_false(landd_cmac_verify(&k, msg, 40, mac, 17));
}

/* A "hardware unit" built on the software AES, counting its use: the hook is what encrypts. */
typedef struct {
    landd_aes128_t aes;
    unsigned loads, blocks;
    int refuse;
} fake_hw_t;

static int hw_load(void *ctx, const uint8_t key[16])
{
    fake_hw_t *h = ctx;
    h->loads++;
    landd_aes128_expand(&h->aes, key);
    return h->refuse;
}

static void hw_encrypt(void *ctx, const uint8_t in[16], uint8_t out[16])
{
    fake_hw_t *h = ctx;
    h->blocks++;
    landd_aes128_encrypt(&h->aes, in, out);
}

static void hardware_hook_encrypts_every_block(void **state)
{
    (void)state;
    fake_hw_t h = {0};
    const landd_aes_hw_t hw = {hw_load, hw_encrypt, &h};
    uint8_t key[16], msg[64], want[16], got[16];
    hex(RFC_KEY, key, 16);
    hex(RFC_MSG, msg, 64);
    hex("51f0bebf7e3b9d92fc49741779363cfe", want, 16);
    landd_cmac_key_t k;
    assert_true(landd_cmac_init(&k, key, &hw));
    assert_int_equal(h.loads, 1);
    const uint8_t zero[LANDD_AES_RK_LEN] = {0};
    assert_memory_equal(k.aes.rk, zero, sizeof(zero)); /* no software copy of the key */
    const unsigned before = h.blocks;
    landd_cmac(&k, msg, 64, got);
    assert_memory_equal(got, want, 16);
    assert_int_equal(h.blocks - before, 4);
    h.refuse = -1;
    assert_false(landd_cmac_init(&k, key, &hw));
    assert_null(k.hw);
}

static void wipe_clears_the_key_material(void **state)
{
    (void)state;
    uint8_t key[16];
    hex(RFC_KEY, key, 16);
    landd_cmac_key_t k;
    assert_true(landd_cmac_init(&k, key, NULL));
    landd_cmac_wipe(&k);
    const uint8_t *p = (const uint8_t *)&k;
    for (size_t i = 0; i < sizeof(k); i++) {
        assert_int_equal(p[i], 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(aes_fips197_vectors),
        cmocka_unit_test(aes_key_schedule_last_round_key),
        cmocka_unit_test(cmac_rfc4493_subkeys),
        cmocka_unit_test(cmac_rfc4493_examples),
        cmocka_unit_test(verify_refuses_any_changed_bit_and_bad_lengths),
        cmocka_unit_test(hardware_hook_encrypts_every_block),
        cmocka_unit_test(wipe_clears_the_key_material),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
