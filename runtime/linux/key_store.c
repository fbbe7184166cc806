/* The Linux node's key slot: see key_store.h. */
#include "key_store.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "landd_hex.h"
#include "params_store.h"

#define KEY_HEX_LEN ((size_t)2u * LANDD_AES_KEY_LEN)

long key_store_read(const char *path, uint8_t *buf, size_t cap, char *err, size_t errlen)
{
    struct stat st;
    if ((lstat(path, &st) == 0) && S_ISREG(st.st_mode) && ((st.st_mode & 077u) != 0u)) {
        snprintf(err, errlen, "%s: mode %03o: a key store must be readable by its owner only (chmod 600)", path,
                 (unsigned)(st.st_mode & 0777u));
        return -1;
    }
    char why[256] = "";
    const long n = params_store_read(path, buf, cap, why, sizeof(why));
    if (n < 0) {
        snprintf(err, errlen, "%s: %s", path, why);
    }
    return n;
}

int key_store_write(const char *path, const uint8_t *blob, size_t len, char *err, size_t errlen)
{
    return params_store_write_mode(path, blob, len, KEY_STORE_MODE, err, errlen);
}

int key_store_read_key_file(const char *path, uint8_t key[LANDD_AES_KEY_LEN], char *err, size_t errlen)
{
    char text[KEY_FILE_MAX + 1u];
    char why[256] = "";
    const long n = params_store_read(path, text, KEY_FILE_MAX, why, sizeof(why));
    if (n <= 0) {
        snprintf(err, errlen, "%s: %s", path, (n == 0) ? "no such key file" : why);
        return -1;
    }
    size_t len = (size_t)n;
    while ((len > 0u) && ((text[len - 1u] == '\n') || (text[len - 1u] == '\r') || (text[len - 1u] == ' '))) {
        len--;
    }
    int bad = (len == KEY_HEX_LEN) ? 0 : 1;
    for (size_t i = 0u; (bad == 0) && (i < LANDD_AES_KEY_LEN); i++) {
        const int hi = landd_hex_digit(text[2u * i]);
        const int lo = landd_hex_digit(text[(2u * i) + 1u]);
        if ((hi < 0) || (lo < 0)) {
            bad = 1;
        } else {
            key[i] = (uint8_t)((hi << 4) | lo);
        }
    }
    (void)memset(text, 0, sizeof(text));
    if (bad != 0) {
        (void)memset(key, 0, LANDD_AES_KEY_LEN);
        snprintf(err, errlen, "%s: not a key file: expected one line of %u hex digits (landtools key generate)", path,
                 (unsigned)KEY_HEX_LEN);
        return -1;
    }
    return 0;
}

int key_store_provision(const char *key_file, unsigned key_id, const char *store, char *err, size_t errlen)
{
    param_secure_slot_t slot;
    (void)memset(&slot, 0, sizeof(slot));
    if (key_id > 255u) {
        snprintf(err, errlen, "--key-id: expected 0..255, got %u", key_id);
        return -1;
    }
    if (key_store_read_key_file(key_file, slot.key, err, errlen) != 0) {
        return -1;
    }
    slot.have_key = true;
    slot.key_id = (uint8_t)key_id;
    uint8_t blob[PARAM_SECURE_BLOB_MAX + 1u];
    const long got = key_store_read(store, blob, sizeof(blob), err, errlen);
    int rc = 0;
    param_secure_slot_t old;
    (void)memset(&old, 0, sizeof(old));
    if (got < 0) {
        rc = -1; /* unreadable or others may read it: not overwritten blindly */
    } else if ((got > 0) && !param_secure_decode(blob, (size_t)got, &old)) {
        snprintf(err, errlen, "%s: exists but is not a key store (damaged?): not overwritten; remove it first", store);
        rc = -1;
    } else if (old.have_key && (memcmp(old.key, slot.key, LANDD_AES_KEY_LEN) == 0)) {
        /* The same key again: its counters stay, or its old frames would be fresh again. */
        slot.rx_last = old.rx_last;
        slot.tx_reserved = old.tx_reserved;
        slot.n_out = old.n_out;
        (void)memcpy(slot.out_reserved, old.out_reserved, sizeof(slot.out_reserved));
    } else if (old.have_key && (old.key_id == slot.key_id)) {
        snprintf(err, errlen, "%s: holds another key under key ID %u: a new key needs a new --key-id (rotation, "
                 "docs/security.md)", store, key_id);
        rc = -1;
    } else {
        /* a new key: counters from 0 */
    }
    if (rc == 0) {
        param_secure_encode(&slot, blob);
        rc = key_store_write(store, blob, param_secure_blob_len(&slot), err, errlen);
    }
    (void)memset(blob, 0, sizeof(blob));
    (void)memset(&slot, 0, sizeof(slot));
    (void)memset(&old, 0, sizeof(old));
    return rc;
}
