/* Raw SocketCAN helpers shared by the bench's bus programs (flood, latency, echo). They are
 * deliberately minimal and independent of runtime/linux: the echo node built from them is
 * the baseline of figure 4, so it must do no more than read a frame and write one. */
#ifndef BENCH_VCAN_UTIL_H
#define BENCH_VCAN_UTIL_H

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

/* A raw CAN socket on iface receiving only rx_id (standard 11-bit), or nothing when rx_id
 * is negative; -1 on error (printed). */
static inline int bench_can_open(const char *iface, int rx_id)
{
    const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd < 0) {
        perror("socket(PF_CAN)");
        return -1;
    }
    struct can_filter flt = {.can_id = (canid_t)rx_id, .can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, (rx_id >= 0) ? &flt : NULL,
                   (rx_id >= 0) ? (socklen_t)sizeof(flt) : 0u) != 0) {
        perror("setsockopt(CAN_RAW_FILTER)");
        close(fd);
        return -1;
    }
    struct ifreq ifr;
    memset(&ifr, 0, sizeof(ifr));
    snprintf(ifr.ifr_name, sizeof(ifr.ifr_name), "%s", iface);
    if (ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
        perror(iface);
        close(fd);
        return -1;
    }
    struct sockaddr_can addr = {.can_family = AF_CAN, .can_ifindex = ifr.ifr_ifindex};
    if (bind(fd, (struct sockaddr *)&addr, sizeof(addr)) != 0) {
        perror("bind");
        close(fd);
        return -1;
    }
    return fd;
}

static inline uint64_t bench_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ((uint64_t)ts.tv_sec * 1000000000u) + (uint64_t)ts.tv_nsec;
}

#endif /* BENCH_VCAN_UTIL_H */
