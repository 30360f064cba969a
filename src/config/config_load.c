/* The YAML loader: libyaml events walked against the key table, every error with file:line:column. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

#include "config_schema.h"
#include "dacpaint/config.h"
#include "dacpaint/file_read.h"
#include "dacpaint/num.h"

/* A config is a few kB; anything much larger is not one (and would only cost memory). */
#define MAX_FILE_BYTES (16L * 1024 * 1024)
/* Keys per section or shape map, an upper bound for the loader's small tables. */
#define MAX_SECTION_KEYS 16

typedef struct {
    yaml_parser_t parser;
    yaml_event_t ev; /* the current event, valid when have_ev */
    bool have_ev;
    const char *text;
    size_t len;
    /* dp_cfg_load_events: events replayed from the caller's list instead of parsed (not owned) */
    const yaml_event_t *queue;
    size_t queue_n, queue_i;
    dp_cfg_errctx_t ectx;
    dp_config_t work; /* copied to the caller's struct only when everything passed */
    dp_cfg_marks_t marks;
    /* cerebellum lists, resolved once the whole document is read (replicas may come after them) */
    size_t n_decay, n_rise;
    double decay[DP_CONFIG_MAX_REPLICAS], rise[DP_CONFIG_MAX_REPLICAS];
    double ratio;
} loader_t;

static dp_cfg_mark_t mark_of(yaml_mark_t m)
{
    return (dp_cfg_mark_t){(unsigned long)m.line + 1, (unsigned long)m.column + 1};
}

static dp_cfg_mark_t here(const loader_t *L)
{
    return mark_of(L->ev.start_mark);
}

#define FAIL(L, where, ...) dp_cfg_fail(&(L)->ectx, (where), __VA_ARGS__)

/* The reader reports a byte offset, not a mark: count lines and UTF-8 characters up to it. */
static dp_cfg_mark_t mark_of_offset(const char *text, size_t len, size_t offset)
{
    dp_cfg_mark_t m = {1, 1};
    for (size_t i = 0; i < offset && i < len; i++) {
        unsigned char c = (unsigned char)text[i];
        if (c == '\n') {
            m.line++;
            m.column = 1;
        } else if ((c & 0xC0) != 0x80) {
            m.column++;
        }
    }
    return m;
}

int dp_cfg_syntax_error(dp_cfg_errctx_t *e, const yaml_parser_t *p, const char *text, size_t len)
{
    switch (p->error) {
    case YAML_MEMORY_ERROR:
        return dp_cfg_fail(e, ((dp_cfg_mark_t){0, 0}), "out of memory while parsing");
    case YAML_READER_ERROR:
        return dp_cfg_fail(e, mark_of_offset(text, len, p->problem_offset), "invalid input: %s",
                           p->problem ? p->problem : "unreadable text");
    default:
        if (p->context) {
            dp_cfg_mark_t from = mark_of(p->context_mark);
            return dp_cfg_fail(e, mark_of(p->problem_mark), "YAML syntax error: %s (from %lu:%lu): %s", p->context,
                               from.line, from.column, p->problem ? p->problem : "");
        }
        return dp_cfg_fail(e, mark_of(p->problem_mark), "YAML syntax error: %s", p->problem ? p->problem : "unknown");
    }
}

static int syntax_error(loader_t *L)
{
    return dp_cfg_syntax_error(&L->ectx, &L->parser, L->text, L->len);
}

/* Moves to the next event; refuses aliases, anchors and tags as soon as they appear. */
static int next_event(loader_t *L)
{
    if (L->have_ev) {
        yaml_event_delete(&L->ev);
        L->have_ev = false;
    }
    if (L->queue) {
        if (L->queue_i >= L->queue_n)
            return FAIL(L, ((dp_cfg_mark_t){0, 0}), "unexpected end of the document");
        L->ev = L->queue[L->queue_i++];
    } else {
        if (!yaml_parser_parse(&L->parser, &L->ev))
            return syntax_error(L);
        L->have_ev = true;
    }
    const yaml_event_t *e = &L->ev;
    const yaml_char_t *anchor = NULL, *tag = NULL;
    switch (e->type) {
    case YAML_ALIAS_EVENT:
        return FAIL(L, here(L), "aliases (*%.40s) are not allowed", (const char *)e->data.alias.anchor);
    case YAML_SCALAR_EVENT:
        anchor = e->data.scalar.anchor;
        tag = e->data.scalar.tag;
        break;
    case YAML_SEQUENCE_START_EVENT:
        anchor = e->data.sequence_start.anchor;
        tag = e->data.sequence_start.tag;
        break;
    case YAML_MAPPING_START_EVENT:
        anchor = e->data.mapping_start.anchor;
        tag = e->data.mapping_start.tag;
        break;
    default:
        return 0;
    }
    if (anchor)
        return FAIL(L, here(L), "anchors (&%.40s) are not allowed", (const char *)anchor);
    if (tag)
        return FAIL(L, here(L), "tags (%.40s) are not allowed", (const char *)tag);
    return 0;
}

static bool is_null_scalar(const yaml_event_t *e)
{
    if (e->type != YAML_SCALAR_EVENT || e->data.scalar.style != YAML_PLAIN_SCALAR_STYLE)
        return false;
    const char *v = (const char *)e->data.scalar.value;
    return e->data.scalar.length == 0 || strcmp(v, "~") == 0 || strcmp(v, "null") == 0 || strcmp(v, "Null") == 0 ||
           strcmp(v, "NULL") == 0;
}

/* What the current node is, for "expected X, got Y". */
static const char *describe(const loader_t *L, char *buf, size_t n)
{
    const yaml_event_t *e = &L->ev;
    switch (e->type) {
    case YAML_MAPPING_START_EVENT:
        return "a map";
    case YAML_SEQUENCE_START_EVENT:
        return "a list";
    case YAML_SCALAR_EVENT:
        if (is_null_scalar(e))
            return "an empty value";
        if (e->data.scalar.style != YAML_PLAIN_SCALAR_STYLE)
            snprintf(buf, n, "the quoted string \"%.40s\"", (const char *)e->data.scalar.value);
        else
            snprintf(buf, n, "'%.40s'", (const char *)e->data.scalar.value);
        return buf;
    default:
        return "nothing";
    }
}

static int wrong_type(loader_t *L, const char *path, const char *expected)
{
    char buf[96];
    return FAIL(L, here(L), "%s: expected %s, got %s", path, expected, describe(L, buf, sizeof buf));
}

static int expect_map(loader_t *L, const char *path)
{
    return L->ev.type == YAML_MAPPING_START_EVENT ? 0 : wrong_type(L, path, "a map");
}

static int expect_list(loader_t *L, const char *path, const char *of)
{
    return L->ev.type == YAML_SEQUENCE_START_EVENT ? 0 : wrong_type(L, path, of);
}

/*
 * The next key of the map whose start is the current event: 1 with *index set and the current
 * event on the key's value, 0 at the end of the map, -1 on error. seen[] (n entries, zeroed by the
 * caller) keeps where each key was given, so that duplicates, which libyaml lets pass, are refused.
 */
static int next_key(loader_t *L, const char *path, const char *const *names, size_t n, dp_cfg_mark_t *seen,
                    size_t *index)
{
    if (next_event(L))
        return -1;
    if (L->ev.type == YAML_MAPPING_END_EVENT)
        return 0;
    if (L->ev.type != YAML_SCALAR_EVENT) {
        char buf[96];
        return FAIL(L, here(L), "%s: keys must be names, got %s", path, describe(L, buf, sizeof buf));
    }
    const char *key = (const char *)L->ev.data.scalar.value;
    size_t klen = L->ev.data.scalar.length;
    size_t i = 0;
    while (i < n && !(strlen(names[i]) == klen && memcmp(names[i], key, klen) == 0))
        i++;
    if (i == n) {
        if (path[0] == '\0')
            return FAIL(L, here(L), "unknown section '%.60s'", key);
        return FAIL(L, here(L), "unknown key '%.60s' in %s", key, path);
    }
    if (seen[i].line != 0)
        return FAIL(L, here(L), "duplicate key '%s'%s%s (first given at line %lu)", names[i], path[0] ? " in " : "",
                    path, seen[i].line);
    seen[i] = here(L);
    *index = i;
    if (next_event(L))
        return -1;
    return 1;
}

/* Integer fields only; doubles go through read_double. */
static int read_integer(loader_t *L, const char *path, const dp_cfg_range_t *r, long long *out)
{
    if (L->ev.type != YAML_SCALAR_EVENT || L->ev.data.scalar.style != YAML_PLAIN_SCALAR_STYLE || is_null_scalar(&L->ev))
        return wrong_type(L, path, "an integer");
    const char *s = (const char *)L->ev.data.scalar.value;
    long long v = 0;
    switch (dp_num_parse_integer(s, L->ev.data.scalar.length, &v)) {
    case DP_NUM_OK:
        break;
    case DP_NUM_OVERFLOW: {
        char range[64];
        dp_cfg_range_text(r, range, sizeof range);
        return FAIL(L, here(L), "%s: %.40s is out of range %s", path, s, range);
    }
    default:
        return FAIL(L, here(L), "%s: expected an integer (decimal digits only), got '%.40s'", path, s);
    }
    if (!dp_cfg_in_range(r, (double)v)) {
        char range[64];
        dp_cfg_range_text(r, range, sizeof range);
        return FAIL(L, here(L), "%s: %lld is out of range %s", path, v, range);
    }
    *out = v;
    return 0;
}

static int read_double(loader_t *L, const char *path, const dp_cfg_range_t *r, double *out)
{
    if (L->ev.type != YAML_SCALAR_EVENT || L->ev.data.scalar.style != YAML_PLAIN_SCALAR_STYLE || is_null_scalar(&L->ev))
        return wrong_type(L, path, "a number");
    const char *s = (const char *)L->ev.data.scalar.value;
    double v = 0.0;
    char range[64];
    dp_cfg_range_text(r, range, sizeof range);
    switch (dp_num_parse_double(s, L->ev.data.scalar.length, &v)) {
    case DP_NUM_OK:
        break;
    case DP_NUM_OVERFLOW:
        return FAIL(L, here(L), "%s: %.40s is out of range %s", path, s, range);
    default:
        return FAIL(L, here(L), "%s: expected a number, got '%.40s'", path, s);
    }
    if (!dp_cfg_in_range(r, v))
        return FAIL(L, here(L), "%s: %.40s is out of range %s", path, s, range);
    *out = v;
    return 0;
}

/* YAML 1.2's core booleans, plain: true or false (not yes/no/on/off, which 1.1 also read as booleans). */
static int read_bool(loader_t *L, const char *path, bool *out)
{
    if (L->ev.type != YAML_SCALAR_EVENT || L->ev.data.scalar.style != YAML_PLAIN_SCALAR_STYLE)
        return wrong_type(L, path, "true or false");
    const char *s = (const char *)L->ev.data.scalar.value;
    if (!strcmp(s, "true") || !strcmp(s, "false")) {
        *out = s[0] == 't';
        return 0;
    }
    return FAIL(L, here(L), "%s: expected true or false, got '%.40s'", path, s);
}

/* A numeric value of a table field (or one element of it) stored through its kind. */
static int read_field_value(loader_t *L, const dp_cfg_field_t *f, const char *path, size_t i)
{
    char *base = (char *)&L->work + f->offset;
    if (f->kind == DP_CFG_BOOL)
        return read_bool(L, path, &((bool *)(void *)base)[i]);
    if (f->kind == DP_CFG_DOUBLE)
        return read_double(L, path, &f->range, &((double *)(void *)base)[i]);
    long long v = 0;
    if (read_integer(L, path, &f->range, &v))
        return -1;
    if (f->kind == DP_CFG_LONG)
        ((long *)(void *)base)[i] = (long)v;
    else if (f->kind == DP_CFG_ULONG)
        ((unsigned long *)(void *)base)[i] = (unsigned long)v;
    else
        ((int *)(void *)base)[i] = (int)v;
    return 0;
}

/*
 * The next item of the list whose start is the current event: 1 with the current event on the
 * item and sub = "path[n]" (for messages), 0 at the end of the list, -1 on error.
 */
static int next_item(loader_t *L, const char *path, size_t n, char *sub, size_t sub_len)
{
    if (next_event(L))
        return -1;
    if (L->ev.type == YAML_SEQUENCE_END_EVENT)
        return 0;
    snprintf(sub, sub_len, "%.70s[%zu]", path, n);
    return 1;
}

/*
 * A list of doubles, each in r, stored up to cap; *count is the full length, so that a caller can
 * say "expected 2, got 3". elem_marks (cap entries) may be NULL.
 */
static int read_double_list(loader_t *L, const char *path, const dp_cfg_range_t *r, double *out, size_t cap,
                            size_t *count, dp_cfg_mark_t *elem_marks)
{
    if (expect_list(L, path, "a list of numbers"))
        return -1;
    size_t n = 0;
    char sub[96];
    int more;
    while ((more = next_item(L, path, n, sub, sizeof sub)) == 1) {
        double v;
        if (read_double(L, sub, r, &v))
            return -1;
        if (n < cap) {
            out[n] = v;
            if (elem_marks)
                elem_marks[n] = here(L);
        }
        n++;
    }
    if (more < 0)
        return -1;
    *count = n;
    return 0;
}

/* A point [x, y] of coordinates; of names what was expected, for a value that is not a list. */
static int read_point(loader_t *L, const char *path, const char *of, double out[2])
{
    dp_cfg_mark_t at = here(L);
    size_t k = 0;
    if (expect_list(L, path, of) || read_double_list(L, path, &dp_cfg_range_coord, out, 2, &k, NULL))
        return -1;
    if (k != 2)
        return FAIL(L, at, "%s: expected 2 values, got %zu", path, k);
    return 0;
}

static int read_field(loader_t *L, const dp_cfg_field_t *f, const char *path)
{
    if (f->count == 1)
        return read_field_value(L, f, path, 0);
    if (expect_list(L, path, "a list"))
        return -1;
    dp_cfg_mark_t list_mark = here(L);
    size_t n = 0;
    char sub[96];
    int more;
    while ((more = next_item(L, path, n, sub, sizeof sub)) == 1) {
        if (n < f->count) {
            if (read_field_value(L, f, sub, n))
                return -1;
        } else {
            /* Past the end: still a wrong type is reported as such, before the length. */
            double unused;
            long long unused_int;
            dp_cfg_range_t any = {-1e308, 1e308, false, false};
            if (f->kind == DP_CFG_DOUBLE ? read_double(L, sub, &any, &unused) : read_integer(L, sub, &any, &unused_int))
                return -1;
        }
        n++;
    }
    if (more < 0)
        return -1;
    if (n != f->count)
        return FAIL(L, list_mark, "%s: expected %zu values, got %zu", path, f->count, n);
    return 0;
}

static int read_string(loader_t *L, const char *path, const char **out)
{
    if (L->ev.type != YAML_SCALAR_EVENT || is_null_scalar(&L->ev))
        return wrong_type(L, path, "a name");
    *out = (const char *)L->ev.data.scalar.value;
    return 0;
}

static int read_cs_source(loader_t *L, const char *path)
{
    const char *s = NULL;
    if (read_string(L, path, &s))
        return -1;
    if (strcmp(s, "geometry") == 0)
        L->work.cs_source = DP_CONFIG_CS_GEOMETRY;
    else if (strcmp(s, "camera") == 0)
        L->work.cs_source = DP_CONFIG_CS_CAMERA;
    else
        return FAIL(L, here(L), "%s: unknown source '%.40s' (geometry or camera)", path, s);
    return 0;
}

static int read_teacher_model(loader_t *L, const char *path)
{
    const char *s = NULL;
    if (read_string(L, path, &s))
        return -1;
    if (strcmp(s, "step") == 0)
        L->work.teacher_model = DP_CONFIG_TEACHER_STEP;
    else if (strcmp(s, "person") == 0)
        L->work.teacher_model = DP_CONFIG_TEACHER_PERSON;
    else
        return FAIL(L, here(L), "%s: unknown model '%.40s' (step or person)", path, s);
    return 0;
}

static int read_response(loader_t *L, const char *path)
{
    const char *s = NULL;
    if (read_string(L, path, &s))
        return -1;
    if (strcmp(s, "home") == 0)
        L->work.response_correct = false;
    else if (strcmp(s, "correct") == 0)
        L->work.response_correct = true;
    else
        return FAIL(L, here(L), "%s: unknown response '%.40s' (home or correct)", path, s);
    return 0;
}

static int read_conditions(loader_t *L, const char *path)
{
    if (expect_list(L, path, "a list of conditions (reactive, adaptive)"))
        return -1;
    dp_cfg_mark_t list_mark = here(L);
    bool reactive = false, adaptive = false;
    for (size_t n = 0;; n++) {
        if (next_event(L))
            return -1;
        if (L->ev.type == YAML_SEQUENCE_END_EVENT)
            break;
        char sub[96];
        snprintf(sub, sizeof sub, "%.70s[%zu]", path, n);
        const char *s = NULL;
        if (read_string(L, sub, &s))
            return -1;
        bool *slot = strcmp(s, "reactive") == 0 ? &reactive : strcmp(s, "adaptive") == 0 ? &adaptive : NULL;
        if (!slot)
            return FAIL(L, here(L), "%s: unknown condition '%.40s' (reactive or adaptive)", sub, s);
        if (*slot)
            return FAIL(L, here(L), "%s: '%s' is listed twice", sub, s);
        *slot = true;
    }
    if (!reactive && !adaptive)
        return FAIL(L, list_mark, "%s: needs at least one condition (reactive, adaptive)", path);
    L->work.run_reactive = reactive;
    L->work.run_adaptive = adaptive;
    return 0;
}

static int read_vertices(loader_t *L, const char *path, double out[DP_SHAPE_MAX_VERTICES][2], size_t *count,
                         dp_cfg_mark_t *elem_marks)
{
    if (expect_list(L, path, "a list of [x, y] points"))
        return -1;
    dp_cfg_mark_t list_mark = here(L);
    size_t n = 0;
    char sub[96];
    int more;
    while ((more = next_item(L, path, n, sub, sizeof sub)) == 1) {
        dp_cfg_mark_t at = here(L);
        double xy[2];
        if (read_point(L, sub, "an [x, y] point", xy))
            return -1;
        if (n < DP_SHAPE_MAX_VERTICES) {
            out[n][0] = xy[0];
            out[n][1] = xy[1];
            elem_marks[n] = at;
        }
        n++;
    }
    if (more < 0)
        return -1;
    if (n < 3 || n > DP_SHAPE_MAX_VERTICES)
        return FAIL(L, list_mark, "%s: a polygon needs 3 to %d vertices, got %zu", path, DP_SHAPE_MAX_VERTICES, n);
    *count = n;
    return 0;
}

/*
 * A shape map on top of *shape. Key order is free, so the type is known only at the end of the
 * map; then the keys given are checked against it (a square has no vertices, a polygon no size).
 */
static int read_shape(loader_t *L, const char *path, dp_shape_def_t *shape, dp_cfg_shape_marks_t *m)
{
    enum { K_TYPE, K_CENTER, K_SIZE, K_VERTICES, K_N };
    static const char *const names[K_N] = {"type", "center", "size", "vertices"};
    if (expect_map(L, path))
        return -1;
    memset(m, 0, sizeof *m);
    m->map = here(L);
    dp_shape_def_t s = *shape;
    double verts[DP_SHAPE_MAX_VERTICES][2];
    size_t n_verts = 0;
    dp_cfg_mark_t seen[K_N] = {{0, 0}};
    size_t i;
    int r;
    char sub[96];
    while ((r = next_key(L, path, names, K_N, seen, &i)) == 1) {
        snprintf(sub, sizeof sub, "%.70s.%.20s", path, names[i]);
        if (i == K_TYPE) {
            const char *t = NULL;
            if (read_string(L, sub, &t))
                return -1;
            if (dp_shape_type_parse(t, &s.type) != 0)
                return FAIL(L, here(L), "%s: unknown shape type '%.40s' (square, circle or polygon)", sub, t);
        } else if (i == K_CENTER) {
            if (read_point(L, sub, "a list of numbers", s.center))
                return -1;
        } else if (i == K_SIZE) {
            if (read_double(L, sub, &dp_cfg_range_size, &s.size))
                return -1;
        } else {
            if (read_vertices(L, sub, verts, &n_verts, m->vertex))
                return -1;
        }
    }
    if (r < 0)
        return -1;
    m->type = seen[K_TYPE];
    m->center = seen[K_CENTER];
    m->size = seen[K_SIZE];
    m->vertices = seen[K_VERTICES];

    if (s.type == DP_SHAPE_POLYGON) {
        for (int k = K_CENTER; k <= K_SIZE; k++)
            if (seen[k].line)
                return FAIL(L, seen[k], "%s.%s: a polygon is given by its vertices only", path, names[k]);
        if (seen[K_VERTICES].line) {
            memset(s.vertices, 0, sizeof s.vertices);
            memcpy(s.vertices, verts, n_verts * sizeof verts[0]);
            s.n_vertices = n_verts;
        } else if (s.n_vertices < 3) {
            return FAIL(L, m->map, "%s: a polygon needs 'vertices'", path);
        }
    } else {
        if (seen[K_VERTICES].line)
            return FAIL(L, seen[K_VERTICES], "%s.vertices: only a polygon has vertices (this is a %s)", path,
                        dp_shape_type_name(s.type));
        memset(s.vertices, 0, sizeof s.vertices);
        s.n_vertices = 0;
    }
    if (dp_cfg_check_shape(&s, path, m, &L->ectx))
        return -1;
    *shape = s;
    return 0;
}

static int read_switch(loader_t *L, const char *path)
{
    enum { K_AT, K_SHAPE, K_HOME, K_N };
    static const char *const names[K_N] = {"at", "shape", "home"};
    if (expect_map(L, path))
        return -1;
    dp_cfg_mark_t map_mark = here(L);
    dp_cfg_mark_t seen[K_N] = {{0, 0}};
    size_t i;
    int r;
    while ((r = next_key(L, path, names, K_N, seen, &i)) == 1) {
        if (i == K_AT) {
            long long v = 0;
            if (read_integer(L, "experiment.switch.at", &dp_cfg_range_iteration, &v))
                return -1;
            L->work.switch_at = (long)v;
            L->marks.key[DP_CFG_KEY_SWITCH_AT] = seen[K_AT];
        } else if (i == K_HOME) {
            L->marks.key[DP_CFG_KEY_SWITCH_HOME] = seen[K_HOME];
            if (read_point(L, "experiment.switch.home", "a list of numbers", L->work.switch_home))
                return -1;
            L->work.has_switch_home = true;
        } else {
            L->marks.key[DP_CFG_KEY_SWITCH_SHAPE] = seen[K_SHAPE];
            if (read_shape(L, "experiment.switch.shape", &L->work.switch_shape, &L->marks.shape[1]))
                return -1;
        }
    }
    if (r < 0)
        return -1;
    /* A switch already in the config (a base, then an override of one of its keys) needs no repeat. */
    for (int k = 0; k < K_HOME && !L->work.has_switch; k++)
        if (!seen[k].line)
            return FAIL(L, map_mark, "%s: needs '%s' (the switch is {at: iteration, shape: {...}, home: [x, y]})", path,
                        names[k]);
    L->work.has_switch = true;
    return 0;
}

static int read_section(loader_t *L, const char *section)
{
    const char *names[MAX_SECTION_KEYS];
    const dp_cfg_field_t *fields[MAX_SECTION_KEYS];
    size_t n = 0;
    for (size_t i = 0; i < dp_cfg_n_fields && n < MAX_SECTION_KEYS; i++) {
        if (strcmp(dp_cfg_fields[i].section, section) == 0) {
            names[n] = dp_cfg_fields[i].name;
            fields[n] = &dp_cfg_fields[i];
            n++;
        }
    }
    if (expect_map(L, section))
        return -1;
    dp_cfg_mark_t seen[MAX_SECTION_KEYS];
    memset(seen, 0, sizeof seen);
    size_t i;
    int r;
    while ((r = next_key(L, section, names, n, seen, &i)) == 1) {
        const dp_cfg_field_t *f = fields[i];
        dp_cfg_mark_t *key_mark = &L->marks.key[f->key];
        *key_mark = seen[i];
        char path[64];
        snprintf(path, sizeof path, "%.20s.%.30s", section, f->name);
        int rc = 0;
        switch (f->kind) {
        case DP_CFG_CONDITIONS:
            rc = read_conditions(L, path);
            break;
        case DP_CFG_SWITCH:
            rc = read_switch(L, path);
            break;
        case DP_CFG_TEACHER_MODEL:
            rc = read_teacher_model(L, path);
            break;
        case DP_CFG_RESPONSE:
            rc = read_response(L, path);
            break;
        case DP_CFG_CS_SOURCE:
            rc = read_cs_source(L, path);
            break;
        case DP_CFG_TAU_DECAY:
            rc = read_double_list(L, path, &dp_cfg_range_tau, L->decay, DP_CONFIG_MAX_REPLICAS, &L->n_decay,
                                  L->marks.tau_decay);
            if (rc == 0 && (L->n_decay == 0 || L->n_decay > DP_CONFIG_MAX_REPLICAS))
                rc = FAIL(L, *key_mark, "%s: expected [lo, hi] or 1 to %d values, got %zu", path,
                          DP_CONFIG_MAX_REPLICAS, L->n_decay);
            break;
        case DP_CFG_TAU_RISE:
        case DP_CFG_TAU_RATIO: {
            dp_cfg_key_t other = f->kind == DP_CFG_TAU_RISE ? DP_CFG_KEY_TAU_RISE_RATIO : DP_CFG_KEY_TAU_RISE;
            if (L->marks.key[other].line)
                return FAIL(L, *key_mark,
                            "%s: give either cerebellum.tau_rise or cerebellum.tau_rise_ratio, not both "
                            "(the other is at line %lu)",
                            path, L->marks.key[other].line);
            if (f->kind == DP_CFG_TAU_RATIO) {
                rc = read_double(L, path, &dp_cfg_range_ratio, &L->ratio);
            } else {
                rc = read_double_list(L, path, &dp_cfg_range_tau, L->rise, DP_CONFIG_MAX_REPLICAS, &L->n_rise,
                                      L->marks.tau_rise);
                if (rc == 0 && (L->n_rise == 0 || L->n_rise > DP_CONFIG_MAX_REPLICAS))
                    rc = FAIL(L, *key_mark, "%s: expected 1 to %d values, got %zu", path, DP_CONFIG_MAX_REPLICAS,
                              L->n_rise);
            }
            break;
        }
        default:
            rc = read_field(L, f, path);
            if (rc == 0 && f->flag_offset != DP_CFG_NO_FLAG)
                *(bool *)(void *)((char *)&L->work + f->flag_offset) = true;
            break;
        }
        if (rc)
            return -1;
    }
    return r < 0 ? -1 : 0;
}

/*
 * tau_decay and tau_rise against the final replicas. A 2-list is [lo, hi] unless replicas is 2, when
 * it is the two values themselves (the same numbers for an increasing pair). replicas without
 * tau_decay gives the default range; tau_rise follows tau_decay with the default ratio unless
 * tau_rise or tau_rise_ratio is given.
 */
static int resolve_taus(loader_t *L)
{
    const dp_cfg_mark_t *k = L->marks.key;
    dp_config_t *c = &L->work;
    int n = c->replicas;
    bool decay_changed = k[DP_CFG_KEY_TAU_DECAY].line || k[DP_CFG_KEY_REPLICAS].line;
    if (k[DP_CFG_KEY_TAU_DECAY].line) {
        if (L->n_decay == (size_t)n) {
            memset(c->tau_decay, 0, sizeof c->tau_decay);
            memcpy(c->tau_decay, L->decay, (size_t)n * sizeof L->decay[0]);
        } else if (L->n_decay == 2) {
            if (!(L->decay[0] <= L->decay[1]))
                return FAIL(L, k[DP_CFG_KEY_TAU_DECAY],
                            "cerebellum.tau_decay: the range [%.10g, %.10g] must have lo <= hi", L->decay[0],
                            L->decay[1]);
            dp_cfg_logspace(L->decay[0], L->decay[1], n, c->tau_decay);
            memset(L->marks.tau_decay, 0, sizeof L->marks.tau_decay);
        } else {
            return FAIL(L, k[DP_CFG_KEY_TAU_DECAY],
                        "cerebellum.tau_decay: %zu values but cerebellum.replicas is %d (give [lo, hi] or %d values)",
                        L->n_decay, n, n);
        }
    } else if (k[DP_CFG_KEY_REPLICAS].line) {
        dp_cfg_logspace(DP_CFG_TAU_DECAY_LO, DP_CFG_TAU_DECAY_HI, n, c->tau_decay);
    }
    if (k[DP_CFG_KEY_TAU_RISE].line) {
        if (L->n_rise != (size_t)n)
            return FAIL(L, k[DP_CFG_KEY_TAU_RISE], "cerebellum.tau_rise: %zu values but cerebellum.replicas is %d",
                        L->n_rise, n);
        memset(c->tau_rise, 0, sizeof c->tau_rise);
        memcpy(c->tau_rise, L->rise, (size_t)n * sizeof L->rise[0]);
    } else if (k[DP_CFG_KEY_TAU_RISE_RATIO].line) {
        dp_cfg_rise_from_ratio(L->ratio, c->tau_decay, n, c->tau_rise);
    } else if (decay_changed) {
        dp_cfg_rise_from_ratio(DP_CFG_TAU_RISE_RATIO, c->tau_decay, n, c->tau_rise);
    }
    return 0;
}

static int read_root(loader_t *L)
{
    const char *names[MAX_SECTION_KEYS];
    size_t n = 0;
    for (size_t i = 0; i < dp_cfg_n_fields; i++) {
        const char *sec = dp_cfg_fields[i].section;
        if (n == 0 || strcmp(names[n - 1], sec) != 0)
            names[n++] = sec;
    }
    dp_cfg_mark_t seen[MAX_SECTION_KEYS];
    memset(seen, 0, sizeof seen);
    size_t i;
    int r;
    while ((r = next_key(L, "", names, n, seen, &i)) == 1) {
        if (strcmp(names[i], "shape") == 0) {
            L->marks.key[DP_CFG_KEY_SHAPE] = seen[i];
            if (read_shape(L, "shape", &L->work.shape, &L->marks.shape[0]))
                return -1;
        } else if (read_section(L, names[i])) {
            return -1;
        }
    }
    return r < 0 ? -1 : 0;
}

/*
 * One document that is a map of sections. No document at all (an empty file, or only comments)
 * and a document that is empty (`---` alone, `~`) both mean "nothing to change": every key is
 * optional, so the empty config is the default one.
 */
static int read_stream(loader_t *L)
{
    if (next_event(L)) /* stream start */
        return -1;
    if (next_event(L))
        return -1;
    if (L->ev.type == YAML_STREAM_END_EVENT)
        return 0;
    if (next_event(L)) /* the document's root node */
        return -1;
    if (L->ev.type == YAML_MAPPING_START_EVENT) {
        if (read_root(L))
            return -1;
    } else if (!is_null_scalar(&L->ev)) {
        char buf[96];
        return FAIL(L, here(L), "the document must be a map of sections (experiment:, shape:, ...), got %s",
                    describe(L, buf, sizeof buf));
    }
    if (next_event(L)) /* document end */
        return -1;
    if (next_event(L))
        return -1;
    if (L->ev.type == YAML_DOCUMENT_START_EVENT)
        return FAIL(L, here(L), "only one YAML document is allowed, a second one starts here");
    return 0;
}

int dp_config_load_string(dp_config_t *cfg, const char *text, size_t len, const char *name, dp_error_t *err)
{
    dp_error_t scratch;
    if (!err)
        err = &scratch;
    memset(err, 0, sizeof *err);
    if (!name)
        name = "";
    dp_cfg_errctx_t e = {name, err};
    dp_num_locale_t guard;
    if (dp_num_locale_enter(&guard))
        return dp_cfg_fail(&e, (dp_cfg_mark_t){0, 0}, "cannot create the C locale");
    loader_t *L = calloc(1, sizeof *L);
    if (!L) {
        dp_num_locale_leave(&guard);
        return dp_cfg_fail(&e, (dp_cfg_mark_t){0, 0}, "out of memory");
    }
    L->text = text ? text : "";
    L->len = text ? len : 0;
    L->ectx = e;
    L->work = *cfg;
    int rc = -1;
    if (!yaml_parser_initialize(&L->parser)) {
        dp_cfg_fail(&e, (dp_cfg_mark_t){0, 0}, "out of memory");
    } else {
        yaml_parser_set_input_string(&L->parser, (const unsigned char *)L->text, L->len);
        rc = read_stream(L);
        if (L->have_ev)
            yaml_event_delete(&L->ev);
        yaml_parser_delete(&L->parser);
    }
    if (rc == 0)
        rc = resolve_taus(L);
    if (rc == 0)
        rc = dp_cfg_check(&L->work, &L->marks, &L->ectx);
    if (rc == 0)
        *cfg = L->work;
    free(L);
    dp_num_locale_leave(&guard);
    return rc;
}

int dp_cfg_load_events(dp_config_t *cfg, dp_cfg_marks_t *marks, const yaml_event_t *events, size_t n,
                       dp_cfg_errctx_t *e)
{
    loader_t *L = calloc(1, sizeof *L);
    if (!L)
        return dp_cfg_fail(e, (dp_cfg_mark_t){0, 0}, "out of memory");
    L->text = "";
    L->queue = events;
    L->queue_n = n;
    L->ectx = *e;
    L->work = *cfg;
    int rc = read_stream(L);
    if (rc == 0)
        rc = resolve_taus(L);
    if (rc == 0) {
        *cfg = L->work;
        *marks = L->marks;
    }
    free(L);
    return rc;
}

int dp_config_load_file(dp_config_t *cfg, const char *path, dp_error_t *err)
{
    dp_error_t scratch;
    if (!err)
        err = &scratch;
    memset(err, 0, sizeof *err);
    dp_cfg_errctx_t e = {path, err};
    size_t len = 0;
    char *buf = dp_file_read_all(path, MAX_FILE_BYTES, &len);
    int rc = 0;
    if (!buf && errno == EFBIG)
        rc = dp_cfg_fail(&e, (dp_cfg_mark_t){0, 0}, "larger than %ld bytes, not a config", MAX_FILE_BYTES);
    else if (!buf)
        rc = dp_cfg_fail(&e, (dp_cfg_mark_t){0, 0}, "cannot open: %s", strerror(errno));
    if (rc == 0)
        rc = dp_config_load_string(cfg, buf, len, path, err);
    free(buf);
    return rc;
}
