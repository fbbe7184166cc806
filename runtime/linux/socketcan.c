/* SocketCAN layer of the landd node: see socketcan.h. */
#include "socketcan.h"

#include <errno.h>
#include <net/if.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/raw.h>

uint64_t socketcan_now_us(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return ((uint64_t)ts.tv_sec * 1000000u) + ((uint64_t)ts.tv_nsec / 1000u);
}

static uint64_t realtime_us(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_REALTIME, &ts);
    return ((uint64_t)ts.tv_sec * 1000000u) + ((uint64_t)ts.tv_nsec / 1000u);
}

static void close_fd(int *fd)
{
    if (*fd >= 0) {
        (void)close(*fd);
        *fd = -1;
    }
}

/* Interface flags by name; -errno when it cannot be asked (ENODEV: no such interface). */
static int iface_flags(const socketcan_t *s, short *flags)
{
    struct ifreq ifr;
    memset(&ifr, 0, sizeof(ifr));
    memcpy(ifr.ifr_name, s->iface, sizeof(s->iface));
    if (ioctl(s->ctl_fd, SIOCGIFFLAGS, &ifr) != 0) {
        return -errno;
    }
    *flags = ifr.ifr_flags;
    return 0;
}

static bool flags_up(short flags)
{
    /* IFF_RUNNING too: a real controller that is up but bus-off (no carrier) cannot
     * send or receive either. vcan reports both as soon as it is up. */
    return ((flags & IFF_UP) != 0) && ((flags & IFF_RUNNING) != 0);
}

/* Creates, configures and binds the CAN_RAW socket; s->fd stays -1 on failure. */
static int open_bound(socketcan_t *s)
{
    short flags = 0;
    int rc = iface_flags(s, &flags);
    if (rc != 0) {
        return rc;
    }
    if (!flags_up(flags)) {
        return -ENETDOWN;
    }
    const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
        return -errno;
    }
    struct can_filter cf[SOCKETCAN_MAX_FILTERS];
    for (size_t i = 0; i < s->n_filters; i++) {
        /* The EFF flag is in the mask so 0x100 standard and 0x100 extended stay apart;
         * the RTR flag is not, so remote requests for our IDs reach the node's counters. */
        if (s->filters[i].any_extended) {
            cf[i].can_id = CAN_EFF_FLAG;
            cf[i].can_mask = CAN_EFF_FLAG;
        } else if (s->filters[i].extended) {
            cf[i].can_id = (s->filters[i].id & CAN_EFF_MASK) | CAN_EFF_FLAG;
            cf[i].can_mask = CAN_EFF_MASK | CAN_EFF_FLAG;
        } else {
            cf[i].can_id = s->filters[i].id & CAN_SFF_MASK;
            cf[i].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG;
        }
    }
    /* With no IDs at all the filter list is empty, which the kernel reads as "nothing". */
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, (s->n_filters > 0u) ? cf : NULL,
                   (socklen_t)(s->n_filters * sizeof(cf[0]))) != 0) {
        rc = -errno;
        (void)close(fd);
        return rc;
    }
    const can_err_mask_t err_mask = CAN_ERR_MASK; /* every error class: each is counted */
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) != 0) {
        rc = -errno;
        (void)close(fd);
        return rc;
    }
    const int on = 1;
    s->timestamps = setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof(on)) == 0;

    struct ifreq ifr;
    memset(&ifr, 0, sizeof(ifr));
    memcpy(ifr.ifr_name, s->iface, sizeof(s->iface));
    if (ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
        rc = -errno;
        (void)close(fd);
        return rc;
    }
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof(addr));
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(fd, (const struct sockaddr *)&addr, sizeof(addr)) != 0) {
        rc = -errno;
        (void)close(fd);
        return rc;
    }
    s->fd = fd;
    return 0;
}

int socketcan_open(socketcan_t *s, const char *iface, const socketcan_filter_t *ids, size_t n)
{
    memset(s, 0, sizeof(*s));
    s->fd = -1;
    s->ctl_fd = -1;
    if ((iface == NULL) || (iface[0] == '\0') || (strlen(iface) >= sizeof(s->iface)) ||
        (strlen(iface) >= (size_t)IFNAMSIZ) || (n > SOCKETCAN_MAX_FILTERS) || ((n > 0u) && (ids == NULL))) {
        return -EINVAL;
    }
    memcpy(s->iface, iface, strlen(iface) + 1u);
    if (n > 0u) {
        memcpy(s->filters, ids, n * sizeof(ids[0]));
    }
    s->n_filters = n;
    /* An unbound CAN socket answers interface ioctls (the kernel falls back to the
     * generic device ioctls) and keeps working while the interface is away. */
    s->ctl_fd = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (s->ctl_fd < 0) {
        return -errno;
    }
    const int rc = open_bound(s);
    if ((rc != 0) && (rc != -ENETDOWN)) {
        socketcan_close(s);
    }
    return rc;
}

void socketcan_close(socketcan_t *s)
{
    close_fd(&s->fd);
    close_fd(&s->ctl_fd);
}

int socketcan_fd(const socketcan_t *s) { return s->fd; }
bool socketcan_is_open(const socketcan_t *s) { return s->fd >= 0; }

static bool link_lost(int err) { return (err == ENETDOWN) || (err == ENODEV) || (err == ENXIO); }

/* A kernel timestamp is CLOCK_REALTIME; move it to CLOCK_MONOTONIC through the current
 * offset of the two clocks and clamp it to [previous frame, now]. The clamp matters: a
 * wall-clock step between arrival and this read would otherwise put a frame in the
 * future, and a future time could let a detector timer (a disarm) fire early. */
static uint64_t frame_time(socketcan_t *s, const struct timeval *tv)
{
    const uint64_t mono = socketcan_now_us();
    uint64_t t = mono;
    if (tv != NULL) {
        const uint64_t rt = realtime_us();
        const uint64_t stamp = ((uint64_t)tv->tv_sec * 1000000u) + (uint64_t)tv->tv_usec;
        const uint64_t age = (rt > stamp) ? (rt - stamp) : 0u;
        t = (age < mono) ? (mono - age) : 0u;
    }
    if (t < s->last_t_us) {
        t = s->last_t_us;
    }
    if (t > mono) {
        t = mono;
    }
    s->last_t_us = t;
    return t;
}

int socketcan_recv(socketcan_t *s, node_frame_t *f)
{
    if (s->fd < 0) {
        return -ENETDOWN;
    }
    struct can_frame cf;
    struct iovec iov = {.iov_base = &cf, .iov_len = sizeof(cf)};
    union {
        char buf[CMSG_SPACE(sizeof(struct timeval))];
        struct cmsghdr align;
    } ctl;
    struct msghdr msg;
    memset(&msg, 0, sizeof(msg));
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = ctl.buf;
    msg.msg_controllen = sizeof(ctl.buf);
    ssize_t n;
    do {
        n = recvmsg(s->fd, &msg, MSG_DONTWAIT);
    } while ((n < 0) && (errno == EINTR));
    if (n < 0) {
        const int e = errno;
        if ((e == EAGAIN) || (e == EWOULDBLOCK)) {
            return 0;
        }
        if (link_lost(e)) {
            close_fd(&s->fd);
        }
        return -e;
    }
    if (((size_t)n != sizeof(cf)) || ((msg.msg_flags & MSG_TRUNC) != 0)) {
        return -EPROTO; /* not a classic CAN frame: CAN FD is not enabled on this socket */
    }
    const struct timeval *tv = NULL;
    for (struct cmsghdr *c = CMSG_FIRSTHDR(&msg); c != NULL; c = CMSG_NXTHDR(&msg, c)) {
        if ((c->cmsg_level == SOL_SOCKET) && (c->cmsg_type == SCM_TIMESTAMP) &&
            (c->cmsg_len >= CMSG_LEN(sizeof(struct timeval)))) {
            tv = (const struct timeval *)(const void *)CMSG_DATA(c);
        }
    }
    memset(f, 0, sizeof(*f));
    if ((cf.can_id & CAN_ERR_FLAG) != 0u) {
        f->flags = (uint8_t)NODE_FRAME_ERR;
        f->id = cf.can_id & CAN_ERR_MASK;
    } else if ((cf.can_id & CAN_EFF_FLAG) != 0u) {
        f->flags = (uint8_t)NODE_FRAME_EXT;
        f->id = cf.can_id & CAN_EFF_MASK;
    } else {
        f->id = cf.can_id & CAN_SFF_MASK;
    }
    if ((cf.can_id & CAN_RTR_FLAG) != 0u) {
        f->flags |= (uint8_t)NODE_FRAME_RTR;
    }
    f->len = (cf.len <= NODE_FRAME_MAX_LEN) ? cf.len : (uint8_t)NODE_FRAME_MAX_LEN;
    memcpy(f->data, cf.data, f->len);
    s->kernel_time = tv != NULL;
    f->t_us = frame_time(s, tv);
    return 1;
}

int socketcan_send(socketcan_t *s, const node_frame_t *f)
{
    if (s->fd < 0) {
        return -ENETDOWN;
    }
    if (f->len > NODE_FRAME_MAX_LEN) {
        return -EINVAL;
    }
    struct can_frame cf;
    memset(&cf, 0, sizeof(cf));
    cf.can_id = ((f->flags & NODE_FRAME_EXT) != 0u) ? ((f->id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f->id & CAN_SFF_MASK);
    cf.len = f->len;
    memcpy(cf.data, f->data, f->len);
    ssize_t n;
    do {
        n = send(s->fd, &cf, sizeof(cf), MSG_DONTWAIT);
    } while ((n < 0) && (errno == EINTR));
    if (n < 0) {
        const int e = errno;
        if (link_lost(e)) {
            close_fd(&s->fd);
        }
        return (e == EAGAIN) ? -ENOBUFS : -e;
    }
    return ((size_t)n == sizeof(cf)) ? 0 : -EIO;
}

int socketcan_poll_link(socketcan_t *s)
{
    short flags = 0;
    const int rc = iface_flags(s, &flags);
    if ((rc == -ENODEV) || ((rc == 0) && !flags_up(flags))) {
        close_fd(&s->fd);
        return 0;
    }
    if (rc != 0) {
        return rc;
    }
    if (s->fd >= 0) {
        return 1;
    }
    const int o = open_bound(s);
    if (o == 0) {
        s->reopens++;
        return 1;
    }
    return ((o == -ENETDOWN) || (o == -ENODEV)) ? 0 : o;
}
