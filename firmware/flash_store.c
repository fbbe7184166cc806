/* Two-page parameter store on flash: see flash_store.h. */
#include "flash_store.h"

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
static uint32_t crc_update(uint32_t crc, const uint8_t *d, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        crc ^= d[i];
        for (unsigned k = 0; k < 8u; k++) {
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
        }
    }
    return crc;
}

/* The header's sequence and length words, then the blob. */
static uint32_t page_crc(const uint8_t seq_len[8], const uint8_t *blob, size_t len)
{
    return ~crc_update(crc_update(0xFFFFFFFFu, seq_len, 8u), blob, len);
}

/* Whether page p holds a valid copy; its sequence and length if so. */
static int valid(const flash_dev_t *dev, unsigned p, uint32_t *seq, uint32_t *len)
{
    const uint8_t *pg = dev->page(dev->ctx, p);
    if (get32(pg) != MAGIC) {
        return 0;
    }
    const uint32_t n = get32(pg + 8);
    if (n > (dev->page_size - FLASH_STORE_HEADER)) {
        return 0;
    }
    if (page_crc(pg + 4, pg + FLASH_STORE_HEADER, n) != get32(pg + 12)) {
        return 0;
    }
    *seq = get32(pg + 4);
    *len = n;
    return 1;
}

/* The page with the newest valid copy, or -1. Sequence numbers compare as serial numbers
 * (the difference as signed), so wrapping after 2^32 saves changes nothing. */
static int newest(const flash_dev_t *dev, uint32_t *seq, uint32_t *len)
{
    uint32_t s[2] = {0u, 0u}, n[2] = {0u, 0u};
    const int v0 = valid(dev, 0u, &s[0], &n[0]);
    const int v1 = valid(dev, 1u, &s[1], &n[1]);
    int p = -1;
    if (v0 && v1) {
        p = ((int32_t)(s[1] - s[0]) > 0) ? 1 : 0;
    } else if (v0) {
        p = 0;
    } else if (v1) {
        p = 1;
    }
    if (p >= 0) {
        *seq = s[p];
        *len = n[p];
    }
    return p;
}

long flash_store_load(const flash_dev_t *dev, uint8_t *buf, size_t cap)
{
    uint32_t seq = 0u, len = 0u;
    const int p = newest(dev, &seq, &len);
    if (p < 0) {
        return 0;
    }
    if (len > cap) {
        return -1;
    }
    memcpy(buf, dev->page(dev->ctx, (unsigned)p) + FLASH_STORE_HEADER, len);
    return (long)len;
}

int flash_store_save(const flash_dev_t *dev, const uint8_t *blob, size_t len)
{
    if (len > (dev->page_size - FLASH_STORE_HEADER)) {
        return -1;
    }
    uint32_t seq = 0u, old_len = 0u;
    const int cur = newest(dev, &seq, &old_len);
    const unsigned target = (cur == 0) ? 1u : 0u;
    const uint32_t next = (cur < 0) ? 1u : (seq + 1u);
    uint8_t hdr[FLASH_STORE_HEADER];
    put32(hdr, MAGIC);
    put32(hdr + 4, next);
    put32(hdr + 8, (uint32_t)len);
    put32(hdr + 12, page_crc(hdr + 4, blob, len));
    /* Blob, then the header's sequence, length and CRC, then the magic: a copy becomes
     * visible only with its last word. */
    if ((dev->erase(dev->ctx, target) != 0) ||
        ((len > 0u) && (dev->program(dev->ctx, target, FLASH_STORE_HEADER, blob, len) != 0)) ||
        (dev->program(dev->ctx, target, 4u, hdr + 4, FLASH_STORE_HEADER - 4u) != 0) ||
        (dev->program(dev->ctx, target, 0u, hdr, 4u) != 0)) {
        return -1;
    }
    uint32_t s = 0u, n = 0u;
    const uint8_t *pg = dev->page(dev->ctx, target);
    if (!valid(dev, target, &s, &n) || (s != next) || (n != len) ||
        (memcmp(pg + FLASH_STORE_HEADER, blob, len) != 0)) {
        return -1;
    }
    return 0;
}
