/*
 * codec_tool: packs and unpacks landd's CAN frames with the generated codecs, so that
 * tests (and people) can compare them with other tools such as cantools.
 *
 *   codec_tool list                          one line per frame: name id extended dlc dir fields
 *   codec_tool pack <frame> name=value...    prints "ok <hex payload>" or "error <status>"
 *   codec_tool unpack <frame> <hex>          prints "ok name=value..." ("bad <mask> ..." when
 *                                            some values are NaN) or "error <status>"
 *   codec_tool -                             reads such commands from stdin, one per line
 *
 * Input frames use landd_frame_pack_input() / landd_frame_unpack() (physical values, "nan"
 * allowed). Output frames are packed with landd_frame_pack() from the values of their
 * sources (a state is set when its value is non-zero) and unpacked as raw integers.
 */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "landd_frames.h"

#define MAX_LINE 4096
#define MAX_ARGS 80

static const char *status_name(landd_codec_status_t st)
{
    static const char *const names[] = {"ok", "arg", "dlc", "direction", "some_bad", "not_finite", "range"};
    return ((unsigned)st < sizeof(names) / sizeof(names[0])) ? names[st] : "unknown";
}

static int find_frame(const char *name)
{
    for (unsigned i = 0; i < LANDD_N_FRAMES; i++) {
        if (strcmp(landd_frames[i].name, name) == 0) {
            return (int)i;
        }
    }
    return -1;
}

static const char *field_name(const landd_frame_info_t *f, unsigned k)
{
    return (f->direction == (uint8_t)LANDD_DIR_IN) ? f->fields[k].name : f->out_fields[k].name;
}

static int find_field(const landd_frame_info_t *f, const char *name, size_t len)
{
    for (unsigned k = 0; k < f->n_fields; k++) {
        const char *n = field_name(f, k);
        if ((strlen(n) == len) && (strncmp(n, name, len) == 0)) {
            return (int)k;
        }
    }
    return -1;
}

static void print_hex(const uint8_t *data, unsigned len)
{
    printf("ok ");
    for (unsigned i = 0; i < len; i++) {
        printf("%02x", data[i]);
    }
    printf("\n");
}

static int parse_hex(const char *text, uint8_t *data, unsigned *len)
{
    const size_t n = strlen(text);
    if ((n % 2u != 0u) || (n / 2u > LANDD_FRAMES_MAX_DLC)) {
        return -1;
    }
    for (size_t i = 0; i < n / 2u; i++) {
        char byte[3] = {text[2 * i], text[2 * i + 1], '\0'};
        char *end = NULL;
        data[i] = (uint8_t)strtoul(byte, &end, 16);
        if (*end != '\0') {
            return -1;
        }
    }
    *len = (unsigned)(n / 2u);
    return 0;
}

/* Splits "name=value" and finds the field; -1 when malformed or unknown. */
static int assignment(const landd_frame_info_t *f, const char *arg, const char **value)
{
    const char *eq = strchr(arg, '=');
    if (eq == NULL) {
        return -1;
    }
    *value = eq + 1;
    return find_field(f, arg, (size_t)(eq - arg));
}

static int pack_input(const landd_frame_info_t *f, unsigned frame, int argc, char **argv)
{
    float values[LANDD_FRAMES_MAX_VALUES];
    uint64_t given = 0u;
    for (int i = 0; i < argc; i++) {
        const char *text = NULL;
        const int k = assignment(f, argv[i], &text);
        char *end = NULL;
        if (k < 0) {
            printf("error unknown_signal %s\n", argv[i]);
            return 1;
        }
        values[k] = strtof(text, &end);
        if ((end == text) || (*end != '\0')) {
            printf("error bad_number %s\n", argv[i]);
            return 1;
        }
        given |= 1ULL << (unsigned)k;
    }
    if (given != landd_raw_mask(f->n_fields)) {
        printf("error missing_signals\n");
        return 1;
    }
    uint8_t data[LANDD_FRAMES_MAX_DLC];
    const landd_codec_status_t st = landd_frame_pack_input(frame, values, data);
    if (st != LANDD_CODEC_OK) {
        printf("error %s\n", status_name(st));
        return 1;
    }
    print_hex(data, f->dlc);
    return 0;
}

static int pack_output(const landd_frame_info_t *f, unsigned frame, int argc, char **argv)
{
    landd_output_t out;
    landd_node_counters_t node;
    uint8_t counter = 0u;
    memset(&out, 0, sizeof(out));
    memset(&node, 0, sizeof(node));
    for (int i = 0; i < argc; i++) {
        const char *text = NULL;
        const int k = assignment(f, argv[i], &text);
        char *end = NULL;
        if (k < 0) {
            printf("error unknown_signal %s\n", argv[i]);
            return 1;
        }
        const unsigned long long v = strtoull(text, &end, 0);
        if ((end == text) || (*end != '\0')) {
            printf("error bad_number %s\n", argv[i]);
            return 1;
        }
        const landd_out_field_t *fl = &f->out_fields[k];
        uint32_t *slot = NULL;
        switch (fl->source) {
        case LANDD_SRC_STATE:
            out.states |= (v != 0u) ? (1u << fl->arg) : 0u;
            break;
        case LANDD_SRC_CONDITIONS:
            out.conditions = (uint32_t)v;
            break;
        case LANDD_SRC_COUNTER:
            counter = (uint8_t)v;
            break;
        case LANDD_SRC_NODE:
            slot = landd_node_counter(&node, fl->arg);
            if (slot != NULL) {
                *slot = (uint32_t)v;
            }
            break;
        default: /* a constant: the frame supplies it */
            break;
        }
    }
    uint8_t data[LANDD_FRAMES_MAX_DLC];
    const landd_codec_status_t st = landd_frame_pack(frame, &out, &node, counter, data);
    if (st != LANDD_CODEC_OK) {
        printf("error %s\n", status_name(st));
        return 1;
    }
    print_hex(data, f->dlc);
    return 0;
}

static int unpack(const landd_frame_info_t *f, unsigned frame, const char *hex)
{
    uint8_t data[LANDD_FRAMES_MAX_DLC];
    unsigned len = 0u;
    if (parse_hex(hex, data, &len) != 0) {
        printf("error bad_hex\n");
        return 1;
    }
    if (f->direction == (uint8_t)LANDD_DIR_OUT) {
        if (len != f->dlc) {
            printf("error %s\n", status_name(LANDD_CODEC_ERR_DLC));
            return 1;
        }
        printf("ok");
        for (unsigned k = 0; k < f->n_fields; k++) {
            uint64_t raw = 0u;
            if (!landd_bits_get(data, len, &f->out_fields[k].bits, &raw)) {
                printf("\nerror arg\n");
                return 1;
            }
            printf(" %s=%" PRIu64, f->out_fields[k].name, raw);
        }
        printf("\n");
        return 0;
    }
    float values[LANDD_FRAMES_MAX_VALUES];
    landd_field_faults_t why = {0u, 0u};
    const landd_codec_status_t st = landd_frame_unpack(frame, data, (uint8_t)len, values, &why);
    const uint64_t bad = why.not_available | why.out_of_range;
    if ((st != LANDD_CODEC_OK) && (st != LANDD_CODEC_SOME_BAD)) {
        printf("error %s\n", status_name(st));
        return 1;
    }
    if (st == LANDD_CODEC_OK) {
        printf("ok");
    } else {
        printf("bad 0x%" PRIx64, bad);
    }
    for (unsigned k = 0; k < f->n_fields; k++) {
        if (isnan(values[k])) {
            printf(" %s=nan", f->fields[k].name);
        } else {
            printf(" %s=%.9g", f->fields[k].name, (double)values[k]);
        }
    }
    printf("\n");
    return 0;
}

static void list(void)
{
    for (unsigned i = 0; i < LANDD_N_FRAMES; i++) {
        const landd_frame_info_t *f = &landd_frames[i];
        printf("%s 0x%" PRIx32 " %d %u %s ", f->name, f->id, f->extended ? 1 : 0, (unsigned)f->dlc,
               (f->direction == (uint8_t)LANDD_DIR_IN) ? "in" : "out");
        for (unsigned k = 0; k < f->n_fields; k++) {
            printf("%s%s", (k > 0u) ? "," : "", field_name(f, k));
        }
        printf("\n");
    }
}

static int run(int argc, char **argv)
{
    if ((argc == 1) && (strcmp(argv[0], "list") == 0)) {
        list();
        return 0;
    }
    if (argc < 2) {
        printf("error usage\n");
        return 2;
    }
    const int frame = find_frame(argv[1]);
    if (frame < 0) {
        printf("error unknown_frame %s\n", argv[1]);
        return 1;
    }
    const landd_frame_info_t *f = &landd_frames[frame];
    if (strcmp(argv[0], "pack") == 0) {
        return (f->direction == (uint8_t)LANDD_DIR_IN) ? pack_input(f, (unsigned)frame, argc - 2, argv + 2)
                                                       : pack_output(f, (unsigned)frame, argc - 2, argv + 2);
    }
    if ((strcmp(argv[0], "unpack") == 0) && (argc == 3)) {
        return unpack(f, (unsigned)frame, argv[2]);
    }
    printf("error usage\n");
    return 2;
}

/* One command per line; keeps going after a failing command, exits non-zero if any failed. */
static int run_stdin(void)
{
    char line[MAX_LINE];
    int worst = 0;
    while (fgets(line, sizeof(line), stdin) != NULL) {
        char *args[MAX_ARGS];
        int n = 0;
        for (char *tok = strtok(line, " \t\r\n"); (tok != NULL) && (n < MAX_ARGS); tok = strtok(NULL, " \t\r\n")) {
            args[n++] = tok;
        }
        if (n > 0) {
            const int rc = run(n, args);
            worst = (rc > worst) ? rc : worst;
        }
        fflush(stdout);
    }
    return worst;
}

int main(int argc, char **argv)
{
    if ((argc == 2) && (strcmp(argv[1], "-") == 0)) {
        return run_stdin();
    }
    return run(argc - 1, argv + 1);
}
