/*
 * libFuzzer target: the E2E receiver (runtime/core/landd_e2e.c) fed any sequence of
 * frames: protected ones (with any counter, from the right or another data ID) that
 * the input then corrupts, repeats or reorders at will, and raw ones.
 * Input: a configuration (max_delta, counter position), then records: an opcode byte,
 * 0 protect a new frame (counter byte, fill byte) and send it, 1 resend one of the last
 * 8 sent, 2 flip a bit of the last one and send it, 3 send 8 raw bytes.
 * Invariants, beyond "no crash":
 *   - check never changes the state (it is const, and a copy is compared anyway);
 *   - an accepted frame has the CRC of this data ID, a counter below 15, and (unless it
 *     is the first) a counter 1..max_delta after the last accepted one;
 *   - a frame identical to the last accepted one is never accepted again;
 *   - refused frames never move the state.
 */
#include <stdlib.h>
#include <string.h>

#include "fuzz_input.h"
#include "landd_e2e.h"

#define check(cond) ((cond) ? (void)0 : abort())
#define LEN 8u
#define HISTORY 8u

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void receive(const landd_e2e_config_t *cfg, landd_e2e_state_t *st, const uint8_t *f, uint8_t *last_ok,
                    int *have_last)
{
    const landd_e2e_state_t before = *st;
    const landd_e2e_status_t s = landd_e2e_check(cfg, st, f, LEN);
    check(memcmp(&before, st, sizeof(before)) == 0);
    landd_e2e_update(cfg, st, f, s);
    if (!landd_e2e_accepted(s)) {
        check(memcmp(&before, st, sizeof(before)) == 0);
        return;
    }
    const uint8_t c = (uint8_t)((f[cfg->counter_byte] >> cfg->counter_shift) & 0x0Fu);
    check(f[cfg->crc_byte] == landd_e2e_crc(cfg, f));
    check(c < LANDD_E2E_COUNTER_MODULO);
    if (before.seen) {
        const unsigned d = ((unsigned)c + 15u - before.last) % 15u;
        check((d >= 1u) && (d <= cfg->max_delta));
        check(!*have_last || (memcmp(last_ok, f, LEN) != 0));
    } else {
        check(s == LANDD_E2E_INITIAL);
    }
    memcpy(last_ok, f, LEN);
    *have_last = 1;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_in_t in = {data, size};
    landd_e2e_config_t cfg = {0x0A0Bu, LEN, 7u, 0u, 0u, 1u};
    cfg.max_delta = (uint8_t)(1u + (take_u8(&in) % 14u));
    cfg.counter_shift = ((take_u8(&in) & 1u) != 0u) ? 4u : 0u;
    landd_e2e_config_t other = cfg;
    other.data_id = 0x0A0Cu;
    landd_e2e_state_t st;
    landd_e2e_reset(&st);
    uint8_t sent[HISTORY][LEN];
    memset(sent, 0, sizeof(sent));
    unsigned n_sent = 0;
    uint8_t last_ok[LEN] = {0};
    int have_last = 0;
    while (fuzz_more(&in)) {
        uint8_t f[LEN] = {0};
        switch (take_u8(&in) % 4u) {
        case 0: {
            const uint8_t counter = take_u8(&in);
            const uint8_t fill = take_u8(&in);
            for (unsigned i = 0; i < LEN; i++) {
                f[i] = (uint8_t)(fill + i);
            }
            const landd_e2e_config_t *who = ((counter & 0x80u) != 0u) ? &other : &cfg;
            check(landd_e2e_protect(who, (uint8_t)(counter & 0x7Fu), f) == LANDD_E2E_OK);
            break;
        }
        case 1:
            if (n_sent == 0u) {
                continue;
            }
            memcpy(f, sent[(n_sent - 1u - (take_u8(&in) % (n_sent < HISTORY ? n_sent : HISTORY))) % HISTORY], LEN);
            break;
        case 2: {
            memcpy(f, sent[(n_sent + HISTORY - 1u) % HISTORY], LEN);
            const uint8_t b = take_u8(&in);
            f[(b >> 3) % LEN] ^= (uint8_t)(1u << (b & 7u));
            break;
        }
        default:
            take_bytes(&in, f, LEN);
            break;
        }
        memcpy(sent[n_sent % HISTORY], f, LEN);
        n_sent++;
        receive(&cfg, &st, f, last_ok, &have_last);
    }
    return 0;
}
