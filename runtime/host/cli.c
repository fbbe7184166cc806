/* Command line of the landd node: see cli.h. */
#include "cli.h"

#include <stdlib.h>
#include <string.h>

#include "landd_gen.h"
#include "params_file.h"

void cli_print_help(FILE *f)
{
    fprintf(f,
            "usage: landd --iface IFACE [--vehicle NAME] [--param NAME=VALUE]... [--params FILE]\n"
            "             [--param-store FILE] [--key-store FILE] [--node-id N] [--verbose]\n"
            "       landd [--vehicle NAME] [--params FILE] [--param NAME=VALUE]... --save-params FILE\n"
            "       landd --provision-key KEYFILE --key-id N --key-store FILE\n"
            "       landd --help | --version\n"
            "\n"
            "Land detector node: reads the input frames of spec/frames.yaml from a SocketCAN\n"
            "interface, runs the detector and sends land state, disarm and node status frames.\n"
            "\n"
            "  --iface IFACE       SocketCAN interface (e.g. can0, vcan0); required\n"
            "  --vehicle NAME      detector tables to use (default %s; known:",
            LANDD_DEFAULT_VEHICLE);
    for (unsigned i = 0; i < landd_spec.n_vehicles; i++) {
        fprintf(f, " %s", landd_spec.vehicles[i]->name);
    }
    fprintf(f, ")\n"
               "  --param NAME=VALUE  set a parameter; repeatable, wins over --params\n"
               "  --params FILE       QGroundControl parameter file (tab-separated: vehicle-id,\n"
               "                      component-id, name, value, type); names landd does not\n"
               "                      know are reported and ignored\n"
               "  --param-store FILE  parameters set over CAN (landparam) are kept in FILE and\n"
               "                      applied at start, over --params and --param (they are the\n"
               "                      latest tuning); a damaged FILE is reported and ignored whole\n"
               "  --key-store FILE    the key slot of secured parameter sets (docs/security.md):\n"
               "                      key, key ID and freshness counters, mode 0600, apart from\n"
               "                      --param-store and never sent on the bus\n"
               "  --provision-key KEYFILE --key-id N\n"
               "                      write KEYFILE's key (landtools key generate) under key ID N\n"
               "                      (0..255) into --key-store FILE atomically and exit\n"
               "  --node-id N         join DroneCAN (UAVCAN v0) as node N (1..127): the messages\n"
               "                      spec/dronecan.yaml binds are inputs besides the classic\n"
               "                      frames; sends LandState, DisarmRequest and NodeStatus, and\n"
               "                      answers GetNodeInfo, param GetSet/ExecuteOpcode and\n"
               "                      RestartNode (docs/dronecan.md); over the node ID stored\n"
               "                      in --param-store (CANNODE_NODE_ID, set over CAN), which\n"
               "                      is used without --node-id (0 or none: no DroneCAN)\n"
               "  --save-params FILE  write the parameters in effect as a QGroundControl file\n"
               "                      and exit (no --iface needed)\n"
               "  --verbose           log every frame, not only state transitions\n"
               "  --help, --version   print this or the version and exit\n"
               "\n"
               "Parameters:\n");
    for (unsigned i = 0; i < landd_spec.n_params; i++) {
        const landd_param_info_t *p = &landd_spec.params[i];
        fprintf(f, "  %-18s %g (%g to %g%s%s)\n", p->name, (double)p->def, (double)p->min, (double)p->max,
                (p->unit[0] != '\0') ? " " : "", p->unit);
    }
    fprintf(f, "\nExit status: 0 after SIGINT/SIGTERM, 1 on a runtime failure, 2 on a usage or parameter error.\n");
}

void cli_print_version(FILE *f)
{
    fprintf(f, "landd %s (spec version %d)\n", LANDD_GEN_VERSION, LANDD_SPEC_VERSION);
}

const char *cli_option_value(int argc, char *const argv[], int *i, const char *name, bool *matched)
{
    const char *a = argv[*i];
    const size_t n = strlen(name);
    *matched = false;
    if (strncmp(a, name, n) != 0) {
        return NULL;
    }
    if (a[n] == '=') {
        *matched = true;
        return a + n + 1;
    }
    if (a[n] != '\0') {
        return NULL; /* a longer option that merely starts with name */
    }
    *matched = true;
    if ((*i + 1) >= argc) {
        return NULL;
    }
    *i += 1;
    return argv[*i];
}

int cli_config_arg(int argc, char *const argv[], int *i, cli_options_t *o, const char *prog, char *err, size_t errlen)
{
    static const char *const names[] = {"--vehicle", "--params", "--param"};
    for (size_t k = 0; k < (sizeof(names) / sizeof(names[0])); k++) {
        bool matched = false;
        const int at = *i;
        const char *v = cli_option_value(argc, argv, i, names[k], &matched);
        if (!matched) {
            continue;
        }
        if (v == NULL) {
            *i = at;
            return 0; /* no value follows: not taken as one (the caller reports it as it does) */
        }
        if (k == 0u) {
            o->vehicle = v;
        } else if (k == 1u) {
            o->params_file = v;
        } else {
            if (o->n_assign >= CLI_MAX_ASSIGN) {
                snprintf(err, errlen, "%s: too many --param", prog);
                return -1;
            }
            o->assign[o->n_assign++].text = v;
        }
        return 1;
    }
    return 0;
}

cli_result_t cli_parse(int argc, char *const argv[], cli_options_t *o, char *err, size_t errlen)
{
    memset(o, 0, sizeof(*o));
    o->key_id = -1;
    static const char *const valued[] = {"--iface", "--vehicle", "--params", "--param", "--save-params",
                                         "--param-store", "--node-id", "--key-store", "--provision-key",
                                         "--key-id"};
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if ((strcmp(a, "--help") == 0) || (strcmp(a, "-h") == 0)) {
            o->help = true;
            continue;
        }
        if ((strcmp(a, "--version") == 0) || (strcmp(a, "-V") == 0)) {
            o->version = true;
            continue;
        }
        if ((strcmp(a, "--verbose") == 0) || (strcmp(a, "-v") == 0)) {
            o->verbose = true;
            continue;
        }
        bool known = false;
        for (size_t k = 0; k < (sizeof(valued) / sizeof(valued[0])) && !known; k++) {
            bool matched = false;
            const char *v = cli_option_value(argc, argv, &i, valued[k], &matched);
            if (!matched) {
                continue;
            }
            known = true;
            if ((v == NULL) || (v[0] == '\0')) {
                snprintf(err, errlen, "%s needs a value (see landd --help)", valued[k]);
                return CLI_ERROR;
            }
            if (k == 6u) {
                char *end = NULL;
                const unsigned long id = strtoul(v, &end, 10);
                if ((o->node_id != 0u) || (*end != '\0') || (v[0] < '0') || (v[0] > '9') || (id < 1u) ||
                    (id > CLI_MAX_NODE_ID)) {
                    snprintf(err, errlen, "--node-id: expected one DroneCAN node ID 1..%u, got '%s'",
                             (unsigned)CLI_MAX_NODE_ID, v);
                    return CLI_ERROR;
                }
                o->node_id = (unsigned)id;
                continue;
            }
            if (k == 9u) {
                char *end = NULL;
                const unsigned long id = strtoul(v, &end, 10);
                if ((o->key_id >= 0) || (*end != '\0') || (v[0] < '0') || (v[0] > '9') || (id > CLI_MAX_KEY_ID)) {
                    snprintf(err, errlen, "--key-id: expected one key ID 0..%u, got '%s'", (unsigned)CLI_MAX_KEY_ID, v);
                    return CLI_ERROR;
                }
                o->key_id = (int)id;
                continue;
            }
            if ((k == 7u) || (k == 8u)) {
                const char **slot = (k == 7u) ? &o->key_store : &o->provision_key;
                if (*slot != NULL) {
                    snprintf(err, errlen, "%s given twice ('%s' and '%s')", valued[k], *slot, v);
                    return CLI_ERROR;
                }
                *slot = v;
                continue;
            }
            switch (k) {
            case 0:
            case 1:
            case 2:
            case 4:
            case 5: {
                const char **slot = (k == 0)   ? &o->iface
                                    : (k == 1) ? &o->vehicle
                                    : (k == 2) ? &o->params_file
                                    : (k == 4) ? &o->save_params
                                               : &o->param_store;
                if (*slot != NULL) {
                    /* Two different buses or vehicles on one line is a mistake, not a preference. */
                    snprintf(err, errlen, "%s given twice ('%s' and '%s')", valued[k], *slot, v);
                    return CLI_ERROR;
                }
                *slot = v;
                break;
            }
            default:
                if (o->n_assign >= CLI_MAX_ASSIGN) {
                    snprintf(err, errlen, "--param: more than %d given", CLI_MAX_ASSIGN);
                    return CLI_ERROR;
                }
                o->assign[o->n_assign++].text = v;
                break;
            }
        }
        if (!known) {
            snprintf(err, errlen, "%s '%s' (see landd --help)",
                     (a[0] == '-') ? "unknown option" : "unexpected argument", a);
            return CLI_ERROR;
        }
    }
    if (o->help || o->version) {
        return CLI_EXIT;
    }
    if (o->provision_key != NULL) {
        if ((o->key_id < 0) || (o->key_store == NULL)) {
            snprintf(err, errlen, "--provision-key needs %s (see landd --help)",
                     (o->key_id < 0) ? "--key-id N" : "--key-store FILE");
            return CLI_ERROR;
        }
        if ((o->iface != NULL) || (o->save_params != NULL)) {
            snprintf(err, errlen, "--provision-key writes the key store and exits: not with %s",
                     (o->iface != NULL) ? "--iface" : "--save-params");
            return CLI_ERROR;
        }
        return CLI_RUN;
    }
    if (o->key_id >= 0) {
        snprintf(err, errlen, "--key-id is for --provision-key (the running node reads it from --key-store)");
        return CLI_ERROR;
    }
    if ((o->iface == NULL) && (o->save_params == NULL)) {
        snprintf(err, errlen, "missing --iface (see landd --help)");
        return CLI_ERROR;
    }
    if ((o->iface != NULL) && (strlen(o->iface) > CLI_IFACE_MAX)) {
        snprintf(err, errlen, "--iface '%.20s...': a Linux interface name is at most %d characters", o->iface,
                 CLI_IFACE_MAX);
        return CLI_ERROR;
    }
    return CLI_RUN;
}

/* ---- applying parameters ---------------------------------------------------------- */

typedef struct {
    int id;
    double value;
    char where[160]; /* "--param NAME=VALUE" or "FILE:LINE: NAME=VALUE", for messages */
    unsigned file_line; /* 0 for the command line */
    bool done;
} pending_t;

typedef struct {
    const landd_spec_t *spec;
    pending_t p[LANDD_MAX_PARAMS];
    unsigned n;
    /* file reading */
    const char *path;
    FILE *warn;
    bool verbose;
    unsigned unknown;
    char unknown_names[5][PARAMS_FILE_NAME_MAX + 1];
} apply_ctx_t;

/* Later assignments of the same parameter replace earlier ones (command line over file). */
static pending_t *slot_for(apply_ctx_t *c, int id)
{
    for (unsigned i = 0; i < c->n; i++) {
        if (c->p[i].id == id) {
            return &c->p[i];
        }
    }
    pending_t *s = &c->p[c->n++]; /* at most one per parameter: n <= n_params <= MAX_PARAMS */
    memset(s, 0, sizeof(*s));
    s->id = id;
    return s;
}

static bool on_file_entry(void *ctx, const params_file_entry_t *e, char *err, size_t errlen)
{
    apply_ctx_t *c = ctx;
    const int id = landd_find_param(c->spec, e->name);
    if (id < 0) {
        /* A QGC export holds the whole autopilot's parameters: most are not ours. */
        if (c->unknown < 5u) {
            memcpy(c->unknown_names[c->unknown], e->name, sizeof(e->name));
        }
        c->unknown++;
        if (c->verbose) {
            fprintf(c->warn, "landd: %s:%u: unknown parameter %s ignored\n", c->path, e->line, e->name);
        }
        return true;
    }
    for (unsigned i = 0; i < c->n; i++) {
        if (c->p[i].id == id) {
            /* QGC never writes a name twice; two values for it mean a hand edit gone wrong. */
            snprintf(err, errlen, "%s given twice (first on line %u)", e->name, c->p[i].file_line);
            return false;
        }
    }
    /* MAVLink types 1-8 are integers, 9-10 floats. PX4 saves each parameter with its own
     * type, so a float saved as an integer (or the reverse) is a parameter of the same
     * name with another meaning: another firmware, or a hand edit. */
    const bool file_float = e->type >= 9u;
    const bool spec_float = c->spec->params[id].type == (uint8_t)LANDD_PTYPE_FLOAT;
    if (file_float != spec_float) {
        snprintf(err, errlen, "%s: type %u (%s) but landd's %s is %s (type %u)", e->name, e->type,
                 file_float ? "a float" : "an integer", e->name, spec_float ? "a float" : "an integer",
                 spec_float ? 9u : 6u);
        return false;
    }
    pending_t *s = slot_for(c, id);
    s->value = e->value;
    s->file_line = e->line;
    snprintf(s->where, sizeof(s->where), "%s:%u: %s=%.17g", c->path, e->line, e->name, e->value);
    return true;
}

static void list_known_params(const landd_spec_t *spec, char *buf, size_t n)
{
    size_t used = 0;
    buf[0] = '\0';
    for (unsigned i = 0; (i < spec->n_params) && (used < n); i++) {
        const int w = snprintf(buf + used, n - used, "%s%s", (i > 0u) ? ", " : "", spec->params[i].name);
        used += (w > 0) ? (size_t)w : 0u;
    }
}

static int parse_assign(apply_ctx_t *c, const char *text, char *err, size_t errlen)
{
    const char *eq = strchr(text, '=');
    if ((eq == NULL) || (eq == text)) {
        snprintf(err, errlen, "--param %s: expected NAME=VALUE", text);
        return -1;
    }
    char name[64];
    const size_t nlen = (size_t)(eq - text);
    if (nlen >= sizeof(name)) {
        snprintf(err, errlen, "--param %s: unknown parameter", text);
        return -1;
    }
    memcpy(name, text, nlen);
    name[nlen] = '\0';
    const int id = landd_find_param(c->spec, name);
    if (id < 0) {
        char known[512];
        list_known_params(c->spec, known, sizeof(known));
        snprintf(err, errlen, "--param %s: unknown parameter %s (known: %s)", text, name, known);
        return -1;
    }
    double v = 0.0;
    if (!params_parse_number(eq + 1, strlen(eq + 1), &v)) {
        snprintf(err, errlen, "--param %s: '%s' is not a number", text, eq + 1);
        return -1;
    }
    const landd_param_info_t *p = &c->spec->params[id];
    if ((p->type != (uint8_t)LANDD_PTYPE_FLOAT) && !params_text_is_whole(eq + 1, strlen(eq + 1))) {
        /* Judged on the text: a value that only rounds to a whole number is not one. */
        snprintf(err, errlen, "--param %s: %s takes %s", text, p->name,
                 (p->type == (uint8_t)LANDD_PTYPE_BOOL) ? "0 or 1" : "a whole number");
        return -1;
    }
    pending_t *s = slot_for(c, id);
    s->value = v;
    s->file_line = 0;
    snprintf(s->where, sizeof(s->where), "--param %s", text);
    return 0;
}

/* Why landd_set_param refused, in the user's terms. */
static void explain(const landd_spec_t *spec, const pending_t *s, landd_status_t st, unsigned rule, char *err,
                    size_t errlen)
{
    const landd_param_info_t *p = &spec->params[s->id];
    switch (st) {
    case LANDD_ERR_RANGE:
    case LANDD_ERR_NOT_FINITE:
        snprintf(err, errlen, "%s: out of range: %s is %g to %g%s%s", s->where, p->name, (double)p->min,
                 (double)p->max, (p->unit[0] != '\0') ? " " : "", p->unit);
        break;
    case LANDD_ERR_NOT_INTEGER:
        snprintf(err, errlen, "%s: %s takes %s", s->where, p->name,
                 (p->type == (uint8_t)LANDD_PTYPE_BOOL) ? "0 or 1" : "a whole number");
        break;
    case LANDD_ERR_RULE:
        snprintf(err, errlen, "%s: rejected by rule %s: %s", s->where, spec->rules[rule].name,
                 spec->rules[rule].reason);
        break;
    default:
        snprintf(err, errlen, "%s: rejected (status %d)", s->where, (int)st);
        break;
    }
}

static int apply_all(apply_ctx_t *c, landd_t *d, char *err, size_t errlen)
{
    /* Passes until nothing more applies: a value that a rule rejects against the defaults
     * may be fine once another pending value is in (e.g. MPC_THR_MIN above the default
     * hover thrust together with a higher MPC_THR_HOVER). Range errors are final at once. */
    bool progress = true;
    while (progress) {
        progress = false;
        for (unsigned i = 0; i < c->n; i++) {
            pending_t *s = &c->p[i];
            if (s->done) {
                continue;
            }
            unsigned rule = 0;
            const landd_status_t st = landd_set_param(d, (unsigned)s->id, (float)s->value, &rule);
            if (st == LANDD_OK) {
                s->done = true;
                progress = true;
            } else if (st != LANDD_ERR_RULE) {
                explain(c->spec, s, st, rule, err, errlen);
                return -1;
            }
        }
    }
    for (unsigned i = 0; i < c->n; i++) {
        if (!c->p[i].done) {
            unsigned rule = 0;
            const landd_status_t st = landd_set_param(d, (unsigned)c->p[i].id, (float)c->p[i].value, &rule);
            explain(c->spec, &c->p[i], st, rule, err, errlen);
            return -1;
        }
    }
    return 0;
}

int cli_configure(const cli_options_t *o, const landd_spec_t *spec, landd_t *d,
                  const landd_vehicle_t **vehicle_out, FILE *warn, char *err, size_t errlen)
{
    const char *vname = (o->vehicle != NULL) ? o->vehicle : LANDD_DEFAULT_VEHICLE;
    const landd_vehicle_t *v = landd_find_vehicle(spec, vname);
    if (v == NULL) {
        char known[256];
        size_t used = 0;
        known[0] = '\0';
        for (unsigned i = 0; (i < spec->n_vehicles) && (used < sizeof(known)); i++) {
            const int w = snprintf(known + used, sizeof(known) - used, "%s%s", (i > 0u) ? ", " : "",
                                   spec->vehicles[i]->name);
            used += (w > 0) ? (size_t)w : 0u;
        }
        snprintf(err, errlen, "--vehicle %s: unknown vehicle (known: %s)", vname, known);
        return -1;
    }
    if (landd_init(d, spec, v) != LANDD_OK) {
        snprintf(err, errlen, "vehicle %s: tables do not fit this core", vname);
        return -1;
    }
    static apply_ctx_t c; /* ~6 KiB: keep it off the stack; the node configures once */
    memset(&c, 0, sizeof(c));
    c.spec = spec;
    c.path = o->params_file;
    c.warn = warn;
    c.verbose = o->verbose;
    if (o->params_file != NULL) {
        if (params_file_load(o->params_file, on_file_entry, &c, err, errlen) != 0) {
            return -1;
        }
        if ((c.unknown > 0u) && (warn != NULL)) {
            fprintf(warn, "landd: %s: ignored %u parameter%s unknown to landd (", o->params_file, c.unknown,
                    (c.unknown == 1u) ? "" : "s");
            for (unsigned i = 0; (i < c.unknown) && (i < 5u); i++) {
                fprintf(warn, "%s%s", (i > 0u) ? ", " : "", c.unknown_names[i]);
            }
            fprintf(warn, "%s)\n", (c.unknown > 5u) ? ", ...; --verbose lists them" : "");
        }
    }
    for (unsigned i = 0; i < o->n_assign; i++) {
        if (parse_assign(&c, o->assign[i].text, err, errlen) != 0) {
            return -1;
        }
    }
    if (apply_all(&c, d, err, errlen) != 0) {
        return -1;
    }
    if (vehicle_out != NULL) {
        *vehicle_out = v;
    }
    return 0;
}
