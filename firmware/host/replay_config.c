/*
 * replay-config: the configuration half of build/firmware/replay. Takes build/replay's
 * configuration arguments and runs them through the same code (cli_configure: vehicle,
 * QGroundControl file, --param, rules applied as a set), so that a mistake is refused
 * with the same message and exit status 2. What it prints is what the firmware needs to
 * configure its detector the same way:
 *
 *   replay-config [--vehicle NAME] [--params FILE] [--param NAME=VALUE]...
 *   stdout:  line 1 the vehicle name, line 2 the store blob (param_blob.h) of every
 *            parameter that differs from the vehicle's default, in hex (empty: none)
 *
 * The firmware applies that blob with param_blob_apply, its own check of the same rules:
 * the values are float bits, so nothing is lost between here and there.
 */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "landd_gen.h"
#include "param_blob.h"

int main(int argc, char *argv[])
{
    static cli_options_t opt;
    memset(&opt, 0, sizeof(opt));
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const bool has_next = (i + 1) < argc;
        if ((strcmp(a, "--vehicle") == 0) && has_next) {
            opt.vehicle = argv[++i];
        } else if ((strcmp(a, "--params") == 0) && has_next) {
            opt.params_file = argv[++i];
        } else if ((strcmp(a, "--param") == 0) && has_next) {
            if (opt.n_assign >= CLI_MAX_ASSIGN) {
                fprintf(stderr, "replay: too many --param\n");
                return CLI_EXIT_USAGE;
            }
            opt.assign[opt.n_assign++].text = argv[++i];
        } else {
            fprintf(stderr, "replay-config: unexpected argument %s\n", a);
            return CLI_EXIT_USAGE;
        }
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
        const float a = landd_get_param(&det, i), b = landd_get_param(&defaults, i);
        if (memcmp(&a, &b, sizeof(a)) != 0) {
            mask |= 1u << i;
        }
    }
    static uint8_t blob[PARAM_BLOB_MAX];
    const size_t n = (mask != 0u) ? param_blob_encode(&det, mask, blob, sizeof(blob)) : 0u;
    printf("%s\n", v->name);
    for (size_t i = 0; i < n; i++) {
        printf("%02X", blob[i]);
    }
    printf("\n");
    return 0;
}
