<?xml version="1.0"?>
<!--
  MISRA C:2012 deviations for the portable core (runtime/core), the portable node
  (runtime/node), the generated tables (gen/) and the firmware (firmware/, its flight image), read by scripts/lint (cppcheck -suppress-xml). Each is an advisory rule or a false
  positive of cppcheck 2.10, and each says why it is taken. Everything else is fixed at
  its source: in runtime/core or runtime/node, or in generator/templates and regenerated.
-->
<suppressions>
  <!-- 15.5 (advisory) single point of exit: an argument check returns at once and the
       rest of the function then reads straight down; every function concerned is short. -->
  <suppress><id>misra-c2012-15.5</id><fileName>runtime/core/*</fileName></suppress>
  <suppress><id>misra-c2012-15.5</id><fileName>gen/*</fileName></suppress>
  <!-- 15.5 in runtime/node as well: a frame or a parameter request is refused at the first
       check it fails (node.c, param_proto.c), a damaged store blob at the first field that
       is wrong (param_blob.c); each early return is one refusal with its reason, and the
       accepted path reads straight down after them. -->
  <suppress><id>misra-c2012-15.5</id><fileName>runtime/node/*</fileName></suppress>
  <!-- 2.5 (advisory) unused macro: landd.h, landd_codec.h, gen/landd_gen.h and
       gen/landd_frames.h are interfaces; their IDs and sizes are used by the node, the
       tests and firmware, not by the core and tables this check sees. -->
  <suppress><id>misra-c2012-2.5</id><fileName>runtime/core/*</fileName></suppress>
  <suppress><id>misra-c2012-2.5</id><fileName>gen/*</fileName></suppress>
  <!-- 2.3, 2.4 (advisory) unused type or tag: the enum types name the values that the
       tables keep in uint8_t fields (one byte each, for flash size); callers use them. -->
  <suppress><id>misra-c2012-2.3</id><fileName>runtime/core/*</fileName></suppress>
  <suppress><id>misra-c2012-2.4</id><fileName>runtime/core/*</fileName></suppress>
  <!-- 8.7 (advisory) external linkage used in one unit: the bit and field functions of
       landd_codec.c are the codec's API, called by gen/landd_frames.c, node.c and tests;
       landd_e2e.c's are the E2E checker's API, called by its users and tests. -->
  <suppress><id>misra-c2012-8.7</id><fileName>runtime/core/landd_codec.c</fileName></suppress>
  <suppress><id>misra-c2012-8.7</id><fileName>runtime/core/landd_e2e.c</fileName></suppress>
  <!-- 8.7: landd_cmac.c's AES and CMAC functions are the MAC's API (param_secure.c, a port's
       own senders, the tests); param_secure.c's encode/decode/sign are the secure store's and
       the senders' API (runtime/linux, tests). -->
  <suppress><id>misra-c2012-8.7</id><fileName>runtime/core/landd_cmac.c</fileName></suppress>
  <suppress><id>misra-c2012-8.7</id><fileName>runtime/node/param_secure.c</fileName></suppress>
  <!-- 8.7: param_blob_crc32_add is the CRC's API for runtime/linux/params_file.c (the
       landd-crc32 line of a saved file), outside the gated set. -->
  <suppress><id>misra-c2012-8.7</id><fileName>runtime/node/param_blob.c</fileName><lineNumber>32</lineNumber></suppress>
  <!-- 8.7: node_loop_advance_part is the port's API (firmware/main.c's catch-up in bounded
       slices, tests/node), outside the gated set. -->
  <suppress><id>misra-c2012-8.7</id><fileName>runtime/node/node_loop.c</fileName><lineNumber>359</lineNumber></suppress>
  <!-- 5.9 (advisory) internal identifiers unique: each gen/landd_vehicle_*.c is one
       vehicle's translation unit, and a vehicle that `extends:` another keeps its element
       names, so its static functions' names, by design; no unit sees another's. -->
  <suppress><id>misra-c2012-5.9</id><fileName>gen/landd_vehicle_*.c</fileName></suppress>
  <!-- 10.4 in the vehicles: a false positive of cppcheck 2.10, which types `a != b` and
       `a && b` differently in `c ? (a != b) : (x && y)`; both operands are essentially
       Boolean. Reproducer: scripts/lint/cppcheck-10.4-false-positive.c (scripts/lint checks
       that it still is one, so the deviation goes when a fixed cppcheck comes). -->
  <suppress><id>misra-c2012-10.4</id><fileName>gen/landd_vehicle_*.c</fileName></suppress>
  <!-- 8.9 (advisory) object defined at block scope when used in one function: the CRC of
       each parameter name (gen/landd_param_proto.h) is the protocol's table, shared as a
       const array by the node (param_proto.c) and the tests and tools that build requests;
       in a header, each of them sees the same generated values without a link symbol. -->
  <suppress><id>misra-c2012-8.9</id><fileName>gen/landd_param_proto.h</fileName></suppress>
  <!-- 5.9 (advisory) internal identifiers unique: the same table, static in each unit that
       includes the header, by design (one copy of the same constants each). -->
  <suppress><id>misra-c2012-5.9</id><fileName>gen/landd_param_proto.h</fileName></suppress>
  <!-- ===== firmware/ (the flight image, LANDD_FW_TEST_HOOKS=0; scripts/lint leaves out the
       test-only files, mk/firmware.mk's FW_TEST_ONLY_SRC) ===== -->
  <!-- 15.5 (advisory) single point of exit, per file: the same reason as runtime/node's.
       slcan.c: a line is refused at the first character that is wrong, each return one
       cause (slcan_bad_t) the counters report; flash_store.c: a load or save gives up at the
       first page check or flash operation that fails, the previous copy kept; main.c: a
       command (test_hook's lines, vendor) is answered at its first refusal; tx_queue.c,
       uart_cmsdk.c: a full queue or ring refuses at once; watchdog.c: the reset reason is
       the first record that matches; flash_emul.c: a program outside the page or into a unit
       already programmed fails at once, as the flash it stands for. -->
  <suppress><id>misra-c2012-15.5</id><fileName>firmware/slcan.c</fileName></suppress>
  <suppress><id>misra-c2012-15.5</id><fileName>firmware/flash_store.c</fileName></suppress>
  <suppress><id>misra-c2012-15.5</id><fileName>firmware/main.c</fileName></suppress>
  <suppress><id>misra-c2012-15.5</id><fileName>firmware/tx_queue.c</fileName></suppress>
  <suppress><id>misra-c2012-15.5</id><fileName>firmware/uart_cmsdk.c</fileName></suppress>
  <suppress><id>misra-c2012-15.5</id><fileName>firmware/watchdog.c</fileName></suppress>
  <suppress><id>misra-c2012-15.5</id><fileName>firmware/flash_emul.c</fileName></suppress>
  <!-- 11.4 (advisory) integer to pointer: the board's memory-mapped registers (QEMU's
       mps2-an386, hw/arm/mps2.c: NVIC and SCB in board.h, the CMSDK timer and SysTick in
       clock_systick.c, the UART in uart_cmsdk.c, the watchdog in watchdog.c, CPACR in
       startup.c) are at fixed addresses; a volatile pointer made from the address is the only
       way C reaches them. In flash_emul.c, the other way round: the linker script's page
       size is a symbol whose address is the value (mps2_an386.ld), read as an integer. -->
  <suppress><id>misra-c2012-11.4</id><fileName>firmware/board.h</fileName></suppress>
  <suppress><id>misra-c2012-11.4</id><fileName>firmware/clock_systick.c</fileName></suppress>
  <suppress><id>misra-c2012-11.4</id><fileName>firmware/uart_cmsdk.c</fileName></suppress>
  <suppress><id>misra-c2012-11.4</id><fileName>firmware/watchdog.c</fileName></suppress>
  <suppress><id>misra-c2012-11.4</id><fileName>firmware/startup.c</fileName></suppress>
  <suppress><id>misra-c2012-11.4</id><fileName>firmware/flash_emul.c</fileName></suppress>
  <!-- 11.3 (required) cast between pointers to different object types, watchdog.c only: the
       no-init block is a region of the linker script (__noinit_start, untouched by resets),
       declared as uint32_t[] and used as the noinit_t it holds; the region is word-aligned
       and as large as noinit_t (mps2_an386.ld). cppcheck then cannot see noinit_t's members
       being used through the cast: its unusedStructMember is the same site. -->
  <suppress><id>misra-c2012-11.3</id><fileName>firmware/watchdog.c</fileName></suppress>
  <suppress><id>unusedStructMember</id><fileName>firmware/watchdog.c</fileName></suppress>
  <!-- 8.11 (advisory) extern array without its size: the linker script's symbols (region
       starts and ends in startup.c, the flash pages in flash_emul.c, the no-init block in
       watchdog.c, the key slot in main.c) have no size in C; the linker script defines them. -->
  <suppress><id>misra-c2012-8.11</id><fileName>firmware/startup.c</fileName></suppress>
  <suppress><id>misra-c2012-8.11</id><fileName>firmware/flash_emul.c</fileName></suppress>
  <suppress><id>misra-c2012-8.11</id><fileName>firmware/main.c</fileName></suppress>
  <suppress><id>misra-c2012-8.11</id><fileName>firmware/watchdog.c</fileName></suppress>
  <!-- comparePointers and 14.2 in startup.c's reset handler: .data is copied and .bss cleared
       between the linker script's start and end symbols of each region, one object to the
       linker though two to C; the loops run before any C object is valid, and advance a
       second pointer (the load address) beside the counter. -->
  <suppress><id>comparePointers</id><fileName>firmware/startup.c</fileName></suppress>
  <suppress><id>misra-c2012-14.2</id><fileName>firmware/startup.c</fileName></suppress>
  <!-- 2.5 (advisory) unused macro: replay_source.h's include guard; the header is the
       test-only replay source's (main.c includes it in the test image only). -->
  <suppress><id>misra-c2012-2.5</id><fileName>firmware/replay_source.h</fileName></suppress>
</suppressions>
