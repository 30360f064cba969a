/* The sweep spec: base, set and axes read with their places in the file; every point merged and checked. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

#include "dacpaint/config_map.h"
#include "dacpaint/experiment.h"
#include "dacpaint/file_read.h"
#include "dacpaint/num.h"
#include "sweep_internal.h"

#define MAX_SPEC_BYTES (4L * 1024 * 1024)
#define MAX_EVENTS 1000000
#define MAX_DEPTH 64
#define LABEL_MAX 512

/* The spec as an event list, walked with a cursor; marks are 0-based as libyaml gives them. */
typedef struct {
    const char *file;
    const char *text;
    size_t len;
    size_t *line_start; /* byte offset of each line */
    size_t n_lines;
    yaml_event_t *ev;
    size_t n;
    dp_error_t *err;
} spec_t;

static int fail(spec_t *S, unsigned long line, unsigned long column, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int fail(spec_t *S, unsigned long line, unsigned long column, const char *fmt, ...)
{
    dp_error_t *err = S->err;
    snprintf(err->file, sizeof err->file, "%s", S->file);
    err->line = line;
    err->column = line ? column : 0;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
    return -1;
}

/* An error at the start of event i. */
static int fail_at(spec_t *S, size_t i, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int fail_at(spec_t *S, size_t i, const char *fmt, ...)
{
    char msg[sizeof S->err->message];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return fail(S, S->ev[i].start_mark.line + 1, S->ev[i].start_mark.column + 1, "%s", msg);
}

/* Byte offset of a mark (libyaml counts characters, not bytes, in a line). */
static size_t offset_of(const spec_t *S, yaml_mark_t m)
{
    if (m.line >= S->n_lines)
        return S->len;
    size_t o = S->line_start[m.line];
    for (size_t c = 0; c < m.column && o < S->len && S->text[o] != '\n';) {
        o++;
        if (o >= S->len || ((unsigned char)S->text[o] & 0xC0) != 0x80)
            c++;
    }
    return o;
}

static int read_events(spec_t *S)
{
    yaml_parser_t p;
    if (!yaml_parser_initialize(&p))
        return fail(S, 0, 0, "out of memory");
    yaml_parser_set_input_string(&p, (const unsigned char *)S->text, S->len);
    size_t cap = 0;
    int rc = 0;
    for (;;) {
        yaml_event_t e;
        if (!yaml_parser_parse(&p, &e)) {
            rc = fail(S, p.problem_mark.line + 1, p.problem_mark.column + 1, "YAML syntax error: %s%s%s",
                      p.context ? p.context : "", p.context ? ": " : "", p.problem ? p.problem : "unknown");
            break;
        }
        const yaml_char_t *anchor = NULL, *tag = NULL;
        if (e.type == YAML_SCALAR_EVENT) {
            anchor = e.data.scalar.anchor;
            tag = e.data.scalar.tag;
        } else if (e.type == YAML_SEQUENCE_START_EVENT) {
            anchor = e.data.sequence_start.anchor;
            tag = e.data.sequence_start.tag;
        } else if (e.type == YAML_MAPPING_START_EVENT) {
            anchor = e.data.mapping_start.anchor;
            tag = e.data.mapping_start.tag;
        }
        if (e.type == YAML_ALIAS_EVENT || anchor || tag) {
            rc = fail(S, e.start_mark.line + 1, e.start_mark.column + 1, "aliases, anchors and tags are not allowed");
            yaml_event_delete(&e);
            break;
        }
        if (S->n == cap) {
            size_t ncap = cap ? 2 * cap : 256;
            yaml_event_t *nev = S->n < MAX_EVENTS ? realloc(S->ev, ncap * sizeof *nev) : NULL;
            if (!nev) {
                yaml_event_delete(&e);
                rc = fail(S, 0, 0, "too large or out of memory");
                break;
            }
            S->ev = nev;
            cap = ncap;
        }
        S->ev[S->n++] = e;
        if (e.type == YAML_STREAM_END_EVENT)
            break;
    }
    yaml_parser_delete(&p);
    return rc;
}

/* Index after the node starting at i. */
static size_t skip_node(const spec_t *S, size_t i)
{
    int depth = 0;
    do {
        yaml_event_type_t t = S->ev[i].type;
        if (t == YAML_MAPPING_START_EVENT || t == YAML_SEQUENCE_START_EVENT)
            depth++;
        else if (t == YAML_MAPPING_END_EVENT || t == YAML_SEQUENCE_END_EVENT)
            depth--;
        i++;
    } while (depth > 0 && i < S->n);
    return i;
}

static bool is_scalar(const spec_t *S, size_t i)
{
    return S->ev[i].type == YAML_SCALAR_EVENT;
}

static const char *scalar(const spec_t *S, size_t i)
{
    return (const char *)S->ev[i].data.scalar.value;
}

/* The label of the node at i: scalars as written, list items joined by ';', map entries as k=v. */
static void label_of(const spec_t *S, size_t i, char *buf, size_t cap, size_t *len)
{
    const yaml_event_t *e = &S->ev[i];
    if (e->type == YAML_SCALAR_EVENT) {
        *len += (size_t)snprintf(buf + *len, *len < cap ? cap - *len : 0, "%s", (const char *)e->data.scalar.value);
        if (*len >= cap)
            *len = cap - 1;
        return;
    }
    bool map = e->type == YAML_MAPPING_START_EVENT;
    size_t j = i + 1, k = 0;
    while (j < S->n && S->ev[j].type != YAML_MAPPING_END_EVENT && S->ev[j].type != YAML_SEQUENCE_END_EVENT) {
        if (k++ && *len + 1 < cap)
            buf[(*len)++] = ';';
        if (map) {
            label_of(S, j, buf, cap, len);
            j = skip_node(S, j);
            if (*len + 1 < cap)
                buf[(*len)++] = '=';
        }
        label_of(S, j, buf, cap, len);
        j = skip_node(S, j);
    }
    buf[*len] = '\0';
}

/* A value node at i as an override of key: its text slice, its place and its label. */
static int take_value(spec_t *S, size_t i, const char *key, unsigned long key_line, unsigned long key_col,
                      dp_sweep_value_t *v)
{
    size_t end = skip_node(S, i);
    size_t a = offset_of(S, S->ev[i].start_mark), b = offset_of(S, S->ev[end - 1].end_mark);
    memset(v, 0, sizeof *v);
    v->ov.key = key;
    v->ov.value = S->text + a;
    v->ov.len = b > a ? b - a : 0;
    v->ov.line = S->ev[i].start_mark.line + 1;
    v->ov.column = S->ev[i].start_mark.column + 1;
    v->ov.key_line = key_line;
    v->ov.key_column = key_col;
    char buf[LABEL_MAX];
    size_t len = 0;
    buf[0] = '\0';
    label_of(S, i, buf, sizeof buf, &len);
    v->label = strdup(buf);
    if (!v->label)
        return fail(S, 0, 0, "out of memory");
    if (is_scalar(S, i) && S->ev[i].data.scalar.style == YAML_PLAIN_SCALAR_STYLE)
        v->is_number = dp_num_parse_double(scalar(S, i), S->ev[i].data.scalar.length, &v->number) == DP_NUM_OK;
    return 0;
}

/* A key of a map at i, checked as a scalar name of at most DP_SWEEP_KEY_LEN - 1 bytes. */
static int key_at(spec_t *S, size_t i, const char *where)
{
    if (!is_scalar(S, i))
        return fail_at(S, i, "%s: keys must be names", where);
    if (S->ev[i].data.scalar.length == 0 || S->ev[i].data.scalar.length >= DP_SWEEP_KEY_LEN)
        return fail_at(S, i, "%s: a key is empty or too long", where);
    return 0;
}

/* The first place (line) among the map entries j0.. that have the same key as the one at j, or 0. */
static unsigned long duplicate_of(const spec_t *S, size_t j0, size_t j)
{
    for (size_t k = j0; k < j; k = skip_node(S, skip_node(S, k)))
        if (strcmp(scalar(S, k), scalar(S, j)) == 0)
            return S->ev[k].start_mark.line + 1;
    return 0;
}

/* The key of the section's map entry at j (entries from j0): a plain scalar given once; 0, or -1 after the error. */
static int entry_key(spec_t *S, size_t j0, size_t j, const char *section)
{
    if (key_at(S, j, section))
        return -1;
    unsigned long dup = duplicate_of(S, j0, j);
    if (dup)
        return fail(S, S->ev[j].start_mark.line + 1, S->ev[j].start_mark.column + 1,
                    "%s: duplicate key '%s' (first given at line %lu)", section, scalar(S, j), dup);
    return 0;
}

static int read_set(spec_t *S, size_t i, dp_sweep_t *sw)
{
    if (S->ev[i].type != YAML_MAPPING_START_EVENT)
        return fail_at(S, i, "set: expected a map of config keys and values");
    size_t j0 = i + 1;
    for (size_t j = j0; S->ev[j].type != YAML_MAPPING_END_EVENT; j = skip_node(S, j + 1)) {
        if (entry_key(S, j0, j, "set"))
            return -1;
        if (sw->n_set == DP_SWEEP_MAX_SET)
            return fail_at(S, j, "set: more than %d keys", DP_SWEEP_MAX_SET);
        size_t k = sw->n_set++;
        snprintf(sw->set_keys[k], DP_SWEEP_KEY_LEN, "%s", scalar(S, j));
        if (take_value(S, j + 1, sw->set_keys[k], S->ev[j].start_mark.line + 1, S->ev[j].start_mark.column + 1,
                       &sw->set[k]))
            return -1;
    }
    return 0;
}

static int read_axes(spec_t *S, size_t i, dp_sweep_t *sw)
{
    if (S->ev[i].type != YAML_MAPPING_START_EVENT)
        return fail_at(S, i, "axes: expected a map of config keys to lists of values");
    size_t j0 = i + 1;
    for (size_t j = j0; S->ev[j].type != YAML_MAPPING_END_EVENT; j = skip_node(S, j + 1)) {
        if (entry_key(S, j0, j, "axes"))
            return -1;
        if (sw->n_axes == DP_SWEEP_MAX_AXES)
            return fail_at(S, j, "axes: more than %d axes", DP_SWEEP_MAX_AXES);
        dp_sweep_axis_t *ax = &sw->axes[sw->n_axes++];
        snprintf(ax->key, sizeof ax->key, "%s", scalar(S, j));
        ax->line = S->ev[j].start_mark.line + 1;
        ax->column = S->ev[j].start_mark.column + 1;
        size_t l = j + 1;
        if (S->ev[l].type != YAML_SEQUENCE_START_EVENT)
            return fail(S, S->ev[l].start_mark.line + 1, S->ev[l].start_mark.column + 1,
                        "axes.%s: expected a list of values ([a, b, ...])", ax->key);
        size_t n = 0;
        for (size_t m = l + 1; S->ev[m].type != YAML_SEQUENCE_END_EVENT; m = skip_node(S, m))
            n++;
        if (n == 0)
            return fail(S, S->ev[l].start_mark.line + 1, S->ev[l].start_mark.column + 1,
                        "axes.%s: the list of values is empty", ax->key);
        ax->v = calloc(n, sizeof *ax->v);
        if (!ax->v)
            return fail(S, 0, 0, "out of memory");
        size_t m = l + 1;
        for (; ax->n < n; m = skip_node(S, m))
            if (take_value(S, m, ax->key, ax->line, ax->column, &ax->v[ax->n++]))
                return -1;
    }
    return 0;
}

/* base: a path relative to the spec's folder. */
static int read_base(spec_t *S, size_t i, dp_sweep_t *sw)
{
    if (!is_scalar(S, i) || S->ev[i].data.scalar.length == 0)
        return fail_at(S, i, "base: expected the path of a config file");
    const char *b = scalar(S, i);
    char path[8192];
    const char *slash = strrchr(S->file, '/');
    if (b[0] == '/' || !slash)
        snprintf(path, sizeof path, "%s", b);
    else
        snprintf(path, sizeof path, "%.*s/%s", (int)(slash - S->file), S->file, b);
    if (dp_config_load_file(&sw->base, path, S->err) != 0) {
        if (S->err->line == 0) {
            /* The file could not be opened or read: point at the spec's line that names it. */
            char msg[sizeof S->err->message];
            snprintf(msg, sizeof msg, "base: %.120s: %.120s", path, S->err->message);
            return fail(S, S->ev[i].start_mark.line + 1, S->ev[i].start_mark.column + 1, "%s", msg);
        }
        return -1;
    }
    return 0;
}

/* A plain scalar at i read as a number; 0, or -1 after the error naming what. */
static int number_at(spec_t *S, size_t i, const char *what, double *x)
{
    if (!is_scalar(S, i) || S->ev[i].data.scalar.style != YAML_PLAIN_SCALAR_STYLE ||
        dp_num_parse_double(scalar(S, i), S->ev[i].data.scalar.length, x) != DP_NUM_OK)
        return fail_at(S, i, "%s: expected a number", what);
    return 0;
}

/* sample: {method: lhs|random|sobol, points: N, seed: S} */
static int read_sample(spec_t *S, size_t i, dp_sweep_t *sw)
{
    static const char *const methods[] = {"lhs", "random", "sobol"};
    static const dp_sweep_method_t method_of[] = {DP_SWEEP_LHS, DP_SWEEP_RANDOM, DP_SWEEP_SOBOL};
    if (S->ev[i].type != YAML_MAPPING_START_EVENT)
        return fail_at(S, i, "sample: expected a map {method: lhs|random|sobol, points: N, seed: S}");
    sw->sample_seed = 1;
    bool have_method = false;
    size_t j0 = i + 1;
    for (size_t j = j0; S->ev[j].type != YAML_MAPPING_END_EVENT; j = skip_node(S, j + 1)) {
        if (entry_key(S, j0, j, "sample"))
            return -1;
        const char *k = scalar(S, j);
        double x;
        if (strcmp(k, "method") == 0) {
            size_t m = 0;
            while (m < 3 && !(is_scalar(S, j + 1) && strcmp(scalar(S, j + 1), methods[m]) == 0))
                m++;
            if (m == 3)
                return fail_at(S, j + 1, "sample.method: expected lhs, random or sobol");
            sw->method = method_of[m];
            have_method = true;
        } else if (strcmp(k, "points") == 0) {
            if (number_at(S, j + 1, "sample.points", &x))
                return -1;
            if (x != floor(x) || x < 1 || x > DP_SWEEP_MAX_POINTS)
                return fail_at(S, j + 1, "sample.points: expected a whole number in [1, %d]", DP_SWEEP_MAX_POINTS);
            sw->n_sample = (size_t)x;
        } else if (strcmp(k, "seed") == 0) {
            if (number_at(S, j + 1, "sample.seed", &x))
                return -1;
            if (x != floor(x) || x < 0 || x > 4294967295.0)
                return fail_at(S, j + 1, "sample.seed: expected a whole number in [0, 4294967295]");
            sw->sample_seed = (uint32_t)x;
        } else {
            return fail_at(S, j, "sample: unknown key '%.60s' (method, points or seed)", k);
        }
    }
    if (!have_method || sw->n_sample == 0)
        return fail_at(S, i, "sample: needs method and points");
    return 0;
}

/* ranges: {key: [lo, hi] | [lo, hi, log]}, key a plain numeric config key or one element of a list, key[i]. */
static int read_ranges(spec_t *S, size_t i, dp_sweep_t *sw)
{
    if (S->ev[i].type != YAML_MAPPING_START_EVENT)
        return fail_at(S, i, "ranges: expected a map of config keys to [lo, hi] or [lo, hi, log]");
    size_t j0 = i + 1;
    for (size_t j = j0; S->ev[j].type != YAML_MAPPING_END_EVENT; j = skip_node(S, j + 1)) {
        if (entry_key(S, j0, j, "ranges"))
            return -1;
        if (sw->n_axes == DP_SWEEP_MAX_RANGES)
            return fail_at(S, j, "ranges: more than %d keys", DP_SWEEP_MAX_RANGES);
        dp_sweep_axis_t *ax = &sw->axes[sw->n_axes];
        dp_sweep_range_t *rg = &sw->ranges[sw->n_axes];
        const char *key = scalar(S, j);
        snprintf(ax->key, sizeof ax->key, "%s", key);
        ax->line = S->ev[j].start_mark.line + 1;
        ax->column = S->ev[j].start_mark.column + 1;
        const char *br = strchr(key, '[');
        size_t flen = br ? (size_t)(br - key) : strlen(key);
        snprintf(rg->field, sizeof rg->field, "%.*s", (int)flen, key);
        rg->index = -1;
        if (br) {
            char *end;
            long idx = strtol(br + 1, &end, 10);
            if (end == br + 1 || idx < 0 || strcmp(end, "]") != 0)
                return fail_at(S, j, "ranges: '%.60s': an element is written key[i], i = 0, 1, ...", key);
            rg->index = idx;
        }
        if (dp_config_numeric_key(rg->field, &rg->kind, &rg->count) != 0)
            return fail_at(S, j, "ranges: '%.60s' is not a numeric or boolean config key (see docs/config.md)",
                           rg->field);
        if (rg->count > 1 && rg->index < 0)
            return fail_at(S, j, "ranges: '%.60s' is a list of %zu: name one element, %s[0] ... %s[%zu]", rg->field,
                           rg->count, rg->field, rg->field, rg->count - 1);
        if (rg->index >= 0 && (size_t)rg->index >= rg->count)
            return fail_at(S, j, "ranges: '%.60s' has %zu element%s", rg->field, rg->count, rg->count > 1 ? "s" : "");
        for (size_t k = 0; k < sw->n_axes; k++)
            if (strcmp(sw->ranges[k].field, rg->field) == 0 && (sw->ranges[k].index == rg->index))
                return fail_at(S, j, "ranges: '%.60s' is given twice", key);
        size_t l = j + 1, n = 0;
        if (S->ev[l].type == YAML_SEQUENCE_START_EVENT)
            for (size_t m = l + 1; S->ev[m].type != YAML_SEQUENCE_END_EVENT; m = skip_node(S, m))
                n++;
        if (S->ev[l].type != YAML_SEQUENCE_START_EVENT || n < 2 || n > 3)
            return fail_at(S, l, "ranges.%s: expected [lo, hi] or [lo, hi, log]", key);
        char what[DP_SWEEP_KEY_LEN + 16];
        snprintf(what, sizeof what, "ranges.%s", key);
        if (number_at(S, l + 1, what, &rg->lo) || number_at(S, l + 2, what, &rg->hi))
            return -1;
        if (n == 3) {
            if (!is_scalar(S, l + 3) || strcmp(scalar(S, l + 3), "log") != 0)
                return fail_at(S, l + 3, "%s: the third item can only be log (log-uniform between lo and hi)", what);
            rg->log = true;
        }
        if (!(rg->lo < rg->hi))
            return fail_at(S, l + 1, "%s: lo must be below hi", what);
        if (rg->log && !(rg->lo > 0))
            return fail_at(S, l + 1, "%s: a log range needs lo > 0", what);
        if (rg->kind == DP_CONFIG_NUM_BOOL && (rg->lo < 0 || rg->hi > 1))
            return fail_at(S, l + 1, "%s: a boolean key ranges within [0, 1] (0: false, 1: true)", what);
        if (rg->kind != DP_CONFIG_NUM_REAL && floor(rg->lo + 0.5) >= floor(rg->hi + 0.5) + 1)
            return fail_at(S, l + 1, "%s: no whole number in the range", what);
        ax->n = l; /* the event of the range's list (errors on a drawn value point there), until the draw */
        sw->n_axes++;
    }
    if (sw->n_axes == 0)
        return fail_at(S, i, "ranges: no key");
    return 0;
}

/* The drawn points: one value per range and point, as the override text and sweep.csv's label. */
static int draw_points(spec_t *S, dp_sweep_t *sw)
{
    size_t n = sw->n_sample, dims = sw->n_axes;
    double *u = malloc(n * dims * sizeof *u);
    if (!u || dp_sweep_unit_points(sw->method, n, dims, sw->sample_seed, u) != 0) {
        free(u);
        return fail(S, 0, 0, "out of memory");
    }
    int rc = 0;
    for (size_t d = 0; d < dims && rc == 0; d++) {
        dp_sweep_axis_t *ax = &sw->axes[d];
        size_t l = ax->n;
        ax->n = 0;
        ax->v = calloc(n, sizeof *ax->v);
        if (!ax->v) {
            rc = fail(S, 0, 0, "out of memory");
            break;
        }
        for (size_t p = 0; p < n; p++) {
            char buf[DP_SWEEP_VALUE_CAP];
            dp_sweep_range_value(&sw->ranges[d], u[p * dims + d], buf, sizeof buf);
            dp_sweep_value_t *v = &ax->v[ax->n++];
            v->label = strdup(buf);
            if (!v->label) {
                rc = fail(S, 0, 0, "out of memory");
                break;
            }
            v->ov.key = sw->ranges[d].field;
            v->ov.value = v->label;
            v->ov.len = strlen(buf);
            v->ov.line = S->ev[l].start_mark.line + 1;
            v->ov.column = S->ev[l].start_mark.column + 1;
            v->ov.key_line = ax->line;
            v->ov.key_column = ax->column;
            v->is_number = sw->ranges[d].kind != DP_CONFIG_NUM_BOOL;
            v->number = v->is_number ? strtod(buf, NULL) : 0.0;
        }
    }
    free(u);
    return rc;
}

/* keep: summary | traces */
static int read_keep(spec_t *S, size_t i, dp_sweep_t *sw)
{
    if (is_scalar(S, i) && strcmp(scalar(S, i), "summary") == 0)
        sw->keep = DP_SWEEP_KEEP_SUMMARY;
    else if (is_scalar(S, i) && strcmp(scalar(S, i), "traces") == 0)
        sw->keep = DP_SWEEP_KEEP_TRACES;
    else
        return fail_at(S, i, "keep: expected summary or traces");
    sw->keep_given = true;
    return 0;
}

static int read_spec(spec_t *S, dp_sweep_t *sw)
{
    /* stream start, document start, root */
    if (S->n < 3 || S->ev[1].type != YAML_DOCUMENT_START_EVENT)
        return fail(S, 1, 1, "the spec is empty (it needs at least axes:)");
    if (S->ev[2].type != YAML_MAPPING_START_EVENT)
        return fail_at(S, 2, "the spec must be a map (base:, set:, axes: or sample: and ranges:, keep:)");
    enum { K_BASE, K_SET, K_AXES, K_SAMPLE, K_RANGES, K_KEEP, K_N };
    size_t i = 3, at[K_N] = {0};
    unsigned long seen[K_N] = {0};
    static const char *const names[K_N] = {"base", "set", "axes", "sample", "ranges", "keep"};
    while (S->ev[i].type != YAML_MAPPING_END_EVENT) {
        if (key_at(S, i, "the spec"))
            return -1;
        int k = 0;
        while (k < K_N && strcmp(names[k], scalar(S, i)) != 0)
            k++;
        if (k == K_N)
            return fail_at(S, i, "unknown key '%.60s' (base, set, axes, sample, ranges or keep)", scalar(S, i));
        if (seen[k])
            return fail(S, S->ev[i].start_mark.line + 1, S->ev[i].start_mark.column + 1,
                        "duplicate key '%s' (first given at line %lu)", names[k], seen[k]);
        seen[k] = S->ev[i].start_mark.line + 1;
        at[k] = i;
        i = skip_node(S, i + 1);
    }
    if (S->ev[i + 2].type == YAML_DOCUMENT_START_EVENT)
        return fail_at(S, i + 2, "only one YAML document is allowed, a second one starts here");
    if (seen[K_AXES] && (seen[K_SAMPLE] || seen[K_RANGES]))
        return fail_at(S, at[seen[K_SAMPLE] ? K_SAMPLE : K_RANGES],
                       "a spec is a grid (axes:) or a sample (sample: and ranges:), not both");
    if (!seen[K_SAMPLE] != !seen[K_RANGES])
        return fail_at(S, at[seen[K_SAMPLE] ? K_SAMPLE : K_RANGES], "sample: and ranges: go together");
    /* The base first, whatever the order of the keys: set and axes go on top of it. */
    if (seen[K_BASE] && read_base(S, at[K_BASE] + 1, sw))
        return -1;
    if ((seen[K_SET] && read_set(S, at[K_SET] + 1, sw)) || (seen[K_AXES] && read_axes(S, at[K_AXES] + 1, sw)) ||
        (seen[K_KEEP] && read_keep(S, at[K_KEEP] + 1, sw)))
        return -1;
    if (seen[K_SAMPLE]) {
        sw->sample_line = S->ev[at[K_SAMPLE]].start_mark.line + 1;
        sw->sample_column = S->ev[at[K_SAMPLE]].start_mark.column + 1;
        if (read_sample(S, at[K_SAMPLE] + 1, sw) || read_ranges(S, at[K_RANGES] + 1, sw) || draw_points(S, sw))
            return -1;
    }
    return 0;
}

static void describe_point(const dp_sweep_t *sw, size_t p, char *buf, size_t cap)
{
    size_t len = (size_t)snprintf(buf, cap, "point %zu", p);
    for (size_t a = 0; a < sw->n_axes && len < cap; a++)
        len += (size_t)snprintf(buf + len, cap - len, "%s%s=%s", a ? ", " : " (", sw->axes[a].key,
                                sw->axes[a].v[dp_sweep_point_value(sw, p, a)].label);
    if (sw->n_axes && len < cap)
        snprintf(buf + len, cap - len, ")");
}

/* An element of a list key as the config file writes it. */
static void element_text(const dp_sweep_range_t *rg, double x, char *buf, size_t cap)
{
    if (rg->kind == DP_CONFIG_NUM_BOOL)
        snprintf(buf, cap, "%s", x != 0.0 ? "true" : "false");
    else
        snprintf(buf, cap, "%.17g", x);
}

/*
 * A sampled point's overrides, one per config key its ranges touch, in the order of the ranges: a
 * scalar key gets the drawn text; a list key gets the list after base and set with the drawn elements
 * put in (after_set). text holds the lists (DP_SWEEP_MAX_RANGES rows of DP_SWEEP_LIST_CAP bytes).
 */
#define DP_SWEEP_LIST_CAP 1024
static size_t sample_overrides(const dp_sweep_t *sw, size_t p, const dp_config_t *after_set, dp_config_override_t *ov,
                               char (*text)[DP_SWEEP_LIST_CAP])
{
    size_t n = 0;
    for (size_t d = 0; d < sw->n_axes; d++) {
        const dp_sweep_range_t *rg = &sw->ranges[d];
        bool earlier = false;
        for (size_t e = 0; e < d; e++)
            earlier = earlier || (rg->index >= 0 && strcmp(sw->ranges[e].field, rg->field) == 0);
        if (earlier)
            continue;
        ov[n] = sw->axes[d].v[p].ov;
        if (rg->index >= 0) {
            size_t len = (size_t)snprintf(text[n], DP_SWEEP_LIST_CAP, "[");
            for (size_t i = 0; i < rg->count; i++) {
                char el[DP_SWEEP_VALUE_CAP];
                double x = 0.0;
                (void)dp_config_number(after_set, rg->field, i, &x);
                element_text(rg, x, el, sizeof el);
                const char *put = el;
                for (size_t e = d; e < sw->n_axes; e++)
                    if (sw->ranges[e].index == (long)i && strcmp(sw->ranges[e].field, rg->field) == 0)
                        put = sw->axes[e].v[p].label;
                len += (size_t)snprintf(text[n] + len, DP_SWEEP_LIST_CAP - len, "%s%s", i ? ", " : "", put);
            }
            snprintf(text[n] + len, DP_SWEEP_LIST_CAP - len, "]");
            ov[n].value = text[n];
            ov[n].len = strlen(text[n]);
        }
        n++;
    }
    return n;
}

/* The last arm and working area found reachable: most sweeps never change them, and their check is 96 % of a load. */
typedef struct {
    bool valid;
    dp_kin_arm_t kin;
    double origin[2], size[2];
} area_memo_t;

/* dp_run_check, without its area check when the arm and area are those already found reachable. */
static int check_run(const dp_config_t *c, area_memo_t *memo, dp_error_t *err)
{
    dp_kin_arm_t kin;
    memset(&kin, 0, sizeof kin);
    bool mapped = dp_config_map_kin(c, &kin) == DP_OK;
    if (mapped && memo->valid && memcmp(&kin, &memo->kin, sizeof kin) == 0 &&
        memcmp(c->ws_origin, memo->origin, sizeof memo->origin) == 0 &&
        memcmp(c->ws_size, memo->size, sizeof memo->size) == 0) {
        dp_run_opts_t o;
        dp_run_opts_default(&o);
        o.keep_trace = 0;
        dp_run_t *r = dp_run_create_ex(c, DP_COND_ADAPTIVE, (uint32_t)c->seed, &o, err);
        dp_run_destroy(r);
        return r ? 0 : -1;
    }
    if (dp_run_check(c, err) != 0)
        return -1;
    if (mapped) {
        memo->valid = true;
        memo->kin = kin;
        memcpy(memo->origin, c->ws_origin, sizeof memo->origin);
        memcpy(memo->size, c->ws_size, sizeof memo->size);
    }
    return 0;
}

/* Every point's merged config: base, then set, then the point's value of each axis (or range) in order. */
static int merge_points(dp_sweep_t *sw, bool check, dp_error_t *err)
{
    area_memo_t memo;
    memset(&memo, 0, sizeof memo);
    size_t n = 1;
    for (size_t a = 0; a < sw->n_axes && sw->method == DP_SWEEP_GRID; a++) {
        if (n > DP_SWEEP_MAX_POINTS / sw->axes[a].n) {
            snprintf(err->file, sizeof err->file, "%s", sw->spec);
            err->line = sw->axes[a].line;
            err->column = sw->axes[a].column;
            snprintf(err->message, sizeof err->message, "the grid has more than %d points", DP_SWEEP_MAX_POINTS);
            return -1;
        }
        n *= sw->axes[a].n;
    }
    if (sw->method != DP_SWEEP_GRID)
        n = sw->n_sample;
    sw->n_points = n;
    if (!sw->keep_given)
        sw->keep = n > 1 ? DP_SWEEP_KEEP_SUMMARY : DP_SWEEP_KEEP_TRACES;
    sw->id_width = 4;
    for (size_t m = n - 1, d = 1; m >= 10; m /= 10)
        if (++d > (size_t)sw->id_width)
            sw->id_width = (int)d;
    sw->points = malloc(n * sizeof *sw->points);
    dp_config_override_t *ov = malloc((sw->n_set + sw->n_axes) * sizeof *ov + 1);
    char(*text)[DP_SWEEP_LIST_CAP] = malloc(DP_SWEEP_MAX_RANGES * sizeof *text);
    if (!sw->points || !ov || !text) {
        free(ov);
        free(text);
        snprintf(err->message, sizeof err->message, "out of memory");
        return -1;
    }
    for (size_t i = 0; i < sw->n_set; i++)
        ov[i] = sw->set[i].ov;
    /* The lists a range puts elements into keep their other elements from base and set (an error there shows at point
     * 0). */
    dp_config_t after_set = sw->base;
    if (sw->method != DP_SWEEP_GRID && dp_config_override(&after_set, ov, sw->n_set, sw->spec, err) != 0)
        after_set = sw->base;
    int rc = 0;
    for (size_t p = 0; p < n && rc == 0; p++) {
        size_t n_ov = sw->n_axes;
        if (sw->method == DP_SWEEP_GRID)
            for (size_t a = 0; a < sw->n_axes; a++)
                ov[sw->n_set + a] = sw->axes[a].v[dp_sweep_point_value(sw, p, a)].ov;
        else
            n_ov = sample_overrides(sw, p, &after_set, ov + sw->n_set, text);
        sw->points[p] = sw->base;
        char where[200], msg[sizeof err->message];
        describe_point(sw, p, where, sizeof where);
        if (dp_config_override(&sw->points[p], ov, sw->n_set + n_ov, sw->spec, err) != 0) {
            snprintf(msg, sizeof msg, "%s", err->message);
            snprintf(err->message, sizeof err->message, "%.120s: %.130s", where, msg);
            rc = -1;
            break;
        }
        /* What a run needs beyond the config's own checks (a reachable area, ...): before any run. */
        if (check && check_run(&sw->points[p], &memo, err) != 0) {
            snprintf(msg, sizeof msg, "%s", err->message);
            snprintf(err->file, sizeof err->file, "%s", sw->spec);
            const dp_sweep_value_t *v = sw->n_axes ? &sw->axes[0].v[dp_sweep_point_value(sw, p, 0)] : NULL;
            err->line = v ? v->ov.line : 0;
            err->column = v ? v->ov.column : 0;
            snprintf(err->message, sizeof err->message, "%.120s: %.130s", where, msg);
            rc = -1;
        }
    }
    free(ov);
    free(text);
    return rc;
}

static int read_whole_file(const char *path, char **text, size_t *len, dp_error_t *err)
{
    *text = dp_file_read_all(path, MAX_SPEC_BYTES, len);
    if (*text)
        return 0;
    if (errno == EFBIG)
        snprintf(err->message, sizeof err->message, "larger than 4 MiB, not a spec");
    else
        snprintf(err->message, sizeof err->message, "cannot open: %s", strerror(errno));
    return -1;
}

dp_sweep_t *dp_sweep_load(const char *spec_path, dp_error_t *err)
{
    return dp_sweep_load_ex(spec_path, 0, err);
}

dp_sweep_t *dp_sweep_load_ex(const char *spec_path, unsigned flags, dp_error_t *err)
{
    dp_error_t scratch;
    if (!err)
        err = &scratch;
    memset(err, 0, sizeof *err);
    snprintf(err->file, sizeof err->file, "%s", spec_path);
    dp_sweep_t *sw = calloc(1, sizeof *sw);
    if (!sw) {
        snprintf(err->message, sizeof err->message, "out of memory");
        return NULL;
    }
    snprintf(sw->spec, sizeof sw->spec, "%s", spec_path);
    dp_config_default(&sw->base);
    if (read_whole_file(spec_path, &sw->text, &sw->len, err) != 0) {
        dp_sweep_free(sw);
        return NULL;
    }
    spec_t S = {spec_path, sw->text, sw->len, NULL, 0, NULL, 0, err};
    int rc = 0;
    S.line_start = malloc((sw->len + 2) * sizeof *S.line_start);
    if (!S.line_start) {
        snprintf(err->message, sizeof err->message, "out of memory");
        rc = -1;
    } else {
        S.line_start[S.n_lines++] = 0;
        for (size_t i = 0; i < sw->len; i++)
            if (sw->text[i] == '\n')
                S.line_start[S.n_lines++] = i + 1;
        dp_num_locale_t guard;
        rc = dp_num_locale_enter(&guard) ? fail(&S, 0, 0, "cannot create the C locale") : 0;
        if (rc == 0) {
            rc = read_events(&S);
            if (rc == 0)
                rc = read_spec(&S, sw);
            /* Inside the C locale: a sampled point's lists are written with '.' decimals. */
            if (rc == 0)
                rc = merge_points(sw, !(flags & DP_SWEEP_LOAD_UNCHECKED), err);
            dp_num_locale_leave(&guard);
        }
    }
    for (size_t i = 0; i < S.n; i++)
        yaml_event_delete(&S.ev[i]);
    free(S.ev);
    free(S.line_start);
    if (rc != 0) {
        dp_sweep_free(sw);
        return NULL;
    }
    return sw;
}

void dp_sweep_free(dp_sweep_t *sw)
{
    if (!sw)
        return;
    for (size_t i = 0; i < sw->n_set; i++)
        free(sw->set[i].label);
    for (size_t a = 0; a < sw->n_axes; a++) {
        for (size_t v = 0; v < sw->axes[a].n; v++)
            free(sw->axes[a].v[v].label);
        free(sw->axes[a].v);
    }
    free(sw->points);
    free(sw->text);
    free(sw);
}

dp_sweep_method_t dp_sweep_method(const dp_sweep_t *s)
{
    return s->method;
}

dp_sweep_keep_t dp_sweep_keep(const dp_sweep_t *s)
{
    return s->keep;
}

bool dp_sweep_keep_given(const dp_sweep_t *s)
{
    return s->keep_given;
}

size_t dp_sweep_n_points(const dp_sweep_t *s)
{
    return s->n_points;
}

size_t dp_sweep_n_axes(const dp_sweep_t *s)
{
    return s->n_axes;
}

const char *dp_sweep_axis_key(const dp_sweep_t *s, size_t axis)
{
    return s->axes[axis].key;
}

size_t dp_sweep_axis_size(const dp_sweep_t *s, size_t axis)
{
    return s->axes[axis].n;
}

const char *dp_sweep_axis_label(const dp_sweep_t *s, size_t axis, size_t value)
{
    return s->axes[axis].v[value].label;
}

bool dp_sweep_axis_number(const dp_sweep_t *s, size_t axis, size_t value, double *x)
{
    const dp_sweep_axis_t *ax = &s->axes[axis];
    for (size_t v = 0; v < ax->n; v++)
        if (!ax->v[v].is_number)
            return false;
    *x = ax->v[value].number;
    return true;
}

size_t dp_sweep_point_value(const dp_sweep_t *s, size_t point, size_t axis)
{
    if (s->method != DP_SWEEP_GRID)
        return point;
    /* Row-major: the last axis varies fastest. */
    size_t stride = 1;
    for (size_t a = s->n_axes; a-- > axis + 1;)
        stride *= s->axes[a].n;
    return (point / stride) % s->axes[axis].n;
}

const dp_config_t *dp_sweep_point_config(const dp_sweep_t *s, size_t point)
{
    return &s->points[point];
}
