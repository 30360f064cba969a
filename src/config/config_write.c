/* Writes the effective configuration as YAML that the loader reads back to the identical struct. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dacpaint/num.h"
#include "config_schema.h"
#include "dacpaint/config.h"

/* Writing stops counting as success at the first number that would not read back. */
typedef struct {
    FILE *f;
    bool bad;
} writer_t;

static void put_double(writer_t *w, double v)
{
    if (!isfinite(v))
        w->bad = true;
    char buf[40];
    dp_num_format_double(v, buf, sizeof buf);
    fputs(buf, w->f);
}

static void put_doubles(writer_t *w, const double *v, size_t n)
{
    fputc('[', w->f);
    for (size_t i = 0; i < n; i++) {
        if (i)
            fputs(", ", w->f);
        put_double(w, v[i]);
    }
    fputc(']', w->f);
}

static void put_comment(writer_t *w, const char *comment)
{
    if (comment && comment[0])
        fprintf(w->f, "  # %s", comment);
    fputc('\n', w->f);
}

static void put_shape(writer_t *w, const dp_shape_def_t *s, const char *indent)
{
    const char *type = dp_shape_type_name(s->type);
    if (!type) {
        w->bad = true;
        return;
    }
    fprintf(w->f, "%stype: %s\n", indent, type);
    if (s->type == DP_SHAPE_POLYGON) {
        fprintf(w->f, "%svertices:  # m, [x, y]\n", indent);
        for (size_t i = 0; i < s->n_vertices && i < DP_SHAPE_MAX_VERTICES; i++) {
            fprintf(w->f, "%s  - ", indent);
            put_doubles(w, s->vertices[i], 2);
            fputc('\n', w->f);
        }
        return;
    }
    fprintf(w->f, "%scenter: ", indent);
    put_doubles(w, s->center, 2);
    fputs("  # m\n", w->f);
    fprintf(w->f, "%ssize: ", indent);
    put_double(w, s->size);
    fprintf(w->f, "  # m, %s\n", s->type == DP_SHAPE_SQUARE ? "side" : "diameter");
}

static void put_number(writer_t *w, const dp_config_t *cfg, const dp_cfg_field_t *f, size_t i)
{
    const char *base = (const char *)cfg + f->offset;
    switch (f->kind) {
    case DP_CFG_LONG:
        fprintf(w->f, "%ld", ((const long *)(const void *)base)[i]);
        break;
    case DP_CFG_ULONG:
        fprintf(w->f, "%lu", ((const unsigned long *)(const void *)base)[i]);
        break;
    case DP_CFG_INT:
        fprintf(w->f, "%d", ((const int *)(const void *)base)[i]);
        break;
    case DP_CFG_BOOL:
        fputs(((const bool *)(const void *)base)[i] ? "true" : "false", w->f);
        break;
    default:
        put_double(w, ((const double *)(const void *)base)[i]);
        break;
    }
}

static void put_field(writer_t *w, const dp_config_t *cfg, const dp_cfg_field_t *f)
{
    int n = cfg->replicas < 0 ? 0 : cfg->replicas > DP_CONFIG_MAX_REPLICAS ? DP_CONFIG_MAX_REPLICAS : cfg->replicas;
    switch (f->kind) {
    case DP_CFG_CONDITIONS:
        fprintf(w->f, "  conditions: [%s%s%s]", cfg->run_reactive ? "reactive" : "",
                cfg->run_reactive && cfg->run_adaptive ? ", " : "", cfg->run_adaptive ? "adaptive" : "");
        put_comment(w, f->comment);
        return;
    case DP_CFG_SWITCH:
        if (!cfg->has_switch)
            return;
        fprintf(w->f, "  switch:  # %s\n    at: %ld\n    shape:\n", f->comment, cfg->switch_at);
        put_shape(w, &cfg->switch_shape, "      ");
        if (cfg->has_switch_home) {
            char x[40], y[40];
            dp_num_format_double(cfg->switch_home[0], x, sizeof x);
            dp_num_format_double(cfg->switch_home[1], y, sizeof y);
            fprintf(w->f, "    home: [%s, %s]  # workspace coordinates, m, home from the switch on\n", x, y);
        }
        return;
    case DP_CFG_CS_SOURCE:
        fprintf(w->f, "  source: %s", cfg->cs_source == DP_CONFIG_CS_CAMERA ? "camera" : "geometry");
        put_comment(w, f->comment);
        return;
    case DP_CFG_TEACHER_MODEL:
        fprintf(w->f, "  model: %s", cfg->teacher_model == DP_CONFIG_TEACHER_PERSON ? "person" : "step");
        put_comment(w, f->comment);
        return;
    case DP_CFG_RESPONSE:
        fprintf(w->f, "  response: %s", cfg->response_correct ? "correct" : "home");
        put_comment(w, f->comment);
        return;
    case DP_CFG_SHAPE:
        return; /* a section of its own, written by the caller */
    case DP_CFG_TAU_DECAY:
        fputs("  tau_decay: ", w->f);
        put_doubles(w, cfg->tau_decay, (size_t)n);
        put_comment(w, "s, one per replica");
        return;
    case DP_CFG_TAU_RATIO:
        return; /* tau_rise is written out in full instead */
    case DP_CFG_TAU_RISE:
        fputs("  tau_rise: ", w->f);
        put_doubles(w, cfg->tau_rise, (size_t)n);
        put_comment(w, "s, one per replica");
        return;
    default:
        break;
    }
    if (f->flag_offset != DP_CFG_NO_FLAG && f->flag_offset != offsetof(dp_config_t, camera_given) &&
        !*(const bool *)(const void *)((const char *)cfg + f->flag_offset))
        return;
    fprintf(w->f, "  %s: ", f->name);
    if (f->count == 1) {
        put_number(w, cfg, f, 0);
    } else {
        fputc('[', w->f);
        for (size_t i = 0; i < f->count; i++) {
            if (i)
                fputs(", ", w->f);
            put_number(w, cfg, f, i);
        }
        fputc(']', w->f);
    }
    put_comment(w, f->comment);
}

int dp_config_write(const dp_config_t *cfg, FILE *f)
{
    dp_num_locale_t guard;
    if (dp_num_locale_enter(&guard))
        return -1;
    writer_t w = {f, false};
    fputs("# dacpaint configuration, every key (SI units); dp_config_load_* reads it back exactly.\n", f);
    const char *section = NULL;
    /* The cs and camera sections only with the camera (or a camera key): the geometry's files stay as before. */
    const bool camera = cfg->cs_source == DP_CONFIG_CS_CAMERA || cfg->camera_given;
    for (size_t i = 0; i < dp_cfg_n_fields; i++) {
        const dp_cfg_field_t *fd = &dp_cfg_fields[i];
        if (!camera && (strcmp(fd->section, "cs") == 0 || strcmp(fd->section, "camera") == 0))
            continue;
        if (!section || strcmp(section, fd->section) != 0) {
            section = fd->section;
            if (fd->kind == DP_CFG_SHAPE) {
                fprintf(f, "shape:  # %s\n", fd->comment);
                put_shape(&w, &cfg->shape, "  ");
                continue;
            }
            fprintf(f, "%s:\n", section);
        }
        put_field(&w, cfg, fd);
    }
    dp_num_locale_leave(&guard);
    if (fflush(f) != 0 || ferror(f))
        return -1;
    return w.bad ? -1 : 0;
}
