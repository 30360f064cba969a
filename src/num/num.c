/* Strict, locale-independent decimal numbers: the syntax is checked here so that strtod never guesses. */
#include "dacpaint/num.h"

#include <errno.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static bool is_digit(char c)
{
    return c >= '0' && c <= '9';
}

/* Index just past a run of digits starting at i. */
static size_t skip_digits(const char *s, size_t len, size_t i)
{
    while (i < len && is_digit(s[i]))
        i++;
    return i;
}

dp_num_status_t dp_num_parse_integer(const char *s, size_t len, long long *out)
{
    size_t i = 0;
    bool neg = false;
    if (i < len && (s[i] == '+' || s[i] == '-')) {
        neg = s[i] == '-';
        i++;
    }
    size_t start = i;
    i = skip_digits(s, len, i);
    if (i == start || i != len) {
        double unused;
        return dp_num_parse_double(s, len, &unused) == DP_NUM_SYNTAX ? DP_NUM_SYNTAX : DP_NUM_NOT_INTEGER;
    }
    if (s[start] == '0' && len - start > 1)
        return DP_NUM_SYNTAX;
    /* Accumulate as a negative number: its range includes LLONG_MIN, and overflow is checked before it happens. */
    long long v = 0;
    for (size_t k = start; k < len; k++) {
        int d = s[k] - '0';
        if (v < (LLONG_MIN + d) / 10)
            return DP_NUM_OVERFLOW;
        v = v * 10 - d;
    }
    if (!neg) {
        if (v == LLONG_MIN)
            return DP_NUM_OVERFLOW;
        v = -v;
    }
    *out = v;
    return DP_NUM_OK;
}

dp_num_status_t dp_num_parse_double(const char *s, size_t len, double *out)
{
    size_t i = 0;
    if (i < len && (s[i] == '+' || s[i] == '-'))
        i++;
    size_t int_start = i;
    i = skip_digits(s, len, i);
    size_t int_digits = i - int_start;
    size_t frac_digits = 0;
    if (i < len && s[i] == '.') {
        size_t frac_start = ++i;
        i = skip_digits(s, len, i);
        frac_digits = i - frac_start;
    }
    if (int_digits == 0 && frac_digits == 0)
        return DP_NUM_SYNTAX;
    if (int_digits > 1 && s[int_start] == '0')
        return DP_NUM_SYNTAX;
    if (i < len && (s[i] == 'e' || s[i] == 'E')) {
        i++;
        if (i < len && (s[i] == '+' || s[i] == '-'))
            i++;
        size_t exp_start = i;
        i = skip_digits(s, len, i);
        if (i == exp_start)
            return DP_NUM_SYNTAX;
    }
    if (i != len)
        return DP_NUM_SYNTAX;

    /* strtod needs a terminated string; numbers in a config are short, longer ones are refused. */
    char buf[128];
    if (len >= sizeof buf)
        return DP_NUM_SYNTAX;
    memcpy(buf, s, len);
    buf[len] = '\0';
    char *end = NULL;
    errno = 0;
    double v = strtod(buf, &end);
    if (end != buf + len)
        return DP_NUM_SYNTAX;
    if (!isfinite(v))
        return DP_NUM_OVERFLOW;
    *out = v;
    return DP_NUM_OK;
}

void dp_num_format_double(double v, char *buf, size_t n)
{
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, v);
        double back = 0.0;
        if (dp_num_parse_double(buf, strlen(buf), &back) == DP_NUM_OK && memcmp(&back, &v, sizeof v) == 0)
            return;
    }
    snprintf(buf, n, "%.17g", v);
}

/* glibc's locale_t is a pointer, so it travels through the header's void * unchanged. */
_Static_assert(sizeof(locale_t) == sizeof(void *), "locale_t is not pointer-sized");

int dp_num_locale_enter(dp_num_locale_t *g)
{
    g->old = NULL;
    locale_t c = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    g->c = c;
    if (c == (locale_t)0)
        return -1;
    g->old = uselocale(c);
    return 0;
}

void dp_num_locale_leave(dp_num_locale_t *g)
{
    if (g->c == NULL)
        return;
    uselocale((locale_t)g->old);
    freelocale((locale_t)g->c);
    g->c = NULL;
}
