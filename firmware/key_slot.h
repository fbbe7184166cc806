/*
 * The key slot of secured frames on flash (param_secure.h's blob: the key, its key ID and
 * the freshness counters, the secured outputs' reserves included), in two flash pages of
 * their own, apart from the parameter store's, kept by flash_store.c's A/B scheme: every
 * write (a provisioning, a rotation, a counter or reserve saved ahead) goes to the page
 * not holding the newest copy and becomes visible with its last unit, so a power cut at
 * any point leaves the slot as it was before the write or as after it, never a mix and
 * never empty once it held a key (tests/firmware/test_key_slot.c cuts every write at
 * every byte operation).
 *
 * Provisioning: a programmer (a debug probe, here QEMU's -device loader) writes the key
 * store blob that `landd --provision-key` and `landtools key provision` write, byte for
 * byte, at the start of the provisioning page. At boot key_slot_provision takes it into the
 * slot by the rules of landd --provision-key (runtime/linux/key_store.c): the same key
 * keeps the slot's counters (the higher of each, so a blob written again never makes old
 * frames fresh), a new key under a new key ID replaces the slot (rotation), another key
 * under the key ID already held is refused. Only once the slot holds it is the
 * provisioning page erased: a cut before leaves it there for the next boot, which takes it
 * again to the same result. Nothing on the link reads either (main.c has no command that
 * does).
 */
#ifndef LANDD_FW_KEY_SLOT_H
#define LANDD_FW_KEY_SLOT_H

#include <stddef.h>
#include <stdint.h>

#include "flash_store.h"
#include "param_secure.h"

typedef enum {
    KEY_SLOT_PROV_NONE = 0, /* the provisioning page holds no key store blob */
    KEY_SLOT_PROV_TAKEN,    /* its key is in the slot now (written, the page erased) */
    KEY_SLOT_PROV_SAME,     /* the slot held that key with counters as high: nothing written */
    KEY_SLOT_PROV_REFUSED,  /* another key under the slot's key ID: the slot kept, the page erased */
    KEY_SLOT_PROV_FAILED    /* the flash failed: the slot as before, the page kept for the next boot */
} key_slot_prov_t;

/* The slot's blob into buf[0, cap): its length, 0 when none, -1 when it does not fit. */
long key_slot_load(const flash_dev_t *slot, uint8_t *buf, size_t cap);

/* Replaces the slot by blob[0, len), which must be a valid key store blob. 0 once written
 * and read back; -1 otherwise (the slot is then as before). */
int key_slot_save(const flash_dev_t *slot, const uint8_t *blob, size_t len);

/* Takes a key store blob from page 0 of prov into slot (see above); *key_id the key ID it
 * was about (TAKEN, SAME, REFUSED). */
key_slot_prov_t key_slot_provision(const flash_dev_t *slot, const flash_dev_t *prov, uint8_t *key_id);

#endif
