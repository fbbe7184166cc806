/*
 * An output file of a host tool (build/replay's -o, --csv, --trace), replaced whole or not
 * at all, and never silently short.
 *
 * A regular file (or a name not yet taken) is written to a new temporary file beside it,
 * created exclusively, and renamed over it only when the tool says the run is complete and
 * every byte was written: a write error (a full disk), a failed run or an interrupt
 * (SIGINT, SIGTERM, SIGHUP) leaves what was there before, and removes the temporary file. A
 * link to a regular file replaces the file it points to. "-" is standard output; a device
 * or a FIFO (/dev/null, /dev/full, a pipe) is written where it is: there, write errors are
 * still reported, but nothing can be put back.
 */
#ifndef LANDD_OUT_FILE_H
#define LANDD_OUT_FILE_H

#include <stdbool.h>
#include <stdio.h>

#define OUT_FILE_MAX 4u          /* open at once, per process */
#define OUT_FILE_PATH_MAX 4096u  /* Linux's PATH_MAX */

typedef struct {
    FILE *f;                    /* write here; NULL when not open */
    const char *path;           /* as the user gave it, for messages */
    char target[OUT_FILE_PATH_MAX];      /* what the rename replaces ("" when written in place) */
    char tmp[OUT_FILE_PATH_MAX + 16u];    /* the temporary file ("" when written in place) */
} out_file_t;

/* Opens path for writing; false with "PROG: PATH: reason" on stderr. */
bool out_file_open(out_file_t *o, const char *path, const char *prog);

/* Ends the file: with keep, puts it in place and reports whether every byte reached it
 * (false with "PROG: PATH: reason" on stderr); without keep, throws it away (returns
 * true). Safe on a file never opened. */
bool out_file_close(out_file_t *o, bool keep, const char *prog);

#endif /* LANDD_OUT_FILE_H */
