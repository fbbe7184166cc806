/*
 * The node's DroneCAN side (node loop, intake, outputs, services) over stdin/stdout, for
 * tests/dronecan/test_services.py: frames in, every frame the node sends out, so that the
 * dronecan package packs the requests and decodes the responses (no bus).
 *
 *   harness NODE_ID          NODE_ID: the default node ID (as the firmware's LANDD_FW_NODE_ID),
 *                            the store's CANNODE_NODE_ID over it; then one command a line:
 *     F T_US CAN_ID HEX      an extended frame received at T_US (CAN_ID, HEX in hex)
 *     D T_US ARMED           vehicle_status written at T_US with armed 0/1, the rest 0
 *     A T_US                 the backup steps due up to T_US (node_loop_advance)
 *   out: "B NODE_ID" at each start (a granted RestartNode starts the node again from the
 *   store it saved, as a reset does), "S T_US CAN_ID HEX" for each extended frame sent; at
 *   the end "R RESTARTS SAVES".
 */
#define _POSIX_C_SOURCE 200809L
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "node_dc_svc.h"
#include "node_loop.h"

#define LINE_MAX_CHARS 256

typedef struct {
    uint64_t now;
    uint8_t blob[PARAM_BLOB_MAX];
    size_t blob_len;
    unsigned restarts;
    unsigned saves;
    bool restart_pending;
} harness_t;

static harness_t h;

static int h_send(void *ctx, const node_frame_t *f)
{
    (void)ctx;
    if ((f->flags & NODE_FRAME_EXT) != 0u) {
        printf("S %" PRIu64 " %08" PRIX32 " ", f->t_us, f->id);
        for (unsigned i = 0; i < f->len; i++) {
            printf("%02X", f->data[i]);
        }
        printf("\n");
    }
    return 0;
}
static uint64_t h_now(void *ctx) { return ((harness_t *)ctx)->now; }
static long h_load(void *ctx, uint8_t *buf, size_t cap)
{
    harness_t *s = (harness_t *)ctx;
    if (s->blob_len > cap) {
        return -1;
    }
    memcpy(buf, s->blob, s->blob_len);
    return (long)s->blob_len;
}
static int h_save(void *ctx, const uint8_t *blob, size_t len)
{
    harness_t *s = (harness_t *)ctx;
    if (len > sizeof(s->blob)) {
        return -1;
    }
    memcpy(s->blob, blob, len);
    s->blob_len = len;
    s->saves++;
    return 0;
}
static void h_uid(void *ctx, uint8_t id[16])
{
    (void)ctx;
    for (unsigned i = 0; i < 16u; i++) {
        id[i] = (uint8_t)(0x10u * i + 1u);
    }
}
static int h_restart(void *ctx)
{
    ((harness_t *)ctx)->restarts++;
    ((harness_t *)ctx)->restart_pending = true;
    return 0;
}

static const node_port_t port = {&h, h_send, h_now, h_load, h_save};
static const node_dc_port_t hooks = {&h, h_uid, h_restart};
static node_loop_t loop;
static landd_t det;

/* A start: the detector configured afresh, the store loaded, the node ID the store's or
 * default_id. */
static int start(uint8_t default_id)
{
    if (landd_init(&det, &landd_spec, landd_find_vehicle(&landd_spec, "mc")) != LANDD_OK) {
        return 1;
    }
    node_loop_init(&loop, &port, &det, NULL, NULL);
    node_loop_dronecan_port(&loop, &hooks);
    node_loop_node_id_default(&loop, default_id);
    if (!node_loop_dronecan(&loop, node_loop_node_id(&loop))) {
        fprintf(stderr, "node_harness: bad node ID\n");
        return 2;
    }
    printf("B %u\n", (unsigned)loop.dc.node_id);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: node_harness NODE_ID\n");
        return 2;
    }
    const unsigned long default_id = strtoul(argv[1], NULL, 10);
    if (default_id > 127u) {
        fprintf(stderr, "node_harness: bad node ID\n");
        return 2;
    }
    const int rc = start((uint8_t)default_id);
    if (rc != 0) {
        return rc;
    }
    char line[LINE_MAX_CHARS];
    while (fgets(line, sizeof line, stdin) != NULL) {
        char *save = NULL;
        const char *cmd = strtok_r(line, " \n", &save);
        const char *t = strtok_r(NULL, " \n", &save);
        if ((cmd == NULL) || (t == NULL)) {
            continue;
        }
        h.now = strtoull(t, NULL, 10);
        if (strcmp(cmd, "F") == 0) {
            const char *id = strtok_r(NULL, " \n", &save);
            const char *hex = strtok_r(NULL, " \n", &save);
            node_frame_t f;
            memset(&f, 0, sizeof f);
            f.t_us = h.now;
            f.id = (uint32_t)strtoul((id != NULL) ? id : "0", NULL, 16);
            f.flags = NODE_FRAME_EXT;
            for (size_t i = 0; (hex != NULL) && (hex[2 * i] != '\0') && (hex[2 * i + 1] != '\0') && (i < 8u); i++) {
                char b[3] = {hex[2 * i], hex[2 * i + 1], '\0'};
                f.data[i] = (uint8_t)strtoul(b, NULL, 16);
                f.len = (uint8_t)(i + 1u);
            }
            node_loop_frame(&loop, &f);
        } else if (strcmp(cmd, "D") == 0) {
            const char *a = strtok_r(NULL, " \n", &save);
            float vals[LANDD_MAX_SIGNALS] = {0};
            vals[LANDD_SIG_ARMED - landd_spec.groups[LANDD_GROUP_VEHICLE_STATUS].first] =
                ((a != NULL) && (a[0] == '1')) ? 1.0f : 0.0f;
            (void)landd_inputs_write(&loop.node.in, &landd_spec, LANDD_GROUP_VEHICLE_STATUS, h.now, vals,
                                     landd_spec.groups[LANDD_GROUP_VEHICLE_STATUS].count, NULL);
        } else if (strcmp(cmd, "A") == 0) {
            node_loop_advance(&loop, h.now);
        } else {
            fprintf(stderr, "node_harness: unknown command %s\n", cmd);
            return 1;
        }
        if (h.restart_pending) {
            h.restart_pending = false;
            const int rs = start((uint8_t)default_id);
            if (rs != 0) {
                return rs;
            }
        }
    }
    printf("R %u %u\n", h.restarts, h.saves);
    return 0;
}
