/*
 * The DroneCAN part of the node's RAM, for bench/m4/run: compiled for the Cortex-M4 with the
 * size images' flags and never linked; each array's size (arm-none-eabi-nm -S) is the figure
 * its name gives, as the compiler lays the structs out. node_loop_t holds the DroneCAN node as
 * its member dc (node_dc_t: the transport's sessions and reassembly buffers, the request being
 * served, the counters); nothing else of the node is DroneCAN's.
 */
#include <stddef.h>

#include "node_loop.h"

char dc_sizeof_node_dc_t[sizeof(node_dc_t)];
char dc_sizeof_dronecan_rx_t[sizeof(dronecan_rx_t)];
char dc_sizeof_dronecan_transfer_t[sizeof(dronecan_transfer_t)];
char dc_sizeof_node_loop_t[sizeof(node_loop_t)];
/* + 1: where dc starts may be 0, and an array of 0 is not C */
char dc_offsetof_node_loop_t_dc_plus_1[offsetof(node_loop_t, dc) + 1u];
