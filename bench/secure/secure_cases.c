/* The secured-set cost cases: see secure_cases.h. */
#include "secure_cases.h"

#include <string.h>

#include "landd_param_proto.h"
#include "param_secure.h"

static const uint8_t bench_key[LANDD_AES_KEY_LEN] = {0x2b, 0x7e, 0x15, 0x16, 0x28, 0xae, 0xd2, 0xa6,
                                                     0xab, 0xf7, 0x15, 0x88, 0x09, 0xcf, 0x4f, 0x3c};

static uint8_t slot_blob[PARAM_SECURE_BLOB_MAX];
static size_t slot_len; /* the blob's length as param_secure_encode wrote it */
static param_secure_t node;
static landd_cmac_key_t sender, scratch;
static node_frame_t req, auth, served;
static uint8_t mac_out[LANDD_AES_BLOCK];
static uint8_t msg[PARAM_SECURE_MAC_MSG_LEN];

static long slot_load(void *ctx, uint8_t *buf, size_t cap)
{
    (void)ctx;
    if (cap < slot_len) {
        return -1;
    }
    (void)memcpy(buf, slot_blob, slot_len);
    return (long)slot_len;
}

static int slot_save(void *ctx, const uint8_t *blob, size_t len)
{
    (void)ctx;
    if (len > sizeof(slot_blob)) {
        return -1;
    }
    (void)memcpy(slot_blob, blob, len);
    slot_len = len;
    return 0;
}

static const param_secure_port_t port = {NULL, slot_load, slot_save};

bool sb_init(void)
{
    param_secure_slot_t slot;
    (void)memset(&slot, 0, sizeof(slot));
    slot.have_key = true;
    slot.key_id = (uint8_t)LANDD_PP_SECURE_SET_REQUEST_KEY_ID;
    (void)memcpy(slot.key, bench_key, sizeof(bench_key));
    param_secure_encode(&slot, slot_blob);
    slot_len = param_secure_blob_len(&slot);
    for (unsigned i = 0u; i < sizeof(msg); i++) {
        msg[i] = (uint8_t)(0x11u * i);
    }
    return param_secure_init(&node, &param_secure_spec_config, &port, NULL) &&
           landd_cmac_init(&sender, bench_key, NULL);
}

void sb_prepare(unsigned i)
{
    (void)memset(&req, 0, sizeof(req));
    req.t_us = 1000000u + (10000u * (uint64_t)i);
    req.id = LANDD_PP_REQUEST_ID;
    req.len = LANDD_PP_DLC;
    req.data[0] = LANDD_PP_OP_SET;
    req.data[1] = (uint8_t)i;
    req.data[2] = (uint8_t)(i % 4u);
    req.data[4] = (uint8_t)i;
    param_secure_sign(&sender, &param_secure_spec_config.request, &req, i + 1u, &auth);
    auth.t_us = req.t_us + 1000u;
}

bool sb_cmac(void)
{
    landd_cmac(&node.cmac, msg, sizeof(msg), mac_out);
    return true; /* the MAC stays in mac_out: the call is not folded away */
}

bool sb_key(void)
{
    const bool ok = landd_cmac_init(&scratch, bench_key, NULL);
    landd_cmac_wipe(&scratch);
    return ok;
}

bool sb_verify(void)
{
    return (param_secure_frame(&node, &req, LANDD_PP_REFUSED_NO_KEY, &served) == PARAM_SECURE_HELD) &&
           (param_secure_frame(&node, &auth, LANDD_PP_REFUSED_NO_KEY, &served) == PARAM_SECURE_SERVE);
}

bool sb_sign_reply(void)
{
    node_frame_t reply = served, reply_auth;
    reply.id = LANDD_PP_REPLY_ID;
    reply.data[3] = 0u;
    return param_secure_sign_reply(&node, &reply, &reply_auth);
}

bool sb_replay(void)
{
    const uint32_t before = node.refused[PARAM_SECURE_REFUSED_FRESHNESS];
    (void)param_secure_frame(&node, &req, LANDD_PP_REFUSED_NO_KEY, &served);
    (void)param_secure_frame(&node, &auth, LANDD_PP_REFUSED_NO_KEY, &served);
    return node.refused[PARAM_SECURE_REFUSED_FRESHNESS] == (before + 1u);
}
