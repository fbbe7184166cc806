/* Secured parameter sets: see param_secure.h. */
#include "param_secure.h"

#include <string.h>

#include "landd_frames.h"
#include "landd_param_proto.h"
#include "param_blob.h"

#if LANDD_N_SECURE_OUT > PARAM_SECURE_MAX_OUT
#error "spec/frames.yaml secures more output frames than PARAM_SECURE_MAX_OUT"
#endif

#if LANDD_PP_SECURED
#if LANDD_N_SECURE_OUT > 0
static const param_secure_out_t secure_out[LANDD_N_SECURE_OUT] = LANDD_SECURE_OUT_TABLE;
#define SECURE_OUT secure_out
#else
#define SECURE_OUT NULL
#endif
const param_secure_config_t param_secure_spec_config = {
    LANDD_PP_REQUEST_ID,
    LANDD_PP_REPLY_ID,
    {LANDD_PP_SECURE_SET_REQUEST_AUTH_ID, LANDD_PP_SECURE_SET_REQUEST_KEY_ID, LANDD_PP_SECURE_SET_REQUEST_FV_BYTES,
     LANDD_PP_SECURE_SET_REQUEST_MAC_BYTES, LANDD_PP_SECURE_SET_REQUEST_WINDOW},
    {LANDD_PP_SECURE_SET_REPLY_AUTH_ID, LANDD_PP_SECURE_SET_REPLY_KEY_ID, LANDD_PP_SECURE_SET_REPLY_FV_BYTES,
     LANDD_PP_SECURE_SET_REPLY_MAC_BYTES, LANDD_PP_SECURE_SET_REPLY_WINDOW},
    SECURE_OUT,
    (uint8_t)LANDD_N_SECURE_OUT};
#endif

#define SECURE_MAGIC_LEN 4u
#define OP_SET_BYTE 0u       /* the request's op byte */
#define FV_MAX 0xFFFFFFFFu

static const uint8_t secure_magic[SECURE_MAGIC_LEN] = {(uint8_t)'L', (uint8_t)'D', (uint8_t)'S', (uint8_t)'K'};

static void put_u32(uint8_t *p, uint32_t v)
{
    for (unsigned i = 0u; i < 4u; i++) {
        p[i] = (uint8_t)(v >> (8u * i));
    }
}

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

#define SECURE_HEAD_LEN 32u /* everything of a version 1 blob before its CRC */

size_t param_secure_blob_len(const param_secure_slot_t *slot)
{
    size_t len = PARAM_SECURE_BLOB_LEN;
    if (slot->n_out > 0u) {
        const size_t n = (slot->n_out > PARAM_SECURE_MAX_OUT) ? (size_t)PARAM_SECURE_MAX_OUT : (size_t)slot->n_out;
        len += 1u + (4u * n);
    }
    return len;
}

void param_secure_encode(const param_secure_slot_t *slot, uint8_t blob[PARAM_SECURE_BLOB_MAX])
{
    const size_t len = param_secure_blob_len(slot);
    (void)memcpy(blob, secure_magic, SECURE_MAGIC_LEN);
    /* version 1 stays the blob of a node without secured outputs, byte for byte */
    blob[4] = (uint8_t)((len == PARAM_SECURE_BLOB_LEN) ? PARAM_SECURE_VERSION : PARAM_SECURE_VERSION_OUT);
    blob[5] = 0u; /* the version's high byte: both versions < 256 */
    blob[6] = slot->key_id;
    blob[7] = slot->have_key ? 1u : 0u;
    (void)memcpy(&blob[8], slot->key, LANDD_AES_KEY_LEN);
    put_u32(&blob[24], slot->rx_last);
    put_u32(&blob[28], slot->tx_reserved);
    if (len != PARAM_SECURE_BLOB_LEN) {
        const unsigned n = (unsigned)((len - PARAM_SECURE_BLOB_LEN - 1u) / 4u);
        blob[SECURE_HEAD_LEN] = (uint8_t)n;
        for (unsigned i = 0u; i < n; i++) {
            put_u32(&blob[SECURE_HEAD_LEN + 1u + (4u * i)], slot->out_reserved[i]);
        }
    }
    put_u32(&blob[len - 4u], param_blob_crc32(blob, len - 4u));
}

bool param_secure_decode(const uint8_t *blob, size_t len, param_secure_slot_t *slot)
{
    if ((len < PARAM_SECURE_BLOB_LEN) || (len > PARAM_SECURE_BLOB_MAX)) {
        return false;
    }
    const uint32_t version = (uint32_t)blob[4] | ((uint32_t)blob[5] << 8);
    const unsigned n = (version == PARAM_SECURE_VERSION_OUT) ? (unsigned)blob[SECURE_HEAD_LEN] : 0u;
    bool shape = false;
    if (version == PARAM_SECURE_VERSION) {
        shape = len == PARAM_SECURE_BLOB_LEN;
    } else if (version == PARAM_SECURE_VERSION_OUT) {
        shape = (n >= 1u) && (n <= PARAM_SECURE_MAX_OUT) && (len == ((size_t)PARAM_SECURE_BLOB_LEN + 1u + (4u * (size_t)n)));
    } else {
        shape = false; /* another version: not ours */
    }
    if (!shape || (memcmp(blob, secure_magic, SECURE_MAGIC_LEN) != 0) || (blob[7] > 1u) ||
        (get_u32(&blob[len - 4u]) != param_blob_crc32(blob, len - 4u))) {
        return false;
    }
    (void)memset(slot, 0, sizeof(*slot));
    slot->n_out = (uint8_t)n;
    for (unsigned i = 0u; i < n; i++) {
        slot->out_reserved[i] = get_u32(&blob[SECURE_HEAD_LEN + 1u + (4u * i)]);
    }
    slot->key_id = blob[6];
    slot->have_key = blob[7] == 1u;
    (void)memcpy(slot->key, &blob[8], LANDD_AES_KEY_LEN);
    slot->rx_last = get_u32(&blob[24]);
    slot->tx_reserved = get_u32(&blob[28]);
    return true;
}

static bool save_slot(const param_secure_t *s, const param_secure_slot_t *slot)
{
    if ((s->port == NULL) || (s->port->save == NULL)) {
        return false;
    }
    uint8_t blob[PARAM_SECURE_BLOB_MAX];
    param_secure_encode(slot, blob);
    const bool ok = s->port->save(s->port->ctx, blob, param_secure_blob_len(slot)) == 0;
    (void)memset(blob, 0, sizeof(blob));
    return ok;
}

/* Each secured output starts at its reserve. When the spec's secured outputs changed since
 * the slot was written (another count), which reserve was whose is unknown: all start at the
 * highest, so no frame can reuse a value it may have sent. */
static void init_outputs(param_secure_t *s, const param_secure_config_t *cfg, const param_secure_slot_t *slot)
{
    const unsigned n = (cfg->n_out > PARAM_SECURE_MAX_OUT) ? PARAM_SECURE_MAX_OUT : cfg->n_out;
    uint32_t top = 0u;
    for (unsigned i = 0u; i < slot->n_out; i++) {
        top = (slot->out_reserved[i] > top) ? slot->out_reserved[i] : top;
    }
    s->slot.n_out = (uint8_t)n;
    const bool same = slot->n_out == n;
    (void)memset(s->slot.out_reserved, 0, sizeof(s->slot.out_reserved));
    for (unsigned i = 0u; i < PARAM_SECURE_MAX_OUT; i++) {
        s->out_next[i] = 1u; /* 0 is never sent: a receiver that accepted nothing holds 0 */
    }
    /* A build whose spec secures no output has n 0 here, which is all cppcheck sees of it. */
    /* cppcheck-suppress knownConditionTrueFalse */
    for (unsigned i = 0u; i < n; i++) {
        s->slot.out_reserved[i] = same ? slot->out_reserved[i] : top;
        s->out_next[i] = (s->slot.out_reserved[i] > 0u) ? s->slot.out_reserved[i] : 1u;
    }
}

bool param_secure_init(param_secure_t *s, const param_secure_config_t *cfg, const param_secure_port_t *port,
                       const landd_aes_hw_t *hw)
{
    (void)memset(s, 0, sizeof(*s));
    s->cfg = cfg;
    s->port = port;
    if ((port == NULL) || (port->load == NULL)) {
        return false;
    }
    uint8_t blob[PARAM_SECURE_BLOB_MAX + 1u];
    const long got = port->load(port->ctx, blob, sizeof(blob));
    param_secure_slot_t slot;
    (void)memset(&slot, 0, sizeof(slot));
    const bool ok = (got > 0) && param_secure_decode(blob, (size_t)got, &slot) && slot.have_key;
    (void)memset(blob, 0, sizeof(blob));
    if (!ok) {
        (void)memset(&slot, 0, sizeof(slot));
        return false;
    }
    s->slot = slot;
    /* Values below the reserve may have gone out before a power cut; 0 is never sent, as a
     * receiver that has accepted nothing yet holds 0 as its last value. */
    s->tx_next = (slot.tx_reserved == 0u) ? 1u : slot.tx_reserved;
    init_outputs(s, cfg, &slot);
    (void)memset(&slot, 0, sizeof(slot));
    if (!landd_cmac_init(&s->cmac, s->slot.key, hw)) {
        s->slot.have_key = false;
        return false;
    }
    return true;
}

static void mac_message(const node_frame_t *f, uint8_t key_id, uint32_t fv, uint8_t msg[PARAM_SECURE_MAC_MSG_LEN])
{
    msg[0] = (uint8_t)(f->id & 0xFFu);
    msg[1] = (uint8_t)((f->id >> 8) & 0xFFu);
    msg[2] = key_id;
    (void)memcpy(&msg[3], f->data, NODE_FRAME_MAX_LEN);
    put_u32(&msg[11], fv);
}

void param_secure_sign(const landd_cmac_key_t *key, const param_secure_layout_t *lay, const node_frame_t *f,
                       uint32_t fv, node_frame_t *auth)
{
    uint8_t msg[PARAM_SECURE_MAC_MSG_LEN];
    uint8_t mac[LANDD_AES_BLOCK];
    mac_message(f, lay->key_id, fv, msg);
    landd_cmac(key, msg, sizeof(msg), mac);
    (void)memset(auth, 0, sizeof(*auth));
    auth->t_us = f->t_us;
    auth->id = lay->auth_id;
    auth->len = (uint8_t)(1u + lay->fv_bytes + lay->mac_bytes);
    auth->data[0] = lay->key_id;
    for (unsigned i = 0u; i < lay->fv_bytes; i++) {
        auth->data[1u + i] = (uint8_t)(fv >> (8u * i));
    }
    (void)memcpy(&auth->data[1u + lay->fv_bytes], mac, lay->mac_bytes);
}

static param_secure_verdict_t refuse(param_secure_t *s, param_secure_cause_t c)
{
    s->refused[c]++;
    return PARAM_SECURE_HELD;
}

/* The full freshness value of the truncated one, SecOC style; false when it cannot be new. */
static bool rebuild_fv(uint32_t last, uint32_t trunc, unsigned fv_bytes, uint32_t window, uint32_t *fv)
{
    const unsigned shift = 8u * fv_bytes;
    const uint64_t span = (uint64_t)1u << shift;
    const uint64_t mask = span - 1u;
    uint64_t cand = ((uint64_t)last & ~mask) | ((uint64_t)trunc & mask);
    if (cand <= (uint64_t)last) {
        cand += span;
    }
    if ((cand > (uint64_t)FV_MAX) || ((cand - (uint64_t)last) > (uint64_t)window)) {
        return false;
    }
    *fv = (uint32_t)cand;
    return true;
}

static bool is_data_frame(const node_frame_t *f)
{
    return (f->flags & (NODE_FRAME_EXT | NODE_FRAME_RTR | NODE_FRAME_ERR)) == 0u;
}

static param_secure_verdict_t verify(param_secure_t *s, const node_frame_t *auth, node_frame_t *out)
{
    const param_secure_layout_t *lay = &s->cfg->request;
    const bool in_pair = (auth->t_us >= s->held.t_us) && ((auth->t_us - s->held.t_us) <= (uint64_t)PARAM_SECURE_PAIR_US);
    if (s->answered && in_pair) {
        s->answered = false; /* the set was refused and counted once, for no key */
        return PARAM_SECURE_HELD;
    }
    s->answered = false;
    if (!s->pending || !in_pair ||
        (auth->len != (uint8_t)(1u + lay->fv_bytes + lay->mac_bytes))) {
        s->pending = false;
        return refuse(s, PARAM_SECURE_REFUSED_LAYOUT);
    }
    s->pending = false;
    if (!s->slot.have_key || (auth->data[0] != s->slot.key_id) || (auth->data[0] != lay->key_id)) {
        return refuse(s, PARAM_SECURE_REFUSED_NO_KEY);
    }
    uint32_t trunc = 0u;
    for (unsigned i = 0u; i < lay->fv_bytes; i++) {
        trunc |= (uint32_t)auth->data[1u + i] << (8u * i);
    }
    uint32_t fv = 0u;
    if (!rebuild_fv(s->slot.rx_last, trunc, lay->fv_bytes, lay->window, &fv)) {
        return refuse(s, PARAM_SECURE_REFUSED_FRESHNESS); /* no MAC computed: cheap to refuse */
    }
    uint8_t msg[PARAM_SECURE_MAC_MSG_LEN];
    mac_message(&s->held, lay->key_id, fv, msg);
    if (!landd_cmac_verify(&s->cmac, msg, sizeof(msg), &auth->data[1u + lay->fv_bytes], lay->mac_bytes)) {
        return refuse(s, PARAM_SECURE_REFUSED_MAC);
    }
    if (s->tx_next == FV_MAX) {
        return refuse(s, PARAM_SECURE_REFUSED_FRESHNESS); /* no reply value left: rotate the key */
    }
    /* Saved before the set is judged: a replay after a restart meets the same last value. */
    param_secure_slot_t next = s->slot;
    next.rx_last = fv;
    if (s->tx_next >= next.tx_reserved) {
        const uint64_t r = (uint64_t)s->tx_next + PARAM_SECURE_TX_BLOCK;
        next.tx_reserved = (r > (uint64_t)FV_MAX) ? FV_MAX : (uint32_t)r;
    }
    if (!save_slot(s, &next)) {
        (void)memset(&next, 0, sizeof(next));
        return refuse(s, PARAM_SECURE_REFUSED_STORE);
    }
    s->slot.rx_last = next.rx_last;
    s->slot.tx_reserved = next.tx_reserved;
    (void)memset(&next, 0, sizeof(next));
    s->accepted++;
    *out = s->held;
    out->t_us = auth->t_us;
    return PARAM_SECURE_SERVE;
}

param_secure_verdict_t param_secure_frame(param_secure_t *s, const node_frame_t *f, uint8_t no_key_status,
                                          node_frame_t *out)
{
    if ((s->cfg == NULL) || !is_data_frame(f)) {
        return PARAM_SECURE_PASS;
    }
    if (f->id == s->cfg->request.auth_id) {
        return verify(s, f, out);
    }
    if ((f->id != s->cfg->request_id) || (f->len != NODE_FRAME_MAX_LEN) || (f->data[OP_SET_BYTE] != LANDD_PP_OP_SET)) {
        return PARAM_SECURE_PASS; /* a get, or a malformed request the protocol answers itself */
    }
    if (s->pending) {
        (void)refuse(s, PARAM_SECURE_REFUSED_LAYOUT); /* the held set never got its frame */
    }
    s->answered = false;
    if (!s->slot.have_key) {
        s->pending = false;
        s->answered = true;
        s->held.t_us = f->t_us;
        s->refused[PARAM_SECURE_REFUSED_NO_KEY]++;
        (void)memset(out, 0, sizeof(*out));
        out->t_us = f->t_us;
        out->id = s->cfg->reply_id;
        out->len = NODE_FRAME_MAX_LEN;
        (void)memcpy(out->data, f->data, 3u); /* op, seq, index: the tool matches its request */
        out->data[3] = no_key_status;
        return PARAM_SECURE_REPLY;
    }
    s->held = *f;
    s->pending = true;
    return PARAM_SECURE_HELD;
}

bool param_secure_sign_reply(param_secure_t *s, const node_frame_t *reply, node_frame_t *auth)
{
    if (!s->slot.have_key || (s->tx_next >= s->slot.tx_reserved)) {
        return false;
    }
    param_secure_sign(&s->cmac, &s->cfg->reply, reply, s->tx_next, auth);
    s->tx_next++;
    return true;
}

const char *param_secure_cause_name(param_secure_cause_t c)
{
    static const char *const names[PARAM_SECURE_N_CAUSES] = {"mac", "freshness", "no_key", "layout", "store"};
    return ((unsigned)c < (unsigned)PARAM_SECURE_N_CAUSES) ? names[c] : "?";
}

param_secure_out_verdict_t param_secure_sign_output(param_secure_t *s, node_frame_t *f, node_frame_t *auth)
{
    if ((s->cfg == NULL) || (s->cfg->out == NULL) || !is_data_frame(f)) {
        return PARAM_SECURE_OUT_PLAIN;
    }
    unsigned k = 0u;
    while ((k < s->cfg->n_out) && (k < PARAM_SECURE_MAX_OUT) && (s->cfg->out[k].frame_id != f->id)) {
        k++;
    }
    if ((k >= s->cfg->n_out) || (k >= PARAM_SECURE_MAX_OUT)) {
        return PARAM_SECURE_OUT_PLAIN;
    }
    const param_secure_out_t *o = &s->cfg->out[k];
    if (!s->slot.have_key || (s->slot.key_id != o->lay.key_id)) {
        s->out_unsigned[PARAM_SECURE_REFUSED_NO_KEY]++;
        return PARAM_SECURE_OUT_UNSIGNED;
    }
    if (s->out_next[k] == FV_MAX) {
        s->out_unsigned[PARAM_SECURE_REFUSED_FRESHNESS]++; /* the counter's end: rotate the key */
        return PARAM_SECURE_OUT_UNSIGNED;
    }
    if (s->out_next[k] >= s->slot.out_reserved[k]) {
        /* the block is reserved before its first value goes out */
        param_secure_slot_t next = s->slot;
        const uint64_t r = (uint64_t)s->out_next[k] + PARAM_SECURE_TX_BLOCK;
        next.out_reserved[k] = (r > (uint64_t)FV_MAX) ? FV_MAX : (uint32_t)r;
        const bool saved = save_slot(s, &next);
        if (saved) {
            s->slot.out_reserved[k] = next.out_reserved[k];
        }
        (void)memset(&next, 0, sizeof(next));
        if (!saved) {
            s->out_unsigned[PARAM_SECURE_REFUSED_STORE]++;
            return PARAM_SECURE_OUT_UNSIGNED;
        }
    }
    /* The MAC covers the payload bytes only (the rest of data[] zero, as param_secure_sign reads 8). */
    for (unsigned i = o->dlc; i < NODE_FRAME_MAX_LEN; i++) {
        f->data[i] = 0u;
    }
    f->len = o->dlc;
    param_secure_sign(&s->cmac, &o->lay, f, s->out_next[k], auth);
    s->out_next[k]++;
    s->out_signed++;
    if (o->in_frame) {
        (void)memcpy(&f->data[o->dlc], auth->data, auth->len);
        f->len = (uint8_t)(o->dlc + auth->len);
        return PARAM_SECURE_OUT_SIGNED;
    }
    return PARAM_SECURE_OUT_FOLLOWED;
}
