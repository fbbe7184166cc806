/*
 * Files landd writes on Linux (runtime/linux/params_store.c): the parameter store's file
 * (the blob of runtime/node/param_blob.h) round trip and all-or-nothing loading, a writer
 * that opens no name an attacker or a user could have put there, and a writer killed at
 * random points (a restart in the middle of a write) leaving either the old or the new
 * store, never a broken one. Also the command line's --save-params and its refusal of a
 * parameter saved with the wrong type.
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
#include "param_blob.h"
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
    char cmd[128];
    snprintf(cmd, sizeof(cmd), "rm -rf %s", dir);
    return system(cmd);
}

static void init(landd_t *d) { assert_int_equal(landd_init(d, &landd_spec, landd_spec.vehicles[0]), LANDD_OK); }

/* Two parameters away from their defaults: what a store set over CAN holds. */
static void tuned(landd_t *d)
{
    init(d);
    assert_int_equal(landd_set_param(d, LANDD_PARAM_COM_DISARM_LAND, 7.25f, NULL), LANDD_OK);
    assert_int_equal(landd_set_param(d, LANDD_PARAM_LNDMC_Z_VEL_MAX, 0.1f, NULL), LANDD_OK);
}

static size_t blob_of(const landd_t *d, uint32_t mask, uint8_t *buf, size_t len)
{
    const size_t n = param_blob_encode(d, mask, buf, len);
    assert_true(n > 0u);
    return n;
}

/* What a start does with the file: read it, apply the blob as node_loop does. */
static int load(landd_t *d, uint32_t *mask)
{
    uint8_t blob[PARAM_BLOB_MAX];
    char err[256];
    const long n = params_store_read(path, blob, sizeof(blob), err, sizeof(err));
    if (n <= 0) {
        return (int)n;
    }
    return (param_blob_apply(blob, (size_t)n, d, mask) == PARAM_BLOB_OK) ? 1 : -1;
}

static unsigned entries_in(const char *folder)
{
    char cmd[256];
    snprintf(cmd, sizeof(cmd), "ls -A %s | wc -l", folder);
    FILE *p = popen(cmd, "r");
    unsigned n = 0;
    assert_non_null(p);
    assert_int_equal(fscanf(p, "%u", &n), 1);
    pclose(p);
    return n;
}

static void test_write_then_read_gives_the_same_store(void **st)
{
    (void)st;
    static landd_t a, d;
    uint8_t blob[PARAM_BLOB_MAX];
    char err[256];
    uint32_t mask = 1;
    init(&d);
    assert_int_equal(load(&d, &mask), 0); /* no file: empty store */
    tuned(&a);
    const uint32_t some = (1u << LANDD_PARAM_COM_DISARM_LAND) | (1u << LANDD_PARAM_LNDMC_Z_VEL_MAX);
    const size_t n = blob_of(&a, some, blob, sizeof(blob));
    assert_int_equal(params_store_write(path, blob, n, err, sizeof(err)), 0);
    assert_int_equal(entries_in(dir), 1); /* the temporary file was renamed away */
    assert_int_equal(load(&d, &mask), 1);
    assert_int_equal(mask, some);
    assert_true(landd_get_param(&d, LANDD_PARAM_COM_DISARM_LAND) == 7.25f);
    assert_int_equal(truncate(path, (off_t)(n - 5u)), 0); /* cut: refused whole */
    init(&d);
    assert_int_equal(load(&d, &mask), -1);
    assert_true(landd_get_param(&d, LANDD_PARAM_COM_DISARM_LAND) == 2.0f);
}

/* The writer never opens a name someone else chose: a link or a user's own file beside
 * the target stays as it was, a folder or a link as the target is refused. */
static void test_the_writer_follows_no_link_and_replaces_only_a_file(void **st)
{
    (void)st;
    char err[256], victim[160], link[160], user_tmp[160];
    const uint8_t data[4] = {1, 2, 3, 4};
    snprintf(victim, sizeof(victim), "%s/victim", dir);
    snprintf(link, sizeof(link), "%s/store.params.tmp", dir);
    snprintf(user_tmp, sizeof(user_tmp), "%s/x.params.tmp", dir);
    FILE *f = fopen(victim, "wb");
    fputs("precious", f);
    fclose(f);
    assert_int_equal(symlink(victim, link), 0); /* the old predictable temporary name */
    f = fopen(user_tmp, "wb");
    fputs("mine", f);
    fclose(f);
    assert_int_equal(params_store_write(path, data, sizeof(data), err, sizeof(err)), 0);
    char got[16] = {0};
    f = fopen(victim, "rb");
    assert_non_null(fgets(got, sizeof(got), f));
    fclose(f);
    assert_string_equal(got, "precious");
    f = fopen(user_tmp, "rb");
    assert_non_null(fgets(got, sizeof(got), f));
    fclose(f);
    assert_string_equal(got, "mine");

    char sub[160];
    snprintf(sub, sizeof(sub), "%s/sub", dir);
    assert_int_equal(mkdir(sub, 0755), 0);
    assert_int_equal(params_store_write(sub, data, sizeof(data), err, sizeof(err)), -1);
    assert_non_null(strstr(err, "not a regular file"));
    assert_int_equal(entries_in(sub), 0);
    assert_int_equal(params_store_write(link, data, sizeof(data), err, sizeof(err)), -1); /* a link */
    assert_int_equal(params_store_read(link, got, sizeof(got), err, sizeof(err)), -1);
    assert_int_equal(entries_in(dir), 5); /* store, victim, link, x.params.tmp, sub: no temporary left */
    (void)rmdir(sub);
    (void)unlink(victim);
    (void)unlink(link);
    (void)unlink(user_tmp);
}

/* A child rewrites the store as fast as it can with values 1, 2, 3...; it is killed at a
 * random moment, as a power cut or SIGKILL would. What is on disk must load, whole. */
static void test_a_writer_killed_mid_write_leaves_a_whole_store(void **st)
{
    (void)st;
    static landd_t d;
    uint8_t blob[PARAM_BLOB_MAX];
    char err[256];
    init(&d);
    const size_t n0 = blob_of(&d, 1u << LANDD_PARAM_COM_DISARM_LAND, blob, sizeof(blob));
    assert_int_equal(params_store_write(path, blob, n0, err, sizeof(err)), 0);
    srand((unsigned)time(NULL));
    unsigned mid_write = 0; /* kills that left a temporary file: caught between open and rename */
    for (int round = 0; round < ROUNDS; round++) {
        const pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            for (unsigned k = 1;; k = (k % 19u) + 1u) {
                (void)landd_set_param(&d, LANDD_PARAM_COM_DISARM_LAND, (float)k, NULL);
                const size_t n = param_blob_encode(&d, 1u << LANDD_PARAM_COM_DISARM_LAND, blob, sizeof(blob));
                (void)params_store_write(path, blob, n, err, sizeof(err));
            }
        }
        usleep((useconds_t)(2000 + (rand() % 20000)));
        kill(pid, SIGKILL);
        int status = 0;
        (void)waitpid(pid, &status, 0);
        if (entries_in(dir) > 1u) {
            mid_write++;
            char cmd[160];
            snprintf(cmd, sizeof(cmd), "rm -f %s/.store.params.*", dir);
            assert_int_equal(system(cmd), 0);
        }
        static landd_t got;
        init(&got);
        uint32_t mask = 0;
        if (load(&got, &mask) != 1) {
            fail_msg("round %d: the store did not survive the kill", round);
        }
        const float v = landd_get_param(&got, LANDD_PARAM_COM_DISARM_LAND);
        assert_int_equal(mask, 1u << LANDD_PARAM_COM_DISARM_LAND);
        assert_true((v >= 1.0f) && (v <= 19.0f) && (v == (float)(int)v));
    }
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

/* A FIFO (or a folder) where a file belongs: refused at once, never waited on. */
static void test_a_fifo_in_place_of_a_file_is_refused_without_blocking(void **st)
{
    (void)st;
    assert_int_equal(mkfifo(path, 0600), 0);
    uint8_t blob[PARAM_BLOB_MAX];
    char err[256] = "";
    alarm(10); /* a blocked open would end the test here, as a failure */
    assert_int_equal(params_store_read(path, blob, sizeof(blob), err, sizeof(err)), -1);
    assert_non_null(strstr(err, "not a regular file"));
    cli_options_t o;
    char line[320];
    snprintf(line, sizeof(line), "--params %s --save-params %s.out", path, path);
    assert_int_equal(parse_args(line, &o, err), CLI_RUN);
    static landd_t d;
    assert_int_equal(cli_configure(&o, &landd_spec, &d, NULL, NULL, err, sizeof(err)), -1);
    alarm(0);
    assert_non_null(strstr(err, "not a regular file"));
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
        cmocka_unit_test_setup_teardown(test_write_then_read_gives_the_same_store, setup, teardown),
        cmocka_unit_test_setup_teardown(test_the_writer_follows_no_link_and_replaces_only_a_file, setup, teardown),
        cmocka_unit_test_setup_teardown(test_a_writer_killed_mid_write_leaves_a_whole_store, setup, teardown),
        cmocka_unit_test_setup_teardown(test_cli_save_params_needs_no_bus_and_types_must_match, setup, teardown),
        cmocka_unit_test_setup_teardown(test_a_fifo_in_place_of_a_file_is_refused_without_blocking, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
