/*
 * replay: the landd node without a bus. Reads input frames from `candump -l` logs (as
 * landtools ulog2can writes them), feeds them to the node's own run loop
 * (runtime/node/node_loop.c, the code build/landd and the firmware run) at the logged
 * times and writes what the node would have sent.
 *
 *   replay [--vehicle NAME] [--param NAME=VALUE]... [--params FILE] [-o OUT.log]
 *          [--csv OUT.csv] [--trace STEPS.csv] [--from T] IN.log [IN2.log ...]
 *
 * Stepping is the node's: every good local_velocity frame steps the detector at its time,
 * and when none came for LANDD_NODE_BACKUP_STEP_US the backup timer steps it
 * (node_loop_advance: each backup step at its due time, as a real clock would). Several input logs are one run (consecutive logs of one boot: the
 * detector's state, the hover thrust in use among it, carries over); time must not go
 * backwards between them.
 *
 * Output: -o, the node's output frames in `candump -l` format stamped with the step time;
 * --csv, one line per step in which a state changed: t_us,states,conditions,lost_groups
 * (and the first step); --trace, the same for every step (and whether it was a backup step).
 * Each output replaces its file only when the run is over and every byte of it was written
 * (tools/out_file.h). Exit status 0, 1 on a bad input line or a write error, 2 on a usage error.
 *
 * Secured sets (spec param_protocol.secure, param_secure.h): attached as build/landd attaches
 * them, with no key, so a logged set request is refused (no_key, its reply written as the
 * node sends it) and its authentication frame is judged by param_secure, never counted as an
 * unknown input ID: an offline replay applies no set that the live node would refuse. No
 * key is taken here: a replay must not move a key slot's counters, and a logged set's
 * freshness depends on the node's slot at the time.
 */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sys/stat.h>

#include "candump_file.h"
#include "out_file.h"
#include "cli.h"
#include "landd_frames.h"
#include "landd_gen.h"
#include "node_loop.h"

#define MAX_INPUTS 64

static node_loop_t loop; /* large: not on the stack */
#if LANDD_PP_SECURED
static param_secure_t secure;
#endif

typedef struct {
    FILE *out;      /* candump of the node's frames, or NULL */
    FILE *csv;      /* state changes, or NULL */
    FILE *trace;    /* every step, or NULL */
    const char *iface;
    uint64_t steps, backup_steps, frames, rejected;
    uint64_t from_us; /* steps before this are run but not written (0: all) */
    uint64_t now_us;  /* the log's time: the port's clock */
} run_t;

static void usage(FILE *f)
{
    fprintf(f, "usage: replay [--vehicle NAME] [--param NAME=VALUE]... [--params FILE] [-o OUT.log] [--csv OUT.csv]\n"
               "              [--trace STEPS.csv] [--from T_US] [--iface NAME] [--node-id N] IN.log [IN2.log ...]\n"
               "  --node-id N   read DroneCAN (UAVCAN v0) messages as node N (1..127), as landd --node-id\n");
}

static void write_frame(run_t *r, const node_frame_t *f)
{
    if ((r->out == NULL) || (f->t_us < r->from_us)) {
        return;
    }
    fprintf(r->out, "(%010" PRIu64 ".%06" PRIu64 ") %s %03" PRIX32 "#", f->t_us / 1000000u, f->t_us % 1000000u,
            r->iface, f->id);
    for (unsigned i = 0; i < f->len; i++) {
        fprintf(r->out, "%02X", f->data[i]);
    }
    fputc('\n', r->out);
}

static int port_send(void *ctx, const node_frame_t *f)
{
    write_frame(ctx, f);
    return 0;
}

static uint64_t port_now_us(void *ctx)
{
    return ((const run_t *)ctx)->now_us;
}

static void on_step(run_t *r, const node_event_t *e)
{
    const bool first = r->steps == 0u;
    r->steps++;
    if (e->backup) {
        r->backup_steps++;
    }
    if ((r->trace != NULL) && (e->t_us >= r->from_us)) {
        fprintf(r->trace, "%" PRIu64 ",%" PRIu32 ",%" PRIu32 ",%" PRIu32 ",%d\n", e->t_us, loop.node.out.states,
                loop.node.out.conditions, (uint32_t)loop.node.counters.lost_groups, e->backup ? 1 : 0);
    }
    if ((r->csv != NULL) && (first || (loop.node.changed != 0u)) && (e->t_us >= r->from_us)) {
        fprintf(r->csv, "%" PRIu64 ",%" PRIu32 ",%" PRIu32 ",%" PRIu32 "\n", e->t_us, loop.node.out.states,
                loop.node.out.conditions, (uint32_t)loop.node.counters.lost_groups);
    }
}

static void on_event(void *ctx, const node_event_t *e)
{
    run_t *r = ctx;
    if (e->kind == NODE_EV_STEP) {
        on_step(r, e);
    } else if ((e->kind == NODE_EV_RX) && (e->rx != NODE_RX_GOOD)) {
        r->rejected++;
    } else {
        /* frames are written by port_send */
    }
}

/* Exits with a usage error when an output would overwrite an input (truncating what is
 * about to be read). */
static bool same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    return (stat(a, &sa) == 0) && (stat(b, &sb) == 0) && (sa.st_dev == sb.st_dev) && (sa.st_ino == sb.st_ino);
}

static bool parse_us(const char *s, uint64_t *out)
{
    uint64_t v = 0;
    if (*s == '\0') {
        return false;
    }
    for (; *s != '\0'; s++) {
        if ((*s < '0') || (*s > '9') || (v > ((UINT64_MAX - 9u) / 10u))) {
            return false;
        }
        v = (v * 10u) + (uint64_t)(*s - '0');
    }
    *out = v;
    return true;
}

int main(int argc, char *argv[])
{
    static cli_options_t opt; /* what cli_configure needs: vehicle, params file, --param */
    memset(&opt, 0, sizeof(opt));
    run_t r;
    memset(&r, 0, sizeof(r));
    r.iface = "vcan0";
    const char *out_path = NULL, *csv_path = NULL, *trace_path = NULL;
    const char *inputs[MAX_INPUTS];
    unsigned n_inputs = 0;
    uint8_t node_id = 0u; /* 0: DroneCAN off */
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const bool has_next = (i + 1) < argc;
        const char *v = NULL;
        bool matched = false;
        char cfg_err[64];
        const int cfg = cli_config_arg(argc, argv, &i, &opt, "replay", cfg_err, sizeof(cfg_err));
        if (cfg < 0) {
            fprintf(stderr, "%s\n", cfg_err);
            return CLI_EXIT_USAGE;
        }
        if (cfg > 0) {
            continue;
        }
        if ((strcmp(a, "-h") == 0) || (strcmp(a, "--help") == 0)) {
            usage(stdout);
            return 0;
        } else if ((strcmp(a, "-o") == 0) && has_next) {
            out_path = argv[++i];
        } else if ((v = cli_option_value(argc, argv, &i, "--csv", &matched)) != NULL) {
            csv_path = v;
        } else if ((v = cli_option_value(argc, argv, &i, "--trace", &matched)) != NULL) {
            trace_path = v;
        } else if ((v = cli_option_value(argc, argv, &i, "--iface", &matched)) != NULL) {
            r.iface = v;
        } else if ((v = cli_option_value(argc, argv, &i, "--node-id", &matched)) != NULL) {
            char *end = NULL;
            const unsigned long id = strtoul(v, &end, 10);
            if ((end == v) || (*end != '\0') || (id < 1u) || (id > 127u)) {
                fprintf(stderr, "replay: --node-id takes a DroneCAN node ID 1..127, not '%s'\n", v);
                return CLI_EXIT_USAGE;
            }
            node_id = (uint8_t)id;
        } else if ((v = cli_option_value(argc, argv, &i, "--from", &matched)) != NULL) {
            if (!parse_us(v, &r.from_us)) {
                fprintf(stderr, "replay: --from takes a time in microseconds, not '%s'\n", v);
                return CLI_EXIT_USAGE;
            }
        } else if (a[0] == '-' && a[1] != '\0') {
            fprintf(stderr, "replay: unknown option %s\n", a);
            usage(stderr);
            return CLI_EXIT_USAGE;
        } else if (n_inputs < MAX_INPUTS) {
            inputs[n_inputs++] = a;
        } else {
            fprintf(stderr, "replay: at most %u input logs\n", (unsigned)MAX_INPUTS);
            return CLI_EXIT_USAGE;
        }
    }
    if (n_inputs == 0) {
        usage(stderr);
        return CLI_EXIT_USAGE;
    }
    const char *outputs[] = {out_path, csv_path, trace_path};
    for (unsigned k = 0; k < n_inputs; k++) {
        for (size_t o = 0; o < (sizeof(outputs) / sizeof(outputs[0])); o++) {
            if ((outputs[o] != NULL) && same_file(outputs[o], inputs[k])) {
                fprintf(stderr, "replay: %s is an input and an output: refused (it would be truncated)\n",
                        inputs[k]);
                return CLI_EXIT_USAGE;
            }
        }
    }
    for (size_t o = 0; o < (sizeof(outputs) / sizeof(outputs[0])); o++) {
        for (size_t q = o + 1u; q < (sizeof(outputs) / sizeof(outputs[0])); q++) {
            if ((outputs[o] != NULL) && (outputs[q] != NULL) && (strcmp(outputs[o], "-") != 0) &&
                ((strcmp(outputs[o], outputs[q]) == 0) || same_file(outputs[o], outputs[q]))) {
                fprintf(stderr, "replay: %s is given for two outputs: refused (one would replace the other)\n",
                        outputs[q]);
                return CLI_EXIT_USAGE;
            }
        }
    }
    static landd_t det;
    char err[1024];
    if (cli_configure(&opt, &landd_spec, &det, NULL, stderr, err, sizeof(err)) != 0) {
        fprintf(stderr, "replay: %s\n", err);
        return CLI_EXIT_USAGE;
    }
    /* Each output replaces its file only when the run is over and all of it was written
     * (out_file.h): a failure leaves what was there. */
    static out_file_t outs[3];
    FILE **streams[] = {&r.out, &r.csv, &r.trace};
    for (size_t o = 0; o < (sizeof(outputs) / sizeof(outputs[0])); o++) {
        if (outputs[o] == NULL) {
            continue;
        }
        if (!out_file_open(&outs[o], outputs[o], "replay")) {
            for (size_t k = 0; k < o; k++) {
                (void)out_file_close(&outs[k], false, "replay");
            }
            return 1;
        }
        *streams[o] = outs[o].f;
    }
    if (r.trace != NULL) {
        fprintf(r.trace, "t_us,states,conditions,lost_groups,backup\n");
    }
    if (r.csv != NULL) {
        fprintf(r.csv, "t_us,states,conditions,lost_groups\n");
    }

    const node_port_t port = {.ctx = &r, .send = port_send, .now_us = port_now_us};
    candump_reader_t rd;
    candump_reader_init(&rd, "replay");
    bool opened = true;
    for (unsigned k = 0; opened && (k < n_inputs); k++) {
        opened = candump_reader_open(&rd, inputs[k]);
        if (!opened) {
            break;
        }
        node_frame_t f;
        while (candump_reader_next(&rd, &f)) {
            if (r.frames == 0u) {
                r.now_us = f.t_us;
                node_loop_init(&loop, &port, &det, on_event, &r);
#if LANDD_PP_SECURED
                (void)param_secure_init(&secure, &param_secure_spec_config, NULL, NULL); /* no key: see the top */
                node_loop_set_secure(&loop, &secure);
#endif
                if ((node_id != 0u) && !node_loop_dronecan(&loop, node_id)) {
                    fprintf(stderr, "replay: --node-id: this build's spec has no DroneCAN side (spec/dronecan.yaml)\n");
                    return CLI_EXIT_USAGE;
                }
            }
            node_loop_advance(&loop, f.t_us);
            r.now_us = f.t_us;
            r.frames++;
            node_loop_frame(&loop, &f);
        }
    }
    int status = opened ? rd.status : 1;
    fprintf(stderr,
            "replay: vehicle %s: %" PRIu64 " frames (%" PRIu64 " rejected), %" PRIu64 " steps (%" PRIu64
            " backup), %u transitions\n",
            (loop.node.det != NULL) && (loop.node.det->vehicle != NULL) ? loop.node.det->vehicle->name : "?", r.frames, r.rejected, r.steps, r.backup_steps,
            (unsigned)loop.node.transitions);
#if LANDD_PP_SECURED
    /* the same line as build/landd's exit summary */
    fprintf(stderr, "replay: secured sets: %u accepted; refused: %u mac, %u freshness, %u no-key, %u layout, %u store\n",
            (unsigned)secure.accepted, (unsigned)secure.refused[PARAM_SECURE_REFUSED_MAC],
            (unsigned)secure.refused[PARAM_SECURE_REFUSED_FRESHNESS], (unsigned)secure.refused[PARAM_SECURE_REFUSED_NO_KEY],
            (unsigned)secure.refused[PARAM_SECURE_REFUSED_LAYOUT], (unsigned)secure.refused[PARAM_SECURE_REFUSED_STORE]);
#endif
    for (size_t o = 0; o < (sizeof(outputs) / sizeof(outputs[0])); o++) {
        /* A log that could not be opened is a run not made: nothing replaces the outputs. */
        if (!out_file_close(&outs[o], opened, "replay")) {
            status = 1;
        }
    }
    return status;
}
