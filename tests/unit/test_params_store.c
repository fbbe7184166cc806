/*
 * Parameter files landd writes (--save-params) and the parameter store behind the CAN
 * parameter protocol: round trips, every truncation and every damaged byte detected,
 * all-or-nothing loading, and a writer killed at random points (a restart in the middle
 * of a write) leaving either the old or the new store, never a broken one. Also the
 * command line's --save-params and its refusal of a parameter saved with the wrong type.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "landd_gen.h"
#include "params_store.h"

#define ROUNDS 20
#define ALL_PARAMS ((uint32_t)((1ULL << LANDD_N_PARAMS) - 1u))

static char dir[64];
static char path[128];

static int setup(void **st)
{
    (void)st;
    snprintf(dir, sizeof(dir), "/tmp/landd-store-XXXXXX");
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof(path), "%s/store.params", dir);
    return 0;
}

static int teardown(void **st)
{
    (void)st;
    char tmp[160];
    snprintf(tmp, sizeof(tmp), "%s.tmp", path);
    (void)unlink(tmp);
    (void)unlink(path);
    (void)rmdir(dir);
    return 0;
}

static void init(landd_t *d) { assert_int_equal(landd_init(d, &landd_spec, landd_spec.vehicles[0]), LANDD_OK); }

/* A valid set far from the defaults: every parameter moved, the rules still hold. */
static void tuned(landd_t *d)
{
    init(d);
    assert_int_equal(landd_set_param(d, LANDD_PARAM_COM_DISARM_LAND, 7.25f, NULL), LANDD_OK);
    assert_int_equal(landd_set_param(d, LANDD_PARAM_MPC_THR_HOVER, 0.7f, NULL), LANDD_OK);
    assert_int_equal(landd_set_param(d, LANDD_PARAM_MPC_THR_MIN, 0.55f, NULL), LANDD_OK);
    assert_int_equal(landd_set_param(d, LANDD_PARAM_MPC_USE_HTE, 0.0f, NULL), LANDD_OK);
    assert_int_equal(landd_set_param(d, LANDD_PARAM_LNDMC_ALT_GND, -1.0f, NULL), LANDD_OK);
    assert_int_equal(landd_set_param(d, LANDD_PARAM_LNDMC_Z_VEL_MAX, 0.1f, NULL), LANDD_OK);
}

static size_t text_of(const landd_t *d, uint32_t mask, char *buf, size_t len)
{
    const size_t n = params_store_format(&landd_spec, d, mask, "test", buf, len);
    assert_true(n > 0u);
    return n;
}

static void test_format_then_apply_gives_the_same_values(void **st)
{
    (void)st;
    static landd_t a, b;
    static char text[PARAMS_STORE_TEXT_MAX];
    tuned(&a);
    const size_t n = text_of(&a, ALL_PARAMS, text, sizeof(text));
    char err[256];
    assert_int_equal(params_store_verify(text, n, err, sizeof(err)), 0);
    init(&b);
    uint32_t mask = 0;
    /* the store lists MPC_THR_MIN 0.55 before MPC_THR_HOVER 0.7: only a set-wise apply takes it */
    assert_int_equal(params_store_apply(text, n, &landd_spec, &b, &mask, err, sizeof(err)), 0);
    assert_int_equal(mask, ALL_PARAMS);
    for (unsigned i = 0; i < LANDD_N_PARAMS; i++) {
        assert_true(landd_get_param(&a, i) == landd_get_param(&b, i)); /* bit for bit */
    }
    assert_non_null(strstr(text, "1\t1\tMPC_USE_HTE\t0\t6\n"));       /* QGC's INT32 for bools */
    assert_non_null(strstr(text, "1\t1\tCOM_DISARM_LAND\t7.250000000000000000\t9\n"));
}

static void test_every_truncation_and_every_damaged_byte_is_detected(void **st)
{
    (void)st;
    static landd_t a;
    static char text[PARAMS_STORE_TEXT_MAX];
    tuned(&a);
    const size_t n = text_of(&a, ALL_PARAMS, text, sizeof(text));
    char err[256];
    for (size_t cut = 0; cut < n; cut++) {
        if (params_store_verify(text, cut, err, sizeof(err)) == 0) {
            fail_msg("a store cut to %zu of %zu bytes passed", cut, n);
        }
    }
    for (size_t i = 0; i < n; i++) {
        const char keep = text[i];
        text[i] = (char)(keep ^ 0x04);
        if (params_store_verify(text, n, err, sizeof(err)) == 0) {
            fail_msg("byte %zu damaged passed", i);
        }
        text[i] = keep;
    }
    assert_int_equal(params_store_verify(text, n, err, sizeof(err)), 0);
}

static void test_a_refused_value_applies_nothing(void **st)
{
    (void)st;
    static landd_t d, before;
    static char text[PARAMS_STORE_TEXT_MAX];
    const char *body = "1\t1\tCOM_DISARM_LAND\t5\t9\n1\t1\tMPC_THR_MIN\t0.6\t9\n"; /* 0.6 above the hover 0.5 */
    const size_t n = (size_t)snprintf(text, sizeof(text), "%s# landd-crc32 %08lx\n", body,
                                      (unsigned long)params_store_crc32(body, strlen(body)));
    char err[256];
    assert_int_equal(params_store_verify(text, n, err, sizeof(err)), 0);
    init(&d);
    before = d;
    uint32_t mask = 0;
    assert_int_equal(params_store_apply(text, n, &landd_spec, &d, &mask, err, sizeof(err)), -1);
    assert_non_null(strstr(err, "MPC_THR_MIN=0.6 refused (thr_min_below_hover)"));
    assert_memory_equal(&d, &before, sizeof(d));
    assert_int_equal(mask, 0);
}

static void test_load_reports_a_damaged_store_and_keeps_the_defaults(void **st)
{
    (void)st;
    static landd_t a, d;
    static char text[PARAMS_STORE_TEXT_MAX];
    char err[256];
    uint32_t mask = 1;
    init(&d);
    assert_int_equal(params_store_load(path, &landd_spec, &d, &mask, stderr), 0); /* no file: empty store */
    assert_int_equal(mask, 0);

    tuned(&a);
    const uint32_t some = (1u << LANDD_PARAM_COM_DISARM_LAND) | (1u << LANDD_PARAM_LNDMC_Z_VEL_MAX);
    const size_t n = text_of(&a, some, text, sizeof(text));
    assert_int_equal(params_store_write(path, text, n, err, sizeof(err)), 0);
    char tmp[160];
    snprintf(tmp, sizeof(tmp), "%s.tmp", path);
    assert_int_equal(access(tmp, F_OK), -1); /* renamed away */
    FILE *stale = fopen(tmp, "wb");           /* a crash before the rename left this */
    assert_non_null(stale);
    fputs("1\t1\tCOM_DISARM_LAND\t9", stale);
    fclose(stale);
    FILE *warn = tmpfile();
    assert_int_equal(params_store_load(path, &landd_spec, &d, &mask, warn), 0);
    assert_int_equal(mask, some);
    assert_true(landd_get_param(&d, LANDD_PARAM_COM_DISARM_LAND) == 7.25f);
    assert_true(landd_get_param(&d, LANDD_PARAM_MPC_THR_HOVER) == 0.5f); /* not in the store */

    assert_int_equal(truncate(path, (off_t)(n - 5u)), 0);
    init(&d);
    assert_int_equal(params_store_load(path, &landd_spec, &d, &mask, warn), 1);
    assert_int_equal(mask, 0);
    assert_true(landd_get_param(&d, LANDD_PARAM_COM_DISARM_LAND) == 2.0f); /* the default */
    char line[512] = {0};
    rewind(warn);
    assert_non_null(fgets(line, sizeof(line), warn)); /* the "loaded" line of the first load */
    assert_non_null(fgets(line, sizeof(line), warn));
    fclose(warn);
    assert_non_null(strstr(line, "parameter store ignored, no CRC line at the end (truncated?)"));
}

/* A child rewrites the store as fast as it can with values 1, 2, 3...; it is killed at a
 * random moment, as a power cut or SIGKILL would. What is on disk must load, whole. */
static void test_a_writer_killed_mid_write_leaves_a_whole_store(void **st)
{
    (void)st;
    static landd_t d;
    static char text[PARAMS_STORE_TEXT_MAX];
    char err[256];
    init(&d);
    const size_t n0 = text_of(&d, 1u << LANDD_PARAM_COM_DISARM_LAND, text, sizeof(text));
    assert_int_equal(params_store_write(path, text, n0, err, sizeof(err)), 0);
    srand((unsigned)time(NULL));
    FILE *quiet = tmpfile();
    char tmp[160];
    snprintf(tmp, sizeof(tmp), "%s.tmp", path);
    unsigned mid_write = 0; /* kills that left a FILE.tmp: caught between open and rename */
    for (int round = 0; round < ROUNDS; round++) {
        const pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            for (unsigned k = 1;; k = (k % 19u) + 1u) {
                (void)landd_set_param(&d, LANDD_PARAM_COM_DISARM_LAND, (float)k, NULL);
                const size_t n = params_store_format(&landd_spec, &d, 1u << LANDD_PARAM_COM_DISARM_LAND, "t",
                                                     text, sizeof(text));
                (void)params_store_write(path, text, n, err, sizeof(err));
            }
        }
        usleep((useconds_t)(2000 + (rand() % 20000)));
        kill(pid, SIGKILL);
        int status = 0;
        (void)waitpid(pid, &status, 0);
        mid_write += (access(tmp, F_OK) == 0) ? 1u : 0u;
        static landd_t got;
        init(&got);
        uint32_t mask = 0;
        if (params_store_load(path, &landd_spec, &got, &mask, quiet) != 0) {
            fail_msg("round %d: the store did not survive the kill", round);
        }
        const float v = landd_get_param(&got, LANDD_PARAM_COM_DISARM_LAND);
        assert_int_equal(mask, 1u << LANDD_PARAM_COM_DISARM_LAND);
        assert_true((v >= 1.0f) && (v <= 19.0f) && (v == (float)(int)v));
    }
    fclose(quiet);
    print_message("%u of %d kills landed in the middle of a write\n", mid_write, ROUNDS);
    assert_true(mid_write > 0u); /* else the test did not test what it says */
}

static int parse_args(const char *line, cli_options_t *o, char *err)
{
    static char buf[512];
    static char *argv[32];
    snprintf(buf, sizeof(buf), "landd %s", line);
    int argc = 0;
    for (char *t = strtok(buf, " "); (t != NULL) && (argc < 31); t = strtok(NULL, " ")) {
        argv[argc++] = t;
    }
    return (int)cli_parse(argc, argv, o, err, 256);
}

static void test_cli_save_params_needs_no_bus_and_types_must_match(void **st)
{
    (void)st;
    cli_options_t o;
    char err[512];
    assert_int_equal(parse_args("--save-params /tmp/x.params", &o, err), CLI_RUN);
    assert_string_equal(o.save_params, "/tmp/x.params");
    assert_int_equal(parse_args("--param-store /tmp/s --iface vcan0", &o, err), CLI_RUN);
    assert_string_equal(o.param_store, "/tmp/s");
    assert_int_equal(parse_args("--vehicle mc", &o, err), CLI_ERROR); /* neither a bus nor a file */

    static landd_t d;
    const char *cases[][2] = {
        {"1\t1\tCOM_DISARM_LAND\t2\t6\n", "COM_DISARM_LAND: type 6 (an integer) but landd's COM_DISARM_LAND is a float"},
        {"1\t1\tMPC_USE_HTE\t1\t9\n", "MPC_USE_HTE: type 9 (a float) but landd's MPC_USE_HTE is an integer"},
    };
    for (size_t i = 0; i < 2; i++) {
        FILE *f = fopen(path, "wb");
        assert_non_null(f);
        fputs(cases[i][0], f);
        fclose(f);
        char line[256];
        snprintf(line, sizeof(line), "--params %s --save-params /tmp/x", path);
        assert_int_equal(parse_args(line, &o, err), CLI_RUN);
        assert_int_equal(cli_configure(&o, &landd_spec, &d, NULL, NULL, err, sizeof(err)), -1);
        if (strstr(err, cases[i][1]) == NULL) {
            fail_msg("'%s' lacks '%s'", err, cases[i][1]);
        }
    }
    FILE *f = fopen(path, "wb"); /* the right types: taken */
    fputs("1\t1\tCOM_DISARM_LAND\t3\t9\n1\t1\tMPC_USE_HTE\t0\t6\n", f);
    fclose(f);
    char line[256];
    snprintf(line, sizeof(line), "--params %s --save-params /tmp/x", path);
    assert_int_equal(parse_args(line, &o, err), CLI_RUN);
    assert_int_equal(cli_configure(&o, &landd_spec, &d, NULL, NULL, err, sizeof(err)), 0);
    assert_true(landd_get_param(&d, LANDD_PARAM_MPC_USE_HTE) == 0.0f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_format_then_apply_gives_the_same_values),
        cmocka_unit_test(test_every_truncation_and_every_damaged_byte_is_detected),
        cmocka_unit_test(test_a_refused_value_applies_nothing),
        cmocka_unit_test_setup_teardown(test_load_reports_a_damaged_store_and_keeps_the_defaults, setup, teardown),
        cmocka_unit_test_setup_teardown(test_a_writer_killed_mid_write_leaves_a_whole_store, setup, teardown),
        cmocka_unit_test_setup_teardown(test_cli_save_params_needs_no_bus_and_types_must_match, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
