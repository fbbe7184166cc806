/* echo: the baseline node of figure 4. Reads each local_velocity frame and writes its
 * payload back as a land_state frame: the kernel's path in and out of a process, with no
 * detector in between. Runs until killed.   echo IFACE */
#include <errno.h>

#include "landd_frames.h"
#include "vcan_util.h"

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: echo IFACE\n");
        return 2;
    }
    const int fd = bench_can_open(argv[1], (int)LANDD_FRAME_LOCAL_VELOCITY_ID);
    if (fd < 0) {
        return 1;
    }
    for (;;) {
        struct can_frame f;
        const ssize_t n = read(fd, &f, sizeof(f));
        if (n != (ssize_t)sizeof(f)) {
            if ((n < 0) && (errno == EINTR)) {
                continue;
            }
            perror("echo: read");
            return 1;
        }
        f.can_id = LANDD_FRAME_LAND_STATE_ID;
        if (write(fd, &f, sizeof(f)) != (ssize_t)sizeof(f)) {
            perror("echo: write");
            return 1;
        }
    }
}
