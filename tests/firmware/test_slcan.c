/* Host test of firmware/slcan.c: every command, every cause of a bad line, the encoder. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "landd_hex.h"
#include "slcan.h"

static slcan_bad_t parse(const char *line, slcan_cmd_t *c)
{
    return slcan_parse(line, strlen(line), c);
}

static void test_standard_frame(void **state)
{
    (void)state;
    slcan_cmd_t c;
    assert_int_equal(parse("t1238DEADBEEF00112233", &c), SLCAN_BAD_NONE);
    assert_int_equal(c.kind, SLCAN_CMD_FRAME);
    assert_int_equal(c.frame.id, 0x123);
    assert_int_equal(c.frame.flags, 0);
    assert_int_equal(c.frame.len, 8);
    const uint8_t want[8] = {0xDE, 0xAD, 0xBE, 0xEF, 0x00, 0x11, 0x22, 0x33};
    assert_memory_equal(c.frame.data, want, 8);
    assert_int_equal(parse("t7FF0", &c), SLCAN_BAD_NONE);
    assert_int_equal(c.frame.id, 0x7FF);
    assert_int_equal(c.frame.len, 0);
    assert_int_equal(parse("t10a2abcd", &c), SLCAN_BAD_NONE); /* lower-case hex */
    assert_int_equal(c.frame.id, 0x10A);
    assert_int_equal(c.frame.data[1], 0xCD);
}

static void test_extended_and_remote(void **state)
{
    (void)state;
    slcan_cmd_t c;
    assert_int_equal(parse("T1FFFFFFF201FF", &c), SLCAN_BAD_NONE);
    assert_int_equal(c.frame.id, 0x1FFFFFFF);
    assert_int_equal(c.frame.flags, NODE_FRAME_EXT);
    assert_int_equal(c.frame.len, 2);
    assert_int_equal(parse("r1003", &c), SLCAN_BAD_NONE);
    assert_int_equal(c.frame.flags, NODE_FRAME_RTR);
    assert_int_equal(c.frame.len, 3);
    assert_int_equal(parse("R000001008", &c), SLCAN_BAD_NONE);
    assert_int_equal(c.frame.flags, NODE_FRAME_EXT | NODE_FRAME_RTR);
    assert_int_equal(c.frame.id, 0x100);
}

static void test_bad_frames_by_cause(void **state)
{
    (void)state;
    slcan_cmd_t c;
    assert_int_equal(parse("t12", &c), SLCAN_BAD_LENGTH);          /* no DLC */
    assert_int_equal(parse("t1239", &c), SLCAN_BAD_LENGTH);        /* DLC 9 */
    assert_int_equal(parse("t1232AA", &c), SLCAN_BAD_LENGTH);      /* one byte short */
    assert_int_equal(parse("t1231AABB", &c), SLCAN_BAD_LENGTH);    /* one byte over */
    assert_int_equal(parse("t1231A", &c), SLCAN_BAD_LENGTH);       /* half a byte */
    assert_int_equal(parse("t12G1AA", &c), SLCAN_BAD_HEX);         /* in the ID */
    assert_int_equal(parse("t123XAA", &c), SLCAN_BAD_HEX);         /* the DLC */
    assert_int_equal(parse("t1231ZZ", &c), SLCAN_BAD_HEX);         /* the data */
    assert_int_equal(parse("t1232AAZ", &c), SLCAN_BAD_HEX);        /* short, and not hex */
    assert_int_equal(parse("t8001AA", &c), SLCAN_BAD_ID);          /* standard above 7FF */
    assert_int_equal(parse("T200000001AA", &c), SLCAN_BAD_ID);     /* extended above 1FFFFFFF */
    assert_int_equal(parse("r1231AA", &c), SLCAN_BAD_LENGTH);      /* remote frames carry no data */
}

/* DroneCAN rides on 29-bit frames: T and R are held to the same rules as t and r, each
 * bad line refused under its cause (and counted by slcan_parse_counted). */
static void test_bad_extended_frames_by_cause(void **state)
{
    (void)state;
    slcan_cmd_t c;
    assert_int_equal(parse("T1001552A8C3000000000000AA", &c), SLCAN_BAD_NONE); /* 8 bytes */
    assert_int_equal(c.frame.id, 0x1001552A);
    assert_int_equal(c.frame.len, 8);
    assert_int_equal(c.frame.data[0], 0xC3);
    assert_int_equal(c.frame.data[7], 0xAA);
    assert_int_equal(parse("T1001552a1c3", &c), SLCAN_BAD_NONE);  /* lower-case hex */
    assert_int_equal(c.frame.id, 0x1001552A);
    assert_int_equal(c.frame.data[0], 0xC3);
    assert_int_equal(parse("T000000000", &c), SLCAN_BAD_NONE);    /* ID 0, no data */
    assert_int_equal(c.frame.flags, NODE_FRAME_EXT);
    assert_int_equal(parse("T1234567", &c), SLCAN_BAD_LENGTH);    /* 7 ID digits, no DLC */
    assert_int_equal(parse("T12345678", &c), SLCAN_BAD_LENGTH);   /* no DLC */
    assert_int_equal(parse("T1234561AA", &c), SLCAN_BAD_LENGTH);  /* 7 ID digits: the DLC read as A */
    assert_int_equal(parse("T123456789", &c), SLCAN_BAD_LENGTH);  /* DLC 9 */
    assert_int_equal(parse("T123456782AA", &c), SLCAN_BAD_LENGTH);   /* one byte short */
    assert_int_equal(parse("T123456781AABB", &c), SLCAN_BAD_LENGTH); /* one byte over */
    assert_int_equal(parse("T123456781A", &c), SLCAN_BAD_LENGTH);    /* half a byte */
    assert_int_equal(parse("T1234567G1AA", &c), SLCAN_BAD_HEX);      /* in the ID */
    assert_int_equal(parse("T12345678XAA", &c), SLCAN_BAD_HEX);      /* the DLC */
    assert_int_equal(parse("T123456781ZZ", &c), SLCAN_BAD_HEX);      /* the data */
    assert_int_equal(parse("T123456782AAZ", &c), SLCAN_BAD_HEX);     /* short, and not hex */
    assert_int_equal(parse("T+12345671AA", &c), SLCAN_BAD_HEX);      /* a sign is no digit */
    assert_int_equal(parse("TFFFFFFFF0", &c), SLCAN_BAD_ID);         /* above 1FFFFFFF */
    assert_int_equal(parse("R123456781AA", &c), SLCAN_BAD_LENGTH);   /* remote frames carry no data */
    assert_int_equal(parse("R123456789", &c), SLCAN_BAD_LENGTH);     /* DLC 9 */
    slcan_rx_t rx;
    slcan_rx_init(&rx);
    const char *bad[] = {"T1234567", "T1234567G1AA", "TFFFFFFFF0"};
    for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
        (void)slcan_parse_counted(&rx, bad[i], strlen(bad[i]), &c);
    }
    assert_int_equal(rx.bad[SLCAN_BAD_LENGTH], 1);
    assert_int_equal(rx.bad[SLCAN_BAD_HEX], 1);
    assert_int_equal(rx.bad[SLCAN_BAD_ID], 1);
    /* What the node sends in 29 bits comes back as it went (8 ID digits, zero-padded). */
    node_frame_t f;
    memset(&f, 0, sizeof(f));
    f.id = 0x0001552Au;
    f.flags = NODE_FRAME_EXT;
    f.len = 8;
    for (unsigned i = 0; i < 8u; i++) {
        f.data[i] = (uint8_t)(0xA0u + i);
    }
    char buf[SLCAN_FRAME_MAX];
    const size_t n = slcan_encode_frame(&f, buf, sizeof(buf));
    assert_int_equal(n, 27);
    assert_memory_equal(buf, "T0001552A8A0A1A2A3A4A5A6A7\r", 27);
    assert_int_equal(slcan_parse(buf, n - 1u, &c), SLCAN_BAD_NONE);
    assert_int_equal(c.frame.id, f.id);
    assert_int_equal(c.frame.flags, f.flags);
    assert_memory_equal(c.frame.data, f.data, 8);
    f.id = 0x20000000u; /* beyond 29 bits: only the 29 are sent */
    f.len = 0;
    assert_int_equal(slcan_encode_frame(&f, buf, sizeof(buf)), 11);
    assert_memory_equal(buf, "T000000000\r", 11);
}

static void test_commands(void **state)
{
    (void)state;
    slcan_cmd_t c;
    const struct {
        const char *line;
        slcan_cmd_kind_t kind;
    } ok[] = {{"O", SLCAN_CMD_OPEN},      {"L", SLCAN_CMD_LISTEN},      {"C", SLCAN_CMD_CLOSE},
              {"S0", SLCAN_CMD_BITRATE},  {"S8", SLCAN_CMD_BITRATE},    {"V", SLCAN_CMD_VERSION},
              {"v", SLCAN_CMD_FW_VERSION}, {"N", SLCAN_CMD_SERIAL},     {"F", SLCAN_CMD_FLAGS},
              {"Z0", SLCAN_CMD_TIMESTAMP}, {"Z1", SLCAN_CMD_TIMESTAMP}};
    for (size_t i = 0; i < sizeof(ok) / sizeof(ok[0]); i++) {
        assert_int_equal(parse(ok[i].line, &c), SLCAN_BAD_NONE);
        assert_int_equal(c.kind, ok[i].kind);
    }
    assert_int_equal(parse("S6", &c), SLCAN_BAD_NONE);
    assert_int_equal(c.arg, 6);
    const char *bad[] = {"S9", "S", "S12", "Z2", "OO", "Cx", "X", "?", "\xff"};
    for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
        assert_int_equal(parse(bad[i], &c), SLCAN_BAD_UNKNOWN);
    }
}

static void test_vendor_and_clock(void **state)
{
    (void)state;
    slcan_cmd_t c;
    assert_int_equal(parse("@0000000123456789", &c), SLCAN_BAD_NONE);
    assert_int_equal(c.kind, SLCAN_CMD_CLOCK);
    assert_true(c.clock_us == 0x123456789ull);
    assert_int_equal(parse("@123", &c), SLCAN_BAD_LENGTH);
    assert_int_equal(parse("@000000000000000G", &c), SLCAN_BAD_HEX);
    assert_int_equal(parse("!Vmc", &c), SLCAN_BAD_NONE);
    assert_int_equal(c.kind, SLCAN_CMD_VENDOR);
    assert_int_equal(c.text_len, 3);
    assert_memory_equal(c.text, "Vmc", 3);
}

static unsigned dropped; /* lines feed() saw dropped */

/* Feeds text to rx; returns how many lines came out, the last one in last. */
static unsigned feed(slcan_rx_t *rx, const char *text, size_t n, char *last)
{
    unsigned lines = 0;
    for (size_t i = 0; i < n; i++) {
        const char *line = NULL;
        size_t len = 0;
        const slcan_rx_result_t r = slcan_rx_byte(rx, (uint8_t)text[i], &line, &len);
        if (r == SLCAN_RX_LINE) {
            lines++;
            memcpy(last, line, len + 1u);
        } else if (r == SLCAN_RX_DROPPED) {
            dropped++;
        }
    }
    return lines;
}

static void test_line_assembly(void **state)
{
    (void)state;
    slcan_rx_t rx;
    slcan_rx_init(&rx);
    char last[SLCAN_LINE_MAX + 1];
    /* CR or LF ends a line; empty lines are nothing, not errors. */
    assert_int_equal(feed(&rx, "\r\r\nO\rt1000\n", 11, last), 2);
    assert_string_equal(last, "t1000");
    assert_int_equal(rx.lines, 2);
    for (unsigned i = 0; i < SLCAN_BAD_N_CAUSES; i++) {
        assert_int_equal(rx.bad[i], 0);
    }
}

static void test_overlong_dropped_whole(void **state)
{
    (void)state;
    slcan_rx_t rx;
    slcan_rx_init(&rx);
    char last[SLCAN_LINE_MAX + 1] = "";
    char longline[1000];
    memset(longline, '1', sizeof(longline));
    longline[0] = 't';
    assert_int_equal(feed(&rx, longline, sizeof(longline), last), 0);
    dropped = 0;
    assert_int_equal(feed(&rx, "\r", 1, last), 0); /* its end: counted once, not returned */
    assert_int_equal(rx.bad[SLCAN_BAD_OVERLONG], 1);
    assert_int_equal(dropped, 1);
    /* A line of exactly SLCAN_LINE_MAX is still a line. */
    char maxline[SLCAN_LINE_MAX + 1];
    memset(maxline, 'B', SLCAN_LINE_MAX);
    maxline[0] = '!';
    maxline[SLCAN_LINE_MAX] = '\r';
    assert_int_equal(feed(&rx, maxline, sizeof(maxline), last), 1);
    assert_int_equal(strlen(last), SLCAN_LINE_MAX);
    assert_int_equal(feed(&rx, "t1000\r", 6, last), 1);
    assert_string_equal(last, "t1000");
    assert_int_equal(rx.bad[SLCAN_BAD_OVERLONG], 1);
}

static void test_lost_bytes_drop_the_line(void **state)
{
    (void)state;
    slcan_rx_t rx;
    slcan_rx_init(&rx);
    char last[SLCAN_LINE_MAX + 1] = "";
    /* "t1001AA" with bytes lost after "t10", then "1BB": not a frame of its own. */
    dropped = 0;
    assert_int_equal(feed(&rx, "t10", 3, last), 0);
    slcan_rx_lost(&rx);
    assert_int_equal(feed(&rx, "1BB\rt1000\r", 10, last), 1);
    assert_string_equal(last, "t1000");
    assert_int_equal(rx.bad[SLCAN_BAD_LOST], 1);
    assert_int_equal(rx.bad[SLCAN_BAD_NUL], 0);
    assert_int_equal(dropped, 1);
}

/* A NUL from the host is a bad line of its own cause, wherever it sits, never a UART loss;
 * a loss in the same line still counts as the loss. */
static void test_nul_is_a_bad_line_not_a_loss(void **state)
{
    (void)state;
    slcan_rx_t rx;
    slcan_rx_init(&rx);
    char last[SLCAN_LINE_MAX + 1] = "";
    const char text[] = {'t', '1', '0', '0', '\0', '\r', '\0', '!', 'S', '\r', '!', 'S', '\0', '\r',
                         't', '1', '0', '0', '0', '\r'};
    dropped = 0;
    assert_int_equal(feed(&rx, text, sizeof(text), last), 1);
    assert_string_equal(last, "t1000");
    assert_int_equal(rx.bad[SLCAN_BAD_NUL], 3);
    assert_int_equal(rx.bad[SLCAN_BAD_LOST], 0);
    assert_int_equal(dropped, 3);
    assert_string_equal(slcan_bad_name(SLCAN_BAD_NUL), "nul");
    assert_int_equal(feed(&rx, "t1", 2, last), 0);
    slcan_rx_lost(&rx);
    assert_int_equal(feed(&rx, "\0\r", 2, last), 0);
    assert_int_equal(rx.bad[SLCAN_BAD_LOST], 1);
    assert_int_equal(rx.bad[SLCAN_BAD_NUL], 3);
}

static void test_counted_parse(void **state)
{
    (void)state;
    slcan_rx_t rx;
    slcan_rx_init(&rx);
    slcan_cmd_t c;
    assert_int_equal(slcan_parse_counted(&rx, "t1239", 5, &c), SLCAN_BAD_LENGTH);
    assert_int_equal(slcan_parse_counted(&rx, "hello", 5, &c), SLCAN_BAD_UNKNOWN);
    assert_int_equal(slcan_parse_counted(&rx, "t1000", 5, &c), SLCAN_BAD_NONE);
    assert_int_equal(rx.bad[SLCAN_BAD_LENGTH], 1);
    assert_int_equal(rx.bad[SLCAN_BAD_UNKNOWN], 1);
}

static void test_encode_round_trip(void **state)
{
    (void)state;
    const node_frame_t frames[] = {
        {0, 0x180, 0, 8, {0x17, 0x7F, 0, 0, 0, 0, 0, 0x17}},
        {0, 0x181, 0, 1, {0xA5}},
        {0, 0x7FF, 0, 0, {0}},
        {0, 0x1ABCDEF0, NODE_FRAME_EXT, 3, {1, 2, 3}},
        {0, 0x123, NODE_FRAME_RTR, 4, {0}},
        {0, 0x100, NODE_FRAME_EXT | NODE_FRAME_RTR, 0, {0}},
    };
    for (size_t i = 0; i < sizeof(frames) / sizeof(frames[0]); i++) {
        char buf[SLCAN_FRAME_MAX];
        const size_t n = slcan_encode_frame(&frames[i], buf, sizeof(buf));
        assert_true(n > 1u);
        assert_int_equal(buf[n - 1u], '\r');
        slcan_cmd_t c;
        assert_int_equal(slcan_parse(buf, n - 1u, &c), SLCAN_BAD_NONE);
        assert_int_equal(c.frame.id, frames[i].id);
        assert_int_equal(c.frame.flags, frames[i].flags);
        assert_int_equal(c.frame.len, frames[i].len);
        if ((frames[i].flags & NODE_FRAME_RTR) == 0u) {
            assert_memory_equal(c.frame.data, frames[i].data, frames[i].len);
        }
    }
    char buf[SLCAN_FRAME_MAX];
    assert_int_equal(slcan_encode_frame(&frames[0], buf, sizeof(buf)), 22);
    assert_memory_equal(buf, "t1808177F000000000017\r", 22);
    assert_int_equal(slcan_encode_frame(&frames[0], buf, 21), 0); /* does not fit */
    const node_frame_t too_long = {0, 0x100, 0, 9, {0}};
    assert_int_equal(slcan_encode_frame(&too_long, buf, sizeof(buf)), 0);
}

/* SLCAN's hex is the one parser's (runtime/node/landd_hex.c, which the host programs' candump
 * and parameter file readers use too): every byte value reads the same through both. */
static void test_hex_is_the_shared_parser(void **state)
{
    (void)state;
    static const int want[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
    unsigned digits = 0;
    for (int b = 0; b < 256; b++) {
        const char c = (char)b;
        uint64_t v = 99u;
        const int d = landd_hex_digit(c);
        assert_int_equal(slcan_get_hex(&c, 1u, &v), d >= 0);
        if (d >= 0) {
            assert_int_equal(v, (uint64_t)want[d]);
            digits++;
        }
    }
    assert_int_equal(digits, 22u); /* 0-9, a-f, A-F */
    assert_int_equal(landd_hex_digit('f'), 15);
    assert_int_equal(landd_hex_digit('F'), 15);
    assert_int_equal(landd_hex_digit('g'), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hex_is_the_shared_parser),
        cmocka_unit_test(test_standard_frame),       cmocka_unit_test(test_extended_and_remote),
        cmocka_unit_test(test_bad_extended_frames_by_cause),
        cmocka_unit_test(test_bad_frames_by_cause),  cmocka_unit_test(test_commands),
        cmocka_unit_test(test_vendor_and_clock),     cmocka_unit_test(test_line_assembly),
        cmocka_unit_test(test_overlong_dropped_whole), cmocka_unit_test(test_lost_bytes_drop_the_line),
        cmocka_unit_test(test_nul_is_a_bad_line_not_a_loss),
        cmocka_unit_test(test_counted_parse),        cmocka_unit_test(test_encode_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
