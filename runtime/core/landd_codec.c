/* landd codec: see the design notes in landd_codec.h. */
#include "landd_codec.h"

#include <math.h>
#include <string.h>

#define BITS_PER_BYTE 8u

static bool is_nan(float x) { return x != x; }
static bool codec_is_finite(float x) { return (x == x) && ((x - x) == 0.0f); }

uint64_t landd_raw_mask(unsigned length)
{
    if (length == 0u) {
        return 0u;
    }
    return (length >= LANDD_CODEC_MAX_BITS) ? UINT64_MAX : ((1ULL << length) - 1u);
}

int64_t landd_sign_extend(uint64_t raw, unsigned length)
{
    if ((length == 0u) || (length > LANDD_CODEC_MAX_BITS)) {
        return 0;
    }
    const uint64_t mask = landd_raw_mask(length);
    const uint64_t bits = raw & mask;
    const unsigned top = length - 1u;
    const uint64_t sign = 1ULL << top;
    if ((bits & sign) == 0u) {
        return (int64_t)bits;
    }
    /* Negative: -(complement + 1), computed without converting an out-of-range unsigned
     * value to int64_t (which C leaves implementation-defined). */
    const uint64_t complement = ~bits & mask;
    return -(int64_t)complement - 1;
}

uint64_t landd_saturate(uint64_t value, unsigned length)
{
    const uint64_t largest = landd_raw_mask(length);
    return (value > largest) ? largest : value;
}

/* Finds the field's least significant bit and the direction of the next byte: the more
 * significant bits of a little-endian field are in later bytes, of a big-endian one in
 * earlier bytes. False when the field is malformed or leaves the payload. */
static bool locate_lsb(const landd_bits_t *b, size_t len, unsigned *byte, unsigned *bit, bool *upward)
{
    if ((b == NULL) || (b->length == 0u) || (b->length > LANDD_CODEC_MAX_BITS) || (len > LANDD_CODEC_MAX_LEN)) {
        return false;
    }
    const unsigned total = (unsigned)len * BITS_PER_BYTE;
    const unsigned start = b->start;
    if (start >= total) {
        return false;
    }
    if (b->order == (uint8_t)LANDD_LITTLE_ENDIAN) {
        if ((start + b->length) > total) {
            return false;
        }
        *byte = start / BITS_PER_BYTE;
        *bit = start % BITS_PER_BYTE;
        *upward = true;
        return true;
    }
    if (b->order != (uint8_t)LANDD_BIG_ENDIAN) {
        return false;
    }
    const unsigned msb_byte = start / BITS_PER_BYTE;
    const unsigned in_first = (start % BITS_PER_BYTE) + 1u; /* bits from the MSB down to bit 0 */
    if (b->length <= in_first) {
        *byte = msb_byte;
        *bit = in_first - b->length;
    } else {
        const unsigned rest = b->length - in_first; /* in the following bytes, from bit 7 down */
        *byte = msb_byte + ((rest + BITS_PER_BYTE - 1u) / BITS_PER_BYTE);
        *bit = (BITS_PER_BYTE - (rest % BITS_PER_BYTE)) % BITS_PER_BYTE;
    }
    *upward = false;
    return *byte < len;
}

bool landd_bits_fit(const landd_bits_t *b, size_t len)
{
    unsigned byte = 0u;
    unsigned bit = 0u;
    bool upward = true;
    return locate_lsb(b, len, &byte, &bit, &upward);
}

/* Both byte orders walk from the LSB: a chunk per byte, from `bit` up to bit 7 at most. */
bool landd_bits_get(const uint8_t *data, size_t len, const landd_bits_t *b, uint64_t *raw)
{
    unsigned byte = 0u;
    unsigned bit = 0u;
    bool upward = true;
    if ((data == NULL) || (raw == NULL) || !locate_lsb(b, len, &byte, &bit, &upward)) {
        return false;
    }
    uint64_t value = 0u;
    unsigned done = 0u;
    while (done < b->length) {
        const unsigned room = BITS_PER_BYTE - bit;
        const unsigned take = ((b->length - done) < room) ? (b->length - done) : room;
        const uint64_t chunk = ((uint64_t)data[byte] >> bit) & landd_raw_mask(take);
        value |= chunk << done;
        done += take;
        bit = 0u;
        if (upward) { /* the next byte is unused after the last chunk (and may wrap) */
            byte++;
        } else {
            byte--;
        }
    }
    *raw = value;
    return true;
}

bool landd_bits_put(uint8_t *data, size_t len, const landd_bits_t *b, uint64_t raw)
{
    unsigned byte = 0u;
    unsigned bit = 0u;
    bool upward = true;
    if ((data == NULL) || !locate_lsb(b, len, &byte, &bit, &upward)) {
        return false;
    }
    const uint64_t value = raw & landd_raw_mask(b->length);
    unsigned done = 0u;
    while (done < b->length) {
        const unsigned room = BITS_PER_BYTE - bit;
        const unsigned take = ((b->length - done) < room) ? (b->length - done) : room;
        const unsigned mask = (unsigned)landd_raw_mask(take) << bit;
        const unsigned chunk = (unsigned)((value >> done) & landd_raw_mask(take)) << bit;
        data[byte] = (uint8_t)((data[byte] & ~mask) | chunk);
        done += take;
        bit = 0u;
        if (upward) {
            byte++;
        } else {
            byte--;
        }
    }
    return true;
}

bool landd_put_saturated(uint8_t *data, size_t len, const landd_bits_t *b, uint64_t value)
{
    return (b != NULL) && landd_bits_put(data, len, b, landd_saturate(value, b->length));
}

/* A physical field must fit the payload, decode to a float, and have a usable scale. */
static bool field_usable(const landd_field_t *f, size_t len)
{
    if ((f == NULL) || (f->bits.length > LANDD_CODEC_MAX_VALUE_BITS)) {
        return false;
    }
    /* landd_bits_fit's test, written out for a little-endian field (every frame of the
     * shipped spec): it runs for every field of every frame received. */
    const bool fits = (f->bits.order == (uint8_t)LANDD_LITTLE_ENDIAN)
                          ? ((f->bits.length != 0u) && (len <= LANDD_CODEC_MAX_LEN) &&
                             (((unsigned)f->bits.start + f->bits.length) <= ((unsigned)len * BITS_PER_BYTE)))
                          : landd_bits_fit(&f->bits, len);
    return fits && codec_is_finite(f->scale) && (f->scale != 0.0f) && codec_is_finite(f->offset) &&
           (f->raw_min <= f->raw_max);
}

/* The raw bits of a field that field_usable accepted (at most LANDD_CODEC_MAX_VALUE_BITS,
 * inside the payload), in 32-bit arithmetic: the per-frame decode's hot path, where the
 * 64-bit walk of landd_bits_get costs several instructions per shift on a 32-bit MCU. */
static uint32_t value_bits(const uint8_t *data, size_t len, const landd_bits_t *b)
{
    unsigned byte = (unsigned)b->start / BITS_PER_BYTE; /* little endian: start is the LSB */
    unsigned bit = (unsigned)b->start % BITS_PER_BYTE;
    bool upward = true;
    if (b->order != (uint8_t)LANDD_LITTLE_ENDIAN) {
        (void)locate_lsb(b, len, &byte, &bit, &upward); /* cannot fail: field_usable checked it */
    }
    uint32_t value = 0u;
    unsigned done = 0u;
    while (done < b->length) {
        const unsigned room = BITS_PER_BYTE - bit;
        const unsigned take = ((b->length - done) < room) ? (b->length - done) : room;
        const uint32_t chunk = ((uint32_t)data[byte] >> bit) & ((1u << take) - 1u);
        value |= chunk << done;
        done += take;
        bit = 0u;
        if (upward) {
            byte++;
        } else {
            byte--;
        }
    }
    return value;
}

/* The field's raw integer: two's complement of its length when signed. Exact in int64_t. */
static int64_t raw_value(const landd_field_t *f, uint32_t bits)
{
    if (!f->is_signed || (f->bits.length == 0u)) { /* field_usable refuses length 0 */
        return (int64_t)bits;
    }
    const uint32_t sign = (uint32_t)1u << (f->bits.length - 1u);
    const uint32_t flipped = bits ^ sign; /* bits holds no bit above the sign */
    return (int64_t)flipped - (int64_t)sign;
}

/* The same conversion as (float)r, without the 64-bit integer helper: every raw value of a
 * field of at most 32 bits is an int32_t or, unsigned, a uint32_t, and each conversion
 * rounds the same integer to the same float. */
static float raw_to_float(int64_t r)
{
    return ((r >= (int64_t)INT32_MIN) && (r <= (int64_t)INT32_MAX)) ? (float)(int32_t)r : (float)(uint32_t)r;
}

/* landd_field_decode of a field that field_usable accepted. */
static landd_codec_status_t decode_usable(const landd_field_t *f, const uint8_t *data, size_t len, float *value)
{
    const int64_t r = raw_value(f, value_bits(data, len, &f->bits));
    if (f->has_invalid && (r == f->invalid_raw)) {
        *value = NAN;
        return LANDD_CODEC_NOT_AVAILABLE;
    }
    if ((r < f->raw_min) || (r > f->raw_max)) {
        *value = NAN;
        return LANDD_CODEC_OUT_OF_RANGE;
    }
    float v = (raw_to_float(r) * f->scale) + f->offset;
    /* raw_min..raw_max decode inside [min, max] exactly; float rounding must not push a
     * legal extreme out, or the core would reject it. */
    if (v < f->min) {
        v = f->min;
    }
    if (v > f->max) {
        v = f->max;
    }
    *value = v;
    return LANDD_CODEC_OK;
}

landd_codec_status_t landd_field_decode(const landd_field_t *f, const uint8_t *data, size_t len, float *value)
{
    if ((value == NULL) || (data == NULL) || !field_usable(f, len)) {
        return LANDD_CODEC_ERR_ARG;
    }
    return decode_usable(f, data, len, value);
}

/* Nearest raw value of an in-range physical value, kept within raw_min..raw_max. */
static int64_t to_raw(const landd_field_t *f, float value)
{
    float x = (value - f->offset) / f->scale;
    const float lo = (float)f->raw_min;
    const float hi = (float)f->raw_max;
    if (x < lo) {
        x = lo;
    }
    if (x > hi) {
        x = hi;
    }
    int64_t r = (int64_t)roundf(x);
    if (r < f->raw_min) {
        r = f->raw_min;
    }
    if (r > f->raw_max) {
        r = f->raw_max; /* (float)raw_max may round up past it */
    }
    return r;
}

landd_codec_status_t landd_field_encode(const landd_field_t *f, float value, uint8_t *data, size_t len)
{
    if ((data == NULL) || !field_usable(f, len)) {
        return LANDD_CODEC_ERR_ARG;
    }
    int64_t raw = 0;
    if (is_nan(value)) {
        if (!f->has_invalid) {
            return LANDD_CODEC_ERR_NOT_FINITE;
        }
        raw = f->invalid_raw;
    } else if (!codec_is_finite(value)) {
        return LANDD_CODEC_ERR_NOT_FINITE;
    } else if ((value < f->min) || (value > f->max) || (f->integral && (floorf(value) != value))) {
        return LANDD_CODEC_ERR_RANGE;
    } else {
        raw = to_raw(f, value);
    }
    /* Two's complement for negative raws: the conversion to uint64_t is modulo 2^64. */
    return landd_bits_put(data, len, &f->bits, (uint64_t)raw) ? LANDD_CODEC_OK : LANDD_CODEC_ERR_ARG;
}

static bool fields_usable(const landd_field_t *fields, unsigned n, size_t len)
{
    if ((fields == NULL) || (n > LANDD_CODEC_MAX_FIELDS) || (len > LANDD_CODEC_MAX_LEN)) {
        return false;
    }
    for (unsigned k = 0; k < n; k++) {
        if (!field_usable(&fields[k], len)) {
            return false;
        }
    }
    return true;
}

landd_codec_status_t landd_fields_decode(const landd_field_t *fields, unsigned n, const uint8_t *data, size_t len,
                                         float *values, landd_field_faults_t *faults)
{
    landd_field_faults_t why = {0u, 0u};
    if (faults != NULL) {
        *faults = why;
    }
    if ((data == NULL) || (values == NULL) || !fields_usable(fields, n, len)) {
        return LANDD_CODEC_ERR_ARG;
    }
    uint64_t bit = 1u; /* fields[k]'s, shifted along: no 64-bit shift by k per field */
    for (unsigned k = 0; k < n; k++) {
        const landd_codec_status_t st = decode_usable(&fields[k], data, len, &values[k]); /* checked above */
        if (st == LANDD_CODEC_NOT_AVAILABLE) {
            why.not_available |= bit;
        } else if (st != LANDD_CODEC_OK) {
            why.out_of_range |= bit; /* fields_usable made ERR_ARG impossible */
        } else {
            /* a good value */
        }
        bit <<= 1u;
    }
    if (faults != NULL) {
        *faults = why;
    }
    return ((why.not_available | why.out_of_range) != 0u) ? LANDD_CODEC_SOME_BAD : LANDD_CODEC_OK;
}

landd_codec_status_t landd_fields_encode(const landd_field_t *fields, unsigned n, const float *values, uint8_t *data,
                                         size_t len)
{
    if ((data == NULL) || (values == NULL) || !fields_usable(fields, n, len)) {
        return LANDD_CODEC_ERR_ARG;
    }
    uint8_t payload[LANDD_CODEC_MAX_LEN];
    (void)memset(payload, 0, sizeof(payload));
    for (unsigned k = 0; k < n; k++) {
        const landd_codec_status_t st = landd_field_encode(&fields[k], values[k], payload, len);
        if (st != LANDD_CODEC_OK) {
            return st;
        }
    }
    (void)memcpy(data, payload, len);
    return LANDD_CODEC_OK;
}
