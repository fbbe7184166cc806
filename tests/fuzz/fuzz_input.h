/*
 * A cursor over a fuzzer's input: each take_* consumes bytes and returns 0 once the
 * input is used up, so every byte string is a valid (possibly short) script.
 * Shared by the libFuzzer targets of tests/fuzz/ (one job: turn bytes into values).
 */
#ifndef FUZZ_INPUT_H
#define FUZZ_INPUT_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

typedef struct {
    const uint8_t *p;
    size_t left;
} fuzz_in_t;

static inline int fuzz_more(const fuzz_in_t *in) { return in->left > 0u; }

static inline uint8_t take_u8(fuzz_in_t *in)
{
    if (in->left == 0u) {
        return 0u;
    }
    in->left--;
    return *in->p++;
}

static inline uint16_t take_u16(fuzz_in_t *in)
{
    const uint16_t lo = take_u8(in);
    return (uint16_t)(lo | ((uint16_t)take_u8(in) << 8));
}

static inline void take_bytes(fuzz_in_t *in, uint8_t *out, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        out[i] = take_u8(in);
    }
}

/* A float that is often one of the values that break code (NaN, infinities, limits,
 * signed zero) and otherwise any bit pattern: one selector byte, then 4 raw bytes. */
static inline float take_float(fuzz_in_t *in, float lo, float hi)
{
    const uint8_t sel = take_u8(in);
    switch (sel & 0x0fu) {
    case 0: return NAN;
    case 1: return INFINITY;
    case 2: return -INFINITY;
    case 3: return lo;
    case 4: return hi;
    case 5: return -0.0f;
    case 6: return 0.0f;
    case 7: return 1.0f;
    case 8: /* somewhere inside [lo, hi]: where the detector's conditions change */
        return lo + ((hi - lo) * ((float)take_u8(in) / 255.0f));
    default: {
        uint8_t b[4];
        take_bytes(in, b, sizeof(b));
        float f;
        memcpy(&f, b, sizeof(f));
        return f;
    }
    }
}

#endif /* FUZZ_INPUT_H */
