/* cereb_replay's input: the CSV rows `k,cs0,cs1,cs2,cs3,cs4,us`, parsed strictly and without the locale. */
#ifndef DACPAINT_REPLAY_H
#define DACPAINT_REPLAY_H

#include <stddef.h>
#include <stdint.h>

#include "dacpaint/cereb.h"
#include "dacpaint/error.h"

#define DP_REPLAY_HEADER "k,cs0,cs1,cs2,cs3,cs4,us"
#define DP_REPLAY_OUT_HEADER "k,cr,e"
#define DP_REPLAY_MAX_LINE 1024 /* bytes of one row, newline excluded */

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    long long k; /* echoed to the output */
    uint8_t cs;  /* bit i = cs_i, each given as 0 or 1 */
    double us;   /* in [0, 1] */
} dp_replay_row_t;

/*
 * 0 when line (without its newline; a trailing CR is allowed) is the header; else -1 and a reason in
 * err (message only: the caller knows the line and sets err->line).
 */
int dp_replay_check_header(const char *line, size_t len, dp_error_t *err);
/* 0 and *row filled, or -1 and a reason ("field 7 (us): ...") in err. Call it inside dp_num_locale_enter. */
int dp_replay_parse_row(const char *line, size_t len, dp_replay_row_t *row, dp_error_t *err);

#define DP_REPLAY_BAD_INPUT (-1) /* dp_replay_run: a line is wrong; err->line is its number (1: the header) */
#define DP_REPLAY_NO_MEMORY (-2) /* dp_replay_run: the output did not fit in memory */
/*
 * cereb_replay's run: reads the header and the rows from in, steps c once a row and returns in *out (malloc'd,
 * *out_len bytes, the caller frees it) the header DP_REPLAY_OUT_HEADER and a `k,cr,e` line a row. The output is
 * kept until the last row has been read, so a bad row yields no output at all. At most max_rows rows. 0, or
 * DP_REPLAY_BAD_INPUT / DP_REPLAY_NO_MEMORY with err (a position with a line but no file: "line N: ...").
 */
int dp_replay_run(FILE *in, dp_cereb_t *c, unsigned long max_rows, char **out, size_t *out_len, dp_error_t *err);

#ifdef __cplusplus
}
#endif

#endif
