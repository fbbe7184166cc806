/*
 * landd codec: the bit-level half of the CAN frame codecs, portable C11.
 *
 * Design notes
 * ------------
 * - gen/landd_frames.c only says where each signal sits (tables generated from
 *   spec/frames.yaml) and adds thin wrappers; every operation on bits lives here, once,
 *   so that it can be unit-tested without the spec.
 * - Bit numbering is DBC's: payload bit i is bit (i % 8) of byte (i / 8).
 *     little endian (Intel, DBC "@1"): `start` is the least significant bit; the signal
 *       runs upward, on into bit 0 of the next byte;
 *     big endian (Motorola, DBC "@0"): `start` is the most significant bit; the signal
 *       runs downward within its byte, on into bit 7 of the next byte (DBC's sawtooth).
 * - physical = raw * scale + offset, raw sign-extended (two's complement) when signed.
 * - Range checks happen on raw integers (raw_min..raw_max, computed exactly by the
 *   generator from spec/inputs.yaml [min, max]), so float rounding of scale can neither
 *   reject a legal extreme nor let an illegal raw value through.
 * - No malloc, no OS calls, no global state; every pointer, length and field is checked.
 */
#ifndef LANDD_CODEC_H
#define LANDD_CODEC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "landd_e2e.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Interface version between gen/landd_frames.c and this file; gen/landd_frames.h checks it. */
#define LANDD_CODEC_ABI 3

#define LANDD_CODEC_MAX_BITS 64u       /* widest raw field: one uint64_t */
#define LANDD_CODEC_MAX_VALUE_BITS 32u /* widest field decoded to a float (and kept exact in int64_t) */
#define LANDD_CODEC_CLASSIC_LEN 8u     /* classic CAN payload bytes */
#define LANDD_CODEC_MAX_LEN 64u        /* CAN FD payload bytes */
#define LANDD_CODEC_MAX_FIELDS 64u     /* fields per frame: one bit each in a uint64_t mask */

typedef enum {
    LANDD_CODEC_OK = 0,
    LANDD_CODEC_ERR_ARG,        /* null pointer, unknown frame, a field outside the payload */
    LANDD_CODEC_ERR_DLC,        /* payload length differs from the frame's DLC: frame rejected */
    LANDD_CODEC_ERR_DIRECTION,  /* unpack/pack_input of an output frame, pack of an input frame */
    LANDD_CODEC_SOME_BAD,       /* decode: some values out of range or invalid_raw; they are NAN
                                   and flagged in the faults, the others are good */
    LANDD_CODEC_ERR_NOT_FINITE, /* encode: infinity, or NaN for a field without invalid_raw */
    LANDD_CODEC_ERR_RANGE,      /* encode: outside [min, max], or a fraction for a bool/enum */
    LANDD_CODEC_NOT_AVAILABLE,  /* decode of one field: its invalid_raw ("not available"), NAN */
    LANDD_CODEC_OUT_OF_RANGE    /* decode of one field: a raw value outside raw_min..raw_max, NAN */
} landd_codec_status_t;

/* Why the fields of a decoded frame are unusable, one bit per field (bit k: fields[k]); the
 * two masks are disjoint. Decoding says why once, so no caller reads the raw bits again. */
typedef struct {
    uint64_t not_available; /* the raw value is the field's invalid_raw */
    uint64_t out_of_range;  /* the raw value is outside raw_min..raw_max */
} landd_field_faults_t;

typedef enum { LANDD_LITTLE_ENDIAN = 0, LANDD_BIG_ENDIAN = 1 } landd_byte_order_t;

/* Where a field sits in a payload. */
typedef struct {
    uint16_t start; /* DBC start bit: LSB (little endian) or MSB (big endian) */
    uint8_t length; /* 1..LANDD_CODEC_MAX_BITS */
    uint8_t order;  /* landd_byte_order_t */
} landd_bits_t;

/* A field carrying one input signal (physical value). */
typedef struct {
    const char *name;
    landd_bits_t bits;
    bool is_signed;
    bool integral;    /* bool and enum signals: only whole values are encodable */
    bool has_invalid; /* invalid_raw means "not available" */
    int64_t invalid_raw;
    int64_t raw_min; /* the raw values that decode inside [min, max] */
    int64_t raw_max;
    float scale;
    float offset;
    float min; /* spec/inputs.yaml range */
    float max;
} landd_field_t;

/* Where an output field's value comes from (spec/frames.yaml `source`). */
typedef enum {
    LANDD_SRC_STATE = 0,  /* arg: bit of landd_output_t.states, as 0 or 1 */
    LANDD_SRC_CONDITIONS, /* landd_output_t.conditions */
    LANDD_SRC_COUNTER,    /* the rolling counter given to the pack function */
    LANDD_SRC_NODE,       /* arg: index of a landd_node_counters_t field */
    LANDD_SRC_CONST       /* value */
} landd_source_t;

/* A field of an output frame: an unsigned integer. Counters (LANDD_SRC_COUNTER and
 * LANDD_SRC_NODE) wrap modulo 2^length, as a reader taking differences expects; every
 * other source saturates at the field's largest raw value. */
typedef struct {
    const char *name;
    landd_bits_t bits;
    uint8_t source; /* landd_source_t */
    uint8_t arg;
    uint32_t value;
} landd_out_field_t;

typedef enum { LANDD_DIR_IN = 0, LANDD_DIR_OUT = 1 } landd_direction_t;

typedef enum {
    LANDD_SEND_RECEIVED = 0, /* an input frame: the node does not send it */
    LANDD_SEND_PERIODIC,     /* every period */
    LANDD_SEND_ON_CHANGE,    /* on every change of landd_output_t.states, and every period otherwise */
    LANDD_SEND_ON_RISING     /* once each time a bit of trigger_mask in landd_output_t.states rises */
} landd_send_t;

/* One frame of gen/landd_frames.c. */
typedef struct {
    const char *name;
    uint32_t id;
    bool extended; /* 29-bit identifier */
    bool fd;       /* CAN FD frame */
    uint8_t direction; /* landd_direction_t */
    uint8_t send;      /* landd_send_t */
    uint8_t dlc;       /* payload bytes */
    int8_t group;      /* input: landd group index; output: -1 */
    uint32_t period_us;    /* 0 when the frame has no period */
    uint32_t trigger_mask; /* LANDD_SEND_ON_RISING: state bits; else 0 */
    const landd_field_t *fields; /* input: one per group signal, in group order */
    const landd_out_field_t *out_fields; /* output */
    uint8_t n_fields;
    const landd_e2e_config_t *e2e; /* end-to-end protection (landd_e2e.h), or NULL */
} landd_frame_info_t;

/* Raw bits. */
uint64_t landd_raw_mask(unsigned length);                     /* the low `length` bits set */
int64_t landd_sign_extend(uint64_t raw, unsigned length);     /* two's complement of `length` bits */
uint64_t landd_saturate(uint64_t value, unsigned length);     /* min(value, largest raw) */
bool landd_bits_fit(const landd_bits_t *b, size_t len);       /* inside a payload of len bytes */
bool landd_bits_get(const uint8_t *data, size_t len, const landd_bits_t *b, uint64_t *raw);
/* Writes the low `length` bits of raw (so a wider value wraps) and leaves the rest of data. */
bool landd_bits_put(uint8_t *data, size_t len, const landd_bits_t *b, uint64_t raw);
bool landd_put_saturated(uint8_t *data, size_t len, const landd_bits_t *b, uint64_t value);

/* Physical values. Decode: *value = NAN and LANDD_CODEC_NOT_AVAILABLE for invalid_raw,
 * LANDD_CODEC_OUT_OF_RANGE for a raw value outside raw_min..raw_max. Encode: rounds to the
 * nearest raw value, NaN as invalid_raw. */
landd_codec_status_t landd_field_decode(const landd_field_t *f, const uint8_t *data, size_t len, float *value);
landd_codec_status_t landd_field_encode(const landd_field_t *f, float value, uint8_t *data, size_t len);

/* Whole frames: values[k] belongs to fields[k]. Decode sets *faults (if non-NULL) to the
 * fields that came out NAN and why; on LANDD_CODEC_ERR_ARG no value is written. Encode starts
 * from an all-zero payload and writes data only if every value is encodable. */
landd_codec_status_t landd_fields_decode(const landd_field_t *fields, unsigned n, const uint8_t *data, size_t len,
                                         float *values, landd_field_faults_t *faults);
landd_codec_status_t landd_fields_encode(const landd_field_t *fields, unsigned n, const float *values, uint8_t *data,
                                         size_t len);

#ifdef __cplusplus
}
#endif
#endif /* LANDD_CODEC_H */
