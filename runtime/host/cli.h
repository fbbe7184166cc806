/*
 * The command line of the host programs (runtime/host/: what build/landd, build/replay and
 * the firmware's replay-prep share, none of it Linux-specific). The landd node's:
 *
 *   landd --iface IFACE [--vehicle NAME] [--param NAME=VALUE]... [--params FILE] [--param-store FILE]
 *         [--verbose]
 *   landd [--vehicle NAME] [--params FILE] [--param NAME=VALUE]... [--param-store FILE] --save-params FILE
 *   landd --provision-key KEYFILE --key-id N --key-store FILE
 *   landd --help | --version
 *
 * Parsing (cli_parse) only checks the shape of the arguments; cli_configure then binds a
 * detector to the vehicle and applies the parameters, so every error a user can make
 * comes back as one line naming the argument and the reason, and the caller exits 2.
 * Nothing here touches the bus: it is linked into the unit tests.
 */
#ifndef LANDD_CLI_H
#define LANDD_CLI_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "landd.h"

#define CLI_MAX_ASSIGN 64
#define CLI_IFACE_MAX 15 /* characters in a Linux interface name (IFNAMSIZ less its NUL) */
#define CLI_MAX_NODE_ID 127 /* DroneCAN node IDs: 1..127 (0 is anonymous) */
#define CLI_MAX_KEY_ID 255 /* a secured frame's key ID is one byte */
#define CLI_EXIT_USAGE 2 /* exit status for any command-line or parameter error */

typedef struct {
    const char *text; /* "NAME=VALUE" as given */
} cli_assign_t;

typedef struct {
    const char *iface;
    const char *vehicle;     /* NULL: LANDD_DEFAULT_VEHICLE */
    const char *params_file; /* NULL: none */
    const char *save_params; /* write the parameters in effect here and exit (no bus) */
    const char *param_store; /* parameters set over CAN persist here (params_store.h) */
    unsigned node_id;        /* --node-id: DroneCAN on with this node ID (1..127); 0: off */
    const char *key_store;   /* --key-store: the key slot of secured sets (key_store.h); NULL: none */
    const char *provision_key; /* --provision-key KEYFILE: write it into --key-store and exit */
    int key_id;              /* --key-id (0..255) for --provision-key; -1: not given */
    bool verbose;
    bool help;
    bool version;
    cli_assign_t assign[CLI_MAX_ASSIGN];
    unsigned n_assign;
} cli_options_t;

typedef enum {
    CLI_RUN = 0,   /* options complete: run the node */
    CLI_EXIT,      /* --help or --version: print it and exit 0 */
    CLI_ERROR      /* err holds the reason: print it and exit CLI_EXIT_USAGE */
} cli_result_t;

cli_result_t cli_parse(int argc, char *const argv[], cli_options_t *o, char *err, size_t errlen);

/* argv[*i] as "--name VALUE" or "--name=VALUE" (*matched: it is that option; a longer name
 * that merely starts with it is not): the value, *i advanced past it, or NULL when no value
 * follows. */
const char *cli_option_value(int argc, char *const argv[], int *i, const char *name, bool *matched);

/* The configuration options every offline host program takes the same way (build/replay,
 * replay-prep): argv[*i] "--vehicle NAME", "--params FILE" or "--param NAME=VALUE", each
 * followed by its value or joined to it by '=' (the last --vehicle or --params wins, --param
 * adds up). Returns 1
 * when argv[*i] was one (*i then at its value), 0 when it is not (nothing changed), -1 when
 * --param is given more than CLI_MAX_ASSIGN times (err says so, "PROG: too many --param"). */
int cli_config_arg(int argc, char *const argv[], int *i, cli_options_t *o, const char *prog, char *err, size_t errlen);

/* The texts for --help and --version. */
void cli_print_help(FILE *f);
void cli_print_version(FILE *f);

/* Initialises d for the chosen vehicle and applies the parameter file, then every
 * --param (the command line wins over the file). Parameters are applied as a set: one
 * that a cross-parameter rule rejects is retried after the others, so the order of the
 * arguments does not matter, only whether the final set is valid. Unknown names in the
 * file are reported on warn (one summary line; one line each with verbose) and ignored;
 * everything else that is wrong returns -1 with err set, and d must not be used.
 * *vehicle_out (if non-NULL) receives the vehicle. */
int cli_configure(const cli_options_t *o, const landd_spec_t *spec, landd_t *d,
                  const landd_vehicle_t **vehicle_out, FILE *warn, char *err, size_t errlen);

#endif /* LANDD_CLI_H */
