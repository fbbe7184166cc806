/* Reading candump -l files for build/replay and replay-prep: see candump_file.h. */
#include "candump_file.h"

#include <errno.h>
#include <inttypes.h>
#include <string.h>

#include <sys/stat.h>

void candump_reader_init(candump_reader_t *r, const char *prog)
{
    memset(r, 0, sizeof(*r));
    r->prog = prog;
}

bool candump_reader_open(candump_reader_t *r, const char *path)
{
    struct stat st;
    /* fopen takes a folder on Linux, and a FIFO would block: refuse both before opening. */
    if ((stat(path, &st) == 0) && !S_ISREG(st.st_mode)) {
        fprintf(stderr, "%s: %s: not a regular file\n", r->prog, path);
        return false;
    }
    r->in = fopen(path, "r");
    if (r->in == NULL) {
        fprintf(stderr, "%s: %s: %s\n", r->prog, path, strerror(errno));
        return false;
    }
    r->path = path;
    r->lineno = 0;
    return true;
}

static void finish(candump_reader_t *r)
{
    if (ferror(r->in)) {
        fprintf(stderr, "%s: %s: read error\n", r->prog, r->path);
        r->status = 1;
    }
    fclose(r->in);
    r->in = NULL;
    r->path = NULL;
}

/* One line into buf (its '\n' kept), false at the end. *too_long: it did not fit, and its
 * rest was dropped; *nul: it holds a NUL byte, which would cut it short as a C string. */
static bool read_line(FILE *in, char *buf, size_t cap, size_t *len, bool *too_long, bool *nul)
{
    *too_long = false;
    *nul = false;
    size_t n = 0;
    int c = getc(in);
    if (c == EOF) {
        return false;
    }
    for (; c != EOF; c = getc(in)) {
        *nul = *nul || (c == '\0');
        if (n < (cap - 1u)) {
            buf[n++] = (char)c;
        } else {
            *too_long = true;
        }
        if (c == '\n') {
            break;
        }
    }
    buf[n] = '\0';
    *len = n;
    return true;
}

bool candump_reader_next(candump_reader_t *r, node_frame_t *f)
{
    if (r->in == NULL) {
        return false;
    }
    char line[CANDUMP_LINE_MAX + 2u];
    size_t len = 0;
    bool too_long = false;
    bool nul = false;
    while (read_line(r->in, line, sizeof(line), &len, &too_long, &nul)) {
        r->lineno++;
        const char *why = too_long ? "line too long for a candump -l frame" : "a NUL byte in the line";
        const candump_line_t kind = (too_long || nul) ? CANDUMP_ERROR : candump_parse_line(line, len, f, &why);
        if (kind != CANDUMP_FRAME) {
            if (kind == CANDUMP_ERROR) {
                fprintf(stderr, "%s: %s:%u: %s\n", r->prog, r->path, r->lineno, why);
                r->status = 1;
            }
            continue;
        }
        if (r->started && (f->t_us < r->last_t_us)) {
            fprintf(stderr, "%s: %s:%u: time goes backwards (%" PRIu64 " < %" PRIu64 ")\n", r->prog, r->path,
                    r->lineno, f->t_us, r->last_t_us);
            r->status = 1;
            break;
        }
        r->started = true;
        r->last_t_us = f->t_us;
        return true;
    }
    finish(r);
    return false;
}
