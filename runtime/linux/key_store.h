/*
 * The Linux node's key slot (docs/security.md): the secure store of param_secure.h (key,
 * key ID, the freshness counters) in its own file (--key-store), apart from the parameter
 * store and never sent on the bus. Written atomically as params_store.h does, mode 0600;
 * a key store that others may read or write is refused (as ssh refuses a private key).
 *
 * A key file (landtools key generate) is one line of 32 hex digits: the AES-128 key.
 */
#ifndef LANDD_KEY_STORE_H
#define LANDD_KEY_STORE_H

#include <stddef.h>
#include <stdint.h>

#include "param_secure.h"

#define KEY_STORE_MODE 0600u
#define KEY_FILE_MAX 128u /* a key file is 32 hex digits and a newline: anything longer is not one */

/* The slot's blob into buf[0, cap) as params_store_read does (0: no file), and -1 with a
 * reason when the file is readable or writable by group or others. */
long key_store_read(const char *path, uint8_t *buf, size_t cap, char *err, size_t errlen);

/* Atomically replaces path by blob, mode KEY_STORE_MODE. 0, or -1 with the reason. */
int key_store_write(const char *path, const uint8_t *blob, size_t len, char *err, size_t errlen);

/* The key of a key file: 0, or -1 with "KEYFILE: reason". */
int key_store_read_key_file(const char *path, uint8_t key[LANDD_AES_KEY_LEN], char *err, size_t errlen);

/* Provisions key_file's key under key_id into the key store at store. Provisioning the key
 * already there keeps its counters (a replay of a frame it accepted stays refused); another
 * key starts them at 0 (its old frames are useless), and must come with another key ID than
 * the one in the store (rotation, docs/security.md). 0, or -1 with the reason. */
int key_store_provision(const char *key_file, unsigned key_id, const char *store, char *err, size_t errlen);

#endif /* LANDD_KEY_STORE_H */
