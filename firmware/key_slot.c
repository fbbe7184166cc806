/* The key slot on flash and its provisioning: see key_slot.h. */
#include "key_slot.h"

#include <stdbool.h>
#include <string.h>

#define VERSION_AT 4u       /* param_secure.h's blob: its version's low byte */
#define N_OUT_AT 32u        /* a version 2 blob: its count of output reserves */

long key_slot_load(const flash_dev_t *slot, uint8_t *buf, size_t cap)
{
    return flash_store_load(slot, buf, cap);
}

int key_slot_save(const flash_dev_t *slot, const uint8_t *blob, size_t len)
{
    param_secure_slot_t s;
    const bool ok = param_secure_decode(blob, len, &s);
    (void)memset(&s, 0, sizeof(s));
    return ok ? flash_store_save(slot, blob, len) : -1; /* never a blob the node could not read back */
}

/* The length of the key store blob at the start of page, by its version (0: none). */
static size_t provision_len(const uint8_t *page, size_t page_size)
{
    size_t len = 0u;
    if (page_size < PARAM_SECURE_BLOB_MAX) {
        len = 0u;
    } else if ((page[VERSION_AT] == (uint8_t)PARAM_SECURE_VERSION) && (page[VERSION_AT + 1u] == 0u)) {
        len = PARAM_SECURE_BLOB_LEN;
    } else if ((page[VERSION_AT] == (uint8_t)PARAM_SECURE_VERSION_OUT) && (page[VERSION_AT + 1u] == 0u) &&
               (page[N_OUT_AT] >= 1u) && (page[N_OUT_AT] <= PARAM_SECURE_MAX_OUT)) {
        len = (size_t)PARAM_SECURE_BLOB_LEN + 1u + (4u * (size_t)page[N_OUT_AT]);
    } else {
        len = 0u;
    }
    return len;
}

static uint32_t max32(uint32_t a, uint32_t b)
{
    return (a > b) ? a : b;
}

/* Whether the slot's own counters are each at least the new blob's. */
static bool covers(const param_secure_slot_t *cur, const param_secure_slot_t *nw)
{
    bool ok = (cur->rx_last >= nw->rx_last) && (cur->tx_reserved >= nw->tx_reserved) && (cur->n_out >= nw->n_out);
    for (unsigned i = 0u; ok && (i < nw->n_out); i++) {
        ok = cur->out_reserved[i] >= nw->out_reserved[i];
    }
    return ok;
}

/* The same key again: the higher of each counter, so that no value used is fresh again. */
static void merge(param_secure_slot_t *cur, const param_secure_slot_t *nw)
{
    cur->rx_last = max32(cur->rx_last, nw->rx_last);
    cur->tx_reserved = max32(cur->tx_reserved, nw->tx_reserved);
    if (nw->n_out > cur->n_out) {
        cur->n_out = nw->n_out;
    }
    for (unsigned i = 0u; i < PARAM_SECURE_MAX_OUT; i++) {
        cur->out_reserved[i] = max32(cur->out_reserved[i], nw->out_reserved[i]);
    }
}

/* What the slot becomes with nw: SAME (nothing to write), TAKEN (*out to write) or REFUSED. */
static key_slot_prov_t judge(const flash_dev_t *slot, const param_secure_slot_t *nw, param_secure_slot_t *out)
{
    uint8_t blob[PARAM_SECURE_BLOB_MAX];
    param_secure_slot_t cur;
    (void)memset(&cur, 0, sizeof(cur));
    const long got = key_slot_load(slot, blob, sizeof(blob));
    const bool have = (got > 0) && param_secure_decode(blob, (size_t)got, &cur) && cur.have_key;
    (void)memset(blob, 0, sizeof(blob));
    key_slot_prov_t r = KEY_SLOT_PROV_TAKEN;
    *out = *nw;
    if (have && (memcmp(cur.key, nw->key, LANDD_AES_KEY_LEN) == 0)) {
        if ((cur.key_id == nw->key_id) && covers(&cur, nw)) {
            r = KEY_SLOT_PROV_SAME;
        } else {
            merge(&cur, nw);
            cur.key_id = nw->key_id;
            *out = cur;
        }
    } else if (have && (cur.key_id == nw->key_id)) {
        r = KEY_SLOT_PROV_REFUSED; /* a new key needs a new key ID (docs/security.md, rotation) */
    } else {
        /* a new key (or none held): the blob as it is */
    }
    (void)memset(&cur, 0, sizeof(cur));
    return r;
}

key_slot_prov_t key_slot_provision(const flash_dev_t *slot, const flash_dev_t *prov, uint8_t *key_id)
{
    const uint8_t *page = prov->page(prov->ctx, 0u);
    const size_t len = provision_len(page, prov->page_size);
    param_secure_slot_t nw;
    param_secure_slot_t next;
    (void)memset(&nw, 0, sizeof(nw));
    (void)memset(&next, 0, sizeof(next));
    const bool found = (len != 0u) && param_secure_decode(page, len, &nw);
    key_slot_prov_t r = KEY_SLOT_PROV_NONE;
    if (found && nw.have_key) {
        *key_id = nw.key_id;
        r = judge(slot, &nw, &next);
    }
    if (r == KEY_SLOT_PROV_TAKEN) {
        uint8_t blob[PARAM_SECURE_BLOB_MAX];
        param_secure_encode(&next, blob);
        if (key_slot_save(slot, blob, param_secure_blob_len(&next)) != 0) {
            r = KEY_SLOT_PROV_FAILED;
        }
        (void)memset(blob, 0, sizeof(blob));
    }
    (void)memset(&nw, 0, sizeof(nw));
    (void)memset(&next, 0, sizeof(next));
    /* The key now lives in the slot only (a blob without a key is consumed as well). */
    if (found && (r != KEY_SLOT_PROV_FAILED) && (flash_store_erase(prov, 0u) != 0)) {
        r = KEY_SLOT_PROV_FAILED;
    }
    return r;
}
