/* The host's error value and the core's status in words (error.h). */
#include "dacpaint/error.h"

#include <stdarg.h>
#include <string.h>

const char *dp_status_message(dp_status_t st)
{
    switch (st) {
    case DP_OK:
        return "ok";
    case DP_E_RANGE:
        return "a parameter is outside its range";
    case DP_E_CAPACITY:
        return "larger than the compile-time capacity";
    case DP_E_FORMAT:
        return "not in the expected format";
    case DP_E_VERSION:
        return "a version this build does not read";
    case DP_E_MISMATCH:
        return "made with another configuration";
    case DP_E_NOTFINITE:
        return "not a finite number";
    }
    return "unknown status";
}

static void set_v(dp_error_t *err, const char *file, unsigned long line, unsigned long column, const char *fmt,
                  va_list ap)
{
    memset(err, 0, sizeof *err);
    if (file)
        snprintf(err->file, sizeof err->file, "%s", file);
    err->line = line;
    err->column = line ? column : 0;
    vsnprintf(err->message, sizeof err->message, fmt, ap);
}

int dp_error_set(dp_error_t *err, const char *fmt, ...)
{
    if (!err)
        return -1;
    va_list ap;
    va_start(ap, fmt);
    set_v(err, NULL, 0, 0, fmt, ap);
    va_end(ap);
    return -1;
}

int dp_error_set_at(dp_error_t *err, const char *file, unsigned long line, unsigned long column, const char *fmt, ...)
{
    if (!err)
        return -1;
    va_list ap;
    va_start(ap, fmt);
    set_v(err, file, line, column, fmt, ap);
    va_end(ap);
    return -1;
}

int dp_error_format(const dp_error_t *err, char *buf, size_t len)
{
    if (err->file[0] && err->line && err->column)
        return snprintf(buf, len, "%s:%lu:%lu: %s", err->file, err->line, err->column, err->message);
    if (err->file[0] && err->line)
        return snprintf(buf, len, "%s:%lu: %s", err->file, err->line, err->message);
    if (err->file[0])
        return snprintf(buf, len, "%s: %s", err->file, err->message);
    if (err->line)
        return snprintf(buf, len, "line %lu: %s", err->line, err->message);
    return snprintf(buf, len, "%s", err->message);
}

void dp_error_print(FILE *f, const char *prog, const dp_error_t *err)
{
    char line[sizeof err->file + sizeof err->message + 64];
    dp_error_format(err, line, sizeof line);
    if (prog)
        fprintf(f, "%s: %s\n", prog, line);
    else
        fprintf(f, "%s\n", line);
}
