/* A replay's SLCAN stream in PSRAM: see replay_source.h. */
#include "replay_source.h"

#include <stddef.h>

extern const uint8_t __replay_start[], __replay_size[];

#define MAGIC 0x5052444Cu /* "LDRP" as little-endian bytes */
#define HEADER 8u

static const uint8_t *pos, *end;

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

bool replay_source_init(void)
{
    pos = end = NULL;
    const uintptr_t room = (uintptr_t)__replay_size;
    if (get32(__replay_start) != MAGIC) {
        return false;
    }
    const uint32_t len = get32(__replay_start + 4);
    if (len > (room - HEADER)) {
        return false;
    }
    pos = __replay_start + HEADER;
    end = pos + len;
    return true;
}

bool replay_source_getc(uint8_t *b)
{
    if (pos == end) {
        return false;
    }
    *b = *pos++;
    return true;
}
