/* The flights the M4 step bench replays: a table generated from candump logs into build/
 * by bench/m4/gen_flights.py. */
#ifndef BENCH_M4_FLIGHTS_H
#define BENCH_M4_FLIGHTS_H

#include <stdint.h>

typedef struct {
    uint32_t t_us; /* from the log's first frame */
    uint32_t id;
    uint8_t flags; /* NODE_FRAME_EXT, NODE_FRAME_RTR */
    uint8_t len;
    uint8_t data[8];
} bench_frame_t;

typedef struct {
    const char *name;
    unsigned first, count; /* into bench_frames */
} bench_run_t;

extern const bench_frame_t bench_frames[];
extern const bench_run_t bench_runs[];
extern const unsigned bench_n_runs;

#endif
