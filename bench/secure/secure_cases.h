/*
 * The cases of the secured-set cost figures (bench/secure/run, bench/README.md figure 7),
 * shared by the host program (bench/secure/secure_bench.c, counted by callgrind) and the
 * Cortex-M4 image (bench/secure/secure_m4.c, counted by SysTick under QEMU -icount). Each
 * case is one extern function, so callgrind can collect it alone (--toggle-collect) and the
 * M4 image can time exactly its call.
 *
 * The node side is the spec's param_secure (param_secure_spec_config) over an in-memory key
 * slot; the sender's side (its signature of each request) is prepared outside every case.
 */
#ifndef BENCH_SECURE_CASES_H
#define BENCH_SECURE_CASES_H

#include <stdbool.h>

#define SB_SETS 16u /* secured sets per run: each a fresh freshness value */

/* The node's slot with the bench key (public, RFC 4493's: the cost does not depend on it). */
bool sb_init(void);
/* The sender's set request number i (0..) and its authentication frame; not a case. */
void sb_prepare(unsigned i);

/* The cases. */
bool sb_cmac(void);       /* one CMAC of the MAC input (15 bytes: one AES block) */
bool sb_key(void);        /* landd_cmac_init: round keys and subkeys, once at start-up */
bool sb_verify(void);     /* the node takes the prepared set request and its frame: served */
bool sb_sign_reply(void); /* the node signs the served set's reply: its authentication frame */
bool sb_replay(void);     /* the same set and frame again: refused (freshness) before any MAC */

#endif
