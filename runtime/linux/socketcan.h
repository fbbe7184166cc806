/*
 * SocketCAN access for the landd node: one CAN_RAW socket on one interface.
 *
 * - The kernel filters: only the IDs given to socketcan_open() (the spec's input frames)
 *   reach user space, matched with their standard/extended kind, so the node never wakes
 *   for the rest of a busy bus. RTR frames with those IDs still pass (the filter leaves
 *   the RTR bit out of its mask) and so do error frames (CAN_RAW_ERR_FILTER), because
 *   the node counts both as rejected frames: hiding them would hide a sick bus.
 * - Receive is nonblocking; each frame carries a CLOCK_MONOTONIC time in µs, taken from
 *   the kernel's receive timestamp (SO_TIMESTAMP) when available, so a frame read late
 *   (the node was descheduled) is still stamped when it arrived.
 * - The link: an interface that goes down makes recv/send fail with ENETDOWN (ENODEV if
 *   it was removed); the socket is then closed and socketcan_poll_link(), called from the
 *   node's backup timer, watches SIOCGIFFLAGS and reopens it once the interface is up again.
 */
#ifndef LANDD_SOCKETCAN_H
#define LANDD_SOCKETCAN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "node_port.h" /* node_frame_t: the one frame type, from this socket to the node and back */

#define SOCKETCAN_MAX_FILTERS 32

typedef struct {
    uint32_t id;
    bool extended;
    bool any_extended; /* every 29-bit frame, id ignored (DroneCAN: its IDs carry node and type) */
} socketcan_filter_t;

typedef struct {
    int fd;      /* the CAN_RAW socket, or -1 while the interface is down */
    int ctl_fd;  /* unbound socket kept for SIOCGIFFLAGS while fd is closed */
    char iface[16];
    socketcan_filter_t filters[SOCKETCAN_MAX_FILTERS];
    size_t n_filters;
    bool timestamps;     /* SO_TIMESTAMP accepted */
    uint64_t last_t_us;  /* receive times are kept non-decreasing */
    bool kernel_time;    /* the last frame received was stamped by the kernel (SO_TIMESTAMP) */
    uint32_t reopens;
} socketcan_t;

/* Opens and binds the socket with kernel filters for exactly ids[0, n). Returns 0, or
 * -errno (ENODEV: no such interface; ENETDOWN: the interface exists but is down, s is
 * then ready for socketcan_poll_link to open it later). */
int socketcan_open(socketcan_t *s, const char *iface, const socketcan_filter_t *ids, size_t n);
void socketcan_close(socketcan_t *s);

/* The fd to wait on, or -1 while the interface is down. */
int socketcan_fd(const socketcan_t *s);
bool socketcan_is_open(const socketcan_t *s);

/* Reads one frame without blocking: 1 with *f filled (flags NODE_FRAME_*; for an error frame
 * id holds the CAN_ERR_* class bits; t_us CLOCK_MONOTONIC), 0 when none is queued, or -errno.
 * -ENETDOWN/-ENODEV mean the interface went away: the socket is already closed. */
int socketcan_recv(socketcan_t *s, node_frame_t *f);

/* Sends one classic frame (f->len 0..8; of f->flags only NODE_FRAME_EXT counts): 0, or -errno
 * (-ENETDOWN/-ENODEV close the socket, as for recv; -ENOBUFS/-EAGAIN: the transmit queue is
 * full, the frame is dropped). */
int socketcan_send(socketcan_t *s, const node_frame_t *f);

/* Link watch: returns 1 when the interface is up and the socket open (reopening it if it
 * was closed and the interface came back), 0 while it is down or absent, -errno on
 * another failure. Also closes the socket when it finds the interface down, so a link
 * that went down without a frame to tell us is noticed too. */
int socketcan_poll_link(socketcan_t *s);

/* CLOCK_MONOTONIC in µs: the node's one time base. */
uint64_t socketcan_now_us(void);

#endif /* LANDD_SOCKETCAN_H */
