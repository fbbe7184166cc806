/*
 * Writing parameter files, and the parameter store (parameters set over CAN).
 *
 * Both are QGroundControl parameter files (params_file.h) that end with one more
 * comment line,
 *
 *     # landd-crc32 1a2b3c4d
 *
 * the CRC-32 (IEEE) of every byte before that line. QGC and `landd --params` skip it as
 * a comment; the store requires it, so a file cut short or damaged on disk is detected
 * at start and none of it is applied (no half-loaded set of parameters).
 *
 * Files are replaced atomically: the text goes to FILE.tmp, which is fsync'ed and
 * renamed over FILE, and the folder is fsync'ed. A crash at any point leaves FILE as it
 * was before or as it is after, never in between; a stale FILE.tmp is ignored.
 *
 * params_store_format/_verify/_apply are pure (no OS calls) and unit-tested;
 * params_store_write/_read touch the file system.
 */
#ifndef LANDD_PARAMS_STORE_H
#define LANDD_PARAMS_STORE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "landd.h"

/* One line per parameter, ~60 characters: the whole spec fits with room to spare. */
#define PARAMS_STORE_TEXT_MAX (LANDD_MAX_PARAMS * 96u + 256u)
#define PARAMS_STORE_VEHICLE_ID 1u   /* QGC's default system and component id */
#define PARAMS_STORE_COMPONENT_ID 1u

uint32_t params_store_crc32(const void *data, size_t len);

/* QGC text of the parameters in mask (bit i: parameter i) with d's values, with the CRC
 * line. Returns the length written into buf (< len), or 0 when buf is too small. */
size_t params_store_format(const landd_spec_t *spec, const landd_t *d, uint32_t mask, const char *title,
                           char *buf, size_t len);

/* 0 when text ends with a CRC line matching the bytes before it, else -1 with a reason. */
int params_store_verify(const char *text, size_t len, char *err, size_t errlen);

/* Applies every parameter of a verified text to d as one set (rules checked after all are
 * in, as cli_configure does), or nothing: on failure d is unchanged and err names the
 * line. *mask (if non-NULL) receives the parameters the text set. Names the spec does not
 * know fail it too: a store is written by this node, so an unknown name means another build. */
int params_store_apply(const char *text, size_t len, const landd_spec_t *spec, landd_t *d, uint32_t *mask,
                       char *err, size_t errlen);

/* Atomically replaces path by text (see above). 0, or -1 with "PATH: reason". */
int params_store_write(const char *path, const char *text, size_t len, char *err, size_t errlen);

/* Start-up: loads the store at path into d. A missing file is an empty store (returns 0,
 * *mask 0). A corrupt, truncated or unusable one is reported on warn and ignored as a
 * whole: d keeps the values it had (the spec's defaults and the command line), returns 1.
 * Never fails the start. */
int params_store_load(const char *path, const landd_spec_t *spec, landd_t *d, uint32_t *mask, FILE *warn);

#endif /* LANDD_PARAMS_STORE_H */
