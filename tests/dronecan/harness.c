/*
 * The generated DroneCAN codecs and the transport over stdin/stdout, one request a line,
 * for tests/dronecan/test_codec_vs_dronecan.py (batches of thousands per process start).
 * Payloads and frames are hex ("-" for none); floats are their IEEE bits in hex.
 *
 *   harness decode       IN_INDEX HEX            -> STATUS BITS...  (the group's values)
 *   harness encode       OUTPUT V1 V2 ...        -> HEX             (fields in DSDL order)
 *   harness decode-out   OUTPUT HEX              -> STATUS V1 V2 ...
 *   harness rx NODE_ID   CAN_ID HEX              -> "T TYPE SRC TID HEX" per whole transfer;
 *                                                   at the end "R" and the rejection counters
 *   harness tx           TYPE SRC TID SEED PRIO HEX -> "CAN_ID HEX" for each frame, one line
 */
#define _POSIX_C_SOURCE 200809L /* strtok_r */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dronecan_transport.h"
#include "landd_dronecan.h"

#define LINE_MAX_CHARS 4096
#define MAX_BYTES 1024u

static size_t unhex(const char *s, uint8_t *out, size_t cap)
{
    size_t n = 0u;
    if (s == NULL || strcmp(s, "-") == 0) {
        return 0u;
    }
    while (s[0] != '\0' && s[1] != '\0' && n < cap) {
        char b[3] = {s[0], s[1], '\0'};
        out[n++] = (uint8_t)strtoul(b, NULL, 16);
        s += 2;
    }
    return n;
}

static void puthex(const uint8_t *p, size_t n)
{
    if (n == 0u) {
        fputs("-", stdout);
    }
    for (size_t i = 0u; i < n; i++) {
        printf("%02x", p[i]);
    }
}

static uint32_t float_bits(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

static void decode(char *line)
{
    char *save = NULL;
    const char *idx = strtok_r(line, " \n", &save);
    const char *hex = strtok_r(NULL, " \n", &save);
    const unsigned i = (unsigned)strtoul(idx, NULL, 10);
    uint8_t p[MAX_BYTES];
    const size_t n = unhex(hex, p, sizeof p);
    float out[64];
    for (size_t k = 0u; k < 64u; k++) {
        out[k] = 0.0f;
    }
    const landd_dc_status_t st = landd_dc_inputs[i].decode(p, n, out);
    printf("%d", (int)st);
    if (st == LANDD_DC_OK) {
        for (unsigned k = 0u; k < landd_dc_inputs[i].n_values; k++) {
            printf(" %08" PRIx32, float_bits(out[k]));
        }
    }
    putchar('\n');
}

/* One value of a field, parsed and printed by its C type. */
#define PARSE(v, s) _Generic((v), bool: (strtoll((s), NULL, 10) != 0), float: strtof((s), NULL), \
    double: strtod((s), NULL), default: strtoll((s), NULL, 10))
#define PRINT(v) _Generic((v), bool: printf(" %d", (int)(v)), float: printf(" %a", (double)(v)), \
    double: printf(" %a", (double)(v)), default: printf(" %lld", (long long)(v)))

#define SET_FIELD(name, ctype, source) \
    tok = strtok_r(NULL, " \n", &save); \
    m.name = (ctype)PARSE(m.name, tok == NULL ? "0" : tok);
#define PUT_FIELD(name, ctype, source) PRINT(m.name);

#define ENCODE(name, NAME) \
    if (strcmp(which, #name) == 0) { \
        landd_dc_##name##_t m; \
        memset(&m, 0, sizeof m); \
        LANDD_DC_OUT_##NAME##_FIELDS(SET_FIELD) \
        uint8_t buf[LANDD_DC_OUT_##NAME##_MAX_BYTES]; \
        const size_t n = landd_dc_encode_##name(&m, buf); \
        puthex(buf, n); \
        putchar('\n'); \
        return; \
    }
#define DECODE_OUT(name, NAME) \
    if (strcmp(which, #name) == 0) { \
        landd_dc_##name##_t m; \
        memset(&m, 0, sizeof m); \
        const landd_dc_status_t st = landd_dc_decode_##name(p, n, &m); \
        printf("%d", (int)st); \
        if (st == LANDD_DC_OK) { \
            LANDD_DC_OUT_##NAME##_FIELDS(PUT_FIELD) \
        } \
        putchar('\n'); \
        return; \
    }

static void encode(char *line)
{
    char *save = NULL;
    const char *which = strtok_r(line, " \n", &save);
    const char *tok = NULL;
    LANDD_DC_OUTPUTS(ENCODE)
    fprintf(stderr, "harness: unknown output %s\n", which);
    exit(2);
}

static void decode_out(char *line)
{
    char *save = NULL;
    const char *which = strtok_r(line, " \n", &save);
    uint8_t p[MAX_BYTES];
    const size_t n = unhex(strtok_r(NULL, " \n", &save), p, sizeof p);
    LANDD_DC_OUTPUTS(DECODE_OUT)
    fprintf(stderr, "harness: unknown output %s\n", which);
    exit(2);
}

static dronecan_rx_t rx;

static void rx_frame(char *line, uint64_t now)
{
    char *save = NULL;
    const uint32_t id = (uint32_t)strtoul(strtok_r(line, " \n", &save), NULL, 16);
    uint8_t d[16];
    const size_t n = unhex(strtok_r(NULL, " \n", &save), d, sizeof d);
    dronecan_transfer_t t;
    if (dronecan_rx_frame(&rx, now, id, true, d, (uint8_t)n, &t) == DRONECAN_RX_TRANSFER) {
        printf("T %u %u %u ", t.id.type_id, t.id.source, t.transfer_id);
        puthex(t.payload, t.len);
        putchar('\n');
    }
}

static void tx(char *line)
{
    char *save = NULL;
    dronecan_id_t id;
    memset(&id, 0, sizeof id);
    id.type_id = (uint16_t)strtoul(strtok_r(line, " \n", &save), NULL, 10);
    id.source = (uint8_t)strtoul(strtok_r(NULL, " \n", &save), NULL, 10);
    const uint8_t tid = (uint8_t)strtoul(strtok_r(NULL, " \n", &save), NULL, 10);
    const uint16_t seed = (uint16_t)strtoul(strtok_r(NULL, " \n", &save), NULL, 10);
    id.priority = (uint8_t)strtoul(strtok_r(NULL, " \n", &save), NULL, 10);
    uint8_t p[MAX_BYTES];
    const size_t n = unhex(strtok_r(NULL, " \n", &save), p, sizeof p);
    dronecan_frame_t f[MAX_BYTES / DRONECAN_FRAME_DATA + 2u];
    const size_t k = dronecan_tx_message(&id, tid, seed, p, n, f, sizeof f / sizeof f[0]);
    for (size_t i = 0u; i < k; i++) {
        printf("%s%08" PRIx32 " ", i == 0u ? "" : " ", f[i].can_id);
        puthex(f[i].data, f[i].len);
    }
    putchar('\n');
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fputs("usage: harness decode|encode|decode-out|rx NODE_ID|tx\n", stderr);
        return 2;
    }
    const char *mode = argv[1];
    if (strcmp(mode, "rx") == 0 &&
        !dronecan_rx_init(&rx, (uint8_t)(argc > 2 ? atoi(argv[2]) : 1), landd_dc_rx_types,
                          (uint8_t)LANDD_DC_N_RX_TYPES, LANDD_DC_TRANSFER_TIMEOUT_US)) {
        return 2;
    }
    static char line[LINE_MAX_CHARS];
    uint64_t now = 0u;
    while (fgets(line, sizeof line, stdin) != NULL) {
        now += 100u;
        if (strcmp(mode, "decode") == 0) {
            decode(line);
        } else if (strcmp(mode, "encode") == 0) {
            encode(line);
        } else if (strcmp(mode, "decode-out") == 0) {
            decode_out(line);
        } else if (strcmp(mode, "rx") == 0) {
            rx_frame(line, now);
        } else if (strcmp(mode, "tx") == 0) {
            tx(line);
        } else {
            return 2;
        }
    }
    if (strcmp(mode, "rx") == 0) {
        const dronecan_rx_rejected_t *r = &rx.rejected;
        printf("R %u %u %u %u %u %u %u %u %u %u %u %u\n", r->not_extended, r->malformed, r->anonymous,
               r->own_node_id, r->not_for_us, r->unknown_type, r->no_session, r->order, r->toggle, r->timeout,
               r->oversize, r->crc);
    }
    return 0;
}
