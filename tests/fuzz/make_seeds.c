/*
 * make_seeds: seed corpora for the fuzz targets from a real flight, i.e. a `candump -l`
 * log as landtools/flight.py writes it (`landtools flight log --scenario normal`).
 *   make_seeds LOG OUTDIR  ->  OUTDIR/{unpack,core,node}/seed-*
 * unpack: each input frame as it appears in the log (first, middle and last of each ID).
 * node:   the whole flight in the node target's script language: every WINDOW_US, the
 *         latest frame of each ID, then a run of WINDOW_US / 10 ms repeating them.
 * core:   the same flight as group writes of the decoded values (exact floats) and runs.
 * Compressing the flight so keeps a seed a few kB (libFuzzer mutates short inputs
 * fast) while it still takes the detector through take-off, landing and disarm.
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "landd_frames.h"

#define WINDOW_US 250000u
#define RUN_STEP_US 10000u
#define MAX_SEED 65536u
#define MAX_FRAMES 100000u

typedef struct {
    uint64_t t_us;
    uint32_t id;
    uint8_t len;
    uint8_t data[8];
} rec_t;

static rec_t recs[MAX_FRAMES];

typedef struct {
    uint8_t b[MAX_SEED];
    size_t n;
} buf_t;

static void put(buf_t *s, uint8_t v)
{
    if (s->n >= MAX_SEED) {
        fprintf(stderr, "make_seeds: seed longer than %u bytes\n", MAX_SEED);
        exit(1);
    }
    s->b[s->n++] = v;
}

static void save(const char *dir, const char *sub, const char *name, const uint8_t *b, size_t n)
{
    char path[4096];
    snprintf(path, sizeof(path), "%s/%s", dir, sub);
    (void)mkdir(path, 0777);
    snprintf(path, sizeof(path), "%s/%s/%s", dir, sub, name);
    FILE *f = fopen(path, "wb");
    if ((f == NULL) || (fwrite(b, 1, n, f) != n) || (fclose(f) != 0)) {
        perror(path);
        exit(1);
    }
}

static size_t load(const char *path)
{
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        perror(path);
        exit(1);
    }
    char line[256];
    size_t n = 0;
    while ((fgets(line, sizeof(line), f) != NULL) && (n < MAX_FRAMES)) {
        double t = 0;
        char iface[32], frame[64];
        if ((line[0] != '(') || (sscanf(line, "(%lf) %31s %63s", &t, iface, frame) != 3)) {
            continue;
        }
        char *hash = strchr(frame, '#');
        if (hash == NULL) {
            continue;
        }
        *hash = '\0';
        rec_t *r = &recs[n];
        r->t_us = (uint64_t)(t * 1e6 + 0.5);
        r->id = (uint32_t)strtoul(frame, NULL, 16);
        const char *hex = hash + 1;
        r->len = 0;
        while ((hex[0] != '\0') && (hex[1] != '\0') && (r->len < 8u)) {
            char two[3] = {hex[0], hex[1], '\0'};
            r->data[r->len++] = (uint8_t)strtoul(two, NULL, 16);
            hex += 2;
        }
        n++;
    }
    fclose(f);
    return n;
}

static void put_float(buf_t *s, float v)
{
    uint8_t b[4];
    memcpy(b, &v, sizeof(b));
    put(s, 0x0f); /* take_float: raw bits follow */
    for (unsigned i = 0; i < 4u; i++) {
        put(s, b[i]);
    }
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: make_seeds LOG OUTDIR\n");
        return 2;
    }
    const size_t n = load(argv[1]);
    if (n == 0u) {
        fprintf(stderr, "make_seeds: no frames in %s\n", argv[1]);
        return 1;
    }
    (void)mkdir(argv[2], 0777);

    /* unpack: first, middle and last of each input frame */
    for (unsigned f = 0; f < LANDD_N_FRAMES; f++) {
        size_t idx[MAX_FRAMES / 4];
        size_t k = 0;
        for (size_t i = 0; (i < n) && (k < MAX_FRAMES / 4); i++) {
            if (landd_frame_lookup(recs[i].id, false) == (int)f) {
                idx[k++] = i;
            }
        }
        const size_t pick[3] = {0, k / 2, (k > 0) ? k - 1 : 0};
        for (unsigned p = 0; (p < 3u) && (k > 0); p++) {
            const rec_t *r = &recs[idx[pick[p]]];
            uint8_t b[10] = {(uint8_t)f, r->len};
            memcpy(b + 2, r->data, r->len);
            char name[64];
            snprintf(name, sizeof(name), "seed-%s-%u", landd_frames[f].name, p);
            save(argv[2], "unpack", name, b, 2u + r->len);
        }
    }

    /* node and core: the flight, window by window */
    for (unsigned vehicle = 0; vehicle < landd_spec.n_vehicles; vehicle++) {
        static buf_t node, core;
        node.n = core.n = 0;
        put(&node, (uint8_t)vehicle);
        put(&core, (uint8_t)vehicle);
        size_t i = 0;
        uint64_t window_end = recs[0].t_us + WINDOW_US;
        while (i < n) {
            int latest[LANDD_N_FRAMES];
            for (unsigned f = 0; f < LANDD_N_FRAMES; f++) {
                latest[f] = -1;
            }
            for (; (i < n) && (recs[i].t_us < window_end); i++) {
                const int f = landd_frame_lookup(recs[i].id, false);
                if (f >= 0) {
                    latest[f] = (int)i;
                }
            }
            for (unsigned f = 0; f < LANDD_N_FRAMES; f++) {
                if (latest[f] < 0) {
                    continue;
                }
                const rec_t *r = &recs[latest[f]];
                put(&node, 0); /* a frame */
                put(&node, 0); /* standard, data */
                put(&node, (uint8_t)(r->id & 0xffu));
                put(&node, (uint8_t)(r->id >> 8));
                put(&node, r->len);
                for (unsigned b = 0; b < 8u; b++) {
                    put(&node, (b < r->len) ? r->data[b] : 0u);
                }
                put(&node, 0); /* no delay */
                float v[LANDD_FRAMES_MAX_VALUES];
                if (landd_frame_unpack(f, r->data, r->len, v, NULL) == LANDD_CODEC_OK) {
                    put(&core, 0); /* a group write */
                    put(&core, (uint8_t)landd_frames[f].group);
                    for (unsigned k = 0; k < landd_frames[f].n_fields; k++) {
                        put_float(&core, v[k]);
                    }
                }
            }
            put(&node, 1); /* a run over the window */
            put(&node, (uint8_t)(WINDOW_US / RUN_STEP_US));
            put(&core, 3);
            put(&core, (uint8_t)(WINDOW_US / RUN_STEP_US));
            window_end += WINDOW_US;
        }
        char name[64];
        snprintf(name, sizeof(name), "seed-flight-%s", landd_spec.vehicles[vehicle]->name);
        save(argv[2], "node", name, node.b, node.n);
        save(argv[2], "core", name, core.b, core.n);
        printf("make_seeds: %s: node %zu bytes, core %zu bytes\n", name, node.n, core.n);
    }
    return 0;
}
