/*
 * The mains of the M4 size rows (bench/m4/run, bench/README.md): one image per LEVEL, each
 * linked from every object of the node with --gc-sections, so what is in an image is what
 * its main references, and the difference between two levels is the component the higher
 * one adds. Inputs come from volatile objects and results go to volatile ones: nothing is
 * folded away.
 *   LEVEL 0  empty: the startup code and a main that returns (what every row subtracts)
 *   LEVEL 1  core + mc tables: landd_init(mc), landd_step
 *   LEVEL 2  + codecs: frame lookup, unpack, pack, landd_inputs_write_whole (the generated frames)
 *   LEVEL 3  + E2E: check, update, lost, protect (landd_e2e.c)
 *   LEVEL 4  + node.c: node_init, node_handle_frame, node_step, node_tx_failed, node_bus_error
 *   LEVEL 5  + run loop, parameter protocol and store blob: node_loop_init/frame/poll/next_due
 *            (node_loop.c, param_proto.c, param_blob.c), with a port of four stubs, and
 *            the DroneCAN node switched on (node_loop_dronecan: node_dc*.c, runtime/dronecan/,
 *            gen/landd_dronecan.c; bench/m4/run counts its objects from the map)
 *   DIRECT   the hand-written multicopter (bench/mc_direct.c): mc_direct_init, mc_direct_step
 * RAM of each level is its static objects: a landd_t with its inputs and output (1..3), a
 * node_t (4), a node_loop_t (5); what the stack needs is measured by step_m4.c.
 */
#include <stdint.h>

#include "landd_gen.h"

#if defined(SIZE_DIRECT)
#include "mc_direct.h"
#endif
#if defined(LEVEL) && (LEVEL >= 2)
#include "landd_frames.h"
#endif
#if defined(LEVEL) && (LEVEL >= 3)
#include "landd_e2e.h"
#endif
#if defined(LEVEL) && (LEVEL >= 4)
#include "node.h"
#endif
#if defined(LEVEL) && (LEVEL >= 5)
#include "node_loop.h"
#endif

volatile uint64_t size_now;
volatile uint32_t size_sink;
volatile uint8_t size_data[8];

#if defined(SIZE_DIRECT)
static float param[LANDD_N_PARAMS];
static mc_direct_t direct;
static landd_inputs_t in;
static landd_output_t out;

int main(void)
{
    mc_direct_init(&direct, param);
    mc_direct_step(&direct, size_now, &in, &out);
    size_sink = out.states;
    return 0;
}
#elif LEVEL == 0
int main(void)
{
    return 0;
}
#else
#if LEVEL <= 3
static landd_t det;
static landd_inputs_t in;
static landd_output_t out;
#define DET (&det)
#define IN (&in)
#define OUT (&out)
#elif LEVEL == 4
static node_t node;
static landd_t det; /* the node's detector: the caller's, borrowed by the node */
#define DET (&det)
#define IN (&node.in)
#define OUT (&node.out)
#else
static node_loop_t loop;
static landd_t det; /* the node's detector: the caller's, borrowed by the loop */
#define DET (&det)
#define IN (&loop.node.in)
#define OUT (&loop.node.out)

static int port_send(void *ctx, const node_frame_t *f)
{
    (void)ctx;
    size_sink = f->id;
    return 0;
}
static uint64_t port_now_us(void *ctx)
{
    (void)ctx;
    return size_now;
}
static long port_load(void *ctx, uint8_t *buf, size_t cap)
{
    (void)ctx;
    (void)buf;
    (void)cap;
    return (long)size_sink;
}
static int port_save(void *ctx, const uint8_t *blob, size_t len)
{
    (void)ctx;
    size_sink = blob[0] + (uint32_t)len;
    return 0;
}
static const node_port_t port = {NULL, port_send, port_now_us, port_load, port_save};
#endif

int main(void)
{
    uint8_t data[8];
    for (unsigned i = 0; i < 8u; i++) {
        data[i] = size_data[i];
    }
    (void)landd_init(DET, &landd_spec, &landd_vehicle_mc);
    (void)landd_step(DET, size_now, IN, OUT);
    size_sink = OUT->states;
#if LEVEL >= 2
    {
        float values[LANDD_N_SIGNALS];
        uint64_t rejected = 0;
        landd_field_faults_t why = {0u, 0u};
        const int fr = landd_frame_lookup(size_sink, false);
        size_sink = (uint32_t)landd_frame_unpack((unsigned)fr, data, 8u, values, &why);
        size_sink = (uint32_t)landd_inputs_write_whole(IN, &landd_spec, size_sink, size_now, values, 8u, why.not_available, &rejected);
        landd_node_counters_t counters = {0};
        size_sink = (uint32_t)landd_frame_pack((unsigned)fr, OUT, &counters, (uint8_t)size_sink, data);
    }
#endif
#if LEVEL >= 3
    {
        const landd_e2e_config_t cfg = {(uint16_t)size_sink, 8u, 0u, 1u, 0u, 1u};
        landd_e2e_state_t st = {0};
        const landd_e2e_status_t s = landd_e2e_check(&cfg, &st, data, 8u);
        landd_e2e_update(&cfg, &st, data, s);
        size_sink = landd_e2e_lost(&cfg, &st, data, s);
        size_sink = (uint32_t)landd_e2e_protect(&cfg, 1u, data);
    }
#endif
#if LEVEL == 4
    {
        node_frame_t tx[NODE_MAX_TX];
        unsigned n_tx = 0;
        node_init(&node, DET, size_now);
        node_frame_t f = {size_now, size_sink, 0u, 8u, {0}};
        for (unsigned i = 0; i < 8u; i++) {
            f.data[i] = data[i];
        }
        size_sink = node_handle_frame(&node, &f);
        size_sink = (uint32_t)node_step(&node, size_now, tx, &n_tx);
        node_tx_failed(&node, &tx[0]);
        node_bus_error(&node);
    }
#endif
#if LEVEL >= 5
    {
        node_loop_init(&loop, &port, DET, NULL, NULL);
        node_loop_dronecan_port(&loop, NULL); /* the DroneCAN node on (node_dc*.c, runtime/dronecan/) */
        size_sink = node_loop_dronecan(&loop, (uint8_t)size_sink) ? 1u : 0u;
        node_frame_t f = {size_now, size_sink, 0u, 8u, {0}};
        for (unsigned i = 0; i < 8u; i++) {
            f.data[i] = data[i];
        }
        node_loop_frame(&loop, &f);
        node_loop_poll(&loop);
        size_now = node_loop_next_due_us(&loop);
    }
#endif
    for (unsigned i = 0; i < 8u; i++) {
        size_data[i] = data[i];
    }
    return 0;
}
#endif
