/* SLCAN line assembly, parsing and encoding: see slcan.h. */
#include "slcan.h"

#include <string.h>

#include "landd_hex.h"

bool slcan_get_hex(const char *s, unsigned n, uint64_t *v)
{
    uint64_t x = 0u;
    for (unsigned i = 0; i < n; i++) {
        const int d = landd_hex_digit(s[i]);
        if (d < 0) {
            return false;
        }
        x = (x << 4) | (uint64_t)d;
    }
    *v = x;
    return true;
}

void slcan_put_hex(char *out, uint64_t v_in, unsigned n)
{
    static const char digits[] = "0123456789ABCDEF";
    uint64_t v = v_in;
    for (unsigned i = 0; i < n; i++) {
        out[n - 1u - i] = digits[v & 0xFu];
        v >>= 4;
    }
}

void slcan_rx_init(slcan_rx_t *rx)
{
    (void)memset(rx, 0, sizeof(*rx));
}

slcan_rx_result_t slcan_rx_byte(slcan_rx_t *rx, uint8_t b, const char **line, size_t *len)
{
    if ((b == (uint8_t)'\r') || (b == (uint8_t)'\n')) {
        if (rx->discarding != SLCAN_BAD_NONE) {
            rx->bad[rx->discarding]++; /* one count per dropped line, however long */
            rx->discarding = SLCAN_BAD_NONE;
            rx->len = 0;
            return SLCAN_RX_DROPPED;
        }
        if (rx->len == 0u) {
            return SLCAN_RX_MORE; /* an empty line: python-can and slcand send a few to flush */
        }
        rx->buf[rx->len] = '\0';
        *line = rx->buf;
        *len = rx->len;
        rx->len = 0;
        rx->lines++;
        return SLCAN_RX_LINE;
    }
    if (b == 0u) {
        /* The host sent it: a bad line, not a loss (a loss already marked wins). */
        if (rx->discarding != SLCAN_BAD_LOST) {
            rx->discarding = SLCAN_BAD_NUL;
        }
        return SLCAN_RX_MORE;
    }
    if (rx->discarding != SLCAN_BAD_NONE) {
        return SLCAN_RX_MORE;
    }
    if (rx->len >= SLCAN_LINE_MAX) {
        rx->discarding = SLCAN_BAD_OVERLONG;
        return SLCAN_RX_MORE;
    }
    rx->buf[rx->len] = (char)b;
    rx->len++;
    return SLCAN_RX_MORE;
}

void slcan_rx_lost(slcan_rx_t *rx)
{
    rx->discarding = SLCAN_BAD_LOST; /* wins over overlong and NUL: the line is damaged */
}

/* The ID's hex digits: 8 for an extended frame, 3 for a standard one. */
static size_t id_digits(bool ext)
{
    size_t n = 3u;
    if (ext) {
        n = 8u;
    }
    return n;
}

/* t/T/r/R: ID, DLC, data; the whole line must be used. */
static slcan_bad_t parse_frame(const char *line, size_t len, slcan_cmd_t *cmd)
{
    const bool ext = (line[0] == 'T') || (line[0] == 'R');
    const bool rtr = (line[0] == 'r') || (line[0] == 'R');
    const size_t idlen = id_digits(ext);
    if (len < (1u + idlen + 1u)) {
        return SLCAN_BAD_LENGTH;
    }
    uint64_t id = 0;
    uint64_t dlc = 0;
    if (!slcan_get_hex(&line[1], (unsigned)idlen, &id) || !slcan_get_hex(&line[1u + idlen], 1u, &dlc)) {
        return SLCAN_BAD_HEX;
    }
    if (ext ? (id > 0x1FFFFFFFu) : (id > 0x7FFu)) {
        return SLCAN_BAD_ID;
    }
    if (dlc > 8u) {
        return SLCAN_BAD_LENGTH;
    }
    const size_t data_digits = rtr ? (size_t)0 : ((size_t)2 * (size_t)dlc);
    const size_t want = 1u + idlen + 1u + data_digits;
    if (len != want) {
        /* A hex digit short or over: the DLC and the data disagree. */
        for (size_t i = 1u + idlen + 1u; i < len; i++) {
            if (landd_hex_digit(line[i]) < 0) {
                return SLCAN_BAD_HEX;
            }
        }
        return SLCAN_BAD_LENGTH;
    }
    (void)memset(&cmd->frame, 0, sizeof(cmd->frame));
    cmd->frame.id = (uint32_t)id;
    cmd->frame.flags = (uint8_t)((ext ? NODE_FRAME_EXT : 0u) | (rtr ? NODE_FRAME_RTR : 0u));
    cmd->frame.len = (uint8_t)dlc;
    if (!rtr) {
        for (unsigned i = 0; i < dlc; i++) {
            uint64_t byte = 0;
            if (!slcan_get_hex(&line[1u + idlen + 1u + (2u * (size_t)i)], 2u, &byte)) {
                return SLCAN_BAD_HEX;
            }
            cmd->frame.data[i] = (uint8_t)byte;
        }
    }
    cmd->kind = SLCAN_CMD_FRAME;
    return SLCAN_BAD_NONE;
}

slcan_bad_t slcan_parse(const char *line, size_t len, slcan_cmd_t *cmd)
{
    (void)memset(cmd, 0, sizeof(*cmd));
    if (len == 0u) {
        return SLCAN_BAD_UNKNOWN;
    }
    switch (line[0]) {
    case 't':
    case 'T':
    case 'r':
    case 'R':
        return parse_frame(line, len, cmd);
    case '@': {
        if (len != 17u) {
            return SLCAN_BAD_LENGTH;
        }
        if (!slcan_get_hex(&line[1], 16u, &cmd->clock_us)) {
            return SLCAN_BAD_HEX;
        }
        cmd->kind = SLCAN_CMD_CLOCK;
        return SLCAN_BAD_NONE;
    }
    case '!':
        cmd->kind = SLCAN_CMD_VENDOR;
        cmd->text = &line[1];
        cmd->text_len = len - 1u;
        return SLCAN_BAD_NONE;
    case 'S':
    case 'Z': {
        const int arg = (len == 2u) ? landd_hex_digit(line[1]) : -1;
        int max = 1; /* Z0/Z1 timestamps */
        if (line[0] == 'S') {
            max = 8; /* S0..S8 bit rates */
        }
        if ((arg < 0) || (arg > max)) {
            return SLCAN_BAD_UNKNOWN;
        }
        cmd->kind = (line[0] == 'S') ? SLCAN_CMD_BITRATE : SLCAN_CMD_TIMESTAMP;
        cmd->arg = (unsigned)arg;
        return SLCAN_BAD_NONE;
    }
    default:
        break;
    }
    static const struct slcan_simple {
        char c;
        slcan_cmd_kind_t kind;
    } simple[] = {{'O', SLCAN_CMD_OPEN},    {'L', SLCAN_CMD_LISTEN},     {'C', SLCAN_CMD_CLOSE},
                  {'V', SLCAN_CMD_VERSION}, {'v', SLCAN_CMD_FW_VERSION}, {'N', SLCAN_CMD_SERIAL},
                  {'F', SLCAN_CMD_FLAGS}};
    for (size_t i = 0; i < (sizeof(simple) / sizeof(simple[0])); i++) {
        const char c = simple[i].c;
        if ((line[0] == c) && (len == 1u)) {
            cmd->kind = simple[i].kind;
            return SLCAN_BAD_NONE;
        }
    }
    return SLCAN_BAD_UNKNOWN;
}

slcan_bad_t slcan_parse_counted(slcan_rx_t *rx, const char *line, size_t len, slcan_cmd_t *cmd)
{
    const slcan_bad_t b = slcan_parse(line, len, cmd);
    if (b != SLCAN_BAD_NONE) {
        rx->bad[b]++;
    }
    return b;
}

size_t slcan_encode_frame(const node_frame_t *f, char *buf, size_t cap)
{
    const bool ext = (f->flags & NODE_FRAME_EXT) != 0u;
    const bool rtr = (f->flags & NODE_FRAME_RTR) != 0u;
    if (f->len > 8u) {
        return 0;
    }
    const size_t idlen = id_digits(ext);
    const size_t data_digits = rtr ? (size_t)0 : ((size_t)2 * (size_t)f->len);
    const size_t n = 1u + idlen + 1u + data_digits + 1u;
    if (n > cap) {
        return 0;
    }
    buf[0] = rtr ? (ext ? 'R' : 'r') : (ext ? 'T' : 't');
    slcan_put_hex(&buf[1], ext ? (f->id & 0x1FFFFFFFu) : (f->id & 0x7FFu), (unsigned)idlen);
    slcan_put_hex(&buf[1u + idlen], f->len, 1u); /* 0-8: one digit */
    size_t p = 2u + idlen;
    if (!rtr) {
        for (unsigned i = 0; i < f->len; i++) {
            slcan_put_hex(&buf[p], f->data[i], 2u);
            p += 2u;
        }
    }
    buf[p] = '\r';
    return p + 1u;
}

const char *slcan_bad_name(slcan_bad_t b)
{
    static const char *const names[SLCAN_BAD_N_CAUSES] = {"none", "unknown", "hex", "length",
                                                          "id", "overlong", "lost", "nul"};
    return ((unsigned)b < (unsigned)SLCAN_BAD_N_CAUSES) ? names[b] : "?";
}
