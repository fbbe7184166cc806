/*
 * The parameter store on flash: two pages, each holding one copy of the store's blob
 * (param_blob.h) behind a header, so that a save interrupted at any point (a reset, a
 * power loss mid-erase or mid-program) leaves the previous copy intact. Pure code over a
 * small flash-driver interface: tests/firmware/test_flash_store.c runs it against a fake
 * flash that can be cut off after any number of operations, at each program granularity;
 * flash_emul.c is the board's.
 *
 * Page layout (little-endian), U the driver's program unit (1, 8 or 16 bytes: STM32F4,
 * L4/G4, H7 style flash), every field starting on a unit of its own:
 *   0                 4  magic "LDFS" (its unit padded with 0xFF)
 *   R(4)              4  sequence number: the newer copy has the higher one
 *   R(4) + 4          4  length of the blob
 *   R(4) + 8          4  CRC-32 of the sequence, the length and the blob
 *   R(4) + R(12)      .. the blob (its last unit padded with 0xFF)
 * where R(n) is n rounded up to a whole number of units (U = 1: 0, 4, 16, the layout of
 * old). A save erases the page that does not hold the newest valid copy, programs the
 * blob, then the header's unit(s), then the magic's unit: until that last unit is in, the
 * page does not even look like a store page. Each unit is programmed exactly once after
 * its erase, as flash with ECC per unit requires. A page whose CRC fails is ignored
 * whole, whatever else is in it. Load takes the valid page with the higher sequence.
 *
 * A sector erase may take longer than the watchdog period (STM32F4: up to 2 s for 128 KiB):
 * the driver's erase is started, then polled, and between polls the save calls the
 * driver's wait hook, where the port kicks its watchdog (docs/porting.md "Persistence").
 */
#ifndef LANDD_FW_FLASH_STORE_H
#define LANDD_FW_FLASH_STORE_H

#include <stddef.h>
#include <stdint.h>

/* The program granularities the store supports (a unit of up to 16 bytes). */
#define FLASH_STORE_UNIT_MAX 16u
#define FLASH_STORE_MAGIC_LEN 4u
#define FLASH_STORE_HDR_LEN 12u /* sequence, length, CRC */

/* erase_poll's answers besides a failure (negative). */
#define FLASH_ERASE_DONE 0
#define FLASH_ERASE_BUSY 1

typedef struct {
    void *ctx;
    size_t page_size;
    /* Program granularity in bytes: 1, 8 or 16 (a divisor of page_size). */
    size_t prog_unit;
    /* Reads page p (0 or 1): memory-mapped, as on an MCU. */
    const uint8_t *(*page)(void *ctx, unsigned p);
    /* Starts setting the whole page to 0xFF. 0 when started. */
    int (*erase_start)(void *ctx, unsigned p);
    /* The erase started last: FLASH_ERASE_BUSY, FLASH_ERASE_DONE, or negative: it failed. */
    int (*erase_poll)(void *ctx);
    /* Called between polls of a running erase: the port serves its watchdog here. NULL: none. */
    void (*wait)(void *ctx);
    /* Programs data at offset off of page p (bits can only be cleared); off and len are
     * whole units, each programmed once after the erase. 0 on success. */
    int (*program)(void *ctx, unsigned p, size_t off, const uint8_t *data, size_t len);
} flash_dev_t;

/* Where the blob starts in a page of dev: the header's size. */
size_t flash_store_blob_offset(const flash_dev_t *dev);

/* The largest blob a page of dev holds. */
size_t flash_store_capacity(const flash_dev_t *dev);

/* The newest valid copy into buf[0, cap): its length, 0 when there is none, -1 when it
 * does not fit in cap. */
long flash_store_load(const flash_dev_t *dev, uint8_t *buf, size_t cap);

/* Erases page p of dev (the port's watchdog served meanwhile, as in a save). 0 when done. */
int flash_store_erase(const flash_dev_t *dev, unsigned p);

/* Replaces the store by blob[0, len). 0 once it is programmed and read back; -1 when it
 * does not fit a page, the driver's unit is not supported, or the flash failed (the
 * previous copy is then still the newest). */
int flash_store_save(const flash_dev_t *dev, const uint8_t *blob, size_t len);

#endif
