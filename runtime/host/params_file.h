/*
 * Reader for QGroundControl parameter files (the "Save to file" format of QGC's
 * parameter editor, also written by PX4 tools):
 *
 *     # Onboard parameters for Vehicle 1
 *     # Vehicle-Id Component-Id Name Value Type
 *     1	1	COM_DISARM_LAND	2.000000000000000000	9
 *
 * One parameter a line, five fields separated by single tabs: vehicle id, component id,
 * name, value, MAVLink type (MAV_PARAM_TYPE 1..10: 1-8 integers, 9 REAL32, 10 REAL64).
 * '#' starts a comment line; blank lines are skipped; CRLF line ends and a UTF-8
 * byte-order mark are accepted.
 *
 * A file landd wrote (--save-params, params_store.h) ends with "# landd-crc32 HHHHHHHH",
 * the CRC-32 of every byte before that line. Where the line is, it is checked: a mismatch
 * (a damaged copy, or one edited by hand: deleting the line accepts the edit) or a
 * parameter after it is an error. A file without it (QGC's own) is read as it is.
 *
 * The reader is strict on purpose: a parameter file that was cut off (a copy that
 * stopped early, a disk full) or garbled (spaces for tabs, binary junk) must not be
 * half-applied to a detector that may disarm a vehicle, so every malformed line is an
 * error naming its line number, and the caller applies nothing.
 *
 * No OS calls beyond stdio and stat(): unit-testable on any host.
 */
#ifndef LANDD_PARAMS_FILE_H
#define LANDD_PARAMS_FILE_H

#include <stdbool.h>
#include <stddef.h>

#define PARAMS_FILE_CRC_TAG "# landd-crc32 "

/* MAVLink's param_id is 16 characters. */
#define PARAMS_FILE_NAME_MAX 16
/* QGC lines are ~50 characters; anything far longer is not a parameter line. */
#define PARAMS_FILE_LINE_MAX 256
/* A full PX4 parameter dump is ~100 KiB; refuse files that cannot be one. */
#define PARAMS_FILE_SIZE_MAX (4u * 1024u * 1024u)

typedef struct {
    unsigned line; /* 1-based line number in the file */
    unsigned vehicle_id, component_id;
    char name[PARAMS_FILE_NAME_MAX + 1];
    double value;
    unsigned type; /* MAV_PARAM_TYPE */
} params_file_entry_t;

/* Called once per parameter line, in file order. Returning false stops the parse; the
 * callback then has written its reason into err, which the parser prefixes with the line. */
typedef bool (*params_file_fn)(void *ctx, const params_file_entry_t *e, char *err, size_t errlen);

/* Parses text[0, len). Returns 0 when every line is well formed and every callback
 * returned true, else -1 with a one-line reason in err ("line N: ..."). Parameter lines
 * before a malformed one have already been passed to fn: callers must buffer and apply
 * only after a 0 return. */
int params_file_parse(const char *text, size_t len, params_file_fn fn, void *ctx, char *err, size_t errlen);

/* Reads path whole (at most PARAMS_FILE_SIZE_MAX bytes) and parses it. err is
 * "PATH: reason" or "PATH:N: reason". */
int params_file_load(const char *path, params_file_fn fn, void *ctx, char *err, size_t errlen);

/* Strict decimal number: [+-]digits[.digits][(e|E)[+-]digits] or [+-].digits..., the
 * whole string, finite. No hex, inf, nan, or surrounding blanks (strtod would take them).
 * Shared with the command line so both accept exactly the same values. */
bool params_parse_number(const char *s, size_t len, double *out);

/* The text is a whole number as written: [+-]digits, optionally '.' and zeros only. Judged
 * on the text, not on the value it converts to: 0.99999999999999999 is 1.0 as a double, but
 * it is not what an integer parameter takes. */
bool params_text_is_whole(const char *s, size_t len);

#endif /* LANDD_PARAMS_FILE_H */
