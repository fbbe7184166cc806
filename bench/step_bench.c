/*
 * step_bench: steps a detector over `candump -l` logs, offline, for callgrind (figure 1).
 *
 *   step_bench --vehicle NAME --impl core|direct|check LOG...
 *
 * Frames go through the node's own receive path (runtime/node/node.c node_handle_frame:
 * the same classification and landd_inputs_t as build/landd), and the detector steps
 * where the node steps: on each good local_velocity frame, and LANDD_NODE_BACKUP_STEP_US
 * after the last step when none came. Each LOG is a run of its own (fresh detector).
 *   core    landd_step() with the vehicle's generated tables
 *   direct  bench/mc_direct.c, the hand-written multicopter (vehicle mc only)
 *   check   both on the same inputs; any difference in states, conditions or lost
 *           signals is printed and the exit status is 1
 * Under `valgrind --tool=callgrind --toggle-collect=landd_step` (or mc_direct_step) only
 * the step function and what it calls are counted; stdout's "steps" divides that.
 * Output (stdout): steps=N backup_steps=N frames=N transitions=N mismatches=N
 */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "landd_gen.h"
#include "mc_direct.h"
#include "node.h"

typedef enum { IMPL_CORE, IMPL_DIRECT, IMPL_CHECK } impl_t;

static node_t node; /* large: not on the stack */

typedef struct {
    impl_t impl;
    const landd_vehicle_t *vehicle;
    landd_t core;
    mc_direct_t direct;
    landd_output_t last;
    bool stepped;
    uint64_t last_step_us;
    uint64_t steps, backup_steps, frames, transitions, mismatches;
} bench_t;

static void step(bench_t *b, uint64_t t_us, bool backup)
{
    landd_output_t oc = {0}, od = {0};
    if (b->impl != IMPL_DIRECT) {
        (void)landd_step(&b->core, t_us, &node.in, &oc);
    }
    if (b->impl != IMPL_CORE) {
        mc_direct_step(&b->direct, t_us, &node.in, &od);
    }
    const landd_output_t *o = (b->impl == IMPL_DIRECT) ? &od : &oc;
    if ((b->impl == IMPL_CHECK) &&
        ((oc.states != od.states) || (oc.conditions != od.conditions) || (oc.lost != od.lost))) {
        if (b->mismatches < 10u) {
            fprintf(stderr,
                    "step_bench: t=%" PRIu64 " us: core states=0x%02" PRIx32 " conditions=0x%02" PRIx32
                    " lost=0x%" PRIx64 ", direct states=0x%02" PRIx32 " conditions=0x%02" PRIx32 " lost=0x%" PRIx64 "\n",
                    t_us, oc.states, oc.conditions, oc.lost, od.states, od.conditions, od.lost);
        }
        b->mismatches++;
    }
    if (b->stepped && (o->states != b->last.states)) {
        b->transitions++;
    }
    b->last = *o;
    b->stepped = true;
    b->last_step_us = t_us;
    b->steps++;
    if (backup) {
        b->backup_steps++;
    }
}

/* "(SEC.USEC) IFACE ID#HEX" -> fields; false if the line is not a classic data frame. */
static bool parse_line(const char *line, uint64_t *t_us, uint32_t *id, unsigned *flags, uint8_t *data, uint8_t *len)
{
    unsigned long long sec = 0, usec = 0;
    char hash[64];
    if (sscanf(line, " (%llu.%6llu) %*s %63s", &sec, &usec, hash) != 3) {
        return false;
    }
    char *p = strchr(hash, '#');
    if (p == NULL) {
        return false;
    }
    *p++ = '\0';
    char *end = NULL;
    const unsigned long v = strtoul(hash, &end, 16);
    if ((end == NULL) || (*end != '\0')) {
        return false;
    }
    *flags = (strlen(hash) > 3u) ? NODE_FRAME_EXT : 0u;
    *id = (uint32_t)v;
    if (*p == 'R') {
        *flags |= NODE_FRAME_RTR;
        *len = 0;
    } else {
        size_t n = strlen(p);
        if (((n % 2u) != 0u) || (n > 16u)) {
            return false;
        }
        for (size_t i = 0; i < n / 2u; i++) {
            unsigned byte = 0;
            if (sscanf(p + (2u * i), "%2x", &byte) != 1) {
                return false;
            }
            data[i] = (uint8_t)byte;
        }
        *len = (uint8_t)(n / 2u);
    }
    *t_us = ((uint64_t)sec * 1000000u) + (uint64_t)usec;
    return true;
}

static int run_log(bench_t *b, const char *path)
{
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        fprintf(stderr, "step_bench: %s: %s\n", path, strerror(errno));
        return 2;
    }
    if (landd_init(&b->core, &landd_spec, b->vehicle) != LANDD_OK) {
        fclose(f);
        return 2;
    }
    node_init(&node, &b->core, 0);
    mc_direct_init(&b->direct, b->core.param);
    b->stepped = false;
    char line[256];
    bool have_t0 = false;
    uint64_t t0 = 0;
    while (fgets(line, sizeof(line), f) != NULL) {
        uint64_t t;
        uint32_t id;
        unsigned flags;
        uint8_t data[8], len;
        if (!parse_line(line, &t, &id, &flags, data, &len)) {
            continue;
        }
        if (!have_t0) {
            t0 = t;
            have_t0 = true;
        }
        for (;;) { /* the backup timer, armed from the first frame until a step happens */
            const uint64_t due = (b->stepped ? b->last_step_us : t0) + LANDD_NODE_BACKUP_STEP_US;
            if (t < due) {
                break;
            }
            step(b, due, true);
        }
        b->frames++;
        node_frame_t nf = {t, id, (uint8_t)flags, len, {0}};
        memcpy(nf.data, data, len);
        if (node_handle_frame(&node, &nf)) {
            step(b, t, false);
        }
    }
    fclose(f);
    return 0;
}

int main(int argc, char **argv)
{
    static bench_t b;
    const char *vehicle = LANDD_DEFAULT_VEHICLE;
    b.impl = IMPL_CORE;
    int i = 1;
    for (; (i < argc) && (argv[i][0] == '-'); i++) {
        if ((strcmp(argv[i], "--vehicle") == 0) && (i + 1 < argc)) {
            vehicle = argv[++i];
        } else if ((strcmp(argv[i], "--impl") == 0) && (i + 1 < argc)) {
            const char *m = argv[++i];
            if (strcmp(m, "core") == 0) {
                b.impl = IMPL_CORE;
            } else if (strcmp(m, "direct") == 0) {
                b.impl = IMPL_DIRECT;
            } else if (strcmp(m, "check") == 0) {
                b.impl = IMPL_CHECK;
            } else {
                fprintf(stderr, "step_bench: --impl core|direct|check\n");
                return 2;
            }
        } else {
            fprintf(stderr, "usage: step_bench --vehicle NAME --impl core|direct|check LOG...\n");
            return 2;
        }
    }
    b.vehicle = landd_find_vehicle(&landd_spec, vehicle);
    if (b.vehicle == NULL) {
        fprintf(stderr, "step_bench: unknown vehicle '%s'\n", vehicle);
        return 2;
    }
    if ((b.impl != IMPL_CORE) && (strcmp(vehicle, "mc") != 0)) {
        fprintf(stderr, "step_bench: the hand-written detector is the multicopter's (--vehicle mc)\n");
        return 2;
    }
    if (i >= argc) {
        fprintf(stderr, "step_bench: no log given\n");
        return 2;
    }
    for (; i < argc; i++) {
        const int rc = run_log(&b, argv[i]);
        if (rc != 0) {
            return rc;
        }
    }
    printf("steps=%" PRIu64 " backup_steps=%" PRIu64 " frames=%" PRIu64 " transitions=%" PRIu64
           " mismatches=%" PRIu64 "\n",
           b.steps, b.backup_steps, b.frames, b.transitions, b.mismatches);
    return (b.mismatches != 0u) ? 1 : 0;
}
