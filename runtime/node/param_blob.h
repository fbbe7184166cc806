/*
 * The parameter store's content: the parameters set over CAN, as one self-checking blob
 * that a port keeps (node_port.h store_load/store_save) without looking inside.
 *
 *   offset  size  what
 *   0       4     magic "LDPS"
 *   4       2     format version (PARAM_BLOB_VERSION), little-endian
 *   6       2     count N of entries, little-endian
 *   8       20*N  entries: the name (16 bytes, NUL-padded, MAVLink's param_id length) and
 *                 the value (IEEE-754 single, little-endian bits)
 *   8+20N   4     CRC-32 (IEEE 802.3) of every byte before it, little-endian
 *
 * Names, not indices: a store written by a build whose spec ordered its parameters
 * differently still applies to the right ones, and a name this build does not know makes
 * the whole blob refused (a store is written by this node, so an unknown name means
 * another spec) rather than half-applied. Values are float bits, exactly what was set: no
 * text, no double arithmetic, the same on a Cortex-M4 as on Linux.
 */
#ifndef LANDD_PARAM_BLOB_H
#define LANDD_PARAM_BLOB_H

#include <stddef.h>
#include <stdint.h>

#include "landd.h"
#include "landd_gen.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PARAM_BLOB_VERSION 1u
#define PARAM_BLOB_NAME_LEN 16u
#define PARAM_BLOB_ENTRY_LEN (PARAM_BLOB_NAME_LEN + 4u)
#define PARAM_BLOB_HEADER_LEN 8u
#define PARAM_BLOB_CRC_LEN 4u
/* The largest blob: every parameter of this build. */
#define PARAM_BLOB_MAX (PARAM_BLOB_HEADER_LEN + ((unsigned)LANDD_N_PARAMS * PARAM_BLOB_ENTRY_LEN) + PARAM_BLOB_CRC_LEN)

typedef enum {
    PARAM_BLOB_OK = 0,
    PARAM_BLOB_TRUNCATED, /* shorter than its header says, or than any blob */
    PARAM_BLOB_MAGIC,     /* not a landd store */
    PARAM_BLOB_VERSION_UNKNOWN,
    PARAM_BLOB_CRC,       /* damaged */
    PARAM_BLOB_NAME,      /* a name this build does not know, or one given twice */
    PARAM_BLOB_REFUSED,   /* a value the detector refuses (range, integer, a rule) */
    PARAM_BLOB_TOO_SMALL  /* encode: buffer too small */
} param_blob_status_t;

/* CRC-32 (IEEE 802.3) of data[0, len). _add continues one: the CRC of a then b is
 * param_blob_crc32_add(param_blob_crc32(a), b), and the CRC of nothing is 0. */
uint32_t param_blob_crc32(const uint8_t *data, size_t len);
uint32_t param_blob_crc32_add(uint32_t crc32, const uint8_t *data, size_t len);

/* Encodes the parameters in mask (bit i: parameter i) with d's values into buf[0, cap).
 * Returns the length, or 0 when cap is too small. */
size_t param_blob_encode(const landd_t *d, uint32_t mask, uint8_t *buf, size_t cap);

/* The same with parameter id taken as value (a set being stored before it is applied), so
 * that the store is written without a trial copy of the detector. */
size_t param_blob_encode_set(const landd_t *d, uint32_t mask, unsigned id, float value, uint8_t *buf, size_t cap);

/* Applies blob[0, len) to d as one set (landd_set_params: every value in, then every rule
 * checked on the whole set, as a rule may hold only once a later value is in). On success d
 * holds the blob's values and *mask the parameters the blob set; on any failure d and *mask
 * are unchanged. */
param_blob_status_t param_blob_apply(const uint8_t *blob, size_t len, landd_t *d, uint32_t *mask);

/* A short reason for logs ("CRC mismatch: damaged", ...). */
const char *param_blob_status_name(param_blob_status_t st);

#ifdef __cplusplus
}
#endif

#endif /* LANDD_PARAM_BLOB_H */
