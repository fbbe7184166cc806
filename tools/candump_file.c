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

/* One line into buf; false at the end. *too_long: it did not fit, and its rest was dropped. */
static bool read_line(FILE *in, char *buf, size_t cap, size_t *len, bool *too_long)
{
    *too_long = false;
    if (fgets(buf, (int)cap, in) == NULL) {
        return false;
    }
    *len = strlen(buf);
    if ((*len == (cap - 1u)) && (buf[*len - 1u] != '\n')) {
        *too_long = true;
        int c;
        do {
            c = fgetc(in);
        } while ((c != '\n') && (c != EOF));
    }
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
    while (read_line(r->in, line, sizeof(line), &len, &too_long)) {
        r->lineno++;
        const char *why = "line too long for a candump -l frame";
        const candump_line_t kind = too_long ? CANDUMP_ERROR : candump_parse_line(line, len, f, &why);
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
