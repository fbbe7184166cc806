/* QGroundControl parameter file reader: see params_file.h for the format and why it is strict. */
#include "params_file.h"

#include "landd_hex.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "param_blob.h"

#define N_FIELDS 5

static bool is_digit(char c) { return (c >= '0') && (c <= '9'); }

bool params_text_is_whole(const char *s, size_t len)
{
    size_t i = 0;
    if ((i < len) && ((s[i] == '+') || (s[i] == '-'))) {
        i++;
    }
    const size_t first = i;
    while ((i < len) && is_digit(s[i])) {
        i++;
    }
    if (i == first) {
        return false;
    }
    if ((i < len) && (s[i] == '.')) {
        i++;
        while ((i < len) && (s[i] == '0')) {
            i++;
        }
    }
    return i == len;
}

bool params_parse_number(const char *s, size_t len, double *out)
{
    /* Validate the shape first, then let strtod convert: strtod alone would also take
     * "0x1p3", "inf", " 2" or "nan(...)", none of which a parameter file or a careful
     * user writes, and which in a file are more likely corruption than intent. */
    size_t i = 0;
    if ((i < len) && ((s[i] == '+') || (s[i] == '-'))) {
        i++;
    }
    size_t int_digits = 0;
    while ((i < len) && is_digit(s[i])) {
        i++;
        int_digits++;
    }
    size_t frac_digits = 0;
    if ((i < len) && (s[i] == '.')) {
        i++;
        while ((i < len) && is_digit(s[i])) {
            i++;
            frac_digits++;
        }
    }
    if ((int_digits + frac_digits) == 0u) {
        return false;
    }
    if ((i < len) && ((s[i] == 'e') || (s[i] == 'E'))) {
        i++;
        if ((i < len) && ((s[i] == '+') || (s[i] == '-'))) {
            i++;
        }
        size_t exp_digits = 0;
        while ((i < len) && is_digit(s[i])) {
            i++;
            exp_digits++;
        }
        if (exp_digits == 0u) {
            return false;
        }
    }
    if ((i != len) || (len >= 64u)) {
        return false;
    }
    char buf[64];
    memcpy(buf, s, len);
    buf[len] = '\0';
    errno = 0;
    const double v = strtod(buf, NULL);
    if ((errno == ERANGE) && !isfinite(v)) {
        return false;
    }
    if (!isfinite(v)) {
        return false;
    }
    *out = v;
    return true;
}

/* An unsigned decimal integer of at most 10 digits, the whole field. */
static bool parse_uint(const char *s, size_t len, unsigned long max, unsigned *out)
{
    if ((len == 0u) || (len > 10u)) {
        return false;
    }
    unsigned long v = 0;
    for (size_t i = 0; i < len; i++) {
        if (!is_digit(s[i])) {
            return false;
        }
        v = (v * 10u) + (unsigned long)(s[i] - '0');
    }
    if (v > max) {
        return false;
    }
    *out = (unsigned)v;
    return true;
}

static bool is_name_char(char c)
{
    return is_digit(c) || ((c >= 'A') && (c <= 'Z')) || ((c >= 'a') && (c <= 'z')) || (c == '_');
}

typedef struct {
    const char *p;
    size_t len;
} field_t;

/* Checks one line's bytes (no end of line) and fills e; returns false with err set. */
static bool parse_line(const char *p, size_t len, unsigned line, params_file_entry_t *e, char *err, size_t errlen)
{
    /* Printable ASCII and tabs only: a NUL or a stray control byte means the file was
     * damaged (or is not a text file at all), not that a value is unusual. */
    for (size_t i = 0; i < len; i++) {
        const unsigned char c = (unsigned char)p[i];
        if ((c != '\t') && ((c < 0x20u) || (c > 0x7eu))) {
            snprintf(err, errlen, "line %u: unexpected byte 0x%02x in column %zu (garbled line?)", line, c, i + 1u);
            return false;
        }
    }
    field_t f[N_FIELDS];
    unsigned n = 0;
    size_t start = 0;
    for (size_t i = 0; i <= len; i++) {
        if ((i == len) || (p[i] == '\t')) {
            if (n < N_FIELDS) {
                f[n].p = p + start;
                f[n].len = i - start;
            }
            n++;
            start = i + 1u;
        }
    }
    if (n != N_FIELDS) {
        snprintf(err, errlen,
                 "line %u: expected 5 tab-separated fields (vehicle-id, component-id, name, value, type), found %u%s",
                 line, n, (n < N_FIELDS) ? " (truncated line?)" : "");
        return false;
    }
    memset(e, 0, sizeof(*e));
    e->line = line;
    if (!parse_uint(f[0].p, f[0].len, 255u, &e->vehicle_id)) {
        snprintf(err, errlen, "line %u: vehicle-id '%.*s' is not an integer 0-255", line, (int)f[0].len, f[0].p);
        return false;
    }
    if (!parse_uint(f[1].p, f[1].len, 255u, &e->component_id)) {
        snprintf(err, errlen, "line %u: component-id '%.*s' is not an integer 0-255", line, (int)f[1].len, f[1].p);
        return false;
    }
    bool name_ok = (f[2].len > 0u) && (f[2].len <= PARAMS_FILE_NAME_MAX);
    for (size_t i = 0; name_ok && (i < f[2].len); i++) {
        name_ok = is_name_char(f[2].p[i]);
    }
    if (!name_ok) {
        snprintf(err, errlen, "line %u: '%.*s' is not a parameter name (1-16 of A-Z, a-z, 0-9, _)", line,
                 (int)f[2].len, f[2].p);
        return false;
    }
    memcpy(e->name, f[2].p, f[2].len);
    e->name[f[2].len] = '\0';
    if (!params_parse_number(f[3].p, f[3].len, &e->value)) {
        snprintf(err, errlen, "line %u: %s: value '%.*s' is not a finite decimal number", line, e->name,
                 (int)f[3].len, f[3].p);
        return false;
    }
    if (!parse_uint(f[4].p, f[4].len, 10u, &e->type) || (e->type == 0u)) {
        snprintf(err, errlen, "line %u: %s: type '%.*s' is not a MAVLink parameter type 1-10", line, e->name,
                 (int)f[4].len, f[4].p);
        return false;
    }
    /* Types 1-8 are integers: a fraction there means the value or the type is damaged. */
    if ((e->type <= 8u) && !params_text_is_whole(f[3].p, f[3].len)) {
        snprintf(err, errlen, "line %u: %s: value %.*s has a fraction but type %u is an integer type", line,
                 e->name, (int)f[3].len, f[3].p, e->type);
        return false;
    }
    return true;
}

#define CRC_TAG_LEN (sizeof(PARAMS_FILE_CRC_TAG) - 1u)

/* The landd-crc32 line: 8 hex digits, the CRC-32 of every byte before the line. */
static bool check_crc(const char *covered, size_t covered_len, const char *hex, size_t hex_len, unsigned line,
                      char *err, size_t errlen)
{
    uint32_t want = 0;
    bool ok = hex_len == 8u;
    for (size_t i = 0; ok && (i < hex_len); i++) {
        const int d = landd_hex_digit(hex[i]);
        ok = d >= 0;
        want = (want << 4) | (uint32_t)((d >= 0) ? d : 0);
    }
    if (!ok) {
        snprintf(err, errlen, "line %u: landd-crc32 takes 8 hex digits, not '%.*s'", line, (int)hex_len, hex);
        return false;
    }
    /* landd writes LF; a copy with CRLF line ends (a Windows editor, git's autocrlf) is
     * the same file: each CR before an LF is left out of the sum. */
    uint32_t got = 0;
    size_t from = 0;
    for (size_t i = 0; i < covered_len; i++) {
        if ((covered[i] == '\r') && ((i + 1u) < covered_len) && (covered[i + 1u] == '\n')) {
            got = param_blob_crc32_add(got, (const uint8_t *)covered + from, i - from);
            from = i + 1u;
        }
    }
    got = param_blob_crc32_add(got, (const uint8_t *)covered + from, covered_len - from);
    if (got != want) {
        snprintf(err, errlen,
                 "line %u: landd-crc32 %08lx does not match the lines above it (%08lx): the file changed after "
                 "landd wrote it (damaged; or edited by hand: then delete this line)",
                 line, (unsigned long)want, (unsigned long)got);
        return false;
    }
    return true;
}

int params_file_parse(const char *text, size_t len, params_file_fn fn, void *ctx, char *err, size_t errlen)
{
    if ((text == NULL) && (len > 0u)) {
        snprintf(err, errlen, "no text");
        return -1;
    }
    /* A byte-order mark, as some Windows editors put at the start of a UTF-8 file. */
    size_t pos = ((len >= 3u) && (memcmp(text, "\xef\xbb\xbf", 3u) == 0)) ? 3u : 0u;
    const size_t body = pos;
    unsigned line = 0;
    unsigned crc_line = 0; /* the landd-crc32 line, once read */
    while (pos < len) {
        line++;
        const size_t line_start = pos;
        const char *p = text + pos;
        const char *nl = memchr(p, '\n', len - pos);
        if (nl == NULL) {
            /* QGC ends every line, the last included, with a newline: a last line
             * without one is where a copy was cut off, even if it happens to parse. */
            snprintf(err, errlen, "line %u: no end of line (file truncated?)", line);
            return -1;
        }
        size_t n = (size_t)(nl - p);
        pos += n + 1u;
        if ((n > 0u) && (p[n - 1u] == '\r')) {
            n--;
        }
        if (n > PARAMS_FILE_LINE_MAX) {
            snprintf(err, errlen, "line %u: %zu characters, longer than any parameter line (garbled?)", line, n);
            return -1;
        }
        size_t lead = 0;
        while ((lead < n) && (p[lead] == ' ')) {
            lead++;
        }
        if ((n >= CRC_TAG_LEN) && (memcmp(p, PARAMS_FILE_CRC_TAG, CRC_TAG_LEN) == 0)) {
            if (!check_crc(text + body, line_start - body, p + CRC_TAG_LEN, n - CRC_TAG_LEN, line, err, errlen)) {
                return -1;
            }
            crc_line = line;
            continue;
        }
        if ((lead == n) || (p[lead] == '#')) {
            continue; /* blank or comment */
        }
        if (crc_line != 0u) {
            snprintf(err, errlen, "line %u: a parameter after the landd-crc32 line %u (two files joined?)", line,
                     crc_line);
            return -1;
        }
        params_file_entry_t e;
        if (!parse_line(p, n, line, &e, err, errlen)) {
            return -1;
        }
        char why[200] = "rejected";
        if ((fn != NULL) && !fn(ctx, &e, why, sizeof(why))) {
            snprintf(err, errlen, "line %u: %s", line, why);
            return -1;
        }
    }
    return 0;
}

int params_file_load(const char *path, params_file_fn fn, void *ctx, char *err, size_t errlen)
{
    struct stat st;
    if ((stat(path, &st) == 0) && !S_ISREG(st.st_mode)) {
        /* A folder is no parameter file, and opening a FIFO would block the start. */
        snprintf(err, errlen, "%s: not a regular file", path);
        return -1;
    }
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    char *buf = malloc(PARAMS_FILE_SIZE_MAX + 1u);
    if (buf == NULL) {
        fclose(f);
        snprintf(err, errlen, "%s: out of memory", path);
        return -1;
    }
    const size_t n = fread(buf, 1, PARAMS_FILE_SIZE_MAX + 1u, f);
    const bool read_error = ferror(f) != 0;
    fclose(f);
    int rc = -1;
    if (read_error) {
        snprintf(err, errlen, "%s: read error", path);
    } else if (n > PARAMS_FILE_SIZE_MAX) {
        snprintf(err, errlen, "%s: larger than %u bytes, not a parameter file", path, PARAMS_FILE_SIZE_MAX);
    } else {
        char why[256];
        rc = params_file_parse(buf, n, fn, ctx, why, sizeof(why));
        if (rc != 0) {
            /* "line N: reason" becomes "PATH:N: reason", the compiler-style location. */
            unsigned ln = 0;
            int used = 0;
            if ((sscanf(why, "line %u: %n", &ln, &used) == 1) && (used > 0)) {
                snprintf(err, errlen, "%s:%u: %s", path, ln, why + used);
            } else {
                snprintf(err, errlen, "%s: %s", path, why);
            }
        }
    }
    free(buf);
    return rc;
}
