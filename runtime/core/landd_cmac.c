/* AES-128 and AES-128-CMAC: see landd_cmac.h. */
#include "landd_cmac.h"

#include <string.h>

#define GF_REDUCE 0x1Bu   /* x^8 = x^4 + x^3 + x + 1 in AES's field */
#define SBOX_AFFINE_C 0x63u
#define CMAC_RB 0x87u     /* R_128 of RFC 4493: the subkeys' reduction */

/* Multiplication in GF(2^8): eight fixed passes, each a mask instead of a branch. */
static uint8_t gf_mul(uint8_t a, uint8_t b)
{
    uint32_t x = a;
    uint32_t y = b;
    uint32_t r = 0u;
    for (unsigned i = 0u; i < 8u; i++) {
        r ^= x & (0u - (y & 1u));
        const uint32_t hi = (x >> 7) & 1u;
        x = ((x << 1) ^ (GF_REDUCE & (0u - hi))) & 0xFFu;
        y >>= 1;
    }
    return (uint8_t)r;
}

static uint8_t rotl8(uint8_t v, unsigned n)
{
    return (uint8_t)(((uint32_t)v << n) | ((uint32_t)v >> (8u - n)));
}

/* The S-box computed: the field inverse x^254 (0 for 0) by a fixed chain, then the affine map. */
static uint8_t sbox(uint8_t x)
{
    const uint8_t x2 = gf_mul(x, x);
    const uint8_t x3 = gf_mul(x2, x);
    const uint8_t x6 = gf_mul(x3, x3);
    const uint8_t x12 = gf_mul(x6, x6);
    const uint8_t x14 = gf_mul(x12, x2);
    const uint8_t x15 = gf_mul(x12, x3);
    const uint8_t x30 = gf_mul(x15, x15);
    const uint8_t x60 = gf_mul(x30, x30);
    const uint8_t x120 = gf_mul(x60, x60);
    const uint8_t x240 = gf_mul(x120, x120);
    const uint8_t inv = gf_mul(x240, x14);
    return (uint8_t)(inv ^ rotl8(inv, 1u) ^ rotl8(inv, 2u) ^ rotl8(inv, 3u) ^ rotl8(inv, 4u) ^ SBOX_AFFINE_C);
}

static uint8_t xtime(uint8_t v)
{
    const uint32_t hi = ((uint32_t)v >> 7) & 1u;
    return (uint8_t)((((uint32_t)v << 1) ^ (GF_REDUCE & (0u - hi))) & 0xFFu);
}

void landd_aes128_expand(landd_aes128_t *a, const uint8_t key[LANDD_AES_KEY_LEN])
{
    uint8_t *w = a->rk;
    (void)memcpy(w, key, LANDD_AES_KEY_LEN);
    uint8_t rcon = 1u;
    for (unsigned i = 4u; i < (4u * (LANDD_AES_ROUNDS + 1u)); i++) {
        uint8_t t[4];
        const size_t prev = (size_t)i - 1u;
        (void)memcpy(t, &w[(size_t)4u * prev], 4u);
        if ((i % 4u) == 0u) { /* i is public: the branch reveals nothing of the key */
            const uint8_t t0 = t[0];
            t[0] = (uint8_t)(sbox(t[1]) ^ rcon);
            t[1] = sbox(t[2]);
            t[2] = sbox(t[3]);
            t[3] = sbox(t0);
            rcon = xtime(rcon);
        }
        for (unsigned j = 0u; j < 4u; j++) {
            w[(4u * i) + j] = (uint8_t)(w[(4u * (i - 4u)) + j] ^ t[j]);
        }
    }
}

static void add_round_key(uint8_t s[LANDD_AES_BLOCK], const uint8_t *rk)
{
    for (unsigned i = 0u; i < LANDD_AES_BLOCK; i++) {
        s[i] ^= rk[i];
    }
}

/* SubBytes and ShiftRows together: byte (row r, column c) moves to column c - r. The state
 * is column-major, s[4c + r], as FIPS-197 lays out the input. */
static void sub_shift(uint8_t s[LANDD_AES_BLOCK])
{
    uint8_t t[LANDD_AES_BLOCK];
    for (unsigned c = 0u; c < 4u; c++) {
        for (unsigned r = 0u; r < 4u; r++) {
            const unsigned col = (c + r) % 4u;
            const size_t from = ((size_t)4u * col) + r;
            t[((size_t)4u * c) + r] = sbox(s[from]);
        }
    }
    (void)memcpy(s, t, LANDD_AES_BLOCK);
}

static void mix_columns(uint8_t s[LANDD_AES_BLOCK])
{
    for (unsigned c = 0u; c < 4u; c++) {
        uint8_t *col = &s[(size_t)4u * c];
        const uint8_t a0 = col[0];
        const uint8_t a1 = col[1];
        const uint8_t a2 = col[2];
        const uint8_t a3 = col[3];
        const uint8_t all = (uint8_t)(a0 ^ a1 ^ a2 ^ a3);
        col[0] = (uint8_t)(a0 ^ all ^ xtime((uint8_t)(a0 ^ a1)));
        col[1] = (uint8_t)(a1 ^ all ^ xtime((uint8_t)(a1 ^ a2)));
        col[2] = (uint8_t)(a2 ^ all ^ xtime((uint8_t)(a2 ^ a3)));
        col[3] = (uint8_t)(a3 ^ all ^ xtime((uint8_t)(a3 ^ a0)));
    }
}

void landd_aes128_encrypt(const landd_aes128_t *a, const uint8_t in[LANDD_AES_BLOCK], uint8_t out[LANDD_AES_BLOCK])
{
    uint8_t s[LANDD_AES_BLOCK];
    (void)memcpy(s, in, LANDD_AES_BLOCK);
    add_round_key(s, a->rk);
    for (unsigned round = 1u; round <= LANDD_AES_ROUNDS; round++) {
        sub_shift(s);
        if (round != LANDD_AES_ROUNDS) {
            mix_columns(s);
        }
        add_round_key(s, &a->rk[(size_t)LANDD_AES_BLOCK * round]);
    }
    (void)memcpy(out, s, LANDD_AES_BLOCK);
}

static void encrypt_block(const landd_cmac_key_t *k, const uint8_t in[LANDD_AES_BLOCK], uint8_t out[LANDD_AES_BLOCK])
{
    if (k->hw != NULL) {
        k->hw->encrypt(k->hw->ctx, in, out);
    } else {
        landd_aes128_encrypt(&k->aes, in, out);
    }
}

/* One doubling in GF(2^128) (RFC 4493 2.3): shift left, R_128 folded in by a mask. */
static void dbl(const uint8_t in[LANDD_AES_BLOCK], uint8_t out[LANDD_AES_BLOCK])
{
    const uint32_t msb = ((uint32_t)in[0] >> 7) & 1u;
    for (unsigned i = 0u; i < (LANDD_AES_BLOCK - 1u); i++) {
        out[i] = (uint8_t)(((uint32_t)in[i] << 1) | ((uint32_t)in[i + 1u] >> 7));
    }
    out[LANDD_AES_BLOCK - 1u] = (uint8_t)(((uint32_t)in[LANDD_AES_BLOCK - 1u] << 1) ^ (CMAC_RB & (0u - msb)));
}

bool landd_cmac_init(landd_cmac_key_t *k, const uint8_t key[LANDD_AES_KEY_LEN], const landd_aes_hw_t *hw)
{
    landd_cmac_wipe(k);
    k->hw = hw;
    if (hw != NULL) {
        if (hw->load_key(hw->ctx, key) != 0) {
            landd_cmac_wipe(k);
            return false;
        }
    } else {
        landd_aes128_expand(&k->aes, key);
    }
    uint8_t zero[LANDD_AES_BLOCK] = {0};
    uint8_t l[LANDD_AES_BLOCK];
    encrypt_block(k, zero, l);
    dbl(l, k->k1);
    dbl(k->k1, k->k2);
    (void)memset(l, 0, sizeof(l));
    return true;
}

void landd_cmac(const landd_cmac_key_t *k, const uint8_t *msg, size_t len, uint8_t mac[LANDD_AES_BLOCK])
{
    /* n blocks, the last one complete (XOR K1) or padded 10..0 (XOR K2); none: one padded. */
    const size_t n = (len == 0u) ? 1u : ((len + LANDD_AES_BLOCK - 1u) / LANDD_AES_BLOCK);
    const bool complete = (len != 0u) && ((len % LANDD_AES_BLOCK) == 0u);
    uint8_t x[LANDD_AES_BLOCK] = {0};
    uint8_t y[LANDD_AES_BLOCK];
    for (size_t b = 0u; (b + 1u) < n; b++) {
        for (unsigned i = 0u; i < LANDD_AES_BLOCK; i++) {
            y[i] = (uint8_t)(x[i] ^ msg[(b * LANDD_AES_BLOCK) + i]);
        }
        encrypt_block(k, y, x);
    }
    const size_t off = (n - 1u) * LANDD_AES_BLOCK;
    const size_t rest = len - off;
    uint8_t last[LANDD_AES_BLOCK] = {0};
    if (rest > 0u) {
        (void)memcpy(last, &msg[off], rest);
    }
    const uint8_t *sub = k->k1;
    if (!complete) {
        last[rest] = 0x80u;
        sub = k->k2;
    }
    for (unsigned i = 0u; i < LANDD_AES_BLOCK; i++) {
        y[i] = (uint8_t)(x[i] ^ last[i] ^ sub[i]);
    }
    encrypt_block(k, y, mac);
}

bool landd_cmac_verify(const landd_cmac_key_t *k, const uint8_t *msg, size_t len, const uint8_t *tag, size_t tag_len)
{
    if ((tag_len == 0u) || (tag_len > LANDD_AES_BLOCK)) {
        return false;
    }
    uint8_t mac[LANDD_AES_BLOCK];
    landd_cmac(k, msg, len, mac);
    uint32_t diff = 0u;
    for (size_t i = 0u; i < tag_len; i++) {
        diff |= (uint32_t)mac[i] ^ (uint32_t)tag[i];
    }
    (void)memset(mac, 0, sizeof(mac));
    return diff == 0u;
}

void landd_cmac_wipe(landd_cmac_key_t *k)
{
    volatile uint8_t *p = (volatile uint8_t *)k;
    for (size_t i = 0u; i < sizeof(*k); i++) {
        p[i] = 0u;
    }
}
