/*
 * The DroneCAN per-frame cost (bench/m4/run, bench/README.md "M4"): node_dc_frame() (node_dc.h:
 * the 29-bit ID, the tail byte, reassembly and its CRC, the generated decoder, the input
 * group's whole-sample write; not the step the caller may then run) on every frame of
 * DC_TRANSFERS transfers of two messages, each transfer split by the project's transport
 * (node_dc_split) with the next transfer ID and 10 ms later than the one before:
 *   single  uavcan.equipment.safety.ArmingStatus, status 255 (armed): 1 byte, one frame
 *   multi   uavcan.equipment.gnss.Fix2, status 3 (3D fix), every other field 0: 50 bytes,
 *           8 frames (the payloads as the dronecan package packs them)
 * Built twice from this file: for the Cortex-M4 (QEMU mps2-an386 -icount shift=0, each call
 * between two reads of SysTick, an empty call of the same signature subtracted, calibrated
 * as bench/m4/step_m4.c) and for the host (bench/run's callgrind, --toggle-collect on
 * node_dc_frame). Every transfer must become a sample: a refused one would time another path.
 *
 * Output, one line each: "dc: key=value ..."; exit status 1 when a transfer was not a sample.
 */
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "landd_gen.h"
#include "node.h"
#include "node_dc.h"

#define DC_TRANSFERS 200u
#define DC_SOURCE 10u
#define DC_OUR_NODE 42u
#define DC_PERIOD_US 10000u
#define DC_PRIORITY 16u
#define DC_FRAMES_MAX 16u

static const uint8_t arming_payload[] = {0xffu};
static const uint8_t fix2_payload[50] = {[43] = 0x03u};

static landd_t det;
static node_t node;
static node_dc_t dc;

#if defined(__arm__)
#include "semihost.h"
#include "systick.h"
#define TIMED BM4_TIMED
#define put bm4_put
static void put_name(const char *s)
{
    sh_write0(s);
}
static void put_end(void)
{
    sh_write0("\n");
}
#else
#define TIMED(acc, call)                                                                                               \
    do {                                                                                                               \
        call;                                                                                                          \
        (acc) += 0u;                                                                                                   \
    } while (0)
static void put(const char *key, uint64_t v)
{
    printf(" %s=%llu", key, (unsigned long long)v);
}
static void put_name(const char *s)
{
    fputs(s, stdout);
}
static void put_end(void)
{
    putchar('\n');
}
#endif

__attribute__((noipa)) static unsigned empty_frame(node_dc_t *d, node_t *n, const node_frame_t *f)
{
    (void)d;
    (void)n;
    (void)f;
    return 0u;
}

/* DC_TRANSFERS transfers of rx type k with this payload, every frame through node_dc_frame. */
static bool run(const char *name, unsigned k, const uint8_t *payload, size_t len)
{
    (void)landd_init(&det, &landd_spec, &landd_vehicle_mc);
    node_init(&node, &det, 0u);
    if (!node_dc_init(&dc, DC_OUR_NODE)) {
        return false;
    }
    const landd_dc_type_t *t = &landd_dc_rx_types[k];
    dronecan_id_t id;
    (void)memset(&id, 0, sizeof id);
    id.priority = DC_PRIORITY;
    id.type_id = t->type_id;
    id.source = DC_SOURCE;
    uint64_t ticks = 0u, ticks_empty = 0u, frames = 0u, per_transfer = 0u;
    for (unsigned i = 0u; i < DC_TRANSFERS; i++) {
        node_frame_t f[DC_FRAMES_MAX];
        const uint64_t now = (uint64_t)(i + 1u) * DC_PERIOD_US;
        const size_t n = node_dc_split(&id, (uint8_t)(i % 32u), t->crc_seed, payload, len, now, f, DC_FRAMES_MAX);
        per_transfer = n;
        for (size_t j = 0u; j < n; j++) {
            unsigned got = 0u;
            TIMED(ticks, got = node_dc_frame(&dc, &node, &f[j]));
            TIMED(ticks_empty, got |= empty_frame(&dc, &node, &f[j]));
            (void)got;
            frames++;
        }
    }
    put_name("dc: run=");
    put_name(name);
    put("frames", frames);
    put("frames_per_transfer", per_transfer);
    put("transfers", DC_TRANSFERS);
    put("samples", dc.counters.samples);
    put("ticks", ticks);
    put("ticks_empty", ticks_empty);
    put_end();
    return dc.counters.samples == DC_TRANSFERS;
}

int main(int argc, char **argv)
{
#if defined(__arm__)
    /* the firmware's startup calls main without arguments: both runs */
    (void)argc;
    (void)argv;
    const char *only = "";
#else
    /* the host: only the run argv[1] names ("single", "multi"), one callgrind count each */
    const char *only = (argc > 1) ? argv[1] : "";
#endif
#if defined(__arm__)
    bm4_systick_calibrate("dc");
#endif
    bool ok = true;
    if ((only[0] == '\0') || (strcmp(only, "single") == 0)) {
        ok = run("single", LANDD_DC_RX_UAVCAN_EQUIPMENT_SAFETY_ARMINGSTATUS, arming_payload, sizeof arming_payload);
    }
    if ((only[0] == '\0') || (strcmp(only, "multi") == 0)) {
        ok = run("multi", LANDD_DC_RX_UAVCAN_EQUIPMENT_GNSS_FIX2, fix2_payload, sizeof fix2_payload) && ok;
    }
    put_name(ok ? "dc: done" : "dc: a transfer was not a sample");
    put_end();
#if defined(__arm__)
    sh_exit(ok ? 0 : 1);
#else
    return ok ? 0 : 1;
#endif
}
