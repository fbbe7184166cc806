/* landd E2E protection: see the design notes in landd_e2e.h. */
#include "landd_e2e.h"

#include <stddef.h>

#define CRC8_J1850_POLY 0x1Du
#define CRC8_J1850_INIT 0xFFu
#define CRC8_J1850_XOR 0xFFu
#define COUNTER_MASK 0x0Fu
#define BITS_PER_BYTE 8u
#define TOP_BIT 0x80u

uint8_t landd_crc8_j1850(uint8_t crc, const uint8_t *data, unsigned len)
{
    uint8_t c = crc;
    for (unsigned i = 0; (data != NULL) && (i < len); i++) {
        c ^= data[i];
        for (unsigned b = 0; b < BITS_PER_BYTE; b++) {
            const bool top = (c & TOP_BIT) != 0u;
            c = (uint8_t)(c << 1u);
            if (top) {
                c ^= (uint8_t)CRC8_J1850_POLY;
            }
        }
    }
    return c;
}

static bool config_ok(const landd_e2e_config_t *cfg)
{
    return (cfg != NULL) && (cfg->len >= 2u) && (cfg->len <= LANDD_E2E_MAX_LEN) && (cfg->crc_byte < cfg->len) &&
           (cfg->counter_byte < cfg->len) && (cfg->counter_byte != cfg->crc_byte) &&
           ((cfg->counter_shift == 0u) || (cfg->counter_shift == 4u)) && (cfg->max_delta >= 1u) &&
           (cfg->max_delta < LANDD_E2E_COUNTER_MODULO);
}

uint8_t landd_e2e_crc(const landd_e2e_config_t *cfg, const uint8_t *data)
{
    const uint8_t id[2] = {(uint8_t)(cfg->data_id & 0xFFu), (uint8_t)(cfg->data_id >> BITS_PER_BYTE)};
    uint8_t crc = landd_crc8_j1850(CRC8_J1850_INIT, id, 2u);
    for (unsigned i = 0; i < cfg->len; i++) {
        if (i != cfg->crc_byte) {
            crc = landd_crc8_j1850(crc, &data[i], 1u);
        }
    }
    return (uint8_t)(crc ^ CRC8_J1850_XOR);
}

static uint8_t counter_of(const landd_e2e_config_t *cfg, const uint8_t *data)
{
    return (uint8_t)((data[cfg->counter_byte] >> cfg->counter_shift) & COUNTER_MASK);
}

landd_e2e_status_t landd_e2e_protect(const landd_e2e_config_t *cfg, uint8_t counter, uint8_t *data)
{
    if (!config_ok(cfg) || (data == NULL)) {
        return LANDD_E2E_ERR_ARG;
    }
    const uint8_t c = (uint8_t)(counter % LANDD_E2E_COUNTER_MODULO);
    const uint8_t keep = (uint8_t)~(uint8_t)(COUNTER_MASK << cfg->counter_shift);
    data[cfg->counter_byte] = (uint8_t)((data[cfg->counter_byte] & keep) | (uint8_t)(c << cfg->counter_shift));
    data[cfg->crc_byte] = landd_e2e_crc(cfg, data);
    return LANDD_E2E_OK;
}

/* Counts from a to b, modulo the counter's range. */
static unsigned delta(uint8_t a, uint8_t b)
{
    return ((unsigned)b + LANDD_E2E_COUNTER_MODULO - (unsigned)a) % LANDD_E2E_COUNTER_MODULO;
}

landd_e2e_status_t landd_e2e_check(const landd_e2e_config_t *cfg, const landd_e2e_state_t *st, const uint8_t *data,
                                   uint8_t len)
{
    landd_e2e_status_t status = LANDD_E2E_ERR_ARG;
    if (config_ok(cfg) && (st != NULL) && (data != NULL) && (len == cfg->len)) {
        const uint8_t c = counter_of(cfg, data);
        if (data[cfg->crc_byte] != landd_e2e_crc(cfg, data)) {
            status = LANDD_E2E_WRONG_CRC;
        } else if (c >= LANDD_E2E_COUNTER_MODULO) {
            status = LANDD_E2E_BAD_COUNTER;
        } else if (!st->seen) {
            status = LANDD_E2E_INITIAL;
        } else {
            const unsigned d = delta(st->last, c);
            if (d == 0u) {
                status = LANDD_E2E_REPEATED;
            } else if (d == 1u) {
                status = LANDD_E2E_OK;
            } else if (d <= cfg->max_delta) {
                status = LANDD_E2E_OK_SOME_LOST;
            } else {
                status = LANDD_E2E_WRONG_SEQUENCE;
            }
        }
    }
    return status;
}

unsigned landd_e2e_lost(const landd_e2e_config_t *cfg, const landd_e2e_state_t *st, const uint8_t *data,
                        landd_e2e_status_t status)
{
    unsigned lost = 0u;
    if ((status == LANDD_E2E_OK_SOME_LOST) && config_ok(cfg) && (st != NULL) && (data != NULL) && st->seen) {
        lost = delta(st->last, counter_of(cfg, data)) - 1u;
    }
    return lost;
}

bool landd_e2e_accepted(landd_e2e_status_t status)
{
    return (status == LANDD_E2E_OK) || (status == LANDD_E2E_OK_SOME_LOST) || (status == LANDD_E2E_INITIAL);
}

void landd_e2e_update(const landd_e2e_config_t *cfg, landd_e2e_state_t *st, const uint8_t *data,
                      landd_e2e_status_t status)
{
    if (!config_ok(cfg) || (st == NULL) || (data == NULL)) {
        return;
    }
    if (landd_e2e_accepted(status)) {
        st->seen = true;
        st->last = counter_of(cfg, data);
    }
    /* Anything refused: nothing is learnt from the frame (landd_e2e.h). */
}

void landd_e2e_reset(landd_e2e_state_t *st)
{
    if (st != NULL) {
        st->seen = false;
        st->last = 0u;
    }
}
