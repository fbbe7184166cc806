/*
 * landd E2E: end-to-end protection of a CAN frame, in the manner of AUTOSAR E2E
 * Profile 1 (variant "both data ID bytes"): a 4-bit rolling counter and a CRC-8 SAE
 * J1850 (polynomial 0x1D, initial value 0xFF, final XOR 0xFF) over the two bytes of a
 * 16-bit data ID (low byte first) and every payload byte except the CRC's own.
 * Written from the profile's published behaviour, not from any implementation of it.
 *
 * Design notes
 * ------------
 * - The data ID is never sent: it enters the CRC only. A frame of another data ID (a
 *   frame put under the wrong CAN ID, or a sender mixed up) fails the CRC like a
 *   corrupted one, so the receiver cannot tell the two apart and needs not.
 * - The counter runs 0..14 and wraps to 0 (15 is never sent, as in Profile 1).
 * - The receiver's decision and its state are apart: landd_e2e_check() only reads the
 *   state and says what the frame is; landd_e2e_update() moves the state, and only for
 *   a frame that check accepted. A refused frame teaches the receiver nothing, so no
 *   sequence of replayed or corrupted frames can make it expect a different counter.
 * - Accepted: the counter 1..max_delta after the last accepted one (OK, OK_SOME_LOST).
 *   Refused: the same (REPEATED), or any other step, which is a counter going backwards
 *   (a frame reordered or replayed) or too many frames lost (WRONG_SEQUENCE). So a
 *   replay of any of the last 15 - max_delta accepted frames is always refused; with a
 *   4-bit counter nothing older can be told from new, as in the profile itself.
 * - After a loss of more than max_delta frames the sender's counter comes round to the
 *   accepted window again within one cycle: at most 15 - max_delta frames are refused
 *   (140 ms at 100 Hz with max_delta 1); no frame is believed on trust to get back in step.
 * - No malloc, no OS calls, no global state.
 */
#ifndef LANDD_E2E_H
#define LANDD_E2E_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define LANDD_E2E_COUNTER_MODULO 15u /* counter values 0..14 */
#define LANDD_E2E_COUNTER_BITS 4u
#define LANDD_E2E_MAX_LEN 64u        /* CAN FD payload bytes */

typedef struct {
    uint16_t data_id;
    uint8_t len;           /* payload bytes (the frame's DLC) */
    uint8_t crc_byte;      /* byte index of the CRC */
    uint8_t counter_byte;  /* byte index of the counter nibble */
    uint8_t counter_shift; /* 0: low nibble, 4: high nibble */
    uint8_t max_delta;     /* largest counter step still accepted (1: no frame may be lost) */
} landd_e2e_config_t;

typedef enum {
    LANDD_E2E_OK = 0,         /* the next counter: accepted */
    LANDD_E2E_OK_SOME_LOST,   /* 2..max_delta counts on: accepted, frames were lost */
    LANDD_E2E_INITIAL,        /* the first frame since start: accepted, counter taken as is */
    LANDD_E2E_REPEATED,       /* the same counter as the last accepted: refused */
    LANDD_E2E_WRONG_SEQUENCE, /* too many lost, or backwards (reordered, replayed): refused */
    LANDD_E2E_WRONG_CRC,      /* corrupted, or protected with another data ID: refused */
    LANDD_E2E_BAD_COUNTER,    /* counter 15, never sent: refused */
    LANDD_E2E_ERR_ARG         /* wrong length, null pointer, bad configuration: refused */
} landd_e2e_status_t;

/* Receiver state; zero it (or call landd_e2e_reset) before the first frame. */
typedef struct {
    bool seen;    /* a frame was accepted since the reset */
    uint8_t last; /* the counter of the last accepted frame */
} landd_e2e_state_t;

/* CRC-8 SAE J1850 of data[0, len) continuing from crc (start with 0xFF, XOR 0xFF at the end). */
uint8_t landd_crc8_j1850(uint8_t crc, const uint8_t *data, unsigned len);

/* The frame's CRC as the profile computes it (data ID, then the payload without the CRC byte). */
uint8_t landd_e2e_crc(const landd_e2e_config_t *cfg, const uint8_t *data);

/* Sender: writes counter (mod 15) and then the CRC into data[0, cfg->len). */
landd_e2e_status_t landd_e2e_protect(const landd_e2e_config_t *cfg, uint8_t counter, uint8_t *data);

/* Receiver, step 1: what the frame is, given the state. Changes nothing. */
landd_e2e_status_t landd_e2e_check(const landd_e2e_config_t *cfg, const landd_e2e_state_t *st, const uint8_t *data,
                                   uint8_t len);

/* Receiver, step 2: moves the state for the frame check judged (status is what it returned). */
void landd_e2e_update(const landd_e2e_config_t *cfg, landd_e2e_state_t *st, const uint8_t *data,
                      landd_e2e_status_t status);

/* How many frames the counter shows missing before this one: step - 1 for OK_SOME_LOST,
 * else 0. Reads the state as check() left it: call it before landd_e2e_update(). */
unsigned landd_e2e_lost(const landd_e2e_config_t *cfg, const landd_e2e_state_t *st, const uint8_t *data,
                        landd_e2e_status_t status);

/* Whether a status lets the frame's data through. */
bool landd_e2e_accepted(landd_e2e_status_t status);

void landd_e2e_reset(landd_e2e_state_t *st);

#ifdef __cplusplus
}
#endif
#endif /* LANDD_E2E_H */
