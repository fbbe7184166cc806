/* Files landd writes: --save-params and the parameter store (see params_store.h). */
#include "params_store.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <limits.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include "param_blob.h"
#include "landd_gen.h" /* LANDD_GEN_VERSION */
#include "params_file.h" /* PARAMS_FILE_CRC_TAG */

#define MAV_TYPE_INT32 6u
#define MAV_TYPE_REAL32 9u

size_t params_store_format(const landd_spec_t *spec, const landd_t *d, uint32_t mask, const char *vehicle, char *buf,
                           size_t len)
{
    size_t used = 0;
    /* QGroundControl's own header (its "Save to file"), so the file reads as one of its. */
    int w = snprintf(buf, len,
                     "# Onboard parameters for Vehicle %u\n#\n# Stack: landd\n# Vehicle: %s\n# Version: landd %s\n#\n"
                     "# Vehicle-Id Component-Id Name Value Type\n",
                     PARAMS_STORE_VEHICLE_ID, vehicle, LANDD_GEN_VERSION);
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
    w = snprintf(buf + used, len - used, PARAMS_FILE_CRC_TAG "%08lx\n", (unsigned long)param_blob_crc32((const uint8_t *)buf, used));
    if ((w < 0) || ((size_t)w >= (len - used))) {
        return 0;
    }
    return used + (size_t)w;
}

static int write_all(int fd, const void *data, size_t len)
{
    size_t off = 0;
    while (off < len) {
        const ssize_t w = write(fd, (const uint8_t *)data + off, len - off);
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

/* The folder of path, for the temporary file and the fsync after the rename. */
static void dir_of(const char *path, char *dir, size_t len)
{
    snprintf(dir, len, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash == NULL) {
        snprintf(dir, len, ".");
    } else if (slash == dir) {
        dir[1] = '\0';
    } else {
        *slash = '\0';
    }
}

int params_store_write(const char *path, const void *data, size_t len, char *err, size_t errlen)
{
    return params_store_write_mode(path, data, len, 0644, err, errlen);
}

int params_store_write_mode(const char *path, const void *data, size_t len, unsigned mode, char *err, size_t errlen)
{
    struct stat st;
    if ((lstat(path, &st) == 0) && !S_ISREG(st.st_mode)) {
        /* A folder, a link, a device: replacing it would delete or redirect what is there. */
        snprintf(err, errlen, "%s: not a regular file: refused", path);
        return -1;
    }
    char dir[PATH_MAX];
    char tmp[PATH_MAX + 32];
    dir_of(path, dir, sizeof(dir));
    const char *base = strrchr(path, '/');
    base = (base == NULL) ? path : (base + 1);
    /* A fresh name in the target's folder (so rename is atomic), created exclusively:
     * nothing that was there, a link included, is ever opened or followed. */
    if ((size_t)snprintf(tmp, sizeof(tmp), "%s/.%s.XXXXXX", dir, base) >= sizeof(tmp)) {
        snprintf(err, errlen, "%s: path too long", path);
        return -1;
    }
    const int fd = mkostemp(tmp, O_CLOEXEC);
    if (fd < 0) {
        snprintf(err, errlen, "%s: temporary file: %s", path, strerror(errno));
        return -1;
    }
    const char *failed = NULL;
    if (fchmod(fd, (mode_t)mode) != 0) {
        failed = "chmod";
    } else if (write_all(fd, data, len) != 0) {
        failed = "write";
    } else if (fsync(fd) != 0) {
        failed = "fsync";
    } else {
        /* written */
    }
    const int saved = errno;
    if ((close(fd) != 0) && (failed == NULL)) {
        failed = "close";
    }
    if ((failed == NULL) && (rename(tmp, path) != 0)) {
        failed = "rename";
    }
    if (failed != NULL) {
        snprintf(err, errlen, "%s: %s: %s", path, failed, strerror((saved != 0) ? saved : errno));
        (void)unlink(tmp);
        return -1;
    }
    /* The rename is durable only once the folder is on disk too. */
    const int dfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        (void)fsync(dfd);
        (void)close(dfd);
    }
    return 0;
}

long params_store_read(const char *path, void *buf, size_t cap, char *err, size_t errlen)
{
    /* O_NONBLOCK: a FIFO put there must not hold the node's start; fstat refuses it next. */
    const int fd = open(path, O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
    if (fd < 0) {
        if (errno == ENOENT) {
            return 0; /* nothing set over CAN yet */
        }
        snprintf(err, errlen, "%s", strerror(errno));
        return -1;
    }
    struct stat st;
    long rc = -1;
    if ((fstat(fd, &st) != 0) || !S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "not a regular file");
    } else if ((uint64_t)st.st_size > (uint64_t)cap) {
        snprintf(err, errlen, "larger than any store this build writes (%lld bytes)", (long long)st.st_size);
    } else {
        size_t got = 0;
        while (got < (size_t)st.st_size) {
            const ssize_t r = read(fd, (uint8_t *)buf + got, (size_t)st.st_size - got);
            if ((r < 0) && (errno == EINTR)) {
                continue;
            }
            if (r <= 0) {
                break;
            }
            got += (size_t)r;
        }
        if (got == (size_t)st.st_size) {
            rc = (got == 0u) ? -1 : (long)got;
            if (got == 0u) {
                snprintf(err, errlen, "empty");
            }
        } else {
            snprintf(err, errlen, "read error");
        }
    }
    (void)close(fd);
    return rc;
}
