/* latency: the measurer of figure 4. Sends local_velocity frames that each complete a
 * transition of the multicopter's in_ground_effect state (it has no dwell: it follows
 * "in descend and no horizontal movement" at once, so alternating vx between 0 and 5 m/s
 * under a descending setpoint toggles it on every step), and times each from just before
 * the write to the read of the land_state frame showing the new state.
 *   latency IFACE landd|echo COUNT
 * echo mode sends the same frames and waits for a land_state frame carrying the same
 * payload (bench/echo.c). The first WARMUP round trips are not counted.
 * Output: n=N p50_us=.. p99_us=.. max_us=.. over_backup=K timeouts=T
 * (over_backup: round trips longer than the node's backup-step period, the only ones a
 * backup step could have answered; timeouts: no answer within TIMEOUT_MS). */
#include <errno.h>
#include <poll.h>
#include <stdbool.h>
#include <stdlib.h>

#include "landd_frames.h"
#include "vcan_util.h"

#define WARMUP 50u
#define TIMEOUT_MS 2000
#define STATUS_EVERY_NS 100000000u /* vehicle_status at its own 10 Hz, well inside its timeout */

static int fd;

static bool send_frame(unsigned frame, const float *values)
{
    struct can_frame f = {.can_id = landd_frames[frame].id, .can_dlc = landd_frames[frame].dlc};
    if (landd_frame_pack_input(frame, values, f.data) != LANDD_CODEC_OK) {
        fprintf(stderr, "latency: cannot encode %s\n", landd_frames[frame].name);
        exit(1);
    }
    return write(fd, &f, sizeof(f)) == (ssize_t)sizeof(f);
}

static void send_status(void)
{
    float v[LANDD_GROUP_VEHICLE_STATUS_COUNT] = {0};
    v[LANDD_FIELD_VEHICLE_STATUS_ARMED] = 1.0f;
    v[LANDD_FIELD_VEHICLE_STATUS_CLIMB_RATE_CONTROL] = 1.0f;
    v[LANDD_FIELD_VEHICLE_STATUS_VZ_SETPOINT] = 1.0f; /* down, over 1.1 * LNDMC_Z_VEL_MAX */
    v[LANDD_FIELD_VEHICLE_STATUS_VZ_SETPOINT_VALID] = 1.0f;
    v[LANDD_FIELD_VEHICLE_STATUS_TAKEOFF_STATE] = (float)LANDD_TAKEOFF_STATE_FLIGHT;
    v[LANDD_FIELD_VEHICLE_STATUS_VEHICLE_TYPE] = (float)LANDD_VEHICLE_TYPE_ROTARY_WING;
    (void)send_frame(LANDD_FRAME_VEHICLE_STATUS, v);
}

/* The land_state field that carries in_ground_effect, found from the generated layout. */
static const landd_out_field_t *ige_field(void)
{
    const landd_frame_info_t *fi = &landd_frames[LANDD_FRAME_LAND_STATE];
    const unsigned bit = (unsigned)__builtin_ctz(LANDD_STATE_IN_GROUND_EFFECT);
    for (unsigned k = 0; k < fi->n_fields; k++) {
        const landd_out_field_t *o = &fi->out_fields[k];
        if ((o->source == (uint8_t)LANDD_SRC_STATE) && (o->arg == bit)) {
            return o;
        }
    }
    fprintf(stderr, "latency: land_state has no in_ground_effect field\n");
    exit(1);
}

static int cmp_u64(const void *a, const void *b)
{
    const uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    if ((argc != 4) || ((strcmp(argv[2], "landd") != 0) && (strcmp(argv[2], "echo") != 0))) {
        fprintf(stderr, "usage: latency IFACE landd|echo COUNT\n");
        return 2;
    }
    const bool echo = strcmp(argv[2], "echo") == 0;
    const unsigned long count = strtoul(argv[3], NULL, 10);
    fd = bench_can_open(argv[1], (int)LANDD_FRAME_LAND_STATE_ID);
    if ((fd < 0) || (count == 0u)) {
        return 1;
    }
    const landd_out_field_t *ige = ige_field();
    uint64_t *lat = calloc(count, sizeof(*lat));
    if (lat == NULL) {
        return 1;
    }
    unsigned long n = 0, timeouts = 0, over_backup = 0;
    uint64_t last_status = 0;
    for (unsigned long i = 0; n < count; i++) {
        if (timeouts > 100u) {
            fprintf(stderr, "latency: too many timeouts, giving up\n");
            break;
        }
        const uint64_t now = bench_now_ns();
        if ((now - last_status) >= STATUS_EVERY_NS) {
            send_status();
            last_status = now;
        }
        const bool want = (i % 2u) == 0u; /* vx 0: no horizontal movement: in ground effect */
        const float v[LANDD_GROUP_LOCAL_VELOCITY_COUNT] = {want ? 0.0f : 5.0f, 0.0f, 0.5f, 0.5f, 1.0f, 1.0f, 1.0f};
        struct can_frame sent = {.can_dlc = LANDD_FRAME_LOCAL_VELOCITY_DLC};
        (void)landd_frame_pack_input(LANDD_FRAME_LOCAL_VELOCITY, v, sent.data);
        const uint64_t t0 = bench_now_ns();
        if (!send_frame(LANDD_FRAME_LOCAL_VELOCITY, v)) {
            perror("latency: write");
            return 1;
        }
        bool answered = false;
        while (!answered) {
            const uint64_t waited_ms = (bench_now_ns() - t0) / 1000000u;
            if (waited_ms >= (uint64_t)TIMEOUT_MS) {
                break;
            }
            struct pollfd p = {.fd = fd, .events = POLLIN};
            if (poll(&p, 1, TIMEOUT_MS - (int)waited_ms) <= 0) {
                continue;
            }
            struct can_frame f;
            if (read(fd, &f, sizeof(f)) != (ssize_t)sizeof(f)) {
                continue;
            }
            if (echo) {
                answered = (f.can_dlc == sent.can_dlc) && (memcmp(f.data, sent.data, f.can_dlc) == 0);
            } else {
                uint64_t raw = 0;
                answered = landd_bits_get(f.data, f.can_dlc, &ige->bits, &raw) && ((raw != 0u) == want);
            }
        }
        const uint64_t dt = bench_now_ns() - t0;
        if (!answered) {
            timeouts++;
            continue;
        }
        if (i < WARMUP) {
            continue;
        }
        if (dt >= (uint64_t)LANDD_NODE_BACKUP_STEP_US * 1000u) {
            over_backup++;
        }
        lat[n++] = dt;
    }
    if (n == 0u) {
        printf("n=0 timeouts=%lu\n", timeouts);
        return 1;
    }
    qsort(lat, n, sizeof(*lat), cmp_u64);
    printf("n=%lu p50_us=%.1f p99_us=%.1f max_us=%.1f over_backup=%lu timeouts=%lu\n", n, (double)lat[n / 2u] / 1e3,
           (double)lat[(n * 99u) / 100u] / 1e3, (double)lat[n - 1u] / 1e3, over_backup, timeouts);
    return (n == count) ? 0 : 1;
}
