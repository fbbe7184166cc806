/* A strict `candump -l` line reader: see candump_line.h. */
#include "candump_line.h"

#include "landd_hex.h"

#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#define CAN_ERR_FLAG 0x20000000u
#define CAN_EFF_MASK 0x1FFFFFFFu
#define CAN_SFF_MAX 0x7FFu


static bool is_digit(char c) { return (c >= '0') && (c <= '9'); }

static candump_line_t fail(const char **why, const char *reason)
{
    *why = reason;
    return CANDUMP_ERROR;
}

candump_line_t candump_parse_line(const char *line, size_t len, node_frame_t *f, const char **why)
{
    while ((len > 0u) && ((line[len - 1u] == '\n') || (line[len - 1u] == '\r'))) {
        len--;
    }
    if ((len == 0u) || (line[0] == '#')) {
        return CANDUMP_SKIP;
    }
    if (len > CANDUMP_LINE_MAX) {
        return fail(why, "line too long for a candump -l frame");
    }
    memset(f, 0, sizeof(*f));
    size_t i = 0;
    if (line[i++] != '(') {
        return fail(why, "not a candump -l frame line (no '(' timestamp)");
    }
    uint64_t sec = 0;
    size_t digits = 0;
    while ((i < len) && is_digit(line[i])) {
        if (digits == CANDUMP_MAX_SEC_DIGITS) {
            return fail(why, "timestamp out of range");
        }
        sec = (sec * 10u) + (uint64_t)(line[i] - '0');
        digits++;
        i++;
    }
    if ((digits == 0u) || (i >= len) || (line[i] != '.')) {
        return fail(why, "timestamp is not SECONDS.MICROSECONDS");
    }
    i++;
    uint64_t us = 0;
    for (unsigned k = 0; k < 6u; k++, i++) {
        if ((i >= len) || !is_digit(line[i])) {
            return fail(why, "timestamp needs exactly 6 digits of microseconds");
        }
        us = (us * 10u) + (uint64_t)(line[i] - '0');
    }
    if ((i >= len) || (line[i] != ')')) {
        return fail(why, "timestamp needs exactly 6 digits of microseconds");
    }
    i++;
    f->t_us = (sec * 1000000u) + us;
    if ((i >= len) || (line[i] != ' ')) {
        return fail(why, "no interface name after the timestamp");
    }
    while ((i < len) && (line[i] == ' ')) {
        i++;
    }
    const size_t iface = i;
    while ((i < len) && (line[i] != ' ') && (line[i] != '\t')) {
        i++;
    }
    if ((i == iface) || (i >= len)) {
        return fail(why, "no frame after the interface name");
    }
    while ((i < len) && (line[i] == ' ')) {
        i++;
    }
    const size_t id_start = i;
    uint32_t id = 0;
    while ((i < len) && (landd_hex_digit(line[i]) >= 0)) {
        if ((i - id_start) == 8u) {
            return fail(why, "identifier longer than 8 hex digits");
        }
        id = (id << 4) | (uint32_t)landd_hex_digit(line[i]);
        i++;
    }
    const size_t id_digits = i - id_start;
    if ((i >= len) || (line[i] != '#')) {
        return fail(why, "identifier is not 3 or 8 hex digits followed by '#'");
    }
    if (id_digits == 3u) {
        if (id > CAN_SFF_MAX) {
            return fail(why, "standard identifier above 0x7FF");
        }
    } else if (id_digits == 8u) {
        if ((id & CAN_ERR_FLAG) != 0u) {
            f->flags |= (uint8_t)NODE_FRAME_ERR;
        } else if (id > CAN_EFF_MASK) {
            return fail(why, "extended identifier above 0x1FFFFFFF");
        } else {
            /* a data or remote frame */
        }
        f->flags |= (uint8_t)NODE_FRAME_EXT;
        id &= CAN_EFF_MASK;
    } else {
        return fail(why, "identifier is not 3 or 8 hex digits followed by '#'");
    }
    f->id = id;
    i++; /* '#' */
    if ((i < len) && (line[i] == '#')) {
        return fail(why, "CAN FD frames are not supported");
    }
    if ((i < len) && (line[i] == 'R')) {
        f->flags |= (uint8_t)NODE_FRAME_RTR;
        i++;
        if ((i < len) && (line[i] >= '0') && (line[i] <= '8')) {
            f->len = (uint8_t)(line[i] - '0');
            i++;
        }
        return (i == len) ? CANDUMP_FRAME : fail(why, "text after the remote request");
    }
    while (i < len) {
        const int hi = landd_hex_digit(line[i]);
        const int lo = ((i + 1u) < len) ? landd_hex_digit(line[i + 1u]) : -1;
        if ((hi < 0) || (lo < 0)) {
            return fail(why, "data is not pairs of hex digits");
        }
        if (f->len == 8u) {
            return fail(why, "more than 8 data bytes");
        }
        f->data[f->len++] = (uint8_t)((hi << 4) | lo);
        i += 2u;
    }
    return CANDUMP_FRAME;
}
