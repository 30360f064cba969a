/* cereb_replay: the fixed-point cerebellum alone, offline: CS and US rows in, CR and e rows out. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/cereb.h"
#include "dacpaint/coeffs.h"
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/num.h"
#include "dacpaint/replay.h"

#define PROG "cereb_replay"
/* Rows of input at most: the output (about 32 B a row) is held in memory until the last row is read, so a bad
 * row leaves stdout empty; 10^7 rows hold about 320 MB (docs/reliability.md, "Limits"). */
#define REPLAY_MAX_ROWS 10000000ul

static const char usage[] = "usage: cereb_replay [--config FILE.yaml] < in.csv > out.csv\n"
                            "Input header " DP_REPLAY_HEADER " (cs as 0/1, us in [0, 1]);\n"
                            "output header " DP_REPLAY_OUT_HEADER ", one row per input row.\n"
                            "Uses the cerebellum and experiment.period sections of the config.\n";

/*
 * Reads one line into buf (without the newline; buf holds max + 1 bytes). 1: a line; 0: end of
 * input; -1: longer than max bytes (the rest of it skipped).
 */
static int read_line(FILE *in, char *buf, size_t max, size_t *len)
{
    size_t n = 0;
    int c, too_long = 0;
    while ((c = getc(in)) != EOF && c != '\n') {
        if (n < max)
            buf[n++] = (char)c;
        else
            too_long = 1;
    }
    if (c == EOF && n == 0 && !too_long)
        return 0;
    buf[n] = '\0';
    *len = n;
    return too_long ? -1 : 1;
}

typedef struct {
    char *p;
    size_t n, cap;
} out_buf_t;

static int out_append(out_buf_t *b, const char *s)
{
    size_t len = strlen(s);
    if (b->n + len > b->cap) {
        size_t cap = b->cap ? b->cap * 2 : 1 << 16;
        while (cap < b->n + len)
            cap *= 2;
        char *p = realloc(b->p, cap);
        if (!p)
            return -1;
        b->p = p;
        b->cap = cap;
    }
    memcpy(b->p + b->n, s, len);
    b->n += len;
    return 0;
}

static int oom(void)
{
    fprintf(stderr, PROG ": out of memory\n");
    return 1;
}

int main(int argc, char **argv)
{
    const char *config = NULL;
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(usage, stdout);
            return 0;
        } else if (!strcmp(argv[i], "--config") && i + 1 < argc) {
            config = argv[++i];
        } else {
            fprintf(stderr, PROG ": unknown or incomplete option '%s' (see --help)\n", argv[i]);
            return 2;
        }
    }
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_error_t err;
    if (config && (dp_config_load_file(&cfg, config, &err) != 0 || dp_config_check(&cfg, &err) != 0)) {
        dp_error_print(stderr, PROG, &err);
        return 2;
    }
    dp_cereb_config_t cc;
    const char *why = NULL;
    if (dp_config_map_cereb(&cfg, &cc, &why) != DP_OK) {
        fprintf(stderr, PROG ": %s: %s\n", config ? config : "(built-in default)", why);
        return 2;
    }
    static dp_cereb_storage_t mem;
    static dp_cereb_t c;
    if (dp_cereb_init(&c, &cc, dp_cereb_storage_mem(&mem)) != DP_OK) {
        fprintf(stderr, PROG ": the cerebellum refused the config\n");
        return 2;
    }

    char line[DP_REPLAY_MAX_LINE + 1];
    size_t len = 0;
    unsigned long n = 1;
    int got = read_line(stdin, line, DP_REPLAY_MAX_LINE, &len);
    if (got == 0) {
        fprintf(stderr, PROG ": line 1: no header (empty input)\n");
        return 2;
    }
    if (got < 0)
        dp_error_set(&err, "line too long");
    if (got < 0 || dp_replay_check_header(line, len, &err) != 0) {
        err.line = 1; /* the forms of interfaces.md: "cereb_replay: line N: what is wrong" */
        dp_error_print(stderr, PROG, &err);
        return 2;
    }
    /* The output is kept until every row has been read: a bad row leaves stdout empty, not cut short. */
    out_buf_t ob = {NULL, 0, 0};
    dp_num_locale_t guard;
    if (dp_num_locale_enter(&guard) != 0)
        return oom();
    if (out_append(&ob, DP_REPLAY_OUT_HEADER "\n") != 0)
        return oom();
    while ((got = read_line(stdin, line, DP_REPLAY_MAX_LINE, &len)) != 0) {
        ++n;
        if (n - 1 > REPLAY_MAX_ROWS) {
            fprintf(stderr, PROG ": line %lu: more than %lu rows (the output is held until the input ends)\n", n,
                    REPLAY_MAX_ROWS);
            free(ob.p);
            return 2;
        }
        dp_replay_row_t row;
        if (got < 0) {
            fprintf(stderr, PROG ": line %lu: line too long (more than %d bytes)\n", n, DP_REPLAY_MAX_LINE);
            free(ob.p);
            return 2;
        }
        if (dp_replay_parse_row(line, len, &row, &err) != 0) {
            err.line = n;
            dp_error_print(stderr, PROG, &err);
            free(ob.p);
            return 2;
        }
        dp_cereb_out_t out;
        dp_cereb_step(&c, row.cs, dp_q30_from_double_sat(row.us), &out);
        char row_out[96];
        snprintf(row_out, sizeof row_out, "%lld,%.12f,%.12f\n", row.k, dp_q30_to_double(out.cr_q30),
                 dp_q30_to_double(out.e_q30));
        if (out_append(&ob, row_out) != 0)
            return oom();
    }
    dp_num_locale_leave(&guard);
    size_t written = fwrite(ob.p, 1, ob.n, stdout);
    free(ob.p);
    if (written != ob.n || fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, PROG ": cannot write the output\n");
        return 1;
    }
    return 0;
}
