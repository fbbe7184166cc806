/*
 * A bare-metal Cortex-M4 program that pulls in what a firmware links: the core, one
 * vehicle's tables (the build's first) and the portable node, driven through node_loop
 * and a do-nothing port. It never runs. make cross links it with --gc-sections, so the
 * ELF holds exactly the code a node reaches, and then checks it: no double-precision
 * helper (scripts/cross/check-no-double), and arm-none-eabi-size reports the figures of
 * docs/porting.md. The node state is a static object here so that its RAM shows in .bss.
 */
#include <stddef.h>
#include <stdint.h>

#include "landd.h"
#include "landd_gen.h"
#include "node_loop.h"
#include "param_blob.h"

/* Read as volatile so that the compiler cannot fold the program away. */
static volatile uint64_t clock_us;
static volatile uint8_t rx_data[8];
static volatile uint32_t sent;
static uint8_t flash[PARAM_BLOB_MAX];
static size_t flash_len;

static int port_send(void *ctx, const node_frame_t *f)
{
    (void)ctx;
    sent = sent + f->id;
    return 0;
}

static uint64_t port_now_us(void *ctx)
{
    (void)ctx;
    return clock_us;
}

static long port_store_load(void *ctx, uint8_t *buf, size_t cap)
{
    (void)ctx;
    const size_t n = (flash_len < cap) ? flash_len : cap;
    for (size_t i = 0u; i < n; i++) {
        buf[i] = flash[i];
    }
    return (long)n;
}

static int port_store_save(void *ctx, const uint8_t *blob, size_t len)
{
    (void)ctx;
    if (len > sizeof(flash)) {
        return -1;
    }
    for (size_t i = 0u; i < len; i++) {
        flash[i] = blob[i];
    }
    flash_len = len;
    return 0;
}

static node_loop_t loop;
static landd_t configured;

int main(void)
{
    static const node_port_t port = {NULL, port_send, port_now_us, port_store_load, port_store_save};
    if (landd_init(&configured, &landd_spec, landd_spec.vehicles[0]) != LANDD_OK) {
        return 1;
    }
    node_loop_init(&loop, &port, &configured, NULL, NULL);
    for (;;) {
        node_frame_t f = {clock_us, LANDD_FRAME_LOCAL_VELOCITY_ID, 0u, 8u, {0u}};
        for (unsigned i = 0u; i < 8u; i++) {
            f.data[i] = rx_data[i];
        }
        node_loop_frame(&loop, &f);
        node_loop_poll(&loop);
        if (node_loop_next_due_us(&loop) == 0u) {
            break;
        }
    }
    /* The store path as a port's own "save all" would take it. */
    uint8_t blob[PARAM_BLOB_MAX];
    return (int)param_blob_encode(loop.node.det, 1u, blob, sizeof(blob));
}
