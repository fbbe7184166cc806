/* Parameter files written by landd, and the CAN parameter store: see params_store.h. */
#include "params_store.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "params_file.h"

#define CRC_TAG "# landd-crc32 "
#define CRC_LINE_LEN (sizeof(CRC_TAG) - 1u + 8u + 1u) /* tag, 8 hex digits, newline */
#define MAV_TYPE_INT32 6u
#define MAV_TYPE_REAL32 9u

uint32_t params_store_crc32(const void *data, size_t len)
{
    const uint8_t *p = data;
    uint32_t crc = 0xFFFFFFFFu;
    for (size_t i = 0; i < len; i++) {
        crc ^= p[i];
        for (unsigned k = 0; k < 8u; k++) {
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
        }
    }
    return ~crc;
}

size_t params_store_format(const landd_spec_t *spec, const landd_t *d, uint32_t mask, const char *title, char *buf,
                           size_t len)
{
    size_t used = 0;
    int w = snprintf(buf, len, "# %s\n# Vehicle-Id\tComponent-Id\tName\tValue\tType\n", title);
    if ((w < 0) || ((size_t)w >= len)) {
        return 0;
    }
    used = (size_t)w;
    for (unsigned i = 0; i < spec->n_params; i++) {
        if ((mask & (1u << i)) == 0u) {
            continue;
        }
        const landd_param_info_t *p = &spec->params[i];
        const float v = landd_get_param(d, i);
        /* QGC's own layout: integers as integers (INT32), floats with 18 decimals (REAL32);
         * 18 decimals of a float read back as exactly the same float. */
        if (p->type == (uint8_t)LANDD_PTYPE_FLOAT) {
            w = snprintf(buf + used, len - used, "%u\t%u\t%s\t%.18f\t%u\n", PARAMS_STORE_VEHICLE_ID,
                         PARAMS_STORE_COMPONENT_ID, p->name, (double)v, MAV_TYPE_REAL32);
        } else {
            w = snprintf(buf + used, len - used, "%u\t%u\t%s\t%ld\t%u\n", PARAMS_STORE_VEHICLE_ID,
                         PARAMS_STORE_COMPONENT_ID, p->name, (long)v, MAV_TYPE_INT32);
        }
        if ((w < 0) || ((size_t)w >= (len - used))) {
            return 0;
        }
        used += (size_t)w;
    }
    w = snprintf(buf + used, len - used, CRC_TAG "%08lx\n", (unsigned long)params_store_crc32(buf, used));
    if ((w < 0) || ((size_t)w >= (len - used))) {
        return 0;
    }
    return used + (size_t)w;
}

int params_store_verify(const char *text, size_t len, char *err, size_t errlen)
{
    if ((len < CRC_LINE_LEN) || (text[len - 1u] != '\n')) {
        snprintf(err, errlen, "no CRC line at the end (truncated?)");
        return -1;
    }
    const char *line = text + len - CRC_LINE_LEN;
    if (((line != text) && (line[-1] != '\n')) || (memcmp(line, CRC_TAG, sizeof(CRC_TAG) - 1u) != 0)) {
        snprintf(err, errlen, "no CRC line at the end (truncated?)");
        return -1;
    }
    uint32_t want = 0;
    for (size_t i = 0; i < 8u; i++) {
        const char c = line[sizeof(CRC_TAG) - 1u + i];
        const int nib = ((c >= '0') && (c <= '9')) ? (c - '0') : ((c >= 'a') && (c <= 'f')) ? (c - 'a' + 10) : -1;
        if (nib < 0) {
            snprintf(err, errlen, "CRC line is garbled");
            return -1;
        }
        want = (want << 4) | (uint32_t)nib;
    }
    const uint32_t got = params_store_crc32(text, (size_t)(line - text));
    if (got != want) {
        snprintf(err, errlen, "CRC mismatch (file says %08lx, content is %08lx): damaged", (unsigned long)want,
                 (unsigned long)got);
        return -1;
    }
    return 0;
}

typedef struct {
    const landd_spec_t *spec;
    int id[LANDD_MAX_PARAMS];
    float value[LANDD_MAX_PARAMS];
    unsigned line[LANDD_MAX_PARAMS];
    unsigned n;
    uint32_t mask;
} store_ctx_t;

static bool on_entry(void *ctx, const params_file_entry_t *e, char *err, size_t errlen)
{
    store_ctx_t *c = ctx;
    const int id = landd_find_param(c->spec, e->name);
    if (id < 0) {
        snprintf(err, errlen, "%s: unknown to this build of landd", e->name);
        return false;
    }
    if (((c->mask & (1u << (unsigned)id)) != 0u) || (c->n >= LANDD_MAX_PARAMS)) {
        snprintf(err, errlen, "%s given twice", e->name);
        return false;
    }
    c->mask |= 1u << (unsigned)id;
    c->id[c->n] = id;
    c->value[c->n] = (float)e->value;
    c->line[c->n] = e->line;
    c->n++;
    return true;
}

int params_store_apply(const char *text, size_t len, const landd_spec_t *spec, landd_t *d, uint32_t *mask,
                       char *err, size_t errlen)
{
    static store_ctx_t c; /* ~400 B; the store is loaded once, at start */
    memset(&c, 0, sizeof(c));
    c.spec = spec;
    if (params_file_parse(text, len, on_entry, &c, err, errlen) != 0) {
        return -1;
    }
    /* On a copy, in passes (a rule may hold only once a later value is in), like the
     * command line: all or nothing. */
    static landd_t trial;
    trial = *d;
    bool done[LANDD_MAX_PARAMS] = {false};
    bool progress = true;
    while (progress) {
        progress = false;
        for (unsigned i = 0; i < c.n; i++) {
            if (!done[i] && (landd_set_param(&trial, (unsigned)c.id[i], c.value[i], NULL) == LANDD_OK)) {
                done[i] = true;
                progress = true;
            }
        }
    }
    for (unsigned i = 0; i < c.n; i++) {
        if (!done[i]) {
            unsigned rule = 0;
            const landd_status_t st = landd_set_param(&trial, (unsigned)c.id[i], c.value[i], &rule);
            snprintf(err, errlen, "line %u: %s=%g refused (%s)", c.line[i], spec->params[c.id[i]].name,
                     (double)c.value[i], (st == LANDD_ERR_RULE) ? spec->rules[rule].name : "out of range");
            return -1;
        }
    }
    *d = trial;
    if (mask != NULL) {
        *mask = c.mask;
    }
    return 0;
}

static int write_all(int fd, const char *text, size_t len)
{
    size_t off = 0;
    while (off < len) {
        const ssize_t w = write(fd, text + off, len - off);
        if (w < 0) {
            if (errno == EINTR) {
                continue;
            }
            return -1;
        }
        off += (size_t)w;
    }
    return 0;
}

int params_store_write(const char *path, const char *text, size_t len, char *err, size_t errlen)
{
    char tmp[4096];
    if ((size_t)snprintf(tmp, sizeof(tmp), "%s.tmp", path) >= sizeof(tmp)) {
        snprintf(err, errlen, "%s: path too long", path);
        return -1;
    }
    const int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
        snprintf(err, errlen, "%s: %s", tmp, strerror(errno));
        return -1;
    }
    if ((write_all(fd, text, len) != 0) || (fsync(fd) != 0)) {
        snprintf(err, errlen, "%s: %s", tmp, strerror(errno));
        (void)close(fd);
        (void)unlink(tmp);
        return -1;
    }
    if (close(fd) != 0) {
        snprintf(err, errlen, "%s: %s", tmp, strerror(errno));
        (void)unlink(tmp);
        return -1;
    }
    if (rename(tmp, path) != 0) {
        snprintf(err, errlen, "%s: rename: %s", path, strerror(errno));
        (void)unlink(tmp);
        return -1;
    }
    /* The rename is durable only once the folder is on disk too. */
    char dir[4096];
    snprintf(dir, sizeof(dir), "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash == NULL) {
        snprintf(dir, sizeof(dir), ".");
    } else if (slash == dir) {
        dir[1] = '\0';
    } else {
        *slash = '\0';
    }
    const int dfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        (void)fsync(dfd);
        (void)close(dfd);
    }
    return 0;
}

int params_store_load(const char *path, const landd_spec_t *spec, landd_t *d, uint32_t *mask, FILE *warn)
{
    *mask = 0u;
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        if (errno == ENOENT) {
            return 0; /* nothing set over CAN yet */
        }
        fprintf(warn, "landd: %s: parameter store unreadable (%s): using the spec defaults and the command line\n",
                path, strerror(errno));
        return 1;
    }
    static char text[PARAMS_STORE_TEXT_MAX + 1u];
    const size_t n = fread(text, 1, sizeof(text), f);
    const bool bad_read = ferror(f) != 0;
    fclose(f);
    char why[256];
    int rc = -1;
    if (bad_read) {
        snprintf(why, sizeof(why), "read error");
    } else if (n > PARAMS_STORE_TEXT_MAX) {
        snprintf(why, sizeof(why), "larger than any store landd writes");
    } else if (params_store_verify(text, n, why, sizeof(why)) == 0) {
        rc = params_store_apply(text, n, spec, d, mask, why, sizeof(why));
    }
    if (rc != 0) {
        fprintf(warn, "landd: %s: parameter store ignored, %s: using the spec defaults and the command line\n",
                path, why);
        *mask = 0u;
        return 1;
    }
    unsigned count = 0;
    for (uint32_t m = *mask; m != 0u; m &= m - 1u) {
        count++;
    }
    fprintf(warn, "landd: %s: %u parameter%s from the store\n", path, count, (count == 1u) ? "" : "s");
    return 0;
}
