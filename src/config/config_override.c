/* Overrides of single keys (`cerebellum.k_noi: 0.5`): the loader run on the value's own text under its dotted key. */
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

#include "config_schema.h"
#include "dacpaint/config.h"
#include "dacpaint/num.h"

#define MAX_KEY_PARTS 8
#define MAX_KEY_LEN 128
/* The value is parsed at its own line and column (padding before it); bound what a caller may ask for. */
#define MAX_PADDED_BYTES (16L * 1024 * 1024)

typedef struct {
    yaml_event_t *ev;
    size_t n, cap;
} events_t;

static void events_free(events_t *q)
{
    for (size_t i = 0; i < q->n; i++)
        yaml_event_delete(&q->ev[i]);
    free(q->ev);
    memset(q, 0, sizeof *q);
}

/* Appends *e (taken over; deleted on failure). 0, or -1 when out of memory. */
static int events_push(events_t *q, yaml_event_t *e)
{
    if (q->n == q->cap) {
        size_t ncap = q->cap ? 2 * q->cap : 32;
        yaml_event_t *nev = realloc(q->ev, ncap * sizeof *nev);
        if (!nev) {
            yaml_event_delete(e);
            return -1;
        }
        q->ev = nev;
        q->cap = ncap;
    }
    q->ev[q->n++] = *e;
    return 0;
}

static yaml_mark_t mark0(dp_cfg_mark_t m)
{
    yaml_mark_t y = {0, m.line ? m.line - 1 : 0, m.column ? m.column - 1 : 0};
    return y;
}

/* A synthetic event (stream, document, map start or end, key scalar) placed at m. */
static int push_synthetic(events_t *q, yaml_event_type_t type, const char *scalar, dp_cfg_mark_t m)
{
    yaml_event_t e;
    int ok = 0;
    switch (type) {
    case YAML_STREAM_START_EVENT:
        ok = yaml_stream_start_event_initialize(&e, YAML_UTF8_ENCODING);
        break;
    case YAML_STREAM_END_EVENT:
        ok = yaml_stream_end_event_initialize(&e);
        break;
    case YAML_DOCUMENT_START_EVENT:
        ok = yaml_document_start_event_initialize(&e, NULL, NULL, NULL, 1);
        break;
    case YAML_DOCUMENT_END_EVENT:
        ok = yaml_document_end_event_initialize(&e, 1);
        break;
    case YAML_MAPPING_START_EVENT:
        ok = yaml_mapping_start_event_initialize(&e, NULL, NULL, 1, YAML_BLOCK_MAPPING_STYLE);
        break;
    case YAML_MAPPING_END_EVENT:
        ok = yaml_mapping_end_event_initialize(&e);
        break;
    default:
        ok = yaml_scalar_event_initialize(&e, NULL, NULL, (const yaml_char_t *)scalar, (int)strlen(scalar), 1, 1,
                                          YAML_PLAIN_SCALAR_STYLE);
        break;
    }
    if (!ok)
        return -1;
    e.start_mark = e.end_mark = mark0(m);
    return events_push(q, &e);
}

/* Splits "a.b.c" into names of [A-Za-z0-9_]+. Returns the count, or 0 when the key is not such a path. */
static size_t split_key(const char *key, char parts[MAX_KEY_PARTS][MAX_KEY_LEN])
{
    size_t n = 0, len = 0;
    for (const char *p = key;; p++) {
        if (*p == '.' || *p == '\0') {
            if (len == 0 || n == MAX_KEY_PARTS)
                return 0;
            parts[n++][len] = '\0';
            len = 0;
            if (*p == '\0')
                return n;
            continue;
        }
        char c = *p;
        bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
        if (!ok || len + 1 >= MAX_KEY_LEN)
            return 0;
        parts[n][len++] = c;
    }
}

/*
 * The value's own events: its text parsed where it stands in the file (after line - 1 newlines and
 * column - 1 spaces), so that libyaml's marks, and block indentation, are the file's.
 */
static int parse_value(events_t *q, const dp_config_override_t *o, dp_cfg_mark_t at, dp_cfg_errctx_t *e)
{
    size_t pad = (size_t)(at.line - 1) + (size_t)(at.column - 1);
    if (at.line > (unsigned long)MAX_PADDED_BYTES || at.column > (unsigned long)MAX_PADDED_BYTES ||
        o->len > (size_t)MAX_PADDED_BYTES || pad + o->len > (size_t)MAX_PADDED_BYTES)
        return dp_cfg_fail(e, at, "%s: the value is too large, or placed too far into its file", o->key);
    char *text = malloc(pad + o->len + 1);
    if (!text)
        return dp_cfg_fail(e, at, "out of memory");
    memset(text, '\n', at.line - 1);
    memset(text + at.line - 1, ' ', at.column - 1);
    if (o->len)
        memcpy(text + pad, o->value, o->len);
    size_t len = pad + o->len;
    yaml_parser_t p;
    if (!yaml_parser_initialize(&p)) {
        free(text);
        return dp_cfg_fail(e, at, "out of memory");
    }
    yaml_parser_set_input_string(&p, (const unsigned char *)text, len);
    int rc = 0, docs = 0;
    for (;;) {
        yaml_event_t ev;
        if (!yaml_parser_parse(&p, &ev)) {
            rc = dp_cfg_syntax_error(e, &p, text, len);
            break;
        }
        yaml_event_type_t t = ev.type;
        if (t == YAML_STREAM_END_EVENT) {
            yaml_event_delete(&ev);
            break;
        }
        if (t == YAML_DOCUMENT_START_EVENT && ++docs > 1) {
            dp_cfg_mark_t m = {ev.start_mark.line + 1, ev.start_mark.column + 1};
            yaml_event_delete(&ev);
            rc = dp_cfg_fail(e, m, "%s: the value must be one YAML node, a second document starts here", o->key);
            break;
        }
        if (t == YAML_STREAM_START_EVENT || t == YAML_DOCUMENT_START_EVENT || t == YAML_DOCUMENT_END_EVENT) {
            yaml_event_delete(&ev);
            continue;
        }
        if (events_push(q, &ev)) {
            rc = dp_cfg_fail(e, at, "out of memory");
            break;
        }
    }
    yaml_parser_delete(&p);
    free(text);
    if (rc == 0 && docs == 0) {
        /* No text at all: the empty value, which the loader reports as such. */
        yaml_event_t ev;
        if (!yaml_scalar_event_initialize(&ev, NULL, NULL, (const yaml_char_t *)"", 0, 1, 1, YAML_PLAIN_SCALAR_STYLE) ||
            (ev.start_mark = ev.end_mark = mark0(at), events_push(q, &ev)))
            rc = dp_cfg_fail(e, at, "out of memory");
    }
    return rc;
}

static bool same_mark(dp_cfg_mark_t a, dp_cfg_mark_t b)
{
    return a.line == b.line && a.column == b.column;
}

/* One override on top of *cfg; the marks of what it gave are merged into *all. */
static int apply_one(dp_config_t *cfg, dp_cfg_marks_t *all, const dp_config_override_t *o, dp_cfg_errctx_t *e)
{
    dp_cfg_mark_t at = {o->line ? o->line : 1, o->line ? (o->column ? o->column : 1) : 1};
    dp_cfg_mark_t key_at = o->key_line ? (dp_cfg_mark_t){o->key_line, o->key_column ? o->key_column : 1} : at;
    char parts[MAX_KEY_PARTS][MAX_KEY_LEN];
    size_t np = o->key ? split_key(o->key, parts) : 0;
    if (np == 0)
        return dp_cfg_fail(e, key_at, "'%.60s' is not a key (names of letters, digits and _ joined by dots)",
                           o->key ? o->key : "");
    events_t q = {0};
    int rc = 0;
    rc = push_synthetic(&q, YAML_STREAM_START_EVENT, NULL, at) ||
         push_synthetic(&q, YAML_DOCUMENT_START_EVENT, NULL, at);
    for (size_t i = 0; rc == 0 && i < np; i++)
        rc = push_synthetic(&q, YAML_MAPPING_START_EVENT, NULL, key_at) ||
             push_synthetic(&q, YAML_SCALAR_EVENT, parts[i], key_at);
    if (rc) {
        events_free(&q);
        return dp_cfg_fail(e, at, "out of memory");
    }
    if (parse_value(&q, o, at, e)) {
        events_free(&q);
        return -1;
    }
    for (size_t i = 0; rc == 0 && i < np; i++)
        rc = push_synthetic(&q, YAML_MAPPING_END_EVENT, NULL, at);
    if (rc == 0)
        rc = push_synthetic(&q, YAML_DOCUMENT_END_EVENT, NULL, at) ||
             push_synthetic(&q, YAML_STREAM_END_EVENT, NULL, at);
    if (rc) {
        events_free(&q);
        return dp_cfg_fail(e, at, "out of memory");
    }
    dp_cfg_marks_t *m = calloc(1, sizeof *m);
    if (!m) {
        events_free(&q);
        return dp_cfg_fail(e, at, "out of memory");
    }
    rc = dp_cfg_load_events(cfg, m, q.ev, q.n, e);
    events_free(&q);
    if (rc == 0) {
        /* What the dotted key set is located at its value: later checks point there, not at the key. */
        for (int k = 0; k < DP_CFG_N_KEYS; k++) {
            if (m->key[k].line == 0)
                continue;
            all->key[k] = same_mark(m->key[k], key_at) ? at : m->key[k];
        }
        if (m->key[DP_CFG_KEY_SHAPE].line)
            all->shape[0] = m->shape[0];
        if (m->key[DP_CFG_KEY_SWITCH_SHAPE].line)
            all->shape[1] = m->shape[1];
        if (m->key[DP_CFG_KEY_TAU_DECAY].line || m->key[DP_CFG_KEY_REPLICAS].line)
            memcpy(all->tau_decay, m->tau_decay, sizeof all->tau_decay);
        if (m->key[DP_CFG_KEY_TAU_RISE].line || m->key[DP_CFG_KEY_TAU_RISE_RATIO].line)
            memcpy(all->tau_rise, m->tau_rise, sizeof all->tau_rise);
    }
    free(m);
    return rc;
}

int dp_config_override(dp_config_t *cfg, const dp_config_override_t *ov, size_t n, const char *file,
                       dp_error_t *err)
{
    dp_error_t scratch;
    if (!err)
        err = &scratch;
    memset(err, 0, sizeof *err);
    dp_cfg_errctx_t e = {file ? file : "override", err};
    dp_num_locale_t guard;
    if (dp_num_locale_enter(&guard))
        return dp_cfg_fail(&e, (dp_cfg_mark_t){0, 0}, "cannot create the C locale");
    dp_config_t *work = malloc(sizeof *work);
    dp_cfg_marks_t *marks = calloc(1, sizeof *marks);
    int rc = 0;
    if (!work || !marks) {
        rc = dp_cfg_fail(&e, (dp_cfg_mark_t){0, 0}, "out of memory");
    } else {
        *work = *cfg;
        for (size_t i = 0; rc == 0 && i < n; i++)
            rc = apply_one(work, marks, &ov[i], &e);
        if (rc == 0)
            rc = dp_cfg_check(work, marks, &e);
        if (rc == 0)
            *cfg = *work;
    }
    free(work);
    free(marks);
    dp_num_locale_leave(&guard);
    return rc;
}
