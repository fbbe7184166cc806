/* The node's side of secured parameter sets for tests/secoc/test_landtools_key.py: the
 * portable node loop (runtime/node/node_loop.h) with the Linux key store (key_store.h) on
 * argv[1], a parameter store in memory, and a fresh vehicle_status saying disarmed before
 * each frame. Each stdin line "ID HEX" is one received frame (1 ms apart); each gives one
 * line, the parameter protocol's frames the node sent in answer ("ID:HEX ..." or "-").
 * At EOF: "accepted N mac N freshness N no_key N layout N store N COM_DISARM_LAND V".
 * The layout is the spec's when it secures sets, else docs/security.md's example. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "key_store.h"
#include "landd_gen.h"
#include "landd_param_proto.h"
#include "node_loop.h"

#if LANDD_PP_SECURED
#define CFG param_secure_spec_config
#else
static const param_secure_config_t CFG = {
    LANDD_PP_REQUEST_ID, LANDD_PP_REPLY_ID, {0x1A2u, 1u, 3u, 4u, 65535u}, {0x1A3u, 1u, 3u, 4u, 65535u}, NULL, 0u};
#endif

static const char *key_path;
static uint64_t now_us = 1000000u;
static uint8_t pstore[PARAM_BLOB_MAX];
static long pstore_len;
static char out[512];
static size_t out_len;

static int p_send(void *ctx, const node_frame_t *f)
{
    (void)ctx;
    if ((f->id == CFG.reply_id) || (f->id == CFG.reply.auth_id)) {
        out_len += (size_t)snprintf(out + out_len, sizeof(out) - out_len, "%s%03X:", (out_len > 0u) ? " " : "",
                                    (unsigned)f->id);
        for (unsigned i = 0; i < f->len; i++) {
            out_len += (size_t)snprintf(out + out_len, sizeof(out) - out_len, "%02x", f->data[i]);
        }
    }
    return 0;
}
static uint64_t p_now(void *ctx) { (void)ctx; return now_us; }
static long p_load(void *ctx, uint8_t *buf, size_t cap)
{
    (void)ctx;
    if ((size_t)pstore_len > cap) {
        return -1;
    }
    memcpy(buf, pstore, (size_t)pstore_len);
    return pstore_len;
}
static int p_save(void *ctx, const uint8_t *blob, size_t len)
{
    (void)ctx;
    memcpy(pstore, blob, len);
    pstore_len = (long)len;
    return 0;
}
static long k_load(void *ctx, uint8_t *buf, size_t cap)
{
    (void)ctx;
    char err[512];
    const long n = key_store_read(key_path, buf, cap, err, sizeof(err));
    if (n < 0) {
        fprintf(stderr, "harness: %s\n", err);
    }
    return n;
}
static int k_save(void *ctx, const uint8_t *blob, size_t len)
{
    (void)ctx;
    char err[512];
    return key_store_write(key_path, blob, len, err, sizeof(err));
}

static node_loop_t loop;
static landd_t det;
static param_secure_t sec;

static void disarmed(void)
{
    const unsigned f = LANDD_FRAME_VEHICLE_STATUS;
    float vals[LANDD_MAX_SIGNALS] = {0};
    node_frame_t nf;
    memset(&nf, 0, sizeof(nf));
    nf.t_us = now_us;
    nf.id = landd_frames[f].id;
    nf.len = landd_frames[f].dlc;
    (void)landd_frame_pack_input(f, vals, nf.data);
    node_loop_frame(&loop, &nf);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: secure_node_harness KEYSTORE < frames\n");
        return 2;
    }
    key_path = argv[1];
    static const node_port_t port = {NULL, p_send, p_now, p_load, p_save};
    static const param_secure_port_t sport = {NULL, k_load, k_save};
    if ((landd_init(&det, &landd_spec, landd_find_vehicle(&landd_spec, "mc")) != LANDD_OK)) {
        return 1;
    }
    node_loop_init(&loop, &port, &det, NULL, NULL);
    const bool key = param_secure_init(&sec, &CFG, &sport, NULL);
    node_loop_set_secure(&loop, &sec);
    fprintf(stderr, "harness: key %s\n", key ? "loaded" : "none");
    char line[128];
    setvbuf(stdout, NULL, _IOLBF, 0);
    while (fgets(line, sizeof(line), stdin) != NULL) {
        unsigned id = 0;
        char hex[40] = "";
        if (sscanf(line, "%x %39s", &id, hex) != 2) {
            fprintf(stderr, "harness: malformed line: %s", line);
            return 2;
        }
        node_frame_t f;
        memset(&f, 0, sizeof(f));
        now_us += 1000u;
        disarmed();
        f.t_us = now_us;
        f.id = id;
        f.len = (uint8_t)(strlen(hex) / 2u);
        for (unsigned i = 0; (i < f.len) && (i < NODE_FRAME_MAX_LEN); i++) {
            unsigned v = 0;
            (void)sscanf(&hex[2u * i], "%2x", &v);
            f.data[i] = (uint8_t)v;
        }
        out_len = 0;
        out[0] = '\0';
        node_loop_frame(&loop, &f);
        printf("%s\n", (out_len > 0u) ? out : "-");
    }
    const uint32_t *r = sec.refused;
    printf("accepted %u mac %u freshness %u no_key %u layout %u store %u COM_DISARM_LAND %g\n", (unsigned)sec.accepted,
           (unsigned)r[PARAM_SECURE_REFUSED_MAC], (unsigned)r[PARAM_SECURE_REFUSED_FRESHNESS],
           (unsigned)r[PARAM_SECURE_REFUSED_NO_KEY], (unsigned)r[PARAM_SECURE_REFUSED_LAYOUT],
           (unsigned)r[PARAM_SECURE_REFUSED_STORE], (double)landd_get_param(&det, LANDD_PARAM_COM_DISARM_LAND));
    return 0;
}
