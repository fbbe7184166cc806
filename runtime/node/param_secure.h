/*
 * Secured parameter sets, in the manner of AUTOSAR SecOC (docs/security.md): a set request
 * and its reply are each followed by an authentication frame carrying the key ID, the
 * truncated freshness value and the truncated AES-128-CMAC (landd_cmac.h). Gets stay open:
 * parameters are not secret, and a get changes nothing.
 *
 * Authentication frame (auth_id, 8 bytes at most, little endian):
 *   byte 0                 key ID
 *   bytes 1..fv_bytes      the freshness value's low fv_bytes bytes
 *   then mac_bytes         the CMAC's leading bytes
 * MAC input: the secured frame's CAN ID (2 bytes), key ID, its 8 payload bytes, the full
 * 32-bit freshness value (4 bytes): one CMAC block. The CAN ID enters as the data ID, so a
 * request's MAC cannot pass as a reply's, nor one frame's as another's.
 *
 * Freshness: one 32-bit counter per secured frame and direction. The receiver rebuilds the
 * full value from the truncated bits as SecOC does (the last accepted value's high bits,
 * one more when the low bits are not ahead), accepts it only ahead of the last accepted one
 * by at most `window`, and never past 2^32 - 1 (a counter that would wrap: the key must be
 * rotated). A frame is refused before any MAC is computed when its freshness cannot be new.
 * The last accepted request value is saved (secure store, below) before the set is judged,
 * so a replay after a restart is refused as one before. The node's reply counter is
 * reserved ahead in blocks of PARAM_SECURE_TX_BLOCK: a power cut skips values, never
 * reuses one.
 *
 * A set request is held until its authentication frame comes (within
 * PARAM_SECURE_PAIR_US); a verified one is served by the node loop as an unsecured set was.
 * Every refusal is counted by cause and nothing refused is judged, applied or saved: a
 * frame that fails is dropped without a reply (SecOC discards), except with no key, where
 * the node replies no_key so the tool can say why.
 *
 * Secure store: the key slot and the counters, a self-checking blob the port keeps apart
 * from the parameter store (never sent on the bus):
 *   "LDSK" | version u16 | key_id u8 | have_key u8 | key[16] | rx_last u32 | tx_reserved u32 | CRC-32
 */
#ifndef LANDD_PARAM_SECURE_H
#define LANDD_PARAM_SECURE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "landd_cmac.h"
#include "landd_param_proto.h"
#include "node_port.h"

#ifdef __cplusplus
extern "C" {
#endif

/* LANDD_SECURE_SETS, a build's own statement (the firmware's FW_SECURE, mk/firmware.mk): 1 =
 * this build secures sets, 0 = it leaves their code out (the node loop's secured path,
 * param_secure, the CMAC; what bench/secure/run's flash row measures). It must agree with the
 * spec (LANDD_PP_SECURED, spec/frames.yaml param_protocol.secure): an edited spec never makes
 * a flight image accept unsigned sets, nor one built to secure them come out without it.
 * Not given: the code is built and secures sets where a port attaches it. */
#if defined(LANDD_SECURE_SETS)
#if (LANDD_SECURE_SETS != 0) && (LANDD_SECURE_SETS != 1)
#error "LANDD_SECURE_SETS must be 0 or 1"
#elif (LANDD_SECURE_SETS == 1) && !LANDD_PP_SECURED
#error "LANDD_SECURE_SETS=1 but the spec does not secure sets (spec/frames.yaml param_protocol.secure): add it, or build with LANDD_SECURE_SETS=0 (FW_SECURE=0)"
#elif (LANDD_SECURE_SETS == 0) && LANDD_PP_SECURED
#error "LANDD_SECURE_SETS=0 but the spec secures sets (spec/frames.yaml param_protocol.secure): a build without their code would serve sets unsigned; remove the spec's secure block, or build with LANDD_SECURE_SETS=1"
#endif
#define PARAM_SECURE_CODE LANDD_SECURE_SETS
#else
#define PARAM_SECURE_CODE 1
#endif

#define PARAM_SECURE_PAIR_US 100000u /* a set's authentication frame follows within 100 ms */
/* Freshness values reserved per secure store write (replies, each secured output). A port
 * may set its own (a flash port trades values skipped at a reset against erase cycles); it
 * must stay within the receivers' windows, as a reset skips up to a block. */
#ifndef PARAM_SECURE_TX_BLOCK
#define PARAM_SECURE_TX_BLOCK 64u
#endif
#define PARAM_SECURE_VERSION 1u
#define PARAM_SECURE_BLOB_LEN 36u
#define PARAM_SECURE_MAC_MSG_LEN 15u
#define PARAM_SECURE_MAX_OUT 8u      /* secured output frames (generator/frames.py MAX_SECURE_OUT) */
#define PARAM_SECURE_VERSION_OUT 2u  /* the blob with output reserves: written only when outputs are secured */
#define PARAM_SECURE_BLOB_MAX (PARAM_SECURE_BLOB_LEN + 1u + (4u * PARAM_SECURE_MAX_OUT))

/* One secured frame's layout (gen/landd_param_proto.h LANDD_PP_SECURE_*). */
typedef struct {
    uint32_t auth_id;  /* the authentication frame's CAN ID */
    uint8_t key_id;
    uint8_t fv_bytes;  /* 1..4 */
    uint8_t mac_bytes; /* 3..7, with 1 + fv_bytes + mac_bytes <= 8 */
    uint32_t window;   /* how far ahead of the last accepted value a request may be */
} param_secure_layout_t;

/* A secured output frame (spec/frames.yaml frames.<name>.secure, gen/landd_frames.h
 * LANDD_SECURE_OUT_TABLE): in_frame puts the authentication bytes after the dlc payload
 * bytes in the frame itself, else they go in a frame of their own on lay.auth_id. */
typedef struct {
    uint32_t frame_id;
    param_secure_layout_t lay;
    bool in_frame;
    uint8_t dlc; /* the payload's length, without the authentication bytes */
} param_secure_out_t;

typedef struct {
    uint32_t request_id;
    uint32_t reply_id;
    param_secure_layout_t request;
    param_secure_layout_t reply;
    const param_secure_out_t *out; /* the secured outputs, n_out of them (0: none) */
    uint8_t n_out;
} param_secure_config_t;

typedef enum {
    PARAM_SECURE_REFUSED_MAC = 0,   /* wrong key or a changed bit */
    PARAM_SECURE_REFUSED_FRESHNESS, /* replayed, too far ahead, or a counter at its end */
    PARAM_SECURE_REFUSED_NO_KEY,    /* no key provisioned, or another key ID */
    PARAM_SECURE_REFUSED_LAYOUT,    /* wrong length, an authentication frame alone or late */
    PARAM_SECURE_REFUSED_STORE,     /* the counters could not be saved: nothing done */
    PARAM_SECURE_N_CAUSES
} param_secure_cause_t;

typedef struct {
    bool have_key;
    uint8_t key_id;
    uint8_t key[LANDD_AES_KEY_LEN];
    uint32_t rx_last;     /* last accepted request freshness (0: none yet; the first is 1) */
    uint32_t tx_reserved; /* reply values below this may have been used */
    uint8_t n_out;        /* secured outputs with a reserve below (0: a version 1 blob) */
    uint32_t out_reserved[PARAM_SECURE_MAX_OUT]; /* per secured output, as tx_reserved */
} param_secure_slot_t;

/* The secure store through the port: load returns the length, 0 when there is none, < 0
 * when unreadable; save replaces it atomically (0 once durable). */
typedef struct {
    void *ctx;
    long (*load)(void *ctx, uint8_t *buf, size_t cap);
    int (*save)(void *ctx, const uint8_t *blob, size_t len);
} param_secure_port_t;

typedef struct {
    const param_secure_config_t *cfg;
    const param_secure_port_t *port;
    param_secure_slot_t slot;
    uint32_t tx_next;
    landd_cmac_key_t cmac;
    bool pending;
    bool answered;     /* held was refused for no key: its frame is taken, not counted again */
    node_frame_t held; /* the set request awaiting its authentication frame */
    uint32_t accepted;
    uint32_t refused[PARAM_SECURE_N_CAUSES];
    uint32_t out_next[PARAM_SECURE_MAX_OUT]; /* each secured output's next freshness value */
    uint32_t out_signed;                     /* secured outputs sent with their MAC */
    uint32_t out_unsigned[PARAM_SECURE_N_CAUSES]; /* ... sent without one, by cause (no_key, store) */
} param_secure_t;

typedef enum {
    PARAM_SECURE_OUT_PLAIN = 0, /* not a secured output: send it as it is */
    PARAM_SECURE_OUT_SIGNED,    /* in_frame: the frame now carries its authentication bytes */
    PARAM_SECURE_OUT_FOLLOWED,  /* send the frame, then *auth */
    PARAM_SECURE_OUT_UNSIGNED   /* secured but no MAC could be made (no key, store): the frame
                                 * goes out without authentication bytes and no auth frame
                                 * follows, so a verifying consumer refuses it (counted) */
} param_secure_out_verdict_t;

typedef enum {
    PARAM_SECURE_PASS = 0, /* not a secured frame: the loop handles f as it would unsecured */
    PARAM_SECURE_HELD,     /* taken (held or refused and counted): nothing to do */
    PARAM_SECURE_SERVE,    /* *out is a verified set request: serve it */
    PARAM_SECURE_REPLY     /* *out is a reply to send as it is (no_key) */
} param_secure_verdict_t;

#if LANDD_PP_SECURED
/* The spec's secured sets (spec/frames.yaml param_protocol.secure, gen/landd_param_proto.h):
 * what a port passes to param_secure_init, defined once here for every port. */
extern const param_secure_config_t param_secure_spec_config;
#endif

/* Loads the slot through port (NULL: none, no key). False when there is no usable key:
 * the node must say so at start-up (it then refuses every set). hw: a hardware AES unit or NULL. */
bool param_secure_init(param_secure_t *s, const param_secure_config_t *cfg, const param_secure_port_t *port,
                       const landd_aes_hw_t *hw);

/* Judges one received frame (see the header comment). no_key_status is the reply status
 * for a set refused without a key. */
param_secure_verdict_t param_secure_frame(param_secure_t *s, const node_frame_t *f, uint8_t no_key_status,
                                          node_frame_t *out);

/* The authentication frame of reply (a served set's); false, nothing to send, when no value
 * is reserved (cannot happen after PARAM_SECURE_SERVE, which reserves one). */
bool param_secure_sign_reply(param_secure_t *s, const node_frame_t *reply, node_frame_t *auth);

/* A secured output frame (f, as node_step() built it) about to be sent: signs it with the
 * frame's own freshness counter, reserved ahead in blocks of PARAM_SECURE_TX_BLOCK in the
 * secure store (a power cut skips values, never reuses one). See the verdicts. */
param_secure_out_verdict_t param_secure_sign_output(param_secure_t *s, node_frame_t *f, node_frame_t *auth);

/* The slot's blob length: PARAM_SECURE_BLOB_LEN (version 1) without output reserves, else
 * PARAM_SECURE_BLOB_LEN + 1 + 4 * n_out (version 2: n_out and the reserves before the CRC). */
size_t param_secure_blob_len(const param_secure_slot_t *slot);

/* The slot as a blob (param_secure_blob_len bytes), and back: false when damaged. */
void param_secure_encode(const param_secure_slot_t *slot, uint8_t blob[PARAM_SECURE_BLOB_MAX]);
bool param_secure_decode(const uint8_t *blob, size_t len, param_secure_slot_t *slot);

/* Shared with senders (tests, tools): the authentication frame of frame f under freshness
 * fv and key, with layout lay. */
void param_secure_sign(const landd_cmac_key_t *key, const param_secure_layout_t *lay, const node_frame_t *f,
                       uint32_t fv, node_frame_t *auth);

const char *param_secure_cause_name(param_secure_cause_t c);

#ifdef __cplusplus
}
#endif

#endif /* LANDD_PARAM_SECURE_H */
