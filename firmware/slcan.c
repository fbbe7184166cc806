/* SLCAN line assembly, parsing and encoding: see slcan.h. */
#include "slcan.h"

#include <string.h>

static int hexval(char c)
{
    if ((c >= '0') && (c <= '9')) {
        return c - '0';
    }
    if ((c >= 'A') && (c <= 'F')) {
        return c - 'A' + 10;
    }
    if ((c >= 'a') && (c <= 'f')) {
        return c - 'a' + 10;
    }
    return -1;
}

bool slcan_get_hex(const char *s, unsigned n, uint64_t *v)
{
    uint64_t x = 0u;
    for (unsigned i = 0; i < n; i++) {
        const int d = hexval(s[i]);
        if (d < 0) {
            return false;
        }
        x = (x << 4) | (uint64_t)d;
    }
    *v = x;
    return true;
}

void slcan_put_hex(char *out, uint64_t v, unsigned n)
{
    static const char digits[] = "0123456789ABCDEF";
    for (unsigned i = 0; i < n; i++) {
        out[n - 1u - i] = digits[v & 0xFu];
        v >>= 4;
    }
}

void slcan_rx_init(slcan_rx_t *rx)
{
    memset(rx, 0, sizeof(*rx));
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
    rx->buf[rx->len++] = (char)b;
    return SLCAN_RX_MORE;
}

void slcan_rx_lost(slcan_rx_t *rx)
{
    rx->discarding = SLCAN_BAD_LOST; /* wins over overlong and NUL: the line is damaged */
}

/* t/T/r/R: ID, DLC, data; the whole line must be used. */
static slcan_bad_t parse_frame(const char *line, size_t len, slcan_cmd_t *cmd)
{
    const bool ext = (line[0] == 'T') || (line[0] == 'R');
    const bool rtr = (line[0] == 'r') || (line[0] == 'R');
    const unsigned idlen = ext ? 8u : 3u;
    if (len < (1u + idlen + 1u)) {
        return SLCAN_BAD_LENGTH;
    }
    uint64_t id = 0, dlc = 0;
    if (!slcan_get_hex(line + 1, idlen, &id) || !slcan_get_hex(line + 1 + idlen, 1u, &dlc)) {
        return SLCAN_BAD_HEX;
    }
    if (ext ? (id > 0x1FFFFFFFu) : (id > 0x7FFu)) {
        return SLCAN_BAD_ID;
    }
    if (dlc > 8u) {
        return SLCAN_BAD_LENGTH;
    }
    const size_t want = 1u + idlen + 1u + (rtr ? 0u : (2u * (size_t)dlc));
    if (len != want) {
        /* A hex digit short or over: the DLC and the data disagree. */
        for (size_t i = 1u + idlen + 1u; i < len; i++) {
            if (hexval(line[i]) < 0) {
                return SLCAN_BAD_HEX;
            }
        }
        return SLCAN_BAD_LENGTH;
    }
    memset(&cmd->frame, 0, sizeof(cmd->frame));
    cmd->frame.id = (uint32_t)id;
    cmd->frame.flags = (uint8_t)((ext ? NODE_FRAME_EXT : 0u) | (rtr ? NODE_FRAME_RTR : 0u));
    cmd->frame.len = (uint8_t)dlc;
    if (!rtr) {
        for (unsigned i = 0; i < dlc; i++) {
            uint64_t byte = 0;
            if (!slcan_get_hex(line + 1 + idlen + 1 + (2u * i), 2u, &byte)) {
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
    memset(cmd, 0, sizeof(*cmd));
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
        if (!slcan_get_hex(line + 1, 16u, &cmd->clock_us)) {
            return SLCAN_BAD_HEX;
        }
        cmd->kind = SLCAN_CMD_CLOCK;
        return SLCAN_BAD_NONE;
    }
    case '!':
        cmd->kind = SLCAN_CMD_VENDOR;
        cmd->text = line + 1;
        cmd->text_len = len - 1u;
        return SLCAN_BAD_NONE;
    case 'S':
    case 'Z':
        if ((len != 2u) || (line[1] < '0') || (line[1] > ((line[0] == 'S') ? '8' : '1'))) {
            return SLCAN_BAD_UNKNOWN;
        }
        cmd->kind = (line[0] == 'S') ? SLCAN_CMD_BITRATE : SLCAN_CMD_TIMESTAMP;
        cmd->arg = (unsigned)(line[1] - '0');
        return SLCAN_BAD_NONE;
    default:
        break;
    }
    static const struct {
        char c;
        slcan_cmd_kind_t kind;
    } simple[] = {{'O', SLCAN_CMD_OPEN},    {'L', SLCAN_CMD_LISTEN},     {'C', SLCAN_CMD_CLOSE},
                  {'V', SLCAN_CMD_VERSION}, {'v', SLCAN_CMD_FW_VERSION}, {'N', SLCAN_CMD_SERIAL},
                  {'F', SLCAN_CMD_FLAGS}};
    for (size_t i = 0; i < (sizeof(simple) / sizeof(simple[0])); i++) {
        if ((line[0] == simple[i].c) && (len == 1u)) {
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
    const unsigned idlen = ext ? 8u : 3u;
    const size_t n = 1u + idlen + 1u + (rtr ? 0u : (2u * (size_t)f->len)) + 1u;
    if (n > cap) {
        return 0;
    }
    buf[0] = rtr ? (ext ? 'R' : 'r') : (ext ? 'T' : 't');
    slcan_put_hex(buf + 1, ext ? (f->id & 0x1FFFFFFFu) : (f->id & 0x7FFu), idlen);
    buf[1 + idlen] = (char)('0' + f->len);
    size_t p = 2u + idlen;
    if (!rtr) {
        for (unsigned i = 0; i < f->len; i++) {
            slcan_put_hex(buf + p, f->data[i], 2u);
            p += 2u;
        }
    }
    buf[p++] = '\r';
    return p;
}

const char *slcan_bad_name(slcan_bad_t b)
{
    static const char *const names[SLCAN_BAD_N_CAUSES] = {"none", "unknown", "hex", "length",
                                                          "id", "overlong", "lost", "nul"};
    return ((unsigned)b < (unsigned)SLCAN_BAD_N_CAUSES) ? names[b] : "?";
}
