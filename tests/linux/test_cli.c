/*
 * The host programs' configuration (runtime/host/): the QGroundControl parameter file reader
 * (params_file.c), the command line (cli.c) and the one hex-digit parser (runtime/node/landd_hex.c).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "landd_hex.h"
#include "landd_gen.h"
#include "param_blob.h"
#include "params_file.h"

/* ---- parameter file ----------------------------------------------------------------- */

typedef struct {
    unsigned n;
    params_file_entry_t e[8];
} collect_t;

static bool collect(void *ctx, const params_file_entry_t *e, char *err, size_t errlen)
{
    (void)err;
    (void)errlen;
    collect_t *c = ctx;
    if (c->n < 8u) {
        c->e[c->n] = *e;
    }
    c->n++;
    return true;
}

static int parse(const char *text, collect_t *c, char *err)
{
    memset(c, 0, sizeof(*c));
    err[0] = '\0';
    return params_file_parse(text, strlen(text), collect, c, err, 256);
}

static void test_params_file_reads_a_qgc_file(void **st)
{
    (void)st;
    collect_t c;
    char err[256];
    const char *text = "# Onboard parameters for Vehicle 1\n"
                       "#\n"
                       "# Vehicle-Id Component-Id Name Value Type\n"
                       "1\t1\tCOM_DISARM_LAND\t2.000000000000000000\t9\n"
                       "\n"
                       "1\t1\tMPC_USE_HTE\t0\t6\r\n"
                       "1\t1\tLNDMC_ALT_GND\t-1\t9\n";
    assert_int_equal(parse(text, &c, err), 0);
    assert_int_equal(c.n, 3);
    assert_string_equal(c.e[0].name, "COM_DISARM_LAND");
    assert_true(c.e[0].value == 2.0);
    assert_int_equal(c.e[0].line, 4);
    assert_int_equal(c.e[0].type, 9);
    assert_string_equal(c.e[1].name, "MPC_USE_HTE");
    assert_int_equal(c.e[1].line, 6);
    assert_true(c.e[2].value == -1.0);
    assert_int_equal(parse("", &c, err), 0);
    assert_int_equal(c.n, 0);
}

static void expect_parse_error(const char *text, const char *want)
{
    collect_t c;
    char err[256];
    assert_int_equal(parse(text, &c, err), -1);
    if (strstr(err, want) == NULL) {
        fail_msg("error '%s' does not contain '%s'", err, want);
    }
}

static void test_params_file_rejects_truncated_and_garbled_lines(void **st)
{
    (void)st;
    /* cut off in the middle of a line: no end of line */
    expect_parse_error("1\t1\tCOM_DISARM_LAND\t2\t9\n1\t1\tMPC_THR_MIN\t0.1", "line 2: no end of line");
    /* cut off and rejoined: four fields */
    expect_parse_error("1\t1\tCOM_DISARM_LAND\t2\n", "line 1: expected 5 tab-separated fields");
    /* spaces instead of tabs */
    expect_parse_error("# x\n1 1 COM_DISARM_LAND 2 9\n", "line 2: expected 5 tab-separated fields");
    /* six fields */
    expect_parse_error("1\t1\tCOM_DISARM_LAND\t2\t9\t9\n", "found 6");
    /* binary junk */
    expect_parse_error("1\t1\tCOM_DIS\x01RM_LAND\t2\t9\n", "line 1: unexpected byte 0x01");
    expect_parse_error("1\t1\tCOM_DISARM_LAND\t2\t9\n\xff\xfe\n", "line 2: unexpected byte 0xff");
    /* values */
    expect_parse_error("1\t1\tCOM_DISARM_LAND\t2.0.1\t9\n", "not a finite decimal number");
    expect_parse_error("1\t1\tCOM_DISARM_LAND\tnan\t9\n", "not a finite decimal number");
    expect_parse_error("1\t1\tCOM_DISARM_LAND\t1e999\t9\n", "not a finite decimal number");
    expect_parse_error("1\t1\tCOM_DISARM_LAND\t\t9\n", "not a finite decimal number");
    expect_parse_error("1\t1\tMPC_USE_HTE\t0.5\t6\n", "integer type");
    expect_parse_error("1\t1\tCOM_DISARM_LAND\t2\t11\n", "not a MAVLink parameter type");
    expect_parse_error("1\t1\tCOM_DISARM_LAND\t2\tREAL32\n", "not a MAVLink parameter type");
    expect_parse_error("x\t1\tCOM_DISARM_LAND\t2\t9\n", "vehicle-id");
    expect_parse_error("1\t300\tCOM_DISARM_LAND\t2\t9\n", "component-id");
    expect_parse_error("1\t1\tCOM-DISARM\t2\t9\n", "not a parameter name");
    expect_parse_error("1\t1\tA_NAME_LONGER_THAN_16\t2\t9\n", "not a parameter name");
    char longline[400];
    memset(longline, 'x', sizeof(longline));
    longline[398] = '\n';
    longline[399] = '\0';
    expect_parse_error(longline, "longer than any parameter line");
}

/* text, then its landd-crc32 line (as params_store_format ends a file) */
static void with_crc(const char *text, char *out, size_t cap)
{
    snprintf(out, cap, "%s# landd-crc32 %08lx\n", text,
             (unsigned long)param_blob_crc32((const uint8_t *)text, strlen(text)));
}

static void test_params_file_checks_its_crc_line_and_takes_a_bom(void **st)
{
    (void)st;
    collect_t c;
    char err[256];
    char text[512];
    const char *body = "# Onboard parameters\n1\t1\tCOM_DISARM_LAND\t2\t9\n1\t1\tMPC_USE_HTE\t0\t6\n";
    with_crc(body, text, sizeof(text));
    assert_int_equal(parse(text, &c, err), 0);
    assert_int_equal(c.n, 2);
    /* one digit changed, still well formed: only the CRC can tell */
    char edited[512];
    snprintf(edited, sizeof(edited), "%s", text);
    strstr(edited, "\t2\t9")[1] = '3';
    expect_parse_error(edited, "line 4: landd-crc32");
    expect_parse_error(edited, "does not match the lines above it");
    /* the same file with CRLF line ends, or a byte-order mark: the same file */
    char crlf[600] = "";
    for (const char *q = text; *q != '\0'; q++) {
        strncat(crlf, (*q == '\n') ? "\r\n" : (char[2]){*q, '\0'}, sizeof(crlf) - strlen(crlf) - 1u);
    }
    assert_int_equal(parse(crlf, &c, err), 0);
    char bom[520];
    snprintf(bom, sizeof(bom), "\xef\xbb\xbf%s", text);
    assert_int_equal(parse(bom, &c, err), 0);
    assert_int_equal(c.n, 2);
    /* a parameter after it: two files joined */
    char joined[600];
    snprintf(joined, sizeof(joined), "%s1\t1\tLNDMC_ROT_MAX\t10\t9\n", text);
    expect_parse_error(joined, "line 5: a parameter after the landd-crc32 line 4");
    expect_parse_error("1\t1\tCOM_DISARM_LAND\t2\t9\n# landd-crc32 12345\n", "landd-crc32 takes 8 hex digits");
    /* without the line (QGC's own files): read as they are */
    assert_int_equal(parse(body, &c, err), 0);
}

static void test_parse_number_is_strict(void **st)
{
    (void)st;
    double v = 0.0;
    assert_true(params_parse_number("2", 1, &v) && (v == 2.0));
    assert_true(params_parse_number("-0.5", 4, &v) && (v == -0.5));
    assert_true(params_parse_number(".5", 2, &v) && (v == 0.5));
    assert_true(params_parse_number("1e-3", 4, &v) && (v == 1e-3));
    assert_false(params_parse_number("", 0, &v));
    assert_false(params_parse_number(" 2", 2, &v));
    assert_false(params_parse_number("2 ", 2, &v));
    assert_false(params_parse_number("0x10", 4, &v));
    assert_false(params_parse_number("inf", 3, &v));
    assert_false(params_parse_number("1e", 2, &v));
    assert_false(params_parse_number("-", 1, &v));
}

/* ---- command line ------------------------------------------------------------------- */

static cli_result_t parse_args(const char *line, cli_options_t *o, char *err)
{
    static char buf[512];
    static char *argv[32];
    int argc = 0;
    snprintf(buf, sizeof(buf), "landd %s", line);
    for (char *t = strtok(buf, " "); (t != NULL) && (argc < 31); t = strtok(NULL, " ")) {
        argv[argc++] = t;
    }
    argv[argc] = NULL;
    err[0] = '\0';
    return cli_parse(argc, argv, o, err, 512);
}

static void expect_cli_error(const char *line, const char *want)
{
    cli_options_t o;
    char err[512];
    assert_int_equal(parse_args(line, &o, err), CLI_ERROR);
    if (strstr(err, want) == NULL) {
        fail_msg("'%s': error '%s' does not contain '%s'", line, err, want);
    }
}

static void test_cli_parses_options(void **st)
{
    (void)st;
    cli_options_t o;
    char err[512];
    assert_int_equal(parse_args("--iface vcan0 --vehicle mc --param A=1 --param=B=2 --verbose", &o, err), CLI_RUN);
    assert_string_equal(o.iface, "vcan0");
    assert_string_equal(o.vehicle, "mc");
    assert_int_equal(o.n_assign, 2);
    assert_string_equal(o.assign[1].text, "B=2");
    assert_true(o.verbose);
    assert_int_equal(parse_args("--iface=can1", &o, err), CLI_RUN);
    assert_string_equal(o.iface, "can1");
    assert_null(o.vehicle);
    assert_int_equal(parse_args("--help", &o, err), CLI_EXIT);
    assert_int_equal(parse_args("--version", &o, err), CLI_EXIT);
    expect_cli_error("", "missing --iface");
    expect_cli_error("--iface", "--iface needs a value");
    expect_cli_error("--iface vcan0 --bogus", "unknown option '--bogus'");
    expect_cli_error("--iface vcan0 --ifacex", "unknown option");
    expect_cli_error("--iface vcan0 stray", "unexpected argument 'stray'");
    expect_cli_error("--iface vcan0 --iface can0", "given twice");
}

static int configure(const char *line, char *err, FILE *warn)
{
    cli_options_t o;
    static landd_t d;
    assert_int_equal(parse_args(line, &o, err), CLI_RUN);
    return cli_configure(&o, &landd_spec, &d, NULL, warn, err, 512);
}

static void expect_config_error(const char *line, const char *want)
{
    char err[512];
    assert_int_equal(configure(line, err, NULL), -1);
    if (strstr(err, want) == NULL) {
        fail_msg("'%s': error '%s' does not contain '%s'", line, err, want);
    }
}

static void test_cli_refuses_an_interface_name_linux_cannot_have(void **st)
{
    (void)st;
    cli_options_t o;
    char err[256];
    assert_int_equal(parse_args("--iface can_fifteen_char", &o, err), CLI_ERROR);
    assert_non_null(strstr(err, "at most 15 characters"));
    assert_int_equal(parse_args("--iface can_fifteen_chr", &o, err), CLI_RUN); /* 15: the most there is */
}

static void test_cli_parameter_errors_name_the_reason(void **st)
{
    (void)st;
    char err[512];
    assert_int_equal(configure("--iface vcan0", err, NULL), 0);
    expect_config_error("--iface x --vehicle boat", "unknown vehicle (known: ");
    expect_config_error("--iface x --vehicle boat", "mc");
    expect_config_error("--iface x --param NOPE=1", "unknown parameter NOPE");
    expect_config_error("--iface x --param COM_DISARM_LAND", "expected NAME=VALUE");
    expect_config_error("--iface x --param COM_DISARM_LAND=soon", "'soon' is not a number");
    expect_config_error("--iface x --param LNDMC_Z_VEL_MAX=9", "out of range: LNDMC_Z_VEL_MAX is 0 to 5 m/s");
    expect_config_error("--iface x --param MPC_USE_HTE=0.5", "MPC_USE_HTE takes 0 or 1");
    /* Judged on the text: these only round to 1 (as a float, and the second as a double). */
    expect_config_error("--iface x --param MPC_USE_HTE=0.99999999999", "MPC_USE_HTE takes 0 or 1");
    expect_config_error("--iface x --param MPC_USE_HTE=0.99999999999999999", "MPC_USE_HTE takes 0 or 1");
    expect_config_error("--iface x --param MPC_USE_HTE=1e0", "MPC_USE_HTE takes 0 or 1");
    assert_int_equal(configure("--iface x --param MPC_USE_HTE=1.00", err, NULL), 0);
    expect_config_error("--iface x --param MPC_THR_MIN=0.6", "rejected by rule thr_min_below_hover: MPC_THR_MIN must");
}

static void test_cli_parameters_apply_as_a_set(void **st)
{
    (void)st;
    cli_options_t o;
    char err[512];
    static landd_t d;
    /* Each order is valid as a whole; applied one by one in the given order the first
     * would break a rule against the defaults. */
    assert_int_equal(parse_args("--iface x --param MPC_THR_MIN=0.6 --param MPC_THR_HOVER=0.7", &o, err), CLI_RUN);
    assert_int_equal(cli_configure(&o, &landd_spec, &d, NULL, NULL, err, sizeof(err)), 0);
    assert_true(landd_get_param(&d, LANDD_PARAM_MPC_THR_MIN) == 0.6f);
    assert_true(landd_get_param(&d, LANDD_PARAM_MPC_THR_HOVER) == 0.7f);
    assert_int_equal(parse_args("--iface x --param LNDMC_Z_VEL_MAX=1 --param MPC_LAND_CRWL=2", &o, err), CLI_RUN);
    assert_int_equal(cli_configure(&o, &landd_spec, &d, NULL, NULL, err, sizeof(err)), 0);
    /* the last of two values wins */
    assert_int_equal(parse_args("--iface x --param COM_DISARM_LAND=5 --param COM_DISARM_LAND=-1", &o, err), CLI_RUN);
    assert_int_equal(cli_configure(&o, &landd_spec, &d, NULL, NULL, err, sizeof(err)), 0);
    assert_true(landd_get_param(&d, LANDD_PARAM_COM_DISARM_LAND) == -1.0f);
}

#define PFILE "/tmp/landd-test-node-params.txt"

static void write_file(const char *text)
{
    FILE *f = fopen(PFILE, "wb");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void test_cli_params_file_with_unknown_names_and_overrides(void **st)
{
    (void)st;
    write_file("# Vehicle-Id Component-Id Name Value Type\n"
               "1\t1\tACC_TO_GYR\t0.1\t9\n"
               "1\t1\tCOM_DISARM_LAND\t5\t9\n"
               "1\t1\tMPC_THR_HOVER\t0.4\t9\n"
               "1\t1\tBAT_N_CELLS\t4\t6\n");
    cli_options_t o;
    char err[512];
    static landd_t d;
    assert_int_equal(parse_args("--iface x --params " PFILE " --param MPC_THR_HOVER=0.45", &o, err), CLI_RUN);
    FILE *warn = tmpfile();
    assert_non_null(warn);
    assert_int_equal(cli_configure(&o, &landd_spec, &d, NULL, warn, err, sizeof(err)), 0);
    assert_true(landd_get_param(&d, LANDD_PARAM_COM_DISARM_LAND) == 5.0f);
    assert_true(landd_get_param(&d, LANDD_PARAM_MPC_THR_HOVER) == 0.45f); /* command line wins */
    char line[256] = {0};
    rewind(warn);
    assert_non_null(fgets(line, sizeof(line), warn));
    fclose(warn);
    assert_non_null(strstr(line, "ignored 2 parameters unknown to landd (ACC_TO_GYR, BAT_N_CELLS)"));

    write_file("1\t1\tCOM_DISARM_LAND\t50\t9\n"); /* bad value: exit, with the line */
    assert_int_equal(parse_args("--iface x --params " PFILE, &o, err), CLI_RUN);
    assert_int_equal(cli_configure(&o, &landd_spec, &d, NULL, NULL, err, sizeof(err)), -1);
    assert_non_null(strstr(err, PFILE ":1: COM_DISARM_LAND=50: out of range"));

    write_file("1\t1\tCOM_DISARM_LAND\t5\t9\n1\t1\tMPC_THR"); /* truncated */
    assert_int_equal(cli_configure(&o, &landd_spec, &d, NULL, NULL, err, sizeof(err)), -1);
    assert_non_null(strstr(err, PFILE ":2: no end of line"));

    write_file("1\t1\tCOM_DISARM_LAND\t5\t9\n1\t1\tCOM_DISARM_LAND\t3\t9\n"); /* twice */
    assert_int_equal(cli_configure(&o, &landd_spec, &d, NULL, NULL, err, sizeof(err)), -1);
    assert_non_null(strstr(err, PFILE ":2: COM_DISARM_LAND given twice (first on line 1)"));
    remove(PFILE);

    assert_int_equal(parse_args("--iface x --params /nonexistent/landd.params", &o, err), CLI_RUN);
    assert_int_equal(cli_configure(&o, &landd_spec, &d, NULL, NULL, err, sizeof(err)), -1);
    assert_non_null(strstr(err, "/nonexistent/landd.params: "));
}

/* Every cause has a name of its own for the logs, and an unknown value reads "?". */
/* ---- what the offline host programs share ------------------------------------------ */

static void test_config_arg_takes_vehicle_params_and_param(void **st)
{
    (void)st;
    static cli_options_t o;
    memset(&o, 0, sizeof(o));
    char *argv[] = {"replay", "--vehicle", "fw", "--params", "p.params", "--param", "A=1", "-o", "x", "--vehicle"};
    const int argc = (int)(sizeof(argv) / sizeof(argv[0]));
    char err[64] = "";
    int i = 1;
    assert_int_equal(cli_config_arg(argc, argv, &i, &o, "replay", err, sizeof(err)), 1);
    assert_int_equal(i, 2);
    assert_string_equal(o.vehicle, "fw");
    i = 3;
    assert_int_equal(cli_config_arg(argc, argv, &i, &o, "replay", err, sizeof(err)), 1);
    assert_string_equal(o.params_file, "p.params");
    i = 5;
    assert_int_equal(cli_config_arg(argc, argv, &i, &o, "replay", err, sizeof(err)), 1);
    assert_int_equal(o.n_assign, 1);
    assert_string_equal(o.assign[0].text, "A=1");
    i = 7; /* not a configuration option: untouched */
    assert_int_equal(cli_config_arg(argc, argv, &i, &o, "replay", err, sizeof(err)), 0);
    assert_int_equal(i, 7);
    i = 9; /* --vehicle without its value: left to the caller */
    assert_int_equal(cli_config_arg(argc, argv, &i, &o, "replay", err, sizeof(err)), 0);
    assert_int_equal(i, 9);
    o.n_assign = CLI_MAX_ASSIGN;
    i = 5;
    assert_int_equal(cli_config_arg(argc, argv, &i, &o, "replay-prep", err, sizeof(err)), -1);
    assert_string_equal(err, "replay-prep: too many --param");
}

static void test_hex_digit_knows_every_digit_and_nothing_else(void **st)
{
    (void)st;
    for (int c = 0; c < 256; c++) {
        const char ch = (char)c;
        const char *p = (c != 0) ? strchr("0123456789abcdef", ch) : NULL;
        const char *q = (c != 0) ? strchr("0123456789ABCDEF", ch) : NULL;
        const int want = (p != NULL) ? (int)(p - "0123456789abcdef") : (q != NULL) ? (int)(q - "0123456789ABCDEF") : -1;
        assert_int_equal(landd_hex_digit(ch), want);
    }
}

/* --node-id: DroneCAN on with one node ID 1..127, off without it; anything else refused. */
static void test_cli_node_id(void **st)
{
    (void)st;
    cli_options_t o;
    char err[512];
    assert_int_equal(parse_args("--iface vcan0", &o, err), CLI_RUN);
    assert_int_equal(o.node_id, 0);
    assert_int_equal(parse_args("--iface vcan0 --node-id 127", &o, err), CLI_RUN);
    assert_int_equal(o.node_id, 127);
    assert_int_equal(parse_args("--iface vcan0 --node-id=1", &o, err), CLI_RUN);
    assert_int_equal(o.node_id, 1);
    expect_cli_error("--iface vcan0 --node-id 0", "--node-id: expected one DroneCAN node ID 1..127, got '0'");
    expect_cli_error("--iface vcan0 --node-id 128", "--node-id: expected one DroneCAN node ID 1..127, got '128'");
    expect_cli_error("--iface vcan0 --node-id 12x", "--node-id: expected one DroneCAN node ID 1..127, got '12x'");
    expect_cli_error("--iface vcan0 --node-id -5", "--node-id: expected one DroneCAN node ID 1..127, got '-5'");
    expect_cli_error("--iface vcan0 --node-id 5 --node-id 6", "--node-id: expected one DroneCAN node ID 1..127, got '6'");
}

/* --key-store for the node; --provision-key needs --key-id and --key-store, and runs alone. */
static void test_cli_key_store_and_provisioning(void **st)
{
    (void)st;
    cli_options_t o;
    char err[512];
    assert_int_equal(parse_args("--iface vcan0", &o, err), CLI_RUN);
    assert_null(o.key_store);
    assert_null(o.provision_key);
    assert_int_equal(o.key_id, -1);
    assert_int_equal(parse_args("--iface vcan0 --key-store k.store", &o, err), CLI_RUN);
    assert_string_equal(o.key_store, "k.store");
    assert_int_equal(parse_args("--provision-key v.key --key-id 0 --key-store=k.store", &o, err), CLI_RUN);
    assert_string_equal(o.provision_key, "v.key");
    assert_int_equal(o.key_id, 0);
    assert_int_equal(parse_args("--provision-key v.key --key-id 255 --key-store k.store", &o, err), CLI_RUN);
    assert_int_equal(o.key_id, 255);
    expect_cli_error("--provision-key v.key --key-store k", "--provision-key needs --key-id N (see landd --help)");
    expect_cli_error("--provision-key v.key --key-id 1", "--provision-key needs --key-store FILE (see landd --help)");
    expect_cli_error("--provision-key v.key --key-id 256 --key-store k", "--key-id: expected one key ID 0..255, got '256'");
    expect_cli_error("--provision-key v.key --key-id 1x --key-store k", "--key-id: expected one key ID 0..255, got '1x'");
    expect_cli_error("--provision-key v.key --key-id -1 --key-store k", "--key-id: expected one key ID 0..255, got '-1'");
    expect_cli_error("--provision-key v.key --key-id 1 --key-id 2 --key-store k",
                     "--key-id: expected one key ID 0..255, got '2'");
    expect_cli_error("--provision-key v.key --key-id 1 --key-store k --iface vcan0",
                     "--provision-key writes the key store and exits: not with --iface");
    expect_cli_error("--iface vcan0 --key-id 1", "--key-id is for --provision-key (the running node reads it from --key-store)");
    expect_cli_error("--iface vcan0 --key-store a --key-store b", "--key-store given twice ('a' and 'b')");
    expect_cli_error("--iface vcan0 --key-store", "--key-store needs a value (see landd --help)");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cli_key_store_and_provisioning),
        cmocka_unit_test(test_config_arg_takes_vehicle_params_and_param),
        cmocka_unit_test(test_hex_digit_knows_every_digit_and_nothing_else),
        cmocka_unit_test(test_params_file_reads_a_qgc_file),
        cmocka_unit_test(test_params_file_rejects_truncated_and_garbled_lines),
        cmocka_unit_test(test_params_file_checks_its_crc_line_and_takes_a_bom),
        cmocka_unit_test(test_parse_number_is_strict),
        cmocka_unit_test(test_cli_parses_options),
        cmocka_unit_test(test_cli_refuses_an_interface_name_linux_cannot_have),
        cmocka_unit_test(test_cli_node_id),
        cmocka_unit_test(test_cli_parameter_errors_name_the_reason),
        cmocka_unit_test(test_cli_parameters_apply_as_a_set),
        cmocka_unit_test(test_cli_params_file_with_unknown_names_and_overrides),
    };
    return cmocka_run_group_tests_name("cli", tests, NULL, NULL);
}
