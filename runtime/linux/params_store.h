/*
 * Files landd writes on Linux: the parameters in effect (--save-params, a QGroundControl
 * parameter file, params_file.h) and the parameter store behind the CAN parameter
 * protocol (--param-store: the node's blob, runtime/node/param_blob.h, kept as it is).
 *
 * --save-params text ends with one more comment line,
 *
 *     # landd-crc32 1a2b3c4d
 *
 * the CRC-32 (IEEE) of every byte before it: `landd --params` checks it (params_file.h),
 * so a damaged copy is refused rather than applied; QGC skips it as a comment.
 *
 * Both are replaced atomically: the bytes go to a new temporary file in the target's folder,
 * created exclusively (O_EXCL: no existing file or link there is opened or followed),
 * fsync'ed and renamed over the target, and the folder is fsync'ed. A crash at any point
 * leaves the target as it was before or as it is after, never in between; a failed write
 * removes its temporary file. A target that exists and is not a regular file (a folder, a
 * link) is refused.
 */
#ifndef LANDD_PARAMS_STORE_H
#define LANDD_PARAMS_STORE_H

#include <stddef.h>
#include <stdint.h>

#include "landd.h"

/* One line per parameter, ~60 characters: the whole spec fits with room to spare. */
#define PARAMS_STORE_TEXT_MAX (LANDD_MAX_PARAMS * 96u + 256u)
#define PARAMS_STORE_VEHICLE_ID 1u   /* QGC's default system and component id */
#define PARAMS_STORE_COMPONENT_ID 1u

/* QGC text of the parameters in mask (bit i: parameter i) with d's values: QGC's header
 * (vehicle: the spec vehicle's name), the lines, the CRC line. Returns the length written
 * into buf (< len), or 0 when buf is too small. */
size_t params_store_format(const landd_spec_t *spec, const landd_t *d, uint32_t mask, const char *vehicle,
                           char *buf, size_t len);

/* Atomically replaces path by data[0, len) (see above). 0, or -1 with "PATH: reason". */
int params_store_write(const char *path, const void *data, size_t len, char *err, size_t errlen);

/* The same with the file's permission bits (the key store: 0600, set on the temporary file
 * before a byte is written, so the key is never readable by others, not even briefly). */
int params_store_write_mode(const char *path, const void *data, size_t len, unsigned mode, char *err, size_t errlen);

/* Reads the whole of path into buf[0, cap): its length; 0 when there is no such file; -1
 * with a reason in err when it cannot be read, is not a regular file, is empty or is
 * larger than cap. */
long params_store_read(const char *path, void *buf, size_t cap, char *err, size_t errlen);

#endif /* LANDD_PARAMS_STORE_H */
