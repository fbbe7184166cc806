/* Output files replaced whole or not at all: see out_file.h. */
#define _GNU_SOURCE /* mkostemp */
#include "out_file.h"

#include <errno.h>
#include <limits.h>
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* One file name's limit (NAME_MAX on Linux) and the letters mkostemp replaces. */
#define OUT_FILE_NAME_MAX 255
#define OUT_FILE_TMP_LETTERS "XXXXXX"

/* The temporary files in flight, for the signal handler to remove. */
static out_file_t *volatile open_files[OUT_FILE_MAX];

static void on_signal(int sig)
{
    for (unsigned i = 0; i < OUT_FILE_MAX; i++) {
        if ((open_files[i] != NULL) && (open_files[i]->tmp[0] != '\0')) {
            (void)unlink(open_files[i]->tmp); /* async-signal-safe */
        }
    }
    (void)signal(sig, SIG_DFL);
    (void)raise(sig);
}

static bool track(out_file_t *o)
{
    static bool handlers;
    if (!handlers) {
        handlers = true;
        const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
        for (size_t i = 0; i < (sizeof(sigs) / sizeof(sigs[0])); i++) {
            struct sigaction sa;
            memset(&sa, 0, sizeof(sa));
            sa.sa_handler = on_signal;
            (void)sigaction(sigs[i], &sa, NULL);
        }
    }
    for (unsigned i = 0; i < OUT_FILE_MAX; i++) {
        if (open_files[i] == NULL) {
            open_files[i] = o;
            return true;
        }
    }
    return false;
}

static void untrack(const out_file_t *o)
{
    for (unsigned i = 0; i < OUT_FILE_MAX; i++) {
        if (open_files[i] == o) {
            open_files[i] = NULL;
        }
    }
}

static int fail(const char *prog, const char *path, const char *what, int err)
{
    fprintf(stderr, "%s: %s: %s%s%s\n", prog, path, what, (what[0] != '\0') ? ": " : "", strerror(err));
    return 0;
}

bool out_file_open(out_file_t *o, const char *path, const char *prog)
{
    memset(o, 0, sizeof(*o));
    o->path = path;
    if (strcmp(path, "-") == 0) {
        o->f = stdout;
        return true;
    }
    struct stat st;
    if ((stat(path, &st) == 0) && !S_ISREG(st.st_mode)) {
        /* A device or a FIFO is written where it is (a folder fails here, by name). */
        o->f = fopen(path, "w");
        return (o->f != NULL) || fail(prog, path, "", errno);
    }
    /* Through a link, the file it names; a new name, as given. */
    char real[PATH_MAX];
    const bool exists = realpath(path, real) != NULL;
    if ((size_t)snprintf(o->target, sizeof(o->target), "%s", exists ? real : path) >= sizeof(o->target)) {
        return fail(prog, path, "path", ENAMETOOLONG);
    }
    const char *slash = strrchr(o->target, '/');
    const int dir_len = (slash == NULL) ? 0 : (int)(slash - o->target + 1);
    const char *base = o->target + dir_len;
    /* ".name.XXXXXX" must fit in one name: a legal long name is cut short in the temporary one. */
    const int base_max = OUT_FILE_NAME_MAX - (int)sizeof(".." OUT_FILE_TMP_LETTERS) + 1;
    if ((size_t)snprintf(o->tmp, sizeof(o->tmp), "%.*s.%.*s." OUT_FILE_TMP_LETTERS, dir_len, o->target, base_max,
                         base) >= sizeof(o->tmp)) {
        o->tmp[0] = '\0';
        return fail(prog, path, "path", ENAMETOOLONG);
    }
    if (!track(o)) {
        o->tmp[0] = '\0';
        return fail(prog, path, "too many outputs", EMFILE);
    }
    const int fd = mkostemp(o->tmp, O_CLOEXEC); /* exclusive: nothing there is opened or followed */
    if (fd < 0) {
        const int e = errno;
        o->tmp[0] = '\0';
        untrack(o);
        return fail(prog, path, "temporary file", e);
    }
    const mode_t mask = umask(0);
    (void)umask(mask);
    (void)fchmod(fd, 0666 & ~mask); /* as fopen would have made it, not mkstemp's 0600 */
    o->f = fdopen(fd, "w");
    if (o->f == NULL) {
        const int e = errno;
        (void)close(fd);
        (void)unlink(o->tmp);
        o->tmp[0] = '\0';
        untrack(o);
        return fail(prog, path, "", e);
    }
    return true;
}

bool out_file_close(out_file_t *o, bool keep, const char *prog)
{
    if (o->f == NULL) {
        return true;
    }
    /* ferror: a write that failed earlier (fflush and fclose only see what is left). */
    errno = 0;
    bool ok = (fflush(o->f) == 0) && (ferror(o->f) == 0);
    int err = (errno != 0) ? errno : EIO;
    if (o->f == stdout) {
        o->f = NULL;
        return !keep || ok || fail(prog, "standard output", "write", err);
    }
    if (ok && keep && (o->tmp[0] != '\0') && (fsync(fileno(o->f)) != 0)) {
        ok = false;
        err = errno;
    }
    if ((fclose(o->f) != 0) && ok) {
        ok = false;
        err = errno;
    }
    o->f = NULL;
    if (o->tmp[0] != '\0') {
        if (ok && keep && (rename(o->tmp, o->target) != 0)) {
            ok = false;
            err = errno;
        }
        if (!ok || !keep) {
            (void)unlink(o->tmp);
        }
        o->tmp[0] = '\0';
        untrack(o);
    }
    if (!keep) {
        return true;
    }
    return ok || fail(prog, o->path, "write", err);
}
