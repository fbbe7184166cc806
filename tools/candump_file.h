/*
 * Frames from `candump -l` log files, one after another as one timeline: the reading loop
 * build/replay and build/firmware/replay-prep share, so that both take and refuse the same
 * input with the same messages (on stderr, "PROG: FILE:LINE: reason").
 *
 * A bad line (candump_line.h) is reported and skipped; a line longer than CANDUMP_LINE_MAX
 * is one bad line, however long. A frame whose time is before the previous frame's, in this
 * file or an earlier one, is reported and ends that file. A read error ends it too. Any of
 * these sets status to 1; the caller goes on with the next file and exits with status.
 */
#ifndef LANDD_CANDUMP_FILE_H
#define LANDD_CANDUMP_FILE_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "candump_line.h"

typedef struct {
    const char *prog; /* the message prefix */
    const char *path; /* the open file, or NULL */
    FILE *in;
    unsigned lineno;
    bool started;     /* a frame was read: last_t_us holds */
    uint64_t last_t_us;
    int status;       /* 0, or 1 once a line was bad or time went backwards */
} candump_reader_t;

void candump_reader_init(candump_reader_t *r, const char *prog);

/* Opens path (a regular file); false, reported, when it cannot be. */
bool candump_reader_open(candump_reader_t *r, const char *path);

/* The open file's next frame into *f; false at its end (the file is then closed). */
bool candump_reader_next(candump_reader_t *r, node_frame_t *f);

#endif /* LANDD_CANDUMP_FILE_H */
