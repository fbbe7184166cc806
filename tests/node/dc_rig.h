/*
 * A node loop with DroneCAN on, fed the classic input frames of a scripted flight at 100 Hz
 * (test_node.c's rig, through node_loop_frame), every frame it sends recorded: what the
 * DroneCAN output and service tests share.
 */
#ifndef LANDD_TEST_DC_RIG_H
#define LANDD_TEST_DC_RIG_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <string.h>

#include "dronecan_transport.h"
#include "landd_dronecan.h"
#include "landd_gen.h"
#include "node_dc_svc.h"
#include "node_loop.h"
#include "scenario.h"

#define RIG_NODE_ID 42u
#define RIG_TICK_US 10000u
#define RIG_MAX_SENT 20000u
#define RIG_SEC(s) ((uint64_t)((s) * 1e6))
/* Not every test file uses every helper. */
#define RIG_UNUSED __attribute__((unused))

typedef struct {
    uint64_t now;
    node_frame_t sent[RIG_MAX_SENT];
    unsigned n_sent;
    unsigned fail_dc_disarm;  /* refuse this many DroneCAN DisarmRequest frames */
    unsigned fail_all;        /* refuse this many frames of any kind */
    uint8_t blob[PARAM_BLOB_MAX];
    size_t blob_len;
    unsigned saves;
    int save_rc;
    unsigned restarts;
    bool have_uid;
    float v[LANDD_N_SIGNALS];
    uint32_t silent_groups;   /* input groups not sent */
} rig_t;

static rig_t rig;
static node_loop_t loop;
static landd_t det;

static bool is_dc_message(const node_frame_t *f, uint16_t type_id)
{
    dronecan_id_t id;
    dronecan_id_parse(f->id, &id);
    return ((f->flags & NODE_FRAME_EXT) != 0u) && !id.service && (id.type_id == type_id);
}

static int r_send(void *ctx, const node_frame_t *f)
{
    rig_t *r = (rig_t *)ctx;
    if (r->fail_all > 0u) {
        r->fail_all--;
        return -5;
    }
    if ((r->fail_dc_disarm > 0u) && is_dc_message(f, LANDD_DC_OUT_DISARM_TYPE_ID)) {
        r->fail_dc_disarm--;
        return -5;
    }
    assert_true(r->n_sent < RIG_MAX_SENT);
    r->sent[r->n_sent++] = *f;
    return 0;
}
static uint64_t r_now(void *ctx) { return ((rig_t *)ctx)->now; }
static long r_load(void *ctx, uint8_t *buf, size_t cap)
{
    rig_t *r = (rig_t *)ctx;
    assert_true(r->blob_len <= cap);
    memcpy(buf, r->blob, r->blob_len);
    return (long)r->blob_len;
}
static int r_save(void *ctx, const uint8_t *blob, size_t len)
{
    rig_t *r = (rig_t *)ctx;
    r->saves++;
    if (r->save_rc != 0) {
        return r->save_rc;
    }
    memcpy(r->blob, blob, len);
    r->blob_len = len;
    return 0;
}
static void r_uid(void *ctx, uint8_t id[16])
{
    (void)ctx;
    for (unsigned i = 0; i < 16u; i++) {
        id[i] = (uint8_t)(0xA0u + i);
    }
}
static int r_restart(void *ctx)
{
    ((rig_t *)ctx)->restarts++;
    return 0;
}

static const node_port_t rig_port = {&rig, r_send, r_now, r_load, r_save};
static const node_dc_port_t rig_hooks = {&rig, r_uid, r_restart};

static void rig_set(const char *name, float v)
{
    const int i = landd_find_signal(&landd_spec, name);
    assert_true(i >= 0);
    rig.v[i] = v;
}

static void rig_hover(void)
{
    for (size_t i = 0; i < scen_n_hover_values; i++) {
        rig_set(scen_hover_values[i].name, scen_hover_values[i].v);
    }
}

RIG_UNUSED static void rig_touchdown(void)
{
    rig_hover();
    rig_set("thrust", 0.05f);
    rig_set("vz_setpoint", 0.5f);
}

static void rig_start(uint8_t node_id, bool hooks)
{
    memset(&rig, 0, sizeof(rig));
    rig.now = RIG_SEC(100.0);
    assert_int_equal(landd_init(&det, &landd_spec, landd_find_vehicle(&landd_spec, "mc")), LANDD_OK);
    node_loop_init(&loop, &rig_port, &det, NULL, NULL);
    if (hooks) {
        node_loop_dronecan_port(&loop, &rig_hooks);
    }
    assert_true(node_loop_dronecan(&loop, node_id));
    rig_hover();
}

static void rig_feed(unsigned f)
{
    const landd_frame_info_t *fi = &landd_frames[f];
    node_frame_t fr;
    memset(&fr, 0, sizeof(fr));
    fr.t_us = rig.now;
    fr.id = fi->id;
    fr.flags = fi->extended ? NODE_FRAME_EXT : 0u;
    fr.len = fi->dlc;
    const unsigned first = landd_spec.groups[fi->group].first;
    assert_int_equal(landd_frame_pack_input(f, &rig.v[first], fr.data), LANDD_CODEC_OK);
    node_loop_frame(&loop, &fr);
}

/* One 10 ms tick: every required group's frame, the trigger last; the backup step if due. */
static void rig_tick(void)
{
    rig.now += RIG_TICK_US;
    for (unsigned f = 0; f < LANDD_N_FRAMES; f++) {
        const landd_frame_info_t *fi = &landd_frames[f];
        if ((fi->direction != LANDD_DIR_IN) || (f == LANDD_NODE_STEP_FRAME) ||
            ((LANDD_OPTIONAL_GROUPS & (1u << fi->group)) != 0u) || ((rig.silent_groups & (1u << fi->group)) != 0u)) {
            continue;
        }
        rig_feed(f);
    }
    if ((rig.silent_groups & (1u << landd_frames[LANDD_NODE_STEP_FRAME].group)) == 0u) {
        rig_feed(LANDD_NODE_STEP_FRAME);
    }
    (void)node_loop_poll(&loop);
}

static void rig_run(double s)
{
    const uint64_t end = rig.now + RIG_SEC(s);
    while (rig.now < end) {
        rig_tick();
    }
}

/* A request transfer from node `from` to `to`, split by the transport, through the loop. */
RIG_UNUSED static void rig_request(uint8_t from, uint8_t to, uint8_t service, uint16_t seed, uint8_t tid, const uint8_t *p,
                        size_t len)
{
    const dronecan_id_t id = {.priority = 30u, .type_id = service, .service = true, .request = true, .source = from,
                              .destination = to};
    dronecan_frame_t frames[40];
    const size_t n = dronecan_tx_message(&id, tid, seed, p, len, frames, 40u);
    assert_true(n > 0u);
    for (size_t i = 0; i < n; i++) {
        node_frame_t f;
        memset(&f, 0, sizeof(f));
        f.t_us = rig.now;
        f.id = frames[i].can_id;
        f.flags = NODE_FRAME_EXT;
        f.len = frames[i].len;
        memcpy(f.data, frames[i].data, f.len);
        node_loop_frame(&loop, &f);
    }
}

/* The response to `service` sent from rig.sent[from] on, reassembled (the CRC checked for a
 * multi-frame one); returns its length, -1 when there is none. */
RIG_UNUSED static long rig_response(unsigned from, uint8_t service, uint8_t to, uint16_t seed, uint8_t *out, size_t cap)
{
    size_t len = 0u;
    bool started = false;
    bool toggle = false;
    for (unsigned i = from; i < rig.n_sent; i++) {
        const node_frame_t *f = &rig.sent[i];
        dronecan_id_t id;
        dronecan_id_parse(f->id, &id);
        if (((f->flags & NODE_FRAME_EXT) == 0u) || !id.service || id.request || (id.type_id != service)) {
            continue;
        }
        assert_int_equal(id.source, loop.dc.node_id); /* the running node ID */
        assert_int_equal(id.destination, to);
        const uint8_t tail = f->data[f->len - 1u];
        const bool start = (tail & DRONECAN_TAIL_START) != 0u;
        const bool end = (tail & DRONECAN_TAIL_END) != 0u;
        assert_true(started != start);
        assert_int_equal((tail & DRONECAN_TAIL_TOGGLE) != 0u, toggle);
        toggle = !toggle;
        started = true;
        assert_true(len + f->len - 1u <= cap);
        memcpy(&out[len], f->data, f->len - 1u);
        len += f->len - 1u;
        if (end) {
            if (start) {
                return (long)len;
            }
            const uint16_t crc = (uint16_t)(out[0] | (out[1] << 8));
            assert_int_equal(dronecan_crc16(seed, &out[2], len - 2u), crc);
            memmove(out, &out[2], len - 2u);
            return (long)(len - 2u);
        }
    }
    return -1;
}

/* Frames sent since index from: classic ones of a spec frame, DroneCAN messages of a type. */
RIG_UNUSED static unsigned count_classic(unsigned frame, unsigned from)
{
    unsigned k = 0;
    for (unsigned i = from; i < rig.n_sent; i++) {
        if (((rig.sent[i].flags & NODE_FRAME_EXT) == 0u) && (rig.sent[i].id == landd_frames[frame].id)) {
            k++;
        }
    }
    return k;
}

RIG_UNUSED static unsigned count_dc(uint16_t type_id, unsigned from)
{
    unsigned k = 0;
    for (unsigned i = from; i < rig.n_sent; i++) {
        if (is_dc_message(&rig.sent[i], type_id)) {
            k++;
        }
    }
    return k;
}

#endif
