/* The host's error conventions: the core's dp_status_t in words, one error value {file, line, column, message}. */
#ifndef DACPAINT_ERROR_H
#define DACPAINT_ERROR_H

#include <stddef.h>
#include <stdio.h>

#include "dacpaint/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A short English phrase for a core status ("a parameter is outside its range", ...); never NULL. */
const char *dp_status_message(dp_status_t st);

/*
 * What went wrong above the core, and where: everything host-side (config load and check, the
 * experiment, the sweep, replay and trace readers) reports through this value. file is "" when no
 * file is involved; line and column are 1-based, 0 when unknown (column 0 with a line: the whole line).
 * file holds a whole path (PATH_MAX on Linux: the sweep's point folders nest deep); message a sentence
 * that may quote one more path (python/build_ffi.py spells the same sizes).
 */
#define DP_ERROR_FILE_LEN 4096
#define DP_ERROR_MESSAGE_LEN 1024
typedef struct {
    char file[DP_ERROR_FILE_LEN];
    unsigned long line;
    unsigned long column;
    char message[DP_ERROR_MESSAGE_LEN];
} dp_error_t;

/* Fills *err (when not NULL): no position, a printf-formatted message. Returns -1, for `return dp_error_set(...)`. */
int dp_error_set(dp_error_t *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* The same with a file and a position (0: unknown). */
int dp_error_set_at(dp_error_t *err, const char *file, unsigned long line, unsigned long column, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;

/*
 * The one line for a person, by what is known: "FILE:LINE:COLUMN: message", "FILE:LINE: message"
 * (no column), "FILE: message" (no position), "line N: message" (a position but no file), or just
 * "message". Never a made-up ":0:0". Returns what snprintf returns.
 */
int dp_error_format(const dp_error_t *err, char *buf, size_t len);
/* "PROG: " (when prog is not NULL) and dp_error_format's line, with a newline, to f. */
void dp_error_print(FILE *f, const char *prog, const dp_error_t *err);

#ifdef __cplusplus
}
#endif

#endif
