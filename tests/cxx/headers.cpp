// Every public header of runtime/core, runtime/node, runtime/dronecan and gen/, compiled as C++17 and linked
// against the C objects (make test-cxx). A header whose functions lack extern "C" gets
// C++-mangled names here and the link fails; so each header with functions has one called
// below. make test-cxx also fails when a header of those folders is missing from this list.
#include "landd.h"
#include "dronecan_transport.h"
#include "landd_codec.h"
#include "landd_dronecan.h"
#include "landd_e2e.h"
#include "landd_cmac.h"
#include "landd_hex.h"
#include "landd_frames.h"
#include "landd_gen.h"
#include "landd_limits.h"
#include "landd_param_proto.h"
#include "node.h"
#include "node_dc.h"
#include "node_dc_svc.h"
#include "node_loop.h"
#include "node_port.h"
#include "param_blob.h"
#include "param_proto.h"
#include "param_secure.h"

#include <cstdio>
#include <cstring>

namespace {

int failures = 0;

void expect(bool ok, const char *what)
{
    if (!ok) {
        std::fprintf(stderr, "test-cxx: %s\n", what);
        failures++;
    }
}

uint64_t clock_us = 1000u;
unsigned sent = 0u;

int port_send(void *, const node_frame_t *) { sent++; return 0; }
uint64_t port_now_us(void *) { return clock_us; }

node_loop_t loop; // large: not on the stack
landd_t configured;

} // namespace

int main()
{
    // landd.h, landd_gen.h
    expect(landd_init(&configured, &landd_spec, &landd_vehicle_mc) == LANDD_OK, "landd_init");
    expect(landd_find_param(&landd_spec, "MPC_THR_HOVER") == LANDD_PARAM_MPC_THR_HOVER, "landd_find_param");
    expect(landd_dwell_us(0.3f) == 300000u, "landd_dwell_us");
    // landd_codec.h, landd_e2e.h
    expect(landd_raw_mask(12u) == 0xFFFu, "landd_raw_mask");
    const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
    expect((landd_crc8_j1850(0xFFu, check, 9u) ^ 0xFFu) == 0x4Bu, "landd_crc8_j1850 check value");
    // landd_hex.h
    expect((landd_hex_digit('b') == 11) && (landd_hex_digit('x') == -1), "landd_hex_digit");
    // landd_frames.h, landd_param_proto.h
    expect(landd_frame_lookup(LANDD_FRAME_LOCAL_VELOCITY_ID, false) == LANDD_FRAME_LOCAL_VELOCITY, "landd_frame_lookup");
    expect(landd_pp_name_crc[0] != 0u, "landd_pp_name_crc");
    // param_blob.h: the CRC-32 check value
    expect(param_blob_crc32(check, 9u) == 0xCBF43926u, "param_blob_crc32");
    // dronecan_transport.h: CRC-16-CCITT-FALSE's check value; landd_dronecan.h: an encoder
    expect(dronecan_crc16(0xFFFFu, check, 9u) == 0x29B1u, "dronecan_crc16 check value");
    landd_dc_land_state_t ls;
    std::memset(&ls, 0, sizeof(ls));
    uint8_t dc_buf[LANDD_DC_OUT_LAND_STATE_MAX_BYTES];
    expect(landd_dc_encode_land_state(&ls, dc_buf) > 0u, "landd_dc_encode_land_state");
    // node_port.h, node_loop.h, node.h, param_proto.h
    node_port_t port;
    std::memset(&port, 0, sizeof(port));
    port.send = port_send;
    port.now_us = port_now_us;
    node_loop_init(&loop, &port, &configured, nullptr, nullptr);
    expect(node_loop_next_due_us(&loop) > clock_us, "node_loop_next_due_us");
    clock_us = node_loop_next_due_us(&loop);
    node_loop_poll(&loop); // the backup step: it sends the periodic frames
    expect(sent > 0u, "node_loop_poll sent nothing");
    expect(std::strcmp(node_rx_name(NODE_RX_GOOD), "good") == 0, "node_rx_name");
    expect(!param_proto_disarmed(&loop.node.in, clock_us), "param_proto_disarmed with no input");
    if (failures == 0) {
        std::printf("test-cxx: every header compiles as C++17 and links\n");
    }
    return failures == 0 ? 0 : 1;
}
