/*
 * DroneCAN (UAVCAN v0) transport over classic CAN: frames in, whole transfers out, and a
 * transfer split into frames to send. Portable C11: no malloc, no OS calls, no clock (the
 * caller passes the time), every limit a named constant; the buffers are sized by the
 * generator from the messages spec/dronecan.yaml binds (gen/landd_dronecan.h).
 *
 * Design notes
 * - Small and auditable, in the manner of libcanard (not its code): one receive function,
 *   one split function, fixed tables. A frame is judged once, in a fixed order of checks,
 *   and either advances exactly one session or is counted under exactly one cause.
 * - The 29-bit CAN ID: priority (5 bits) | message type ID (16) or, for a service, type ID
 *   (8) | request (1) | destination node (7) | service flag (1) | source node (7). Source 0
 *   is an anonymous message (its type ID shrunk to 2 bits), which this node does not take.
 * - The tail byte, the frame's last: start of transfer | end of transfer | toggle |
 *   transfer ID (5 bits). A transfer is one frame (start and end set, no CRC) or several:
 *   the first starts with the transfer CRC (CRC-16-CCITT-FALSE, seeded with the CRC of the
 *   data type signature), every frame but the last is full (7 payload bytes), the toggle
 *   alternates from 0.
 * - Reassembly: one session per (type, source node), taken from a fixed pool on the first
 *   start frame; a pool that is full gives the newcomer the session idle longest among
 *   those with no transfer in progress (or one past the transfer-ID timeout), otherwise
 *   the frame is counted (no_session): a partial transfer is never taken over while it may
 *   still complete. Sessions of several sources and types proceed interleaved.
 * - A start frame always opens a new transfer: the sender restarted or moved on, and a
 *   stale partial transfer is dropped (counted as order). A continuation must carry the
 *   session's transfer ID and the expected toggle, within the transfer-ID timeout of the
 *   previous frame. Transfer IDs wrap at 32; nothing here compares them by size.
 * - Every payload byte is checked against the type's DSDL maximum before it is stored
 *   (oversize); the CRC is checked at the end. A transfer is handed out only whole.
 * - Services: a service frame not addressed to this node is counted (not_for_us); a
 *   request addressed to it is taken when its type is in the service table
 *   (dronecan_rx_services, the node's services: node_dc_svc.h), else counted as
 *   unknown_type, as is any response (this node asks nothing).
 */
#ifndef DRONECAN_TRANSPORT_H
#define DRONECAN_TRANSPORT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "landd_dronecan.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DRONECAN_FRAME_BYTES 8u           /* classic CAN */
#define DRONECAN_FRAME_DATA 7u            /* payload bytes a frame carries besides its tail byte */
#define DRONECAN_CRC_BYTES 2u             /* a multi-frame transfer's CRC, first */
#define DRONECAN_MAX_NODE_ID 127u
#define DRONECAN_MAX_PRIORITY 31u
#define DRONECAN_TRANSFER_ID_MODULO 32u
#define DRONECAN_MAX_MESSAGE_TYPE 0xFFFFu
#define DRONECAN_MAX_SERVICE_TYPE 0xFFu
#define DRONECAN_CAN_ID_MASK 0x1FFFFFFFu

#define DRONECAN_TAIL_START 0x80u
#define DRONECAN_TAIL_END 0x40u
#define DRONECAN_TAIL_TOGGLE 0x20u
#define DRONECAN_TAIL_TID 0x1Fu

/* What a frame's 29-bit identifier says. */
typedef struct {
    uint8_t priority;
    uint16_t type_id;
    bool service;
    bool request;                 /* service: request (else response) */
    uint8_t source;               /* 0: anonymous */
    uint8_t destination;          /* service only */
} dronecan_id_t;

uint32_t dronecan_id_build(const dronecan_id_t *id);
void dronecan_id_parse(uint32_t can_id, dronecan_id_t *id);
uint8_t dronecan_tail(bool start, bool end, bool toggle, uint8_t transfer_id);

/* CRC-16-CCITT-FALSE over data, from crc. */
uint16_t dronecan_crc16(uint16_t crc, const uint8_t *data, size_t len);

/* Rejected frames, by cause: each frame counted at most once. */
typedef struct {
    uint32_t not_extended;        /* an 11-bit frame: not DroneCAN */
    uint32_t malformed;           /* no tail byte, or a frame short of a full one before the end */
    uint32_t anonymous;           /* source node 0 */
    uint32_t own_node_id;         /* another node sending with this node's ID */
    uint32_t not_for_us;          /* a service frame for another node */
    uint32_t unknown_type;        /* a type the spec binds none of */
    uint32_t no_session;          /* every session busy */
    uint32_t order;               /* a continuation without its start or of another transfer ID; a start cutting one short */
    uint32_t toggle;
    uint32_t timeout;             /* a continuation after the transfer-ID timeout */
    uint32_t oversize;            /* more payload than the type's DSDL allows */
    uint32_t crc;
} dronecan_rx_rejected_t;

typedef struct {
    uint64_t last_us;             /* time of the session's last frame */
    uint16_t len;                 /* payload bytes so far (the CRC not counted) */
    uint16_t crc;                 /* the transfer CRC the first frame carried */
    uint8_t type;                 /* index into the receiver's type table */
    uint8_t source;
    uint8_t transfer_id;
    uint8_t priority;
    bool used;
    bool busy;                    /* a multi-frame transfer in progress */
    bool toggle;                  /* the toggle the next frame must carry */
    uint8_t payload[LANDD_DC_RX_PAYLOAD_MAX];
} dronecan_session_t;

/* A whole transfer, as dronecan_rx_frame hands it out. payload points into the receiver
 * (a session or the frame) and is valid until the next call. */
typedef struct {
    uint64_t time_us;             /* the last frame's */
    const uint8_t *payload;
    uint16_t len;
    uint8_t type;                 /* index into the type table */
    uint8_t transfer_id;
    dronecan_id_t id;             /* the last frame's identifier: type ID, source, service, ... */
} dronecan_transfer_t;

typedef struct {
    uint8_t node_id;              /* this node's, 1..127 */
    const landd_dc_type_t *types; /* the message types received (gen: landd_dc_rx_types) */
    uint8_t n_types;
    const landd_dc_type_t *services; /* the service requests served; a session's type n_types + k */
    uint8_t n_services;
    uint64_t timeout_us;          /* the transfer-ID timeout */
    dronecan_rx_rejected_t rejected;
    uint32_t accepted;            /* whole transfers handed out */
    dronecan_session_t sessions[LANDD_DC_RX_SESSIONS];
} dronecan_rx_t;

typedef enum {
    DRONECAN_RX_NONE = 0,         /* taken: part of a transfer */
    DRONECAN_RX_TRANSFER = 1,     /* a transfer is complete: *out holds it */
    DRONECAN_RX_REJECTED = 2      /* counted in rx->rejected */
} dronecan_rx_result_t;

/* Returns false for a node ID outside 1..127 or more types than a session can index. */
bool dronecan_rx_init(dronecan_rx_t *rx, uint8_t node_id, const landd_dc_type_t *types, uint8_t n_types,
                      uint64_t timeout_us);
/* The service requests this node serves (type_id: the 8-bit service type; max_bytes: the
 * longest request kept). False when the types would exceed what a session can index. */
bool dronecan_rx_services(dronecan_rx_t *rx, const landd_dc_type_t *services, uint8_t n_services);
dronecan_rx_result_t dronecan_rx_frame(dronecan_rx_t *rx, uint64_t now_us, uint32_t can_id, bool extended,
                                       const uint8_t *data, uint8_t len, dronecan_transfer_t *out);

typedef struct {
    uint32_t can_id;              /* 29 bits, extended */
    uint8_t len;
    uint8_t data[DRONECAN_FRAME_BYTES];
} dronecan_frame_t;

/* Splits a transfer into frames (the CRC, seeded with crc_seed, and toggles as the
 * protocol has them): a message, or a service request or response (id->destination
 * 1..127). Returns the number of frames, 0 when they would exceed max_frames or the
 * arguments are out of range. */
size_t dronecan_tx_message(const dronecan_id_t *id, uint8_t transfer_id, uint16_t crc_seed, const uint8_t *payload,
                           size_t len, dronecan_frame_t *frames, size_t max_frames);

/* The frames a payload of len bytes takes. */
size_t dronecan_frames_for(size_t len);

#ifdef __cplusplus
}
#endif
#endif
