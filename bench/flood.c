/* flood: the sender of figure 3. Writes COUNT good local_velocity frames (each steps the
 * node) back to back, or paced at RATE frames/s, and reports how long that took.
 *   flood IFACE COUNT [RATE]
 * Output: sent=N seconds=S enobufs=K  (K: writes the kernel refused for want of buffer and
 * that were retried; no frame is skipped). */
#include <errno.h>
#include <inttypes.h>
#include <poll.h>
#include <stdlib.h>

#include "landd_frames.h"
#include "vcan_util.h"

int main(int argc, char **argv)
{
    if ((argc != 3) && (argc != 4)) {
        fprintf(stderr, "usage: flood IFACE COUNT [RATE]\n");
        return 2;
    }
    const unsigned long count = strtoul(argv[2], NULL, 10);
    const double rate = (argc == 4) ? strtod(argv[3], NULL) : 0.0;
    const int fd = bench_can_open(argv[1], -1);
    if (fd < 0) {
        return 1;
    }
    /* A hovering vehicle: valid, constant values, so the node steps but nothing changes. */
    const float v[LANDD_GROUP_LOCAL_VELOCITY_COUNT] = {0.1f, -0.1f, 0.0f, 0.0f, 1.0f, 1.0f, 1.0f};
    struct can_frame f = {.can_id = LANDD_FRAME_LOCAL_VELOCITY_ID, .can_dlc = LANDD_FRAME_LOCAL_VELOCITY_DLC};
    if (landd_frame_pack_input(LANDD_FRAME_LOCAL_VELOCITY, v, f.data) != LANDD_CODEC_OK) {
        fprintf(stderr, "flood: cannot encode local_velocity\n");
        return 1;
    }
    unsigned long enobufs = 0;
    const uint64_t t0 = bench_now_ns();
    for (unsigned long i = 0; i < count; i++) {
        if (rate > 0.0) {
            const uint64_t due = t0 + (uint64_t)((double)i * 1e9 / rate);
            while (bench_now_ns() < due) {
            }
        }
        while (write(fd, &f, sizeof(f)) != (ssize_t)sizeof(f)) {
            if ((errno != ENOBUFS) && (errno != EAGAIN) && (errno != EINTR)) {
                perror("flood: write");
                return 1;
            }
            enobufs++;
            struct pollfd p = {.fd = fd, .events = POLLOUT};
            (void)poll(&p, 1, 1);
        }
    }
    const double s = (double)(bench_now_ns() - t0) / 1e9;
    printf("sent=%lu seconds=%.6f enobufs=%lu\n", count, s, enobufs);
    return 0;
}
