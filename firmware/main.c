/*
 * The landd node on QEMU's mps2-an386: the port (node_port.h) over the board's drivers,
 * and the loop that drives node_loop. Everything a node decides (steps, what to send,
 * when a disarm is allowed, parameters and the store) is node_loop's; this file only
 * moves frames and time between the UART and it.
 *
 *   send        SLCAN-encode the frame into the UART (only while the channel is open; closed
 *               or listen-only is NODE_PORT_LINK_DOWN)
 *   now_us      the CMSDK timer 0 counter, widened to 64 bits (clock_systick.c)
 *   store       two emulated flash pages (flash_store.c over flash_emul.c)
 *
 * The loop: kick the watchdog, hand every complete SLCAN line to its command (frames to
 * node_loop_frame), node_loop_poll, then sleep until the next interrupt (a received
 * byte, a byte sent, or SysTick's millisecond tick). No pass does unbounded work, whatever
 * the input: at most BYTES_PER_PASS bytes, at most CATCHUP_STEPS_PER_PASS backup steps of a
 * replay clock's catch-up, and output never waits for the host (the transmit ring and the
 * frame queue below).
 *
 * Output when the host stops reading (live): text replies that do not fit the UART's
 * transmit ring are dropped whole and counted (tx_dropped); the node's frames wait in
 * tx_queue.h's queue, where the newest frame of an ID wins (tx_replaced; parameter replies
 * queue, one each), and a frame that finds it full is refused: the port's send fails
 * (tx_failed, and node_health's bus_errors), so a disarm stays pending in the node and goes
 * with a later step.
 *
 * Secured frames (param_secure.h, docs/security.md): the key and its counters (the set
 * replies' and each secured output's freshness reserve) in a key slot of two flash pages
 * apart from the store (key_slot.h). A node without a key refuses every set (no_key) and
 * says so at boot ("!I sets refused"): the flight image until one is provisioned (a key
 * store blob on the provisioning page, taken at boot); the test image seeds the test key
 * (tests/fixtures/secoc-test.key) into an empty slot, so the suites can set parameters
 * over SLCAN. The refusals by cause are on the "!S" line (sec_*), and the secured outputs
 * signed and sent bare (out_signed, out_no_key, out_store).
 *
 * Test hooks (LANDD_FW_TEST_HOOKS, the test image landd-fw-test.elf only): "!X" reset, "!T"
 * power cut, "!H" hang, and replay mode ("!R", its "!V", "!B", "!A" and the '@' clock, the
 * host's clock and configuration). The flight image (landd-fw.elf) refuses each of them.
 *
 * Replay mode (firmware/README.md): after "!R" as the first command, the clock is the
 * host's ('@' lines, node_loop_advance to each), the configuration comes from "!V"/"!B"/"!A"
 * lines before the first clock, there is no store, and every frame sent is preceded by the
 * time of the step that sent it, so the host can write the same log as build/replay.
 */
#include <string.h>

#include "board.h"
#include "clock_systick.h"
#include "flash_emul.h"
#include "flash_store.h"
#include "key_slot.h"
#include "landd_gen.h"
#include "landd_param_proto.h"
#include "node_dc_svc.h"
#include "node_loop.h"
#include "param_blob.h"
#if LANDD_FW_TEST_HOOKS
#include "replay_source.h"
#endif
#include "slcan.h"
#include "tx_queue.h"
#include "uart_cmsdk.h"
#include "watchdog.h"

#define WDOG_TIMEOUT_US 500000u /* the loop wakes every millisecond: this is a stall */
#define BYTES_PER_PASS 256u     /* a flood still lets the loop poll and kick */
/* A replay clock far ahead: its catch-up (up to NODE_ADVANCE_MAX_STEPS + 1 backup steps)
 * runs this many steps a pass, the watchdog kicked between passes, the input waiting. */
#define CATCHUP_STEPS_PER_PASS 8u
#define STAMP_LEN 18u           /* "@" + 16 hex + CR */
/* "!S" at its longest: 34 counters of up to 10 digits with their names, the reset cause:
 * 613 characters (384 was short of the 25 counters before the sec_ ones at 10 digits each). */
#define STATUS_MAX 640u
#define REPLY_MAX 96u
/* Replay's output is never dropped: input is taken only while the transmit ring has room
 * for the most that one line or one catch-up pass can write (its steps' times and frames,
 * a reply, the end-of-stream status). */
#define STEP_TX_MAX (STAMP_LEN + (NODE_MAX_TX * SLCAN_FRAME_MAX))
#define REPLAY_TX_RESERVE ((CATCHUP_STEPS_PER_PASS * STEP_TX_MAX) + STATUS_MAX + REPLY_MAX)
_Static_assert(REPLAY_TX_RESERVE <= UART_TX_RING, "the transmit ring holds a replay pass's output");
#if LANDD_FW_TEST_HOOKS
#define IMAGE_KIND "test"
#else
#define IMAGE_KIND "flight"
#endif

static node_loop_t loop; /* large: static, as nothing is allocated */
#if LANDD_PP_SECURED
static param_secure_t secure;
#endif
static landd_t configured; /* the one detector: configured here, run in place by the node loop */
static slcan_rx_t rx;

static tx_queue_t txq;

static struct fw_state {
    bool open;
    bool listen_only;
    bool replay;            /* replay mode */
    bool started;           /* its clock has started (node_loop_init ran) */
    bool from_memory;       /* the lines come from a replay stream in memory (replay_source.h) */
    bool cfg_failed;        /* a replay's configuration was refused: its frames are refused too */
    uint64_t clock_us;      /* replay clock */
    bool catching_up;       /* a clock line's backup steps are still being run */
#if LANDD_FW_TEST_HOOKS
    unsigned catchup_done;  /* steps of it run so far (node_loop_advance_part) */
#endif
    bool stamped;
    uint64_t stamp_us;      /* last '@' written */
#if LANDD_FW_TEST_HOOKS
    uint8_t cfg[PARAM_BLOB_MAX]; /* a replay's configuration blob ("!B") */
    size_t cfg_len;
#endif
    uint32_t frames;
    uint32_t closed;
    uint32_t refused;
    uint32_t tx;
    uint32_t tx_failed;
    uint32_t param_unserved;
    uint32_t store_ignored; /* loads of the store refused whole ("!I store ignored: why") */
    uint32_t overruns_seen;
    wdog_reset_t reset;
    bool restart_pending;   /* a DroneCAN RestartNode was granted (dc_restart) */
} s;

/* ---- output -------------------------------------------------------------------------- */

static void put_dec(char *buf, size_t *p, uint32_t value)
{
    static const char digits[] = "0123456789";
    char t[10];
    unsigned n = 0;
    uint32_t v = value;
    do {
        t[n] = digits[v % 10u];
        n++;
        v /= 10u;
    } while (v != 0u);
    while (n > 0u) {
        n--;
        buf[*p] = t[n];
        (*p)++;
    }
}

static void put_str(char *buf, size_t *p, const char *str)
{
    const size_t n = strlen(str);
    (void)memcpy(&buf[*p], str, n);
    *p += n;
}

static void reply(const char *str)
{
    (void)uart_puts(str); /* no room: dropped and counted by the UART (tx_dropped) */
}

/* A command's success answer: not sent for a stream from memory, which nobody waits on
 * (its errors are still sent, and counted by the host). */
static void ok(const char *str)
{
    if (!s.from_memory) {
        reply(str);
    }
}

static void error_line(const char *why)
{
    /* "!E why" then BEL: a host that only counts replies sees the BEL, a person the why. */
    char buf[96];
    size_t p = 0;
    put_str(buf, &p, "!E ");
    const size_t n = strlen(why);
    const size_t room = sizeof(buf) - p - 2u;
    const size_t k = (n < room) ? n : room;
    (void)memcpy(&buf[p], why, k);
    p += k;
    buf[p] = '\r';
    buf[p + 1u] = '\a';
    (void)uart_write(buf, p + 2u);
}

static void write_frame(const node_frame_t *f)
{
    char buf[SLCAN_FRAME_MAX];
    const size_t n = slcan_encode_frame(f, buf, sizeof(buf));
    (void)uart_write(buf, n);
}

/* The queued frames into the transmit ring, oldest first, as far as there is room. */
static void txq_pump(void)
{
    while ((tx_queue_head(&txq) != NULL) && (uart_tx_room() >= SLCAN_FRAME_MAX)) {
        write_frame(tx_queue_head(&txq));
        tx_queue_pop(&txq);
    }
}

/* Whether a newer f may take a queued frame's place: not a parameter reply (each request
 * its own), and of DroneCAN's frames (the 29-bit ones no classic frame of the spec has)
 * only a message in one frame (tx_queue.h). */
static bool txq_replaceable(const node_frame_t *f)
{
    if ((f->flags & NODE_FRAME_EXT) == 0u) {
        return f->id != LANDD_PP_REPLY_ID;
    }
    return !loop.dc.on || (landd_frame_lookup(f->id, true) >= 0) || tx_queue_dronecan_whole(f);
}

/* Live output of one frame (the policy at the top of this file). */
static int txq_put(const node_frame_t *f)
{
    if (tx_queue_put(&txq, f, txq_replaceable(f)) == TX_QUEUE_FULL) {
        return -1;
    }
    txq_pump();
    return 0;
}

/* ---- the port ------------------------------------------------------------------------ */

static int port_send(void *ctx, const node_frame_t *f)
{
    (void)ctx;
    if (!s.open || s.listen_only) {
        /* The channel is closed (or listen-only): the link is down. A periodic frame not sent
         * then is no fault; a disarm stays pending (node_loop). */
        return NODE_PORT_LINK_DOWN;
    }
    if (!s.replay) {
        return txq_put(f);
    } /* replay: on_event writes it behind the step's time */
    return 0;
}

static uint64_t port_now_us(void *ctx)
{
    (void)ctx;
    return s.replay ? s.clock_us : clock_now_us();
}

/* While a flash erase runs (longer than the watchdog period): the watchdog kicked, the
 * core asleep until the next interrupt (SysTick's millisecond at the latest), the UART
 * still receiving into its ring. */
static void flash_wait(void *ctx)
{
    (void)ctx;
    wdog_kick();
    board_wait_for_interrupt();
}

static long port_store_load(void *ctx, uint8_t *buf, size_t cap)
{
    (void)ctx;
    return flash_store_load(flash_emul_dev(flash_wait), buf, cap);
}

static int port_store_save(void *ctx, const uint8_t *blob, size_t len)
{
    (void)ctx;
    return flash_store_save(flash_emul_dev(flash_wait), blob, len);
}

/* The key slot: param_secure.h's blob in two flash pages of its own (key_slot.h), apart
 * from the parameter store and never sent on the bus. Provisioned by a programmer through
 * the provisioning page (key_slot_provision at boot), or, in the test image only, seeded
 * with the test key (tests/fixtures/secoc-test.key) when it holds none. */
#if LANDD_PP_SECURED
#if LANDD_FW_TEST_HOOKS
static const uint8_t test_key[LANDD_AES_KEY_LEN] = {0x6c, 0x61, 0x6e, 0x64, 0x64, 0x2d, 0x74, 0x65,
                                                    0x73, 0x74, 0x2d, 0x6b, 0x65, 0x79, 0x2d, 0x31};

/* An empty slot gets the test key, written as any slot write is (atomic, key_slot.h). */
static void seed_test_key(void)
{
    uint8_t blob[PARAM_SECURE_BLOB_MAX];
    if (key_slot_load(flash_emul_key_dev(flash_wait), blob, sizeof(blob)) == 0) {
        param_secure_slot_t slot;
        (void)memset(&slot, 0, sizeof(slot));
        slot.have_key = true;
        slot.key_id = (uint8_t)LANDD_PP_SECURE_SET_REQUEST_KEY_ID;
        (void)memcpy(slot.key, test_key, sizeof(test_key));
        param_secure_encode(&slot, blob);
        (void)key_slot_save(flash_emul_key_dev(flash_wait), blob, param_secure_blob_len(&slot));
        (void)memset(&slot, 0, sizeof(slot));
    }
    (void)memset(blob, 0, sizeof(blob));
}
#endif

/* The line that says what became of a key store blob on the provisioning page (never the key). */
static void provision_said(key_slot_prov_t r, uint8_t id)
{
    static const char *const said[] = {"", "!I key provisioned: key ID ", "!I key provisioned already: key ID ",
                                       "!I key provisioning refused (another key under that ID; rotate to a new key ID): key ID ",
                                       "!I key provisioning failed (flash), kept for the next boot"};
    if (r == KEY_SLOT_PROV_NONE) {
        return;
    }
    char buf[112];
    size_t p = 0;
    put_str(buf, &p, said[r]);
    if (r != KEY_SLOT_PROV_FAILED) {
        put_dec(buf, &p, id);
    }
    put_str(buf, &p, "\r");
    (void)uart_write(buf, p);
}

static long port_key_load(void *ctx, uint8_t *buf, size_t cap)
{
    (void)ctx;
    return key_slot_load(flash_emul_key_dev(flash_wait), buf, cap);
}

static int port_key_save(void *ctx, const uint8_t *blob, size_t len)
{
    (void)ctx;
    return key_slot_save(flash_emul_key_dev(flash_wait), blob, len);
}
#endif

/* ---- DroneCAN (docs/dronecan.md) ----------------------------------------------------- */

/* The node's DroneCAN node ID when the store holds no CANNODE_NODE_ID (firmware/README.md
 * "DroneCAN"): a build setting, the default a set over the bus replaces from the next start.
 * 0 is the classic node (no DroneCAN at all), 1..127 joins the bus as that node. Replay mode
 * stays classic whatever it is, as build/replay. */
#ifndef LANDD_FW_NODE_ID
#define LANDD_FW_NODE_ID 0u
#endif
_Static_assert(LANDD_FW_NODE_ID <= 127u, "a DroneCAN node ID is 1..127 (0: DroneCAN off)");

#define UID_TAG "landd-fw"
#define UID_TAG_LEN 8u
#define UID_NODE_AT 12u

/* GetNodeInfo's unique ID. The AN386 has no factory unique ID (a real MCU has one: STM32's
 * 96-bit UID, nRF's FICR DEVICEID), so it is derived, the same at every boot: the core's
 * CPUID (little-endian), the tag "landd-fw", then the node ID, the rest zero. Node IDs are
 * unique on a bus, so the IDs of the landd nodes on one bus differ too. */
static void dc_unique_id(void *ctx, uint8_t id[16])
{
    (void)ctx;
    const uint32_t cpuid = board_cpuid();
    (void)memset(id, 0, NODE_DC_UNIQUE_ID_BYTES);
    for (unsigned i = 0u; i < 4u; i++) {
        id[i] = (uint8_t)(cpuid >> (8u * i));
    }
    (void)memcpy(&id[4], UID_TAG, UID_TAG_LEN);
    id[UID_NODE_AT] = loop.dc.node_id; /* the running one */
}

/* A granted RestartNode: the loop resets the board once its response is on the wire. */
static int dc_restart(void *ctx)
{
    (void)ctx;
    s.restart_pending = true;
    return 0;
}

/* DroneCAN on after node_loop_init (which leaves it off), in live mode only. */
static void dc_start(void)
{
    static const node_dc_port_t dc_hooks = {NULL, dc_unique_id, dc_restart};
    node_loop_dronecan_port(&loop, &dc_hooks);
    node_loop_node_id_default(&loop, (uint8_t)LANDD_FW_NODE_ID);
    const uint8_t id = node_loop_node_id(&loop); /* the store's, else the build's */
    if (node_loop_dronecan(&loop, id) && loop.dc.on) {
        char buf[40];
        size_t p = 0;
        put_str(buf, &p, "!I DroneCAN node ");
        put_dec(buf, &p, (uint32_t)id);
        put_str(buf, &p, "\r");
        (void)uart_write(buf, p);
    }
}

/* The response of a granted RestartNode out first (the queue into the ring, the ring onto
 * the wire, the watchdog served meanwhile), then the reset a button would do. A host that
 * stopped reading does not hold the restart off: after RESTART_DRAIN_US it resets anyway. */
#define RESTART_DRAIN_US 200000u
static void dc_restart_now(void)
{
    const uint64_t until = clock_now_us() + RESTART_DRAIN_US;
    while (((tx_queue_head(&txq) != NULL) || !uart_tx_idle()) && (clock_now_us() < until)) {
        wdog_kick();
        txq_pump();
    }
    board_reset();
}

#if LANDD_FW_TEST_HOOKS
/* Replay has no store, as build/replay: a log's parameter sets are refused the same way. */
static const node_port_t replay_port = {NULL, port_send, port_now_us, NULL, NULL};
#endif

static void on_event(void *ctx, const node_event_t *e)
{
    (void)ctx;
    char buf[96];
    size_t p = 0;
    switch (e->kind) {
    case NODE_EV_SENT:
        s.tx++;
        if (s.replay) {
            if (!s.stamped || (e->t_us != s.stamp_us)) {
                buf[0] = '@';
                slcan_put_hex(&buf[1], e->t_us, 16u);
                buf[17] = '\r';
                (void)uart_write(buf, STAMP_LEN);
                s.stamped = true;
                s.stamp_us = e->t_us;
            }
            write_frame(e->frame);
        }
        break;
    case NODE_EV_SEND_FAILED:
        s.tx_failed++;
        break;
    case NODE_EV_PARAM_UNSERVED:
        s.param_unserved++;
        break;
    case NODE_EV_STORE_LOADED:
        put_str(buf, &p, "!I store loaded ");
        put_dec(buf, &p, e->count);
        put_str(buf, &p, "\r");
        (void)uart_write(buf, p);
        break;
    case NODE_EV_STORE_IGNORED:
        s.store_ignored++;
        /* An information line, not an error reply: no command caused it. */
        put_str(buf, &p, "!I store ignored: ");
        put_str(buf, &p, (e->why != NULL) ? e->why : "?");
        put_str(buf, &p, "\r");
        (void)uart_write(buf, p);
        break;
    default:
        break;
    }
}

/* ---- commands ------------------------------------------------------------------------ */

static void frame_cmd(node_frame_t *f);

static void configure_default(void)
{
    (void)landd_init(&configured, &landd_spec, landd_find_vehicle(&landd_spec, LANDD_DEFAULT_VEHICLE));
}

typedef struct {
    const char *name;
    uint32_t value;
} counter_t;

static void put_counters(char *buf, size_t *p, const char *prefix, const counter_t *c, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        put_str(buf, p, " ");
        put_str(buf, p, prefix);
        put_str(buf, p, c[i].name);
        put_str(buf, p, "=");
        put_dec(buf, p, c[i].value);
    }
}

/* "!S name=value ...": every counter a test or a person needs to see what was dropped. */
static void status_line(void)
{
    const uart_stats_t u = uart_stats();
    const counter_t lines[] = {{"lines", rx.lines}, {"frames", s.frames}, {"closed", s.closed},
                               {"refused", s.refused}};
    counter_t bad[(size_t)SLCAN_BAD_N_CAUSES - 1u];
    for (unsigned i = 1; i < (unsigned)SLCAN_BAD_N_CAUSES; i++) {
        bad[i - 1u].name = slcan_bad_name((slcan_bad_t)i);
        bad[i - 1u].value = rx.bad[i];
    }
    const counter_t link[] = {{"rx_bytes", u.rx_bytes},       {"uart_overruns", u.overruns},
                              {"tx", s.tx},                 {"tx_failed", s.tx_failed},
                              {"tx_replaced", txq.replaced}, {"tx_dropped", u.tx_dropped},
                              {"param_unserved", s.param_unserved}, {"store_ignored", s.store_ignored},
                              {"boots", wdog_boot_count()}};
#if LANDD_PP_SECURED
    const counter_t sec[] = {{"accepted", secure.accepted},
                             {"mac", secure.refused[PARAM_SECURE_REFUSED_MAC]},
                             {"freshness", secure.refused[PARAM_SECURE_REFUSED_FRESHNESS]},
                             {"no_key", secure.refused[PARAM_SECURE_REFUSED_NO_KEY]},
                             {"layout", secure.refused[PARAM_SECURE_REFUSED_LAYOUT]},
                             {"store", secure.refused[PARAM_SECURE_REFUSED_STORE]},
                             {"out_signed", secure.out_signed},
                             {"out_no_key", secure.out_unsigned[PARAM_SECURE_REFUSED_NO_KEY]},
                             {"out_store", secure.out_unsigned[PARAM_SECURE_REFUSED_STORE]}};
#endif
    char buf[STATUS_MAX];
    size_t p = 0;
    put_str(buf, &p, "!S");
    put_counters(buf, &p, "", lines, sizeof(lines) / sizeof(lines[0]));
    put_counters(buf, &p, "bad_", bad, sizeof(bad) / sizeof(bad[0]));
    put_counters(buf, &p, "", link, sizeof(link) / sizeof(link[0]));
#if LANDD_PP_SECURED
    put_counters(buf, &p, "sec_", sec, sizeof(sec) / sizeof(sec[0]));
#endif
    put_str(buf, &p, " reset=");
    put_str(buf, &p, wdog_reset_name(s.reset));
    put_str(buf, &p, "\r");
    (void)uart_write(buf, p);
}

#if LANDD_FW_TEST_HOOKS
/* Replay configuration: only in replay mode, before its clock starts. */
static bool configuring(void)
{
    if (!s.replay || s.started) {
        s.refused++;
        error_line("only in replay mode before the first clock");
        return false;
    }
    return true;
}

/* A configuration line was refused: the replay would run with another configuration than
 * asked for, so nothing of it runs (every clock and frame refused, each answered BEL). */
static void config_refused(const char *why)
{
    s.refused++;
    s.cfg_failed = true;
    error_line(why);
}

/* The test image's own vendor lines; false when t is none of them. */
static bool test_hook(const char *t, size_t n)
{
    if ((n == 1u) && (t[0] == 'R')) {
        if (s.replay || s.open || (s.frames != 0u)) {
            s.refused++;
            error_line("replay mode only as the first command");
            return true;
        }
        s.replay = true;
        configure_default();
        ok("\r");
    } else if ((n > 1u) && (t[0] == 'V')) {
        if (!configuring()) {
            return true;
        }
        char name[32];
        const size_t k = ((n - 1u) < (sizeof(name) - 1u)) ? (n - 1u) : (sizeof(name) - 1u);
        memcpy(name, t + 1, k);
        name[k] = '\0';
        const landd_vehicle_t *v = landd_find_vehicle(&landd_spec, name);
        if ((v == NULL) || (landd_init(&configured, &landd_spec, v) != LANDD_OK)) {
            config_refused("unknown vehicle");
            return true;
        }
        s.cfg_len = 0;
        ok("\r");
    } else if ((n > 1u) && (t[0] == 'B')) {
        if (!configuring()) {
            return true;
        }
        const size_t bytes = (n - 1u) / 2u;
        if ((((n - 1u) % 2u) != 0u) || (bytes > (sizeof(s.cfg) - s.cfg_len))) {
            config_refused("blob chunk: odd length or too long");
            return true;
        }
        for (size_t i = 0; i < bytes; i++) {
            uint64_t b = 0;
            if (!slcan_get_hex(t + 1 + (2u * i), 2u, &b)) {
                config_refused("blob chunk: not hex");
                return true;
            }
            s.cfg[s.cfg_len++] = (uint8_t)b;
        }
        ok("\r");
    } else if ((n == 1u) && (t[0] == 'A')) {
        if (!configuring()) {
            return true;
        }
        uint32_t mask = 0;
        const param_blob_status_t st = param_blob_apply(s.cfg, s.cfg_len, &configured, &mask);
        s.cfg_len = 0;
        if (st != PARAM_BLOB_OK) {
            config_refused(param_blob_status_name(st));
            return true;
        }
        ok("\r");
    } else if ((n == 9u) && (t[0] == 'T')) {
        /* "!T" + 8 hex: the next save is cut by a reset after that many byte operations. */
        uint64_t ops = 0;
        if (!slcan_get_hex(t + 1, 8u, &ops)) {
            s.refused++;
            error_line("!T takes 8 hex digits");
            return true;
        }
        flash_emul_tear_after((uint32_t)ops);
        ok("\r");
    } else if ((n == 1u) && (t[0] == 'X')) {
        /* A reset, as the button would: the store must come back from flash (tests). */
        reply("\r");
        while (!uart_tx_idle()) {
        } /* the reply out first: the test waits for it */
        board_reset();
    } else if ((n == 1u) && (t[0] == 'H')) {
        /* A stalled loop, on request, so that a test can see the watchdog catch one. */
        if (!s.replay) {
            s.refused++;
            error_line("only in replay mode");
            return true;
        }
        /* Stuck with every interrupt off: no kick, no UART, no SysTick. Sleeping rather than
         * spinning only saves QEMU the instructions (with -icount a busy second of guest
         * time is ~25 s here); to the watchdog both are the same stall. */
        board_quiesce();
        for (;;) {
            board_wait_for_interrupt();
        }
    } else {
        return false;
    }
    return true;
}
#endif

static void vendor(const char *t, size_t n)
{
    if ((n == 1u) && (t[0] == 'S')) {
        status_line();
    } else if ((n > 1u) && (t[0] == 'F')) {
        /* "!F" + a frame line: an error frame the controller reports (SLCAN has none of its
         * own); the node counts it and takes nothing from it, as from SocketCAN's. */
        slcan_cmd_t c;
        if ((slcan_parse(&t[1], n - 1u, &c) != SLCAN_BAD_NONE) || (c.kind != SLCAN_CMD_FRAME)) {
            s.refused++;
            error_line("!F takes a frame");
            return;
        }
        c.frame.flags |= (uint8_t)NODE_FRAME_ERR;
        frame_cmd(&c.frame);
    }
#if LANDD_FW_TEST_HOOKS
    else if (test_hook(t, n)) {
        /* done */
    }
#else
    else if ((n >= 1u) && ((t[0] == 'R') || (t[0] == 'V') || (t[0] == 'B') || (t[0] == 'A') || (t[0] == 'T') ||
                           (t[0] == 'X') || (t[0] == 'H'))) {
        s.refused++;
        error_line("test hook: not in the flight image");
    }
#endif
    else {
        s.refused++;
        error_line("unknown vendor command");
    }
}

#if LANDD_FW_TEST_HOOKS
static void clock_cmd(uint64_t t)
{
    if (s.cfg_failed) {
        s.refused++;
        reply("\a");
        return;
    }
    if (!s.replay) {
        s.refused++;
        error_line("a clock only in replay mode");
        return;
    }
    if (!s.started) {
        s.clock_us = t;
        node_loop_init(&loop, &replay_port, &configured, on_event, NULL);
        node_loop_set_passive(&loop, s.listen_only);
        s.started = true;
        ok("\r");
    } else if (t < s.clock_us) {
        s.refused++;
        error_line("time goes backwards");
    } else {
        /* The backup steps due run in the next passes (catch_up); the reply when they are done. */
        s.clock_us = t;
        s.catching_up = true;
        s.catchup_done = 0u;
    }
}

/* One pass's share of a clock line's backup steps. */
static void catch_up(void)
{
    if (node_loop_advance_part(&loop, s.clock_us, &s.catchup_done, CATCHUP_STEPS_PER_PASS)) {
        s.catching_up = false;
        ok("\r");
    }
}
#else
static void clock_cmd(uint64_t t)
{
    (void)t;
    s.refused++;
    error_line("test hook: not in the flight image");
}
#endif

static void frame_cmd(node_frame_t *f)
{
    if (!s.open || (s.replay && !s.started) || s.cfg_failed) {
        s.closed++;
        reply("\a");
        return;
    }
    s.frames++;
    f->t_us = s.replay ? s.clock_us : clock_now_us();
    node_loop_frame(&loop, f);
    ok(((f->flags & NODE_FRAME_EXT) != 0u) ? "Z\r" : "z\r");
}

static void line(const char *text, size_t len)
{
    slcan_cmd_t c;
    if (slcan_parse_counted(&rx, text, len, &c) != SLCAN_BAD_NONE) {
        reply("\a");
        return;
    }
    switch (c.kind) {
    case SLCAN_CMD_FRAME:
        frame_cmd(&c.frame);
        break;
    case SLCAN_CMD_OPEN:
    case SLCAN_CMD_LISTEN:
        if (s.open) {
            reply("\a");
        } else {
            s.open = true;
            s.listen_only = c.kind == SLCAN_CMD_LISTEN;
            node_loop_set_passive(&loop, s.listen_only); /* a listening node serves no request */
            ok("\r");
        }
        break;
    case SLCAN_CMD_CLOSE:
        if (s.open) {
            ok("\r");
        } else {
            reply("\a");
        }
        s.open = false;
        break;
    case SLCAN_CMD_BITRATE:
        reply(s.open ? "\a" : "\r"); /* a UART link has no bit rate to set */
        break;
    case SLCAN_CMD_VERSION:
        reply("V1013\r");
        break;
    case SLCAN_CMD_FW_VERSION:
        reply("v0100\r");
        break;
    case SLCAN_CMD_SERIAL:
        reply("NLD01\r");
        break;
    case SLCAN_CMD_FLAGS: {
        /* Bit 3, data overrun: bytes the UART lost since the last F. */
        const uint32_t o = uart_stats().overruns;
        char buf[4] = {'F', '0', '0', '\r'};
        slcan_put_hex(&buf[1], (o != s.overruns_seen) ? 0x08u : 0u, 2u);
        s.overruns_seen = o;
        (void)uart_write(buf, sizeof(buf));
        break;
    }
    case SLCAN_CMD_TIMESTAMP:
        reply((c.arg == 0u) ? "\r" : "\a");
        break;
    case SLCAN_CMD_CLOCK:
        clock_cmd(c.clock_us);
        break;
    case SLCAN_CMD_VENDOR:
        vendor(c.text, c.text_len);
        break;
    default:
        reply("\a");
        break;
    }
}

/* The next received byte: the replay stream in memory while there is one, then the UART.
 * The end of the stream is reported (status, then "!END") for the host to stop on. */
static bool next_byte(uint8_t *b)
{
#if LANDD_FW_TEST_HOOKS
    if (s.from_memory) {
        if (replay_source_getc(b)) {
            return true;
        }
        s.from_memory = false;
        status_line();
        reply("!END\r");
    }
#endif
    bool gap = false;
    if (!uart_getc(b, &gap)) {
        return false;
    }
    if (gap) {
        slcan_rx_lost(&rx);
    }
    return true;
}

/* Whether the loop may take another input byte now: not during a catch-up, and in replay
 * not until the transmit ring has room for what it may cause (replay drops no output). */
static bool may_take_input(void)
{
    return !s.catching_up && (!s.replay || (uart_tx_room() >= REPLAY_TX_RESERVE));
}

int main(void)
{
    static const node_port_t live_port = {NULL, port_send, port_now_us, port_store_load, port_store_save};
#if LANDD_PP_SECURED
    static const param_secure_port_t secure_port = {NULL, port_key_load, port_key_save};
#endif
    s.reset = wdog_reset_reason();
    clock_init();
    uart_init();
    slcan_rx_init(&rx);
    tx_queue_init(&txq);
    wdog_start(WDOG_TIMEOUT_US);
#if LANDD_PP_SECURED
    /* The key slot's writes (an erase each) before the boot line: a host that starts on the
     * boot line finds the loop running, not stalled in an erase. */
    uint8_t prov_id = 0u;
    const key_slot_prov_t prov =
        key_slot_provision(flash_emul_key_dev(flash_wait), flash_emul_provision_dev(flash_wait), &prov_id);
#if LANDD_FW_TEST_HOOKS
    seed_test_key();
#endif
#endif

    char boot[96];
    size_t p = 0;
    put_str(boot, &p, "!BOOT landd-fw " LANDD_GEN_VERSION " reset=");
    put_str(boot, &p, wdog_reset_name(s.reset));
    put_str(boot, &p, " boots=");
    put_dec(boot, &p, wdog_boot_count());
    put_str(boot, &p, " image=" IMAGE_KIND "\r");
    (void)uart_write(boot, p);

    configure_default();
    node_loop_init(&loop, &live_port, &configured, on_event, NULL);
#if LANDD_PP_SECURED
    provision_said(prov, prov_id);
    if (!param_secure_init(&secure, &param_secure_spec_config, &secure_port, NULL)) {
        (void)uart_puts("!I sets refused: no key provisioned (secured sets, docs/security.md)\r");
    }
    node_loop_set_secure(&loop, &secure);
#endif
    dc_start();
#if LANDD_FW_TEST_HOOKS
    s.from_memory = replay_source_init();
#endif

    for (;;) {
        wdog_kick();
#if LANDD_FW_TEST_HOOKS
        if (s.catching_up) {
            catch_up();
        }
#endif
        uint8_t b = 0;
        for (unsigned i = 0; (i < BYTES_PER_PASS) && may_take_input() && next_byte(&b); i++) {
            const char *text = NULL;
            size_t len = 0;
            const slcan_rx_result_t r = slcan_rx_byte(&rx, b, &text, &len);
            if (r == SLCAN_RX_LINE) {
                line(text, len);
            } else if (r == SLCAN_RX_DROPPED) {
                reply("\a"); /* every line is answered, a dropped one too */
            } else {
                /* the line goes on */
            }
        }
        if (!s.replay) {
            (void)node_loop_poll(&loop);
        }
        txq_pump();
        if (s.restart_pending) {
            dc_restart_now();
        }
        board_irq_disable();
        if (!s.from_memory && !s.catching_up && uart_rx_empty()) {
            board_wait_for_interrupt();
        }
        board_irq_enable();
    }
}
