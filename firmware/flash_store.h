/*
 * The parameter store on flash: two pages, each holding one copy of the store's blob
 * (param_blob.h) behind a header, so that a save interrupted at any point (a reset, a
 * power loss mid-erase or mid-program) leaves the previous copy intact. Pure code over a
 * small flash-driver interface: tests/firmware/test_flash_store.c runs it against a fake
 * flash that can be cut off after any number of operations; flash_emul.c is the board's.
 *
 * Page layout (little-endian):
 *   0   4  magic "LDFS"
 *   4   4  sequence number: the newer copy has the higher one
 *   8   4  length of the blob
 *   12  4  CRC-32 of bytes 4..11 and of the blob
 *   16  .. the blob
 * A save erases the page that does not hold the newest valid copy, programs the blob,
 * then the header (magic last): until the last word is in, the page does not even look
 * like a store page. A page whose CRC fails is ignored whole, whatever else is in it.
 * Load takes the valid page with the higher sequence number.
 */
#ifndef LANDD_FW_FLASH_STORE_H
#define LANDD_FW_FLASH_STORE_H

#include <stddef.h>
#include <stdint.h>

#define FLASH_STORE_HEADER 16u

typedef struct {
    void *ctx;
    size_t page_size;
    /* Reads page p (0 or 1): memory-mapped, as on an MCU. */
    const uint8_t *(*page)(void *ctx, unsigned p);
    /* Sets the whole page to 0xFF. 0 on success. */
    int (*erase)(void *ctx, unsigned p);
    /* Programs data at offset off of page p (bits can only be cleared). 0 on success. */
    int (*program)(void *ctx, unsigned p, size_t off, const uint8_t *data, size_t len);
} flash_dev_t;

/* The newest valid copy into buf[0, cap): its length, 0 when there is none, -1 when it
 * does not fit in cap. */
long flash_store_load(const flash_dev_t *dev, uint8_t *buf, size_t cap);

/* Replaces the store by blob[0, len). 0 once it is programmed and read back; -1 when it
 * does not fit a page or the flash failed (the previous copy is then still the newest). */
int flash_store_save(const flash_dev_t *dev, const uint8_t *blob, size_t len);

#endif
