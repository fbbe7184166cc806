/*
 * replay-prep: the host half of build/firmware/replay, everything before the firmware runs,
 * done with build/replay's own code so that both take and refuse the same input:
 *
 *   replay-prep --stream OUT.bin [--vehicle NAME] [--params FILE] [--param NAME=VALUE]... IN.log...
 *
 * The configuration goes through cli_configure (same messages, exit status 2); every
 * parameter that then differs from the vehicle's default goes into a store blob
 * (param_blob.h), which the firmware applies with its own checks (the values are float
 * bits: nothing changes on the way). The logs are read with tools/candump_file.c, as
 * build/replay reads them (a bad line is reported and skipped, exit status 1; time going
 * backwards ends that log). What the firmware is to read is written to OUT.bin, behind
 * the header firmware/replay_source.h describes: replay mode, the configuration, "O",
 * then every frame SLCAN-encoded by the firmware's own encoder (firmware/slcan.c) behind
 * its time ("@" + 16 hex µs, when it changes), an error frame as "!F" + its line.
 * stdout: "frames N".
 */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "candump_file.h"
#include "cli.h"
#include "landd_gen.h"
#include "param_blob.h"
#include "slcan.h"

#define MAX_INPUTS 64

static void put(FILE *f, const char *s, size_t n, size_t *total)
{
    fwrite(s, 1, n, f);
    *total += n;
}

static void put_str(FILE *f, const char *s, size_t *total)
{
    put(f, s, strlen(s), total);
}

/* The configuration lines: replay mode, vehicle, the blob in chunks, apply, open. */
static void put_config(FILE *f, const landd_vehicle_t *v, const uint8_t *blob, size_t n, size_t *total)
{
    put_str(f, "!R\r!V", total);
    put_str(f, v->name, total);
    put_str(f, "\r", total);
    for (size_t i = 0; i < n; i += 32u) {
        char line[2u + 64u + 1u] = "!B";
        const size_t k = ((n - i) < 32u) ? (n - i) : 32u;
        for (size_t j = 0; j < k; j++) {
            slcan_put_hex(line + 2u + (2u * j), blob[i + j], 2u);
        }
        line[2u + (2u * k)] = '\r';
        put(f, line, 3u + (2u * k), total);
    }
    if (n > 0u) {
        put_str(f, "!A\r", total);
    }
    put_str(f, "O\r", total);
}

int main(int argc, char *argv[])
{
    static cli_options_t opt;
    memset(&opt, 0, sizeof(opt));
    const char *stream_path = NULL;
    const char *inputs[MAX_INPUTS];
    unsigned n_inputs = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const bool has_next = (i + 1) < argc;
        char cfg_err[64];
        const int cfg = cli_config_arg(argc, argv, &i, &opt, "replay", cfg_err, sizeof(cfg_err));
        if (cfg < 0) {
            fprintf(stderr, "%s\n", cfg_err);
            return CLI_EXIT_USAGE;
        }
        if (cfg > 0) {
            continue;
        }
        if ((strcmp(a, "--stream") == 0) && has_next) {
            stream_path = argv[++i];
        } else if ((a[0] == '-') && (a[1] != '\0')) {
            fprintf(stderr, "replay: unknown option %s\n", a);
            return CLI_EXIT_USAGE;
        } else if (n_inputs < MAX_INPUTS) {
            inputs[n_inputs++] = a;
        } else {
            fprintf(stderr, "replay: at most %u input logs\n", (unsigned)MAX_INPUTS);
            return CLI_EXIT_USAGE;
        }
    }
    if ((stream_path == NULL) || (n_inputs == 0u)) {
        fprintf(stderr, "usage: replay-prep --stream OUT.bin [--vehicle NAME] [--params FILE] [--param N=V]... IN.log...\n");
        return CLI_EXIT_USAGE;
    }
    static landd_t det, defaults;
    const landd_vehicle_t *v = NULL;
    char err[1024];
    if (cli_configure(&opt, &landd_spec, &det, &v, stderr, err, sizeof(err)) != 0) {
        fprintf(stderr, "replay: %s\n", err);
        return CLI_EXIT_USAGE;
    }
    (void)landd_init(&defaults, &landd_spec, v);
    uint32_t mask = 0;
    for (unsigned i = 0; i < landd_spec.n_params; i++) {
        const float x = landd_get_param(&det, i), y = landd_get_param(&defaults, i);
        if (memcmp(&x, &y, sizeof(x)) != 0) {
            mask |= 1u << i;
        }
    }
    static uint8_t blob[PARAM_BLOB_MAX];
    const size_t n_blob = (mask != 0u) ? param_blob_encode(&det, mask, blob, sizeof(blob)) : 0u;

    FILE *out = fopen(stream_path, "wb");
    if (out == NULL) {
        fprintf(stderr, "replay: %s: %s\n", stream_path, strerror(errno));
        return 1;
    }
    const uint8_t header[8] = {'L', 'D', 'R', 'P', 0, 0, 0, 0};
    fwrite(header, 1, sizeof(header), out);
    size_t total = 0;
    put_config(out, v, blob, n_blob, &total);

    candump_reader_t rd;
    candump_reader_init(&rd, "replay");
    uint64_t frames = 0, last_t = 0;
    for (unsigned k = 0; k < n_inputs; k++) {
        if (!candump_reader_open(&rd, inputs[k])) {
            return 1;
        }
        node_frame_t f;
        while (candump_reader_next(&rd, &f)) {
            if ((frames == 0u) || (f.t_us != last_t)) {
                char stamp[18] = "@";
                slcan_put_hex(stamp + 1, f.t_us, 16u);
                stamp[17] = '\r';
                put(out, stamp, sizeof(stamp), &total);
            }
            last_t = f.t_us;
            char buf[SLCAN_FRAME_MAX];
            if ((f.flags & NODE_FRAME_ERR) != 0u) {
                /* SLCAN has no error frames: the firmware's "!F" + the frame line. */
                f.flags &= (uint8_t)~NODE_FRAME_ERR;
                put_str(out, "!F", &total);
            }
            put(out, buf, slcan_encode_frame(&f, buf, sizeof(buf)), &total);
            frames++;
        }
    }
    const int status = rd.status;
    const uint8_t len_le[4] = {(uint8_t)total, (uint8_t)(total >> 8), (uint8_t)(total >> 16), (uint8_t)(total >> 24)};
    if ((fseek(out, 4, SEEK_SET) != 0) || (fwrite(len_le, 1, 4, out) != 4u) || (fclose(out) != 0)) {
        fprintf(stderr, "replay: %s: could not write the stream\n", stream_path);
        return 1;
    }
    printf("vehicle %s frames %" PRIu64 "\n", v->name, frames);
    return status;
}
