/*
 * One line of a `candump -l` log, strictly: either a frame, a line to skip (blank, or a
 * '#' comment), or an error with a reason. The format is candump's own:
 *
 *     (1700000000.123456) vcan0 105#0011223344556677
 *     (1700000000.123456) vcan0 1ABCDEF0#00       extended identifier: 8 hex digits
 *     (1700000000.123456) vcan0 123#R              remote request (an optional DLC digit)
 *     (1700000000.123456) vcan0 20000004#...       error frame (CAN_ERR_FLAG in the identifier)
 *
 * Seconds: 1 to CANDUMP_MAX_SEC_DIGITS digits; microseconds: exactly 6 digits; data: 0 to
 * 8 bytes as pairs of hex digits with nothing between them. Anything else - a negative or
 * overflowing time, spaces or non-hex characters in the data, an odd digit, more than 8
 * bytes, CAN FD (`##`), a standard identifier above 0x7FF, text after the frame - is an
 * error, so a damaged log is never read as frames it does not hold.
 */
#ifndef LANDD_CANDUMP_LINE_H
#define LANDD_CANDUMP_LINE_H

#include <stddef.h>

#include "node_port.h"

/* 12 digits of seconds: about 31,700 years, and the µs count stays far below 2^63. */
#define CANDUMP_MAX_SEC_DIGITS 12u
/* candump's lines are at most ~60 characters; a longer one is not a frame line. */
#define CANDUMP_LINE_MAX 256u

typedef enum { CANDUMP_FRAME = 0, CANDUMP_SKIP, CANDUMP_ERROR } candump_line_t;

/* Parses line[0, len) (its newline, if any, included or not). For CANDUMP_FRAME, *f is the
 * frame with f->t_us its time; for CANDUMP_ERROR, *why is a short reason. */
candump_line_t candump_parse_line(const char *line, size_t len, node_frame_t *f, const char **why);

#endif /* LANDD_CANDUMP_LINE_H */
