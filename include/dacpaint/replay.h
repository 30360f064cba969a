/* cereb_replay's input: the CSV rows `k,cs0,cs1,cs2,cs3,cs4,us`, parsed strictly and without the locale. */
#ifndef DACPAINT_REPLAY_H
#define DACPAINT_REPLAY_H

#include <stddef.h>
#include <stdint.h>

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

#ifdef __cplusplus
}
#endif

#endif
