/* cereb_replay's whole run: CSV rows in, the cerebellum stepped once a row, the output rows kept until the last. */
#include <stdlib.h>
#include <string.h>

#include "dacpaint/coeffs.h"
#include "dacpaint/num.h"
#include "dacpaint/replay.h"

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

/* Grows by doubling: the output's size is not known until the input ends. */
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

/* A bad input line: its number is the position (no file: the input is a stream). */
static int bad_line(out_buf_t *ob, dp_error_t *err, unsigned long n)
{
    err->line = n;
    err->column = 0;
    free(ob->p);
    return DP_REPLAY_BAD_INPUT;
}

static int out_of_memory(out_buf_t *ob, dp_error_t *err)
{
    free(ob->p);
    dp_error_set(err, "out of memory");
    return DP_REPLAY_NO_MEMORY;
}

int dp_replay_run(FILE *in, dp_cereb_t *c, unsigned long max_rows, char **out, size_t *out_len, dp_error_t *err)
{
    char line[DP_REPLAY_MAX_LINE + 1];
    out_buf_t ob = {NULL, 0, 0};
    size_t len = 0;
    unsigned long n = 1;
    int got = read_line(in, line, DP_REPLAY_MAX_LINE, &len);
    if (got == 0) {
        dp_error_set(err, "no header (empty input)");
        return bad_line(&ob, err, 1);
    }
    if (got < 0)
        dp_error_set(err, "line too long");
    if (got < 0 || dp_replay_check_header(line, len, err) != 0)
        return bad_line(&ob, err, 1);
    dp_num_locale_t guard;
    if (dp_num_locale_enter(&guard) != 0 || out_append(&ob, DP_REPLAY_OUT_HEADER "\n") != 0)
        return out_of_memory(&ob, err);
    int rc = 0;
    while (rc == 0 && (got = read_line(in, line, DP_REPLAY_MAX_LINE, &len)) != 0) {
        ++n;
        dp_replay_row_t row;
        if (n - 1 > max_rows) {
            dp_error_set(err, "more than %lu rows (the output is held until the input ends)", max_rows);
            rc = bad_line(&ob, err, n);
        } else if (got < 0) {
            dp_error_set(err, "line too long (more than %d bytes)", DP_REPLAY_MAX_LINE);
            rc = bad_line(&ob, err, n);
        } else if (dp_replay_parse_row(line, len, &row, err) != 0) {
            rc = bad_line(&ob, err, n);
        } else {
            dp_cereb_out_t o;
            dp_cereb_step(c, row.cs, dp_q30_from_double_sat(row.us), &o);
            char row_out[96];
            snprintf(row_out, sizeof row_out, "%lld,%.12f,%.12f\n", row.k, dp_q30_to_double(o.cr_q30),
                     dp_q30_to_double(o.e_q30));
            if (out_append(&ob, row_out) != 0)
                rc = out_of_memory(&ob, err);
        }
    }
    dp_num_locale_leave(&guard);
    if (rc != 0)
        return rc;
    *out = ob.p;
    *out_len = ob.n;
    return 0;
}
