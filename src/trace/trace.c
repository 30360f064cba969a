/* The recorded trace of one run: rows in memory, and their CSV form (atomic writer, strict reader). */
#include "dacpaint/trace.h"

#include "dacpaint/file_read.h"

#include "dacpaint/atomic_file.h"
#include "dacpaint/num.h"

#include <errno.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TRACE_HEADER "k,x,y,d,inside,cs0,cs1,cs2,cs3,cs4,us,cr,h,mode,cause,tx,ty,q0,q1,q2,shape"
#define TRACE_VISION_HEADER TRACE_HEADER ",d_seen,seen"
#define TRACE_FIELDS 21
#define TRACE_VISION_FIELDS 23
#define TRACE_N_CS 5

int dp_trace_init(dp_trace_t *t, size_t capacity)
{
    t->rows = NULL;
    t->n = 0;
    t->cap = 0;
    t->vision = 0;
    if (capacity == 0)
        return 0;
    if (capacity > SIZE_MAX / sizeof *t->rows)
        return -1;
    t->rows = calloc(capacity, sizeof *t->rows);
    if (!t->rows)
        return -1;
    t->cap = capacity;
    return 0;
}

void dp_trace_free(dp_trace_t *t)
{
    free(t->rows);
    t->rows = NULL;
    t->n = 0;
    t->cap = 0;
}

int dp_trace_push(dp_trace_t *t, const dp_trace_row_t *row)
{
    if (t->n >= t->cap)
        return -1;
    t->rows[t->n++] = *row;
    return 0;
}

/*
 * The C locale for the duration of a read, so that strtod reads '.' whatever the program's locale
 * is; uselocale is per thread, so other threads are untouched. (The writer needs none: numbers are
 * formatted by dp_num_format_csv, which never looks at the locale.)
 */
typedef struct {
    locale_t c;
    locale_t old;
} c_locale_scope_t;

static int c_locale_enter(c_locale_scope_t *s)
{
    s->c = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    if (s->c == (locale_t)0)
        return -1;
    s->old = uselocale(s->c);
    return 0;
}

static void c_locale_leave(c_locale_scope_t *s)
{
    uselocale(s->old);
    freelocale(s->c);
}

static const char *mode_word(dp_mode_t m)
{
    return m == DP_MODE_EXPLORE ? "explore" : "home";
}

static const char *cause_word(dp_mode_t m)
{
    switch (m) {
    case DP_MODE_HOME_GRASP:
        return "grasp";
    case DP_MODE_HOME_ANTICIP:
        return "anticipation";
    default:
        return "none";
    }
}

static int row_is_writable(const dp_trace_row_t *r)
{
    const double v[] = {r->x, r->y, r->d, r->us, r->cr, r->h, r->tx, r->ty, r->q[0], r->q[1], r->q[2]};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; ++i)
        if (!isfinite(v[i]))
            return 0;
    return (r->mode == DP_MODE_EXPLORE || r->mode == DP_MODE_HOME_GRASP || r->mode == DP_MODE_HOME_ANTICIP) &&
           r->cs < (1u << TRACE_N_CS) && r->k >= 0 && r->d >= 0.0 && r->us >= 0.0 && r->us <= 1.0 && r->cr >= 0.0 &&
           r->cr <= 1.0 && r->h >= 0.0 && r->h <= 1.0 && (r->shape_index == 0 || r->shape_index == 1);
}

/* Appends s (length n) at p; returns the end. */
static char *put(char *p, const char *s, size_t n)
{
    memcpy(p, s, n);
    return p + n;
}

static char *put_num(char *p, double v)
{
    p += dp_num_format_csv(v, p);
    *p++ = ',';
    return p;
}

/* k >= 0 in decimal. */
static char *put_long(char *p, long k)
{
    char d[24];
    int n = 0;
    unsigned long u = (unsigned long)k;
    do {
        d[n++] = (char)('0' + u % 10);
        u /= 10;
    } while (u);
    while (n)
        *p++ = d[--n];
    return p;
}

/*
 * One writable row as a CSV line (with '\n') at line, which has TRACE_LINE_MAX bytes; returns its
 * length. The bytes printf("%ld,%s,...") made before: 21 fields of at most 24 characters.
 */
#define TRACE_LINE_MAX 640
static size_t format_row(char *line, const dp_trace_row_t *r, int vision)
{
    char *p = put_long(line, r->k);
    *p++ = ',';
    p = put_num(p, r->x);
    p = put_num(p, r->y);
    p = put_num(p, r->d);
    *p++ = r->inside ? '1' : '0';
    for (int b = 0; b < TRACE_N_CS; ++b) {
        *p++ = ',';
        *p++ = (char)('0' + ((r->cs >> b) & 1));
    }
    *p++ = ',';
    p = put_num(p, r->us);
    p = put_num(p, r->cr);
    p = put_num(p, r->h);
    const char *mw = mode_word(r->mode), *cw = cause_word(r->mode);
    p = put(p, mw, strlen(mw));
    *p++ = ',';
    p = put(p, cw, strlen(cw));
    *p++ = ',';
    p = put_num(p, r->tx);
    p = put_num(p, r->ty);
    p = put_num(p, r->q[0]);
    p = put_num(p, r->q[1]);
    p = put_num(p, r->q[2]);
    *p++ = (char)('0' + r->shape_index);
    if (vision) {
        *p++ = ',';
        p = put_num(p, r->d_seen);
        *p++ = r->seen ? '1' : '0';
    }
    *p++ = '\n';
    return (size_t)(p - line);
}

/* Writes the buffered lines; -1 with errno on a short write. */
static int writer_flush(dp_trace_writer_t *w)
{
    if (w->used > 0 && fwrite(w->buf, 1, w->used, w->file.f) != w->used) {
        w->error = errno ? errno : EIO;
        return -1;
    }
    w->used = 0;
    return 0;
}

int dp_trace_writer_open(dp_trace_writer_t *w, const char *path)
{
    return dp_trace_writer_open_cols(w, path, 0);
}

int dp_trace_writer_open_cols(dp_trace_writer_t *w, const char *path, int vision)
{
    memset(w, 0, sizeof *w);
    w->vision = vision != 0;
    w->last_k = -1;
    w->buf = malloc(DP_TRACE_WRITER_BUF);
    if (!w->buf) {
        errno = ENOMEM;
        return -1;
    }
    if (dp_atomic_open(&w->file, path) != 0) {
        int saved = errno;
        free(w->buf);
        w->buf = NULL;
        errno = saved;
        return -1;
    }
    w->open = 1;
    if (w->vision) {
        memcpy(w->buf, TRACE_VISION_HEADER "\n", sizeof TRACE_VISION_HEADER);
        w->used = sizeof TRACE_VISION_HEADER;
    } else {
        memcpy(w->buf, TRACE_HEADER "\n", sizeof TRACE_HEADER);
        w->used = sizeof TRACE_HEADER;
    }
    return 0;
}

int dp_trace_writer_row(dp_trace_writer_t *w, const dp_trace_row_t *r)
{
    if (!w->open || w->error) {
        errno = w->error ? w->error : EBADF;
        return -1;
    }
    if (!row_is_writable(r) || r->k <= w->last_k) {
        w->error = EINVAL;
        errno = EINVAL;
        return -1;
    }
    if (w->used + TRACE_LINE_MAX > DP_TRACE_WRITER_BUF && writer_flush(w) != 0) {
        errno = w->error;
        return -1;
    }
    w->used += format_row(w->buf + w->used, r, w->vision);
    w->last_k = r->k;
    return 0;
}

int dp_trace_writer_commit(dp_trace_writer_t *w)
{
    if (!w->open) {
        errno = EBADF;
        return -1;
    }
    if (!w->error)
        (void)writer_flush(w);
    int rc;
    if (w->error) {
        int saved = w->error;
        dp_atomic_abort(&w->file);
        errno = saved;
        rc = -1;
    } else {
        rc = dp_atomic_commit(&w->file);
    }
    int saved = errno;
    free(w->buf);
    w->buf = NULL;
    w->open = 0;
    errno = saved;
    return rc;
}

void dp_trace_writer_abort(dp_trace_writer_t *w)
{
    if (!w->open)
        return;
    int saved = errno;
    dp_atomic_abort(&w->file);
    free(w->buf);
    w->buf = NULL;
    w->open = 0;
    errno = saved;
}

int dp_trace_write_csv(const dp_trace_t *t, const char *path)
{
    /* refuse what the reader would refuse before anything is opened, so that every file written can be read back */
    for (size_t i = 0; i < t->n; ++i) {
        if (!row_is_writable(&t->rows[i]) || (i > 0 && t->rows[i].k <= t->rows[i - 1].k)) {
            errno = EINVAL;
            return -1;
        }
    }
    dp_trace_writer_t w;
    if (dp_trace_writer_open_cols(&w, path, t->vision) != 0)
        return -1;
    for (size_t i = 0; i < t->n; ++i)
        if (dp_trace_writer_row(&w, &t->rows[i]) != 0)
            break; /* commit sees the error, removes the temporary and sets errno */
    return dp_trace_writer_commit(&w);
}

/* ---- reader ---- */

typedef struct {
    dp_error_t *err;
    const char *path;
    unsigned long line;
} reader_t;

/* The file, the line being read (0 before the first) and what is wrong with it. */
static int fail(reader_t *rd, const char *fmt, ...)
{
    if (rd->err) {
        char msg[sizeof rd->err->message];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(msg, sizeof msg, fmt, ap);
        va_end(ap);
        dp_error_set_at(rd->err, rd->path, rd->line, 0, "%s", msg);
    }
    return -1;
}

static const char *const field_names[TRACE_VISION_FIELDS] = {
    "k",  "x",    "y",  "d",  "inside", "cs0", "cs1", "cs2", "cs3", "cs4",   "us",    "cr",
    "h",  "mode", "cause", "tx", "ty", "q0",  "q1",  "q2",  "shape", "d_seen", "seen"};

/* A decimal number as the writer prints it: [-+]digits[.digits][e[-+]digits]; no spaces, inf, nan or hex. */
static int is_decimal(const char *s)
{
    const char *p = s;
    if (*p == '-' || *p == '+')
        ++p;
    size_t digits = 0;
    while (*p >= '0' && *p <= '9') {
        ++p;
        ++digits;
    }
    if (*p == '.') {
        ++p;
        while (*p >= '0' && *p <= '9') {
            ++p;
            ++digits;
        }
    }
    if (digits == 0)
        return 0;
    if (*p == 'e' || *p == 'E') {
        ++p;
        if (*p == '-' || *p == '+')
            ++p;
        if (!(*p >= '0' && *p <= '9'))
            return 0;
        while (*p >= '0' && *p <= '9')
            ++p;
    }
    return *p == '\0';
}

static int parse_double(reader_t *rd, const char *s, int field, double *out)
{
    if (!is_decimal(s))
        return fail(rd, "%s: '%.40s' is not a number", field_names[field], s);
    errno = 0;
    double v = strtod(s, NULL);
    if (!isfinite(v) || (errno == ERANGE && fabs(v) > 1.0))
        return fail(rd, "%s: '%.40s' is out of range", field_names[field], s);
    *out = v;
    return 0;
}

static int parse_unit(reader_t *rd, const char *s, int field, double *out)
{
    if (parse_double(rd, s, field, out) != 0)
        return -1;
    if (!(*out >= 0.0 && *out <= 1.0))
        return fail(rd, "%s: %.40s is outside [0, 1]", field_names[field], s);
    return 0;
}

static int parse_bit(reader_t *rd, const char *s, int field, int *out)
{
    if ((s[0] != '0' && s[0] != '1') || s[1] != '\0')
        return fail(rd, "%s: '%.40s' is not 0 or 1", field_names[field], s);
    *out = s[0] - '0';
    return 0;
}

static int parse_long(reader_t *rd, const char *s, int field, long *out)
{
    const char *p = s;
    if (*p == '-')
        ++p;
    if (*p == '\0')
        return fail(rd, "%s: '%.40s' is not an integer", field_names[field], s);
    for (const char *q = p; *q; ++q)
        if (*q < '0' || *q > '9')
            return fail(rd, "%s: '%.40s' is not an integer", field_names[field], s);
    errno = 0;
    long v = strtol(s, NULL, 10);
    if (errno == ERANGE)
        return fail(rd, "%s: '%.40s' is out of range", field_names[field], s);
    *out = v;
    return 0;
}

static int parse_row(reader_t *rd, char **f, dp_trace_row_t *r)
{
    memset(r, 0, sizeof *r);
    if (parse_long(rd, f[0], 0, &r->k) != 0)
        return -1;
    if (r->k < 0)
        return fail(rd, "k: %ld is negative", r->k);
    if (parse_double(rd, f[1], 1, &r->x) || parse_double(rd, f[2], 2, &r->y) || parse_double(rd, f[3], 3, &r->d))
        return -1;
    if (r->d < 0.0)
        return fail(rd, "d: %.40s is negative", f[3]);
    if (parse_bit(rd, f[4], 4, &r->inside) != 0)
        return -1;
    for (int i = 0; i < TRACE_N_CS; ++i) {
        int bit = 0;
        if (parse_bit(rd, f[5 + i], 5 + i, &bit) != 0)
            return -1;
        r->cs = (uint8_t)(r->cs | (bit << i));
    }
    if (parse_unit(rd, f[10], 10, &r->us) || parse_unit(rd, f[11], 11, &r->cr) || parse_unit(rd, f[12], 12, &r->h))
        return -1;
    const char *mode = f[13], *cause = f[14];
    if (strcmp(mode, "explore") == 0) {
        if (strcmp(cause, "none") != 0)
            return fail(rd, "cause: '%.40s' with mode explore (only none)", cause);
        r->mode = DP_MODE_EXPLORE;
    } else if (strcmp(mode, "home") == 0) {
        if (strcmp(cause, "grasp") == 0)
            r->mode = DP_MODE_HOME_GRASP;
        else if (strcmp(cause, "anticipation") == 0)
            r->mode = DP_MODE_HOME_ANTICIP;
        else
            return fail(rd, "cause: '%.40s' with mode home (grasp or anticipation)", cause);
    } else {
        return fail(rd, "mode: '%.40s' is not explore or home", mode);
    }
    if (parse_double(rd, f[15], 15, &r->tx) || parse_double(rd, f[16], 16, &r->ty))
        return -1;
    for (int i = 0; i < 3; ++i)
        if (parse_double(rd, f[17 + i], 17 + i, &r->q[i]) != 0)
            return -1;
    long shape = 0;
    if (parse_long(rd, f[20], 20, &shape) != 0)
        return -1;
    if (shape != 0 && shape != 1)
        return fail(rd, "shape: %ld is not 0 or 1", shape);
    r->shape_index = (int)shape;
    return 0;
}

/* Reads the whole file into a NUL-terminated buffer; NULL with errno on failure. */

static int read_rows(reader_t *rd, dp_trace_t *t, char *text, size_t len)
{
    if (memchr(text, '\0', len))
        return fail(rd, "the file holds a NUL byte");
    size_t lines = 0;
    for (size_t i = 0; i < len; ++i)
        lines += text[i] == '\n';
    if (dp_trace_init(t, lines + 1) != 0)
        return fail(rd, "out of memory");

    char *p = text;
    char *end = text + len;
    rd->line = 0;
    while (p < end) {
        ++rd->line;
        char *nl = memchr(p, '\n', (size_t)(end - p));
        char *eol = nl ? nl : end;
        *eol = '\0';
        if (memchr(p, '\r', (size_t)(eol - p)))
            return fail(rd, "carriage return (the format uses \\n line ends)");
        if (rd->line == 1) {
            if (strcmp(p, TRACE_VISION_HEADER) == 0)
                t->vision = 1;
            else if (strcmp(p, TRACE_HEADER) != 0)
                return fail(rd, "header is not '" TRACE_HEADER "'");
        } else {
            if (*p == '\0')
                return fail(rd, "empty line");
            char *field[TRACE_VISION_FIELDS];
            const int want = t->vision ? TRACE_VISION_FIELDS : TRACE_FIELDS;
            int nf = 0;
            char *s = p;
            for (;;) {
                char *comma = strchr(s, ',');
                if (nf < want)
                    field[nf] = s;
                ++nf;
                if (!comma)
                    break;
                *comma = '\0';
                s = comma + 1;
            }
            if (nf != want)
                return fail(rd, "%d fields, expected %d", nf, want);
            dp_trace_row_t row;
            if (parse_row(rd, field, &row) != 0)
                return -1;
            if (t->vision) {
                long seen = 0;
                if (parse_double(rd, field[21], 21, &row.d_seen) != 0 || parse_long(rd, field[22], 22, &seen) != 0)
                    return -1;
                if (row.d_seen < 0 || (seen != 0 && seen != 1))
                    return fail(rd, "d_seen, seen: %g, %ld (a distance >= 0, and 0 or 1)", row.d_seen, seen);
                row.seen = (int)seen;
            }
            if (t->n > 0 && row.k <= t->rows[t->n - 1].k)
                return fail(rd, "k: %ld does not follow %ld", row.k, t->rows[t->n - 1].k);
            dp_trace_push(t, &row);
        }
        p = eol + 1;
    }
    if (rd->line == 0) {
        rd->line = 1;
        return fail(rd, "empty file (no header)");
    }
    return 0;
}

int dp_trace_read_csv(dp_trace_t *t, const char *path, dp_error_t *err)
{
    reader_t rd = {err, path, 0};
    if (err)
        memset(err, 0, sizeof *err);
    t->rows = NULL;
    t->n = t->cap = 0;
    size_t len = 0;
    char *text = dp_file_read_all(path, DP_TRACE_MAX_CSV_BYTES, &len);
    if (!text)
        return fail(&rd, "%s", strerror(errno));
    c_locale_scope_t loc;
    if (c_locale_enter(&loc) != 0) {
        free(text);
        return fail(&rd, "no C locale");
    }
    int rc = read_rows(&rd, t, text, len);
    c_locale_leave(&loc);
    free(text);
    if (rc != 0)
        dp_trace_free(t);
    return rc;
}
