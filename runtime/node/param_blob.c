/* The parameter store's blob: see param_blob.h. */
#include "param_blob.h"

#include <stdbool.h>
#include <string.h>

static const uint8_t MAGIC[4] = {(uint8_t)'L', (uint8_t)'D', (uint8_t)'P', (uint8_t)'S'};

static void blob_put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

static void blob_put_u32(uint8_t *p, uint32_t v)
{
    for (unsigned i = 0; i < 4u; i++) {
        p[i] = (uint8_t)(v >> (8u * i));
    }
}

static uint16_t blob_get_u16(const uint8_t *p)
{
    return (uint16_t)((uint16_t)p[0] | (uint16_t)((uint16_t)p[1] << 8));
}

static uint32_t blob_get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* MISRA 8.7: the CRC's API for runtime/linux/params_file.c (a saved file's landd-crc32
 * line), outside the gated set. */
/* cppcheck-suppress misra-c2012-8.7 */
uint32_t param_blob_crc32_add(uint32_t crc32, const uint8_t *data, size_t len)
{
    uint32_t crc = ~crc32;
    for (size_t i = 0; i < len; i++) {
        crc ^= data[i];
        for (unsigned k = 0; k < 8u; k++) {
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
        }
    }
    return ~crc;
}

uint32_t param_blob_crc32(const uint8_t *data, size_t len) { return param_blob_crc32_add(0u, data, len); }

#define F32_EXP_MASK 0x7F800000u /* all ones: infinity or NaN */

landd_status_t param_blob_check_node_id(float v)
{
    if ((landd_f32_bits(v) & F32_EXP_MASK) == F32_EXP_MASK) {
        return LANDD_ERR_NOT_FINITE;
    }
    if ((v < (float)PARAM_BLOB_NODE_ID_MIN) || (v > (float)PARAM_BLOB_NODE_ID_MAX)) {
        return LANDD_ERR_RANGE;
    }
    /* within 0..127: the conversion is exact, and a fraction does not survive it */
    const uint8_t whole = (uint8_t)v;
    return ((float)whole == v) ? LANDD_OK : LANDD_ERR_NOT_INTEGER;
}

size_t param_blob_encode(const landd_t *d, uint32_t mask, uint8_t *buf, size_t cap)
{
    return param_blob_encode_node(d, mask, NULL, LANDD_MAX_PARAMS, 0.0f, buf, cap);
}

size_t param_blob_encode_set(const landd_t *d, uint32_t mask, unsigned id, float value, uint8_t *buf, size_t cap)
{
    return param_blob_encode_node(d, mask, NULL, id, value, buf, cap);
}

/* One entry at buf[at]: the name NUL-padded (buf zeroed by the caller), the value's bits. */
static void put_entry(uint8_t *buf, size_t at, const char *name, size_t n, float v)
{
    for (size_t c = 0u; c < n; c++) {
        buf[at + c] = (uint8_t)name[c]; /* NUL-padded by the caller's memset, not terminated */
    }
    blob_put_u32(&buf[at + PARAM_BLOB_NAME_LEN], landd_f32_bits(v));
}

size_t param_blob_encode_node(const landd_t *d, uint32_t mask, const param_blob_node_t *node, unsigned id,
                              float value, uint8_t *buf, size_t cap)
{
    const landd_spec_t *spec = d->spec;
    const bool node_id = (node != NULL) && node->has_node_id;
    unsigned count = 0u;
    if (node_id) {
        count = 1u;
    }
    for (unsigned i = 0; i < spec->n_params; i++) {
        if ((mask & (1u << i)) != 0u) {
            count++;
        }
    }
    const size_t len = PARAM_BLOB_HEADER_LEN + ((size_t)count * PARAM_BLOB_ENTRY_LEN) + PARAM_BLOB_CRC_LEN;
    if (len > cap) {
        return 0;
    }
    (void)memset(buf, 0, len);
    (void)memcpy(buf, MAGIC, sizeof(MAGIC));
    blob_put_u16(&buf[4], (uint16_t)PARAM_BLOB_VERSION);
    blob_put_u16(&buf[6], (uint16_t)count);
    size_t at = PARAM_BLOB_HEADER_LEN; /* the next entry */
    for (unsigned i = 0; i < spec->n_params; i++) {
        if ((mask & (1u << i)) == 0u) {
            continue;
        }
        const char *name = spec->params[i].name;
        /* The blob is keyed by name: a build without names (-DLANDD_NO_NAMES) has none to
         * store, so it writes no blob, and the node refuses the set (store failed). */
        if (name == NULL) {
            return 0;
        }
        const size_t n = strlen(name);
        /* The generator keeps names within MAVLink's 16 characters; a longer one would not
         * round-trip, so the blob is not written at all. */
        if (n > PARAM_BLOB_NAME_LEN) {
            return 0;
        }
        put_entry(buf, at, name, n, (i == id) ? value : landd_get_param(d, i));
        at += PARAM_BLOB_ENTRY_LEN;
    }
    if (node_id) {
        put_entry(buf, at, PARAM_BLOB_NODE_ID_NAME, sizeof(PARAM_BLOB_NODE_ID_NAME) - 1u, (float)node->node_id);
        at += PARAM_BLOB_ENTRY_LEN;
    }
    blob_put_u32(&buf[at], param_blob_crc32(buf, len - PARAM_BLOB_CRC_LEN));
    return len;
}

static int find_name(const landd_spec_t *spec, const uint8_t *field)
{
    char name[PARAM_BLOB_NAME_LEN + 1u];
    (void)memcpy(name, field, PARAM_BLOB_NAME_LEN);
    name[PARAM_BLOB_NAME_LEN] = '\0';
    /* NUL-padded: nothing but NULs may follow the name. */
    const size_t n = strlen(name);
    for (size_t i = n; i < PARAM_BLOB_NAME_LEN; i++) {
        if (field[i] != 0u) {
            return -1;
        }
    }
    if (strcmp(name, PARAM_BLOB_NODE_ID_NAME) == 0) {
        return (int)PARAM_BLOB_NODE_ID_INDEX; /* the node setting's index, after the detector's */
    }
    return (n == 0u) ? -1 : landd_find_param(spec, name);
}

param_blob_status_t param_blob_apply(const uint8_t *blob, size_t len, landd_t *d, uint32_t *mask)
{
    return param_blob_apply_node(blob, len, d, mask, NULL);
}

param_blob_status_t param_blob_apply_node(const uint8_t *blob, size_t len, landd_t *d, uint32_t *mask,
                                          param_blob_node_t *node)
{
    if (len < (PARAM_BLOB_HEADER_LEN + PARAM_BLOB_CRC_LEN)) {
        return PARAM_BLOB_TRUNCATED;
    }
    if (memcmp(blob, MAGIC, sizeof(MAGIC)) != 0) {
        return PARAM_BLOB_MAGIC;
    }
    if (blob_get_u16(&blob[4]) != PARAM_BLOB_VERSION) {
        return PARAM_BLOB_VERSION_UNKNOWN;
    }
    const size_t count = blob_get_u16(&blob[6]);
    if (len != (PARAM_BLOB_HEADER_LEN + (count * PARAM_BLOB_ENTRY_LEN) + PARAM_BLOB_CRC_LEN)) {
        return PARAM_BLOB_TRUNCATED;
    }
    if (param_blob_crc32(blob, len - PARAM_BLOB_CRC_LEN) != blob_get_u32(&blob[len - PARAM_BLOB_CRC_LEN])) {
        return PARAM_BLOB_CRC;
    }
    const landd_spec_t *spec = d->spec;
    if (count > ((size_t)spec->n_params + PARAM_BLOB_N_NODE)) {
        return PARAM_BLOB_NAME; /* more entries than names: some name is twice or unknown */
    }
    uint32_t seen = 0;
    param_blob_node_t got = {false, 0u};
    float values[LANDD_MAX_PARAMS];
    (void)memset(values, 0, sizeof(values)); /* only the entries in seen are read */
    for (size_t k = 0; k < count; k++) {
        const size_t at = PARAM_BLOB_HEADER_LEN + (k * PARAM_BLOB_ENTRY_LEN);
        const int id = find_name(spec, &blob[at]);
        const float v = landd_f32_from_bits(blob_get_u32(&blob[at + PARAM_BLOB_NAME_LEN]));
        if (id == (int)PARAM_BLOB_NODE_ID_INDEX) {
            if (got.has_node_id) {
                return PARAM_BLOB_NAME;
            }
            /* Checked here, before anything is applied: a bad node ID refuses the whole blob. */
            if (param_blob_check_node_id(v) != LANDD_OK) {
                return PARAM_BLOB_NODE_SETTING;
            }
            got.has_node_id = true;
            got.node_id = (uint8_t)v;
            continue;
        }
        if ((id < 0) || ((seen & (1u << (unsigned)id)) != 0u)) {
            return PARAM_BLOB_NAME;
        }
        seen |= 1u << (unsigned)id;
        values[id] = v;
    }
    /* One set, checked whole by the core on the detector itself: nothing to copy or undo. */
    if (landd_set_params(d, values, seen, NULL) != LANDD_OK) {
        return PARAM_BLOB_REFUSED;
    }
    *mask = seen;
    if (node != NULL) {
        *node = got;
    }
    return PARAM_BLOB_OK;
}

const char *param_blob_status_name(param_blob_status_t st)
{
    switch (st) {
    case PARAM_BLOB_OK:
        return "ok";
    case PARAM_BLOB_TRUNCATED:
        return "truncated";
    case PARAM_BLOB_MAGIC:
        return "not a landd parameter store";
    case PARAM_BLOB_VERSION_UNKNOWN:
        return "unknown store format version";
    case PARAM_BLOB_CRC:
        return "CRC mismatch: damaged";
    case PARAM_BLOB_NAME:
        return "a parameter this build does not know, or one given twice";
    case PARAM_BLOB_REFUSED:
        return "a value this build refuses (range, whole number, or a rule)";
    case PARAM_BLOB_TOO_SMALL:
        return "buffer too small";
    case PARAM_BLOB_NODE_SETTING:
        return "CANNODE_NODE_ID out of range (a whole number 0..127)";
    default:
        return "?";
    }
}
