/*
 * replay: the landd node without a bus. Reads input frames from `candump -l` logs (as
 * landtools ulog2can writes them), feeds them to the node's own logic (runtime/linux/node.c,
 * the code build/landd runs) at the logged times and writes what the node would have sent.
 *
 *   replay [--vehicle NAME] [--param NAME=VALUE]... [--params FILE] [-o OUT.log]
 *          [--csv OUT.csv] [--trace STEPS.csv] [--from T] IN.log [IN2.log ...]
 *
 * Stepping is the node's: every good local_velocity frame steps the detector at its time,
 * and when none came for LANDD_NODE_BACKUP_STEP_US the backup timer steps it (as main.c's
 * timerfd does). Several input logs are one run (consecutive logs of one boot: the
 * detector's state, the hover thrust in use among it, carries over); time must not go
 * backwards between them.
 *
 * Output: -o, the node's output frames in `candump -l` format stamped with the step time;
 * --csv, one line per step in which a state changed: t_us,states,conditions,lost_groups
 * (and the first step); --trace, the same for every step (and whether it was a backup step).
 * Exit status 0, 1 on a bad input line, 2 on a usage error.
 */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "landd_frames.h"
#include "landd_gen.h"
#include "node.h"

#define MAX_INPUTS 64

static node_t node; /* large: not on the stack */

typedef struct {
    FILE *out;      /* candump of the node's frames, or NULL */
    FILE *csv;      /* state changes, or NULL */
    FILE *trace;    /* every step, or NULL */
    const char *iface;
    uint64_t steps, backup_steps, frames, rejected, lines_skipped;
    uint64_t from_us; /* steps before this are run but not written (0: all) */
} run_t;

static void usage(FILE *f)
{
    fprintf(f, "usage: replay [--vehicle NAME] [--param NAME=VALUE]... [--params FILE] [-o OUT.log] [--csv OUT.csv]\n"
               "              [--trace STEPS.csv] [--from T_US] [--iface NAME] IN.log [IN2.log ...]\n");
}

static void write_frame(run_t *r, uint64_t t_us, const node_tx_t *tx)
{
    if ((r->out == NULL) || (t_us < r->from_us)) {
        return;
    }
    fprintf(r->out, "(%" PRIu64 ".%06" PRIu64 ") %s %03" PRIX32 "#", t_us / 1000000u, t_us % 1000000u, r->iface,
            tx->id);
    for (unsigned i = 0; i < tx->len; i++) {
        fprintf(r->out, "%02X", tx->data[i]);
    }
    fputc('\n', r->out);
}

static void step(run_t *r, uint64_t t_us, bool backup)
{
    node_tx_t tx[NODE_MAX_TX];
    unsigned n_tx = 0;
    const bool first = !node.stepped;
    (void)node_step(&node, t_us, tx, &n_tx);
    r->steps++;
    if (backup) {
        r->backup_steps++;
    }
    for (unsigned i = 0; i < n_tx; i++) {
        write_frame(r, t_us, &tx[i]);
    }
    if ((r->trace != NULL) && (t_us >= r->from_us)) {
        fprintf(r->trace, "%" PRIu64 ",%" PRIu32 ",%" PRIu32 ",%" PRIu32 ",%d\n", t_us, node.out.states,
                node.out.conditions, (uint32_t)node.counters.lost_groups, backup ? 1 : 0);
    }
    if ((r->csv != NULL) && (first || (node.changed != 0u)) && (t_us >= r->from_us)) {
        fprintf(r->csv, "%" PRIu64 ",%" PRIu32 ",%" PRIu32 ",%" PRIu32 "\n", t_us, node.out.states,
                node.out.conditions, (uint32_t)node.counters.lost_groups);
    }
}

/* The backup timer: armed at "last step + backup period" (or from the start). */
static void backup_until(run_t *r, uint64_t t_us, uint64_t *armed_from)
{
    for (;;) {
        const uint64_t base = node.stepped ? node.last_step_us : *armed_from;
        const uint64_t due = base + LANDD_NODE_BACKUP_STEP_US;
        if (t_us < due) {
            return;
        }
        step(r, due, true);
    }
}

/* "(SEC.USEC) IFACE ID#HEX" -> fields; false if the line is not a frame. */
static bool parse_line(const char *line, uint64_t *t_us, uint32_t *id, unsigned *flags, uint8_t *data,
                       uint8_t *len)
{
    const char *p = strchr(line, '(');
    if (p == NULL) {
        return false;
    }
    if ((p[1] < '0') || (p[1] > '9')) {
        return false; /* strtoull would take "-1.5" for a time near 2^64 */
    }
    char *end = NULL;
    errno = 0;
    const unsigned long long sec = strtoull(p + 1, &end, 10);
    if ((errno != 0) || (end == NULL) || (*end != '.')) {
        return false;
    }
    const char *frac = end + 1;
    uint64_t us = 0;
    unsigned digits = 0;
    while ((*frac >= '0') && (*frac <= '9')) {
        if (digits < 6u) {
            us = (us * 10u) + (uint64_t)(*frac - '0');
        }
        digits++;
        frac++;
    }
    for (; digits < 6u; digits++) {
        us *= 10u;
    }
    if (*frac != ')') {
        return false;
    }
    *t_us = ((uint64_t)sec * 1000000u) + us;
    const char *q = frac + 1;
    while (*q == ' ' || *q == '\t') {
        q++;
    }
    while ((*q != '\0') && (*q != ' ') && (*q != '\t')) {
        q++; /* interface name */
    }
    while (*q == ' ' || *q == '\t') {
        q++;
    }
    const char *hash = strchr(q, '#');
    if (hash == NULL) {
        return false;
    }
    const size_t idlen = (size_t)(hash - q);
    const unsigned long v = strtoul(q, &end, 16);
    if (end != hash) {
        return false;
    }
    *id = (uint32_t)v;
    *flags = (idlen > 3u) ? NODE_FRAME_EXT : 0u;
    const char *h = hash + 1;
    if (*h == 'R') {
        *flags |= NODE_FRAME_RTR;
        *len = 0;
        return true;
    }
    unsigned n = 0;
    while ((h[0] != '\0') && (h[1] != '\0') && (h[0] != '\n') && (h[0] != '\r')) {
        char byte[3] = {h[0], h[1], '\0'};
        char *e = NULL;
        const unsigned long b = strtoul(byte, &e, 16);
        if ((e != byte + 2) || (n >= 8u)) {
            return false;
        }
        data[n++] = (uint8_t)b;
        h += 2;
    }
    *len = (uint8_t)n;
    return true;
}

int main(int argc, char *argv[])
{
    static cli_options_t opt; /* what cli_configure needs: vehicle, params file, --param */
    memset(&opt, 0, sizeof(opt));
    run_t r;
    memset(&r, 0, sizeof(r));
    r.iface = "vcan0";
    const char *out_path = NULL, *csv_path = NULL;
    const char *inputs[MAX_INPUTS];
    unsigned n_inputs = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const bool has_next = (i + 1) < argc;
        if ((strcmp(a, "-h") == 0) || (strcmp(a, "--help") == 0)) {
            usage(stdout);
            return 0;
        } else if ((strcmp(a, "--vehicle") == 0) && has_next) {
            opt.vehicle = argv[++i];
        } else if ((strcmp(a, "--params") == 0) && has_next) {
            opt.params_file = argv[++i];
        } else if ((strcmp(a, "--param") == 0) && has_next) {
            if (opt.n_assign >= CLI_MAX_ASSIGN) {
                fprintf(stderr, "replay: too many --param\n");
                return CLI_EXIT_USAGE;
            }
            opt.assign[opt.n_assign++].text = argv[++i];
        } else if ((strcmp(a, "-o") == 0) && has_next) {
            out_path = argv[++i];
        } else if ((strcmp(a, "--csv") == 0) && has_next) {
            csv_path = argv[++i];
        } else if ((strcmp(a, "--trace") == 0) && has_next) {
            const char *p = argv[++i];
            r.trace = (strcmp(p, "-") == 0) ? stdout : fopen(p, "w");
            if (r.trace == NULL) {
                fprintf(stderr, "replay: %s: %s\n", p, strerror(errno));
                return 1;
            }
            fprintf(r.trace, "t_us,states,conditions,lost_groups,backup\n");
        } else if ((strcmp(a, "--iface") == 0) && has_next) {
            r.iface = argv[++i];
        } else if ((strcmp(a, "--from") == 0) && has_next) {
            r.from_us = strtoull(argv[++i], NULL, 10);
        } else if (a[0] == '-' && a[1] != '\0') {
            fprintf(stderr, "replay: unknown option %s\n", a);
            usage(stderr);
            return CLI_EXIT_USAGE;
        } else if (n_inputs < MAX_INPUTS) {
            inputs[n_inputs++] = a;
        }
    }
    if (n_inputs == 0) {
        usage(stderr);
        return CLI_EXIT_USAGE;
    }
    static landd_t det;
    char err[1024];
    if (cli_configure(&opt, &landd_spec, &det, NULL, stderr, err, sizeof(err)) != 0) {
        fprintf(stderr, "replay: %s\n", err);
        return CLI_EXIT_USAGE;
    }
    if (out_path != NULL) {
        r.out = (strcmp(out_path, "-") == 0) ? stdout : fopen(out_path, "w");
        if (r.out == NULL) {
            fprintf(stderr, "replay: %s: %s\n", out_path, strerror(errno));
            return 1;
        }
    }
    if (csv_path != NULL) {
        r.csv = (strcmp(csv_path, "-") == 0) ? stdout : fopen(csv_path, "w");
        if (r.csv == NULL) {
            fprintf(stderr, "replay: %s: %s\n", csv_path, strerror(errno));
            return 1;
        }
        fprintf(r.csv, "t_us,states,conditions,lost_groups\n");
    }

    bool started = false;
    uint64_t armed_from = 0, last_t = 0;
    int status = 0;
    for (unsigned k = 0; k < n_inputs; k++) {
        FILE *in = fopen(inputs[k], "r");
        if (in == NULL) {
            fprintf(stderr, "replay: %s: %s\n", inputs[k], strerror(errno));
            return 1;
        }
        char line[512];
        unsigned lineno = 0;
        while (fgets(line, sizeof(line), in) != NULL) {
            lineno++;
            uint64_t t = 0;
            uint32_t id = 0;
            unsigned flags = 0;
            uint8_t data[8], len = 0;
            if (!parse_line(line, &t, &id, &flags, data, &len)) {
                if (line[0] != '#' && line[0] != '\n') {
                    fprintf(stderr, "replay: %s:%u: not a candump -l frame line\n", inputs[k], lineno);
                    status = 1;
                }
                r.lines_skipped++;
                continue;
            }
            if (!started) {
                node_init(&node, &det, t);
                armed_from = t;
                started = true;
            } else if (t < last_t) {
                fprintf(stderr, "replay: %s:%u: time goes backwards (%" PRIu64 " < %" PRIu64 ")\n", inputs[k],
                        lineno, t, last_t);
                status = 1;
                break;
            }
            last_t = t;
            backup_until(&r, t, &armed_from);
            r.frames++;
            if (node_handle_frame(&node, id, flags, data, len, t)) {
                step(&r, t, false);
            } else if (node.last_rx != NODE_RX_GOOD) {
                r.rejected++;
            }
        }
        fclose(in);
    }
    fprintf(stderr,
            "replay: vehicle %s: %" PRIu64 " frames (%" PRIu64 " rejected), %" PRIu64 " steps (%" PRIu64
            " backup), %u transitions\n",
            node.det.vehicle != NULL ? node.det.vehicle->name : "?", r.frames, r.rejected, r.steps, r.backup_steps,
            (unsigned)node.transitions);
    if ((r.out != NULL) && (r.out != stdout)) {
        fclose(r.out);
    }
    if ((r.csv != NULL) && (r.csv != stdout)) {
        fclose(r.csv);
    }
    if ((r.trace != NULL) && (r.trace != stdout)) {
        fclose(r.trace);
    }
    return status;
}
