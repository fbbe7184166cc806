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
 *
 * Node-level settings sit in the same blob as more named entries, beside the detector's
 * parameters but never in landd_t (which stays within its size, issue 14): today one,
 * CANNODE_NODE_ID, the node's DroneCAN node ID (PX4's cannode firmware names it so;
 * docs/dronecan.md "The node ID"). A blob without it (written before it existed, or never
 * set) loads with the platform's default; one whose value is outside 0..127, not whole or
 * not finite is refused whole (PARAM_BLOB_NODE_SETTING), as a refused detector value is.
 * The layout is unchanged, so the version stays 1: a build that predates the setting
 * refuses a blob holding it as a name it does not know, whole, never half-applied.
 */
#ifndef LANDD_PARAM_BLOB_H
#define LANDD_PARAM_BLOB_H

#include <stdbool.h>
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
/* The node-level settings (see above): their count, and CANNODE_NODE_ID's name, range and
 * its index in the parameter protocols, right after the detector's parameters. */
#define PARAM_BLOB_N_NODE 1u
#define PARAM_BLOB_NODE_ID_NAME "CANNODE_NODE_ID"
#define PARAM_BLOB_NODE_ID_MIN 0u   /* 0: DroneCAN off, the classic node */
#define PARAM_BLOB_NODE_ID_MAX 127u /* UAVCAN v0's highest node ID */
#define PARAM_BLOB_NODE_ID_INDEX ((unsigned)LANDD_N_PARAMS)
/* The largest blob: every parameter of this build and every node setting. */
#define PARAM_BLOB_MAX                                                                                       \
    (PARAM_BLOB_HEADER_LEN + (((unsigned)LANDD_N_PARAMS + PARAM_BLOB_N_NODE) * PARAM_BLOB_ENTRY_LEN) +     \
     PARAM_BLOB_CRC_LEN)

/* The node-level settings a store holds: has_node_id false means the blob has no
 * CANNODE_NODE_ID entry (the platform's default is in effect). */
typedef struct {
    bool has_node_id;
    uint8_t node_id;
} param_blob_node_t;

typedef enum {
    PARAM_BLOB_OK = 0,
    PARAM_BLOB_TRUNCATED, /* shorter than its header says, or than any blob */
    PARAM_BLOB_MAGIC,     /* not a landd store */
    PARAM_BLOB_VERSION_UNKNOWN,
    PARAM_BLOB_CRC,       /* damaged */
    PARAM_BLOB_NAME,      /* a name this build does not know, or one given twice */
    PARAM_BLOB_REFUSED,   /* a value the detector refuses (range, integer, a rule) */
    PARAM_BLOB_TOO_SMALL, /* encode: buffer too small */
    PARAM_BLOB_NODE_SETTING /* a node setting's value out of its range (CANNODE_NODE_ID 0..127, whole) */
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

/* The one range check of CANNODE_NODE_ID, for the store, the CAN parameter protocol and
 * DroneCAN's GetSet alike: LANDD_OK for a whole number 0..127, else LANDD_ERR_NOT_FINITE,
 * LANDD_ERR_RANGE or LANDD_ERR_NOT_INTEGER (the core's codes for a detector parameter). */
landd_status_t param_blob_check_node_id(float v);

/* param_blob_encode_set with the node-level settings: node's (NULL: none) are written
 * beside the masked parameters. */
size_t param_blob_encode_node(const landd_t *d, uint32_t mask, const param_blob_node_t *node, unsigned id,
                              float value, uint8_t *buf, size_t cap);

/* param_blob_apply that also returns the node-level settings in *node (NULL: checked, not
 * returned). On any failure d, *mask and *node are unchanged. */
param_blob_status_t param_blob_apply_node(const uint8_t *blob, size_t len, landd_t *d, uint32_t *mask,
                                          param_blob_node_t *node);

/* A short reason for logs ("CRC mismatch: damaged", ...). */
const char *param_blob_status_name(param_blob_status_t st);

#ifdef __cplusplus
}
#endif

#endif /* LANDD_PARAM_BLOB_H */
