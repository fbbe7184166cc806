/*
 * The SocketCAN layer on a real vcan0 (run through scripts/with-vcan: natively, or in a VM
 * when this kernel has no CAN). A second, unfiltered CAN_RAW socket plays the rest of
 * the bus. Covers: open, kernel filters, send/receive, the receive timeout, RTR / error /
 * bad-DLC frames reaching the node logic and being classified, and the interface going
 * down and coming back (error reported, socket reopened, filters still in place).
 * Needs root (ip link set vcan0 down/up).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <errno.h>
#include <net/if.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include "node.h"
#include "socketcan.h"

#define IFACE "vcan0"
#define WAIT_MS 3000 /* generous: under QEMU without KVM everything is slow */

static const socketcan_filter_t spec_ids[] = {
    {LANDD_FRAME_LOCAL_VELOCITY_ID, false, false},
    {LANDD_FRAME_DISTANCE_ID, false, false},
    {LANDD_FRAME_VEHICLE_STATUS_ID, false, false},
    {0x1abcdeu, true, false}, /* an extended ID, to show both kinds are filtered exactly */
};
#define N_IDS (sizeof(spec_ids) / sizeof(spec_ids[0]))

static socketcan_t sc;

/* The rest of the bus: an unfiltered raw socket of the test's own. */
static int peer_open(void)
{
    const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    assert_true(fd >= 0);
    struct ifreq ifr;
    memset(&ifr, 0, sizeof(ifr));
    strcpy(ifr.ifr_name, IFACE);
    assert_int_equal(ioctl(fd, SIOCGIFINDEX, &ifr), 0);
    struct sockaddr_can a;
    memset(&a, 0, sizeof(a));
    a.can_family = AF_CAN;
    a.can_ifindex = ifr.ifr_ifindex;
    assert_int_equal(bind(fd, (struct sockaddr *)&a, sizeof(a)), 0);
    return fd;
}

static void peer_send(int fd, canid_t id, uint8_t len, const uint8_t *data)
{
    struct can_frame f;
    memset(&f, 0, sizeof(f));
    f.can_id = id;
    f.len = len;
    if (data != NULL) {
        memcpy(f.data, data, len);
    }
    assert_int_equal(write(fd, &f, sizeof(f)), (ssize_t)sizeof(f));
}

static bool wait_readable(int fd, int ms)
{
    struct pollfd p = {.fd = fd, .events = POLLIN};
    return poll(&p, 1, ms) == 1;
}

/* The next frame on the node socket, waiting up to WAIT_MS. */
static void recv_frame(node_frame_t *f)
{
    assert_true(wait_readable(socketcan_fd(&sc), WAIT_MS));
    assert_int_equal(socketcan_recv(&sc, f), 1);
}

/* socketcan_send of one frame built from its parts. */
static int send_frame(uint32_t id, bool extended, const uint8_t *data, uint8_t len)
{
    node_frame_t f;
    memset(&f, 0, sizeof(f));
    f.id = id;
    f.flags = extended ? (uint8_t)NODE_FRAME_EXT : 0u;
    f.len = len;
    memcpy(f.data, data, (len <= sizeof(f.data)) ? len : sizeof(f.data));
    return socketcan_send(&sc, &f);
}

static void ip_link(const char *state)
{
    char cmd[64];
    snprintf(cmd, sizeof(cmd), "ip link set " IFACE " %s", state);
    assert_int_equal(system(cmd), 0);
}

static int setup(void **st)
{
    (void)st;
    ip_link("up");
    return socketcan_open(&sc, IFACE, spec_ids, N_IDS);
}

static int teardown(void **st)
{
    (void)st;
    socketcan_close(&sc);
    ip_link("up");
    return 0;
}

static void test_open_binds_with_kernel_timestamps(void **st)
{
    (void)st;
    assert_true(socketcan_is_open(&sc));
    assert_true(socketcan_fd(&sc) >= 0);
    assert_true(sc.timestamps);
    assert_int_equal(socketcan_poll_link(&sc), 1);
}

static void test_open_unknown_interface_fails(void **st)
{
    (void)st;
    socketcan_t other;
    assert_int_equal(socketcan_open(&other, "nocan9", spec_ids, N_IDS), -ENODEV);
    assert_int_equal(socketcan_open(&other, "a-name-far-too-long-for-linux", spec_ids, N_IDS), -EINVAL);
}

static void test_receive_times_out_without_frames(void **st)
{
    (void)st;
    node_frame_t f;
    assert_int_equal(socketcan_recv(&sc, &f), 0); /* nonblocking: nothing queued */
    const uint64_t t0 = socketcan_now_us();
    assert_false(wait_readable(socketcan_fd(&sc), 200));
    assert_true((socketcan_now_us() - t0) >= 190000u);
    assert_int_equal(socketcan_recv(&sc, &f), 0);
}

static void test_filters_pass_exactly_the_spec_ids(void **st)
{
    (void)st;
    const int peer = peer_open();
    const uint8_t d[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    /* Unknown standard ID, the known ID as an extended one, an ID one off: none pass;
     * the known frame sent after them is the first to arrive. */
    peer_send(peer, 0x123, 8, d);
    peer_send(peer, LANDD_FRAME_LOCAL_VELOCITY_ID | CAN_EFF_FLAG, 8, d);
    peer_send(peer, LANDD_FRAME_LOCAL_VELOCITY_ID + 0x10u, 8, d);
    peer_send(peer, 0x1abcdfu | CAN_EFF_FLAG, 8, d);
    const uint64_t before = socketcan_now_us();
    peer_send(peer, LANDD_FRAME_LOCAL_VELOCITY_ID, 8, d);
    node_frame_t f;
    recv_frame(&f);
    assert_int_equal(f.id, LANDD_FRAME_LOCAL_VELOCITY_ID);
    assert_int_equal(f.flags, 0);
    assert_int_equal(f.len, 8);
    assert_memory_equal(f.data, d, 8);
    assert_true(sc.kernel_time);
    assert_true(f.t_us >= before - 1000u && f.t_us <= socketcan_now_us());
    peer_send(peer, 0x1abcdeu | CAN_EFF_FLAG, 2, d);
    recv_frame(&f);
    assert_int_equal(f.id, 0x1abcdeu);
    assert_int_equal(f.flags, NODE_FRAME_EXT);
    assert_int_equal(f.len, 2);
    assert_false(wait_readable(socketcan_fd(&sc), 100));
    close(peer);
}

static void test_send_reaches_the_bus_and_not_ourselves(void **st)
{
    (void)st;
    const int peer = peer_open();
    const uint8_t d[8] = {1, 42}; /* room for the 9-byte request refused below */
    assert_int_equal(send_frame(LANDD_FRAME_DISARM_ID, false, d, 2), 0);
    assert_true(wait_readable(peer, WAIT_MS));
    struct can_frame f;
    assert_int_equal(read(peer, &f, sizeof(f)), (ssize_t)sizeof(f));
    assert_int_equal(f.can_id, LANDD_FRAME_DISARM_ID);
    assert_int_equal(f.len, 2);
    assert_int_equal(f.data[1], 42);
    assert_int_equal(send_frame(0x1abcdeu, true, d, 2), 0);
    assert_true(wait_readable(peer, WAIT_MS));
    assert_int_equal(read(peer, &f, sizeof(f)), (ssize_t)sizeof(f));
    assert_int_equal(f.can_id, 0x1abcdeu | CAN_EFF_FLAG);
    assert_int_equal(send_frame(0x100, false, d, 9), -EINVAL);
    /* Our socket does not hear its own frames (even one with an input ID). */
    assert_int_equal(send_frame(LANDD_FRAME_LOCAL_VELOCITY_ID, false, d, 2), 0);
    assert_false(wait_readable(socketcan_fd(&sc), 100));
    close(peer);
}

static void test_rtr_error_and_bad_dlc_frames_are_delivered_and_classified(void **st)
{
    (void)st;
    const int peer = peer_open();
    static node_t node;
    static landd_t det; /* borrowed by the node */
    assert_int_equal(landd_init(&det, &landd_spec, landd_find_vehicle(&landd_spec, "mc")), LANDD_OK);
    node_init(&node, &det, socketcan_now_us());
    const uint8_t d[8] = {0};
    node_frame_t f;

    peer_send(peer, LANDD_FRAME_LOCAL_VELOCITY_ID | CAN_RTR_FLAG, 8, NULL);
    recv_frame(&f);
    assert_int_equal(f.flags, NODE_FRAME_RTR);
    assert_false(node_handle_frame(&node, &f));
    assert_int_equal(node.counters.rejected_rtr, 1);

    peer_send(peer, LANDD_FRAME_LOCAL_VELOCITY_ID, 3, d);
    recv_frame(&f);
    assert_int_equal(f.len, 3);
    assert_false(node_handle_frame(&node, &f));
    assert_int_equal(node.counters.rejected_dlc, 1);

    /* An error frame as a controller driver reports one (vcan has no controller, but
     * the kernel delivers any frame with CAN_ERR_FLAG through the error filter). */
    peer_send(peer, CAN_ERR_FLAG | CAN_ERR_BUSOFF, CAN_ERR_DLC, d);
    recv_frame(&f);
    assert_int_equal(f.flags, NODE_FRAME_ERR);
    assert_int_equal(f.id, CAN_ERR_BUSOFF);
    assert_false(node_handle_frame(&node, &f));
    assert_int_equal(node.counters.rejected_error, 1);

    /* and a good trigger frame still steps */
    uint8_t good[8] = {0};
    float v[LANDD_GROUP_LOCAL_VELOCITY_COUNT] = {0.0f, 0.0f, 0.0f, 0.0f, 1.0f, 1.0f, 1.0f};
    assert_int_equal(landd_frame_pack_input(LANDD_FRAME_LOCAL_VELOCITY, v, good), LANDD_CODEC_OK);
    peer_send(peer, LANDD_FRAME_LOCAL_VELOCITY_ID, 8, good);
    recv_frame(&f);
    assert_true(node_handle_frame(&node, &f));
    assert_int_equal(node.counters.rx_frames, 4);
    close(peer);
}

static void test_interface_down_is_reported_and_up_reopens(void **st)
{
    (void)st;
    const uint8_t d[8] = {9, 8, 7, 6, 5, 4, 3, 2};
    node_frame_t f;
    ip_link("down");
    /* The kernel reports ENETDOWN on the bound socket; the layer closes it. */
    (void)wait_readable(socketcan_fd(&sc), WAIT_MS); /* POLLERR wakes it */
    const int rc = socketcan_recv(&sc, &f);
    assert_int_equal(rc, -ENETDOWN);
    assert_false(socketcan_is_open(&sc));
    assert_int_equal(socketcan_fd(&sc), -1);
    assert_int_equal(send_frame(0x180, false, d, 8), -ENETDOWN);
    assert_int_equal(socketcan_poll_link(&sc), 0); /* still down */
    assert_int_equal(sc.reopens, 0);

    ip_link("up");
    assert_int_equal(socketcan_poll_link(&sc), 1);
    assert_true(socketcan_is_open(&sc));
    assert_int_equal(sc.reopens, 1);

    /* Works again, filters included. */
    const int peer = peer_open();
    peer_send(peer, 0x123, 8, d);
    peer_send(peer, LANDD_FRAME_DISTANCE_ID, 3, d);
    recv_frame(&f);
    assert_int_equal(f.id, LANDD_FRAME_DISTANCE_ID);
    assert_int_equal(send_frame(LANDD_FRAME_LAND_STATE_ID, false, d, 8), 0);
    assert_true(wait_readable(peer, WAIT_MS));
    close(peer);
}

static void test_link_poll_notices_down_without_traffic(void **st)
{
    (void)st;
    ip_link("down");
    assert_int_equal(socketcan_poll_link(&sc), 0);
    assert_false(socketcan_is_open(&sc));
    ip_link("up");
    assert_int_equal(socketcan_poll_link(&sc), 1);
    assert_true(socketcan_is_open(&sc));
}

static void test_open_while_down_waits_for_the_link(void **st)
{
    (void)st;
    socketcan_close(&sc);
    ip_link("down");
    assert_int_equal(socketcan_open(&sc, IFACE, spec_ids, N_IDS), -ENETDOWN);
    assert_false(socketcan_is_open(&sc));
    assert_int_equal(socketcan_poll_link(&sc), 0);
    ip_link("up");
    assert_int_equal(socketcan_poll_link(&sc), 1);
    const int peer = peer_open();
    const uint8_t d[8] = {0};
    peer_send(peer, LANDD_FRAME_VEHICLE_STATUS_ID, 8, d);
    node_frame_t f;
    recv_frame(&f);
    assert_int_equal(f.id, LANDD_FRAME_VEHICLE_STATUS_ID);
    close(peer);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_open_binds_with_kernel_timestamps, setup, teardown),
        cmocka_unit_test_setup_teardown(test_open_unknown_interface_fails, setup, teardown),
        cmocka_unit_test_setup_teardown(test_receive_times_out_without_frames, setup, teardown),
        cmocka_unit_test_setup_teardown(test_filters_pass_exactly_the_spec_ids, setup, teardown),
        cmocka_unit_test_setup_teardown(test_send_reaches_the_bus_and_not_ourselves, setup, teardown),
        cmocka_unit_test_setup_teardown(test_rtr_error_and_bad_dlc_frames_are_delivered_and_classified, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_interface_down_is_reported_and_up_reopens, setup, teardown),
        cmocka_unit_test_setup_teardown(test_link_poll_notices_down_without_traffic, setup, teardown),
        cmocka_unit_test_setup_teardown(test_open_while_down_waits_for_the_link, setup, teardown),
    };
    return cmocka_run_group_tests_name("socketcan", tests, NULL, NULL);
}
