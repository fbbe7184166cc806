/* Two-page parameter store on flash: see flash_store.h. */
#include "flash_store.h"

#include <stdbool.h>
#include <string.h>

#define MAGIC 0x5346444Cu /* "LDFS" as little-endian bytes */

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

/* CRC-32 (IEEE 802.3, the blob's own) run over several pieces in turn. */
static uint32_t crc_update(uint32_t crc_in, const uint8_t *d, size_t n)
{
    uint32_t crc = crc_in;
    for (size_t i = 0; i < n; i++) {
        crc ^= d[i];
        for (unsigned k = 0; k < 8u; k++) {
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
        }
    }
    return crc;
}

/* The header's sequence and length words, then the blob. */
static uint32_t page_crc(const uint8_t *seq_len, const uint8_t *blob, size_t len)
{
    return ~crc_update(crc_update(0xFFFFFFFFu, seq_len, 8u), blob, len);
}

/* n rounded up to whole units of dev (a power of two). */
static size_t round_up(const flash_dev_t *dev, size_t n)
{
    return (n + (dev->prog_unit - 1u)) & ~(dev->prog_unit - 1u);
}

static size_t hdr_offset(const flash_dev_t *dev)
{
    return round_up(dev, FLASH_STORE_MAGIC_LEN);
}

size_t flash_store_blob_offset(const flash_dev_t *dev)
{
    return hdr_offset(dev) + round_up(dev, FLASH_STORE_HDR_LEN);
}

/* Whether the driver's unit is one the layout supports: a power of two up to the maximum
 * that divides the page, with room for the header. */
static bool unit_ok(const flash_dev_t *dev)
{
    const size_t u = dev->prog_unit;
    return (u != 0u) && (u <= FLASH_STORE_UNIT_MAX) && ((u & (u - 1u)) == 0u) && ((dev->page_size % u) == 0u) &&
           (dev->page_size > flash_store_blob_offset(dev));
}

size_t flash_store_capacity(const flash_dev_t *dev)
{
    return unit_ok(dev) ? (dev->page_size - flash_store_blob_offset(dev)) : 0u;
}

/* Whether page p holds a valid copy; its sequence and length if so. */
static bool valid(const flash_dev_t *dev, unsigned p, uint32_t *seq, uint32_t *len)
{
    const uint8_t *pg = dev->page(dev->ctx, p);
    const uint8_t *hdr = &pg[hdr_offset(dev)];
    if (get32(pg) != MAGIC) {
        return false;
    }
    const uint32_t n = get32(&hdr[4]);
    if (n > flash_store_capacity(dev)) {
        return false;
    }
    if (page_crc(hdr, &pg[flash_store_blob_offset(dev)], n) != get32(&hdr[8])) {
        return false;
    }
    *seq = get32(hdr);
    *len = n;
    return true;
}

/* The page with the newest valid copy, or -1. Sequence numbers compare as serial numbers
 * (the difference as signed), so wrapping after 2^32 saves changes nothing. */
static int newest(const flash_dev_t *dev, uint32_t *seq, uint32_t *len)
{
    uint32_t s[2] = {0u, 0u};
    uint32_t n[2] = {0u, 0u};
    const bool v0 = valid(dev, 0u, &s[0], &n[0]);
    const bool v1 = valid(dev, 1u, &s[1], &n[1]);
    int p = -1;
    if (v0 && v1) {
        const uint32_t ahead = s[1] - s[0];
        p = 0;
        if ((int32_t)ahead > 0) {
            p = 1;
        }
    } else if (v0) {
        p = 0;
    } else if (v1) {
        p = 1;
    } else {
        /* neither page holds a copy */
    }
    if (p >= 0) {
        *seq = s[p];
        *len = n[p];
    }
    return p;
}

long flash_store_load(const flash_dev_t *dev, uint8_t *buf, size_t cap)
{
    uint32_t seq = 0u;
    uint32_t len = 0u;
    if (!unit_ok(dev)) {
        return 0;
    }
    const int p = newest(dev, &seq, &len);
    if (p < 0) {
        return 0;
    }
    if (len > cap) {
        return -1;
    }
    (void)memcpy(buf, &dev->page(dev->ctx, (unsigned)p)[flash_store_blob_offset(dev)], len);
    return (long)len;
}

/* Erases page p, serving the port's watchdog while the erase runs. */
int flash_store_erase(const flash_dev_t *dev, unsigned p)
{
    if (dev->erase_start(dev->ctx, p) != 0) {
        return -1;
    }
    for (;;) {
        const int st = dev->erase_poll(dev->ctx);
        if (st != FLASH_ERASE_BUSY) {
            return (st == FLASH_ERASE_DONE) ? 0 : -1;
        }
        if (dev->wait != NULL) {
            dev->wait(dev->ctx);
        }
    }
}

/* Programs data[0, len) at off, its last unit padded with 0xFF (erased flash's value). */
static int program_padded(const flash_dev_t *dev, unsigned p, size_t off, const uint8_t *data, size_t len)
{
    const size_t whole = len & ~(dev->prog_unit - 1u);
    if ((whole > 0u) && (dev->program(dev->ctx, p, off, data, whole) != 0)) {
        return -1;
    }
    if (whole == len) {
        return 0;
    }
    uint8_t last[FLASH_STORE_UNIT_MAX];
    (void)memset(last, 0xFF, sizeof(last));
    (void)memcpy(last, &data[whole], len - whole);
    return dev->program(dev->ctx, p, off + whole, last, dev->prog_unit);
}

int flash_store_save(const flash_dev_t *dev, const uint8_t *blob, size_t len)
{
    if (!unit_ok(dev) || (len > flash_store_capacity(dev))) {
        return -1;
    }
    uint32_t seq = 0u;
    uint32_t old_len = 0u;
    const int cur = newest(dev, &seq, &old_len);
    unsigned target = 0u; /* the page not holding the newest copy */
    if (cur == 0) {
        target = 1u;
    }
    const uint32_t next = (cur < 0) ? 1u : (seq + 1u);
    uint8_t magic[FLASH_STORE_MAGIC_LEN];
    uint8_t hdr[FLASH_STORE_HDR_LEN];
    put32(magic, MAGIC);
    put32(hdr, next);
    put32(&hdr[4], (uint32_t)len);
    put32(&hdr[8], page_crc(hdr, blob, len));
    /* Blob, then the header's sequence, length and CRC, then the magic: a copy becomes
     * visible only with its last unit. */
    if ((flash_store_erase(dev, target) != 0) ||
        ((len > 0u) && (program_padded(dev, target, flash_store_blob_offset(dev), blob, len) != 0)) ||
        (program_padded(dev, target, hdr_offset(dev), hdr, sizeof(hdr)) != 0) ||
        (program_padded(dev, target, 0u, magic, sizeof(magic)) != 0)) {
        return -1;
    }
    uint32_t s = 0u;
    uint32_t n = 0u;
    const uint8_t *pg = dev->page(dev->ctx, target);
    if (!valid(dev, target, &s, &n) || (s != next) || (n != len) ||
        (memcmp(&pg[flash_store_blob_offset(dev)], blob, len) != 0)) {
        return -1;
    }
    return 0;
}
