/* The state invariants the core and node fuzz targets both assert after every step. */
#ifndef FUZZ_STATES_H
#define FUZZ_STATES_H

#include <stdint.h>
#include <stdlib.h>

#include "fuzz_chain.h"

/* Since when landed has held without a break, as the disarm invariant needs it. */
typedef struct {
    int valid;
    uint64_t since_us;
} fuzz_landed_t;

/* Aborts unless each state of the spec's chain holds only within the one before it; then
 * tracks landed (restarted after a clock fault, as the core restarts its timers).
 * Returns whether landed holds. */
static inline int fuzz_check_states(const fuzz_chain_t *chain, uint32_t states, fuzz_landed_t *l, uint64_t now_us,
                                    int backwards)
{
    for (unsigned k = 1; k < chain->n; k++) {
        if (((states & chain->bits[k]) != 0u) && ((states & chain->bits[k - 1u]) == 0u)) {
            abort();
        }
    }
    const int landed = (states & LANDD_STATE_LANDED) != 0u;
    if (!landed) {
        l->valid = 0;
    } else if (!l->valid || backwards) {
        l->valid = 1;
        l->since_us = now_us;
    }
    return landed;
}

#endif
