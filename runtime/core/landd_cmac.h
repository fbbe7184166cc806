/*
 * landd CMAC: AES-128 (FIPS-197) and AES-128-CMAC (RFC 4493, NIST SP 800-38B), the MAC of
 * the secured frames (runtime/node/secoc.h, docs/security.md). Written from the standards'
 * text; no code of another project.
 *
 * Design notes
 * ------------
 * - Constant time in the key-dependent parts. The S-box is computed, not looked up: the
 *   inverse in GF(2^8) as x^254 by a fixed chain of multiplications, each a fixed loop of
 *   shifts and masks, then the affine map. No branch and no memory address depends on the
 *   key, the round keys or the state, so neither a data cache nor a branch predictor can
 *   reveal them. The price is speed (about 11 multiplications per S-box; bench/RESULTS.md
 *   has the cost per secured frame): a secured frame is a parameter set, a few per flight.
 *   Residual risk, stated: a compiler may in theory turn the masks back into branches
 *   (none of gcc/clang at -O2 does on x86-64 or Cortex-M4 as built here), and power or EM
 *   analysis by someone holding the board is out of scope (docs/security.md).
 * - A port with an AES unit gives landd_cmac_init() a landd_aes_hw_t: the key goes to the
 *   unit once, every block is encrypted there, and the software round keys stay empty.
 * - The tag comparison (landd_cmac_verify) reads every byte whatever the first
 *   difference, so the time to refuse does not say how many bytes of a forgery were right.
 * - No malloc, no OS calls, no global state: everything lives in the caller's structures.
 *   landd_cmac_wipe() clears a key context through volatile stores that the compiler keeps.
 */
#ifndef LANDD_CMAC_H
#define LANDD_CMAC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define LANDD_AES_BLOCK 16u
#define LANDD_AES_KEY_LEN 16u
#define LANDD_AES_ROUNDS 10u
#define LANDD_AES_RK_LEN (LANDD_AES_BLOCK * (LANDD_AES_ROUNDS + 1u)) /* 176 bytes of round keys */

typedef struct {
    uint8_t rk[LANDD_AES_RK_LEN];
} landd_aes128_t;

/* A hardware AES-128 unit (the port hook). load_key returns 0 when the unit holds the key;
 * encrypt then encrypts one block with it. ctx is the port's own. */
typedef struct {
    int (*load_key)(void *ctx, const uint8_t key[LANDD_AES_KEY_LEN]);
    void (*encrypt)(void *ctx, const uint8_t in[LANDD_AES_BLOCK], uint8_t out[LANDD_AES_BLOCK]);
    void *ctx;
} landd_aes_hw_t;

typedef struct {
    landd_aes128_t aes;        /* software round keys (unused with a hardware unit) */
    const landd_aes_hw_t *hw;  /* NULL: the portable AES */
    uint8_t k1[LANDD_AES_BLOCK];
    uint8_t k2[LANDD_AES_BLOCK];
} landd_cmac_key_t;

/* AES-128: the round keys of key, and one block encrypted with them. */
void landd_aes128_expand(landd_aes128_t *a, const uint8_t key[LANDD_AES_KEY_LEN]);
void landd_aes128_encrypt(const landd_aes128_t *a, const uint8_t in[LANDD_AES_BLOCK], uint8_t out[LANDD_AES_BLOCK]);

/* Prepares k for key (round keys or the hardware unit, and the two CMAC subkeys). hw NULL:
 * software. Returns false (k wiped) when the hardware unit refuses the key. */
bool landd_cmac_init(landd_cmac_key_t *k, const uint8_t key[LANDD_AES_KEY_LEN], const landd_aes_hw_t *hw);

/* The full 128-bit CMAC of msg[0, len) (len 0 allowed). */
void landd_cmac(const landd_cmac_key_t *k, const uint8_t *msg, size_t len, uint8_t mac[LANDD_AES_BLOCK]);

/* True when tag[0, tag_len) is the first tag_len bytes of msg's CMAC (1 <= tag_len <= 16);
 * constant time in the tag's content. */
bool landd_cmac_verify(const landd_cmac_key_t *k, const uint8_t *msg, size_t len, const uint8_t *tag, size_t tag_len);

/* Clears k (round keys, subkeys) so no key material stays in RAM. */
void landd_cmac_wipe(landd_cmac_key_t *k);

#ifdef __cplusplus
}
#endif

#endif /* LANDD_CMAC_H */
