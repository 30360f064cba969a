/* Strict, locale-independent decimal numbers: the one parser the config loader and cereb_replay share. */
#ifndef DACPAINT_NUM_H
#define DACPAINT_NUM_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    DP_NUM_OK = 0,
    DP_NUM_SYNTAX = 1,      /* not a decimal number */
    DP_NUM_NOT_INTEGER = 2, /* a decimal number, but an integer was wanted */
    DP_NUM_OVERFLOW = 3     /* too large in magnitude for the type */
} dp_num_status_t;

/* [+-]?[0-9]+ without leading zeros (YAML 1.1 reads 010 as octal), exponent or point; converted here. */
dp_num_status_t dp_num_parse_integer(const char *s, size_t len, long long *out);

/*
 * [+-]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][+-]?[0-9]+)?, no leading zeros, no inf/nan/hex; converted
 * by strtod, correctly rounded: call it between dp_num_locale_enter and _leave so that the decimal
 * point is '.' whatever the program's locale. At most 127 characters.
 */
dp_num_status_t dp_num_parse_double(const char *s, size_t len, double *out);

/* The shortest of %.15g, %.16g, %.17g that reads back to exactly v (inside the locale guard). */
void dp_num_format_double(double v, char *buf, size_t n);

/*
 * The number of every CSV file the project writes (traces, ...): the shorter of %.15g and %.17g
 * that reads back to exactly v, in the C locale — the same bytes as printf gives, computed with
 * integer arithmetic (printf's slow path only for subnormals, extremes, inf and nan). Writes at
 * most DP_NUM_CSV_MAX bytes with the terminating NUL into buf; returns the length. Thread-safe.
 */
#define DP_NUM_CSV_MAX 32
size_t dp_num_format_csv(double v, char *buf);

/* The "C" locale for this thread only (POSIX uselocale), whatever setlocale() the program did. */
typedef struct {
    void *c, *old; /* locale_t, kept opaque so that this header needs no POSIX feature macro */
} dp_num_locale_t;
int dp_num_locale_enter(dp_num_locale_t *g); /* 0, or -1 when the locale cannot be made */
void dp_num_locale_leave(dp_num_locale_t *g);

#ifdef __cplusplus
}
#endif

#endif
