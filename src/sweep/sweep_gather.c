/* sweep.csv from the points' summary.csv, and the plots of its metrics (mean +- standard error over runs). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/atomic_file.h"
#include "dacpaint/file_read.h"
#include "dacpaint/num.h"
#include "dacpaint/protocol.h"
#include "dacpaint/render.h"
#include "sweep_internal.h"

#define PATH_CAP (DP_SWEEP_PATH_CAP + 104)
#define MAX_CSV_BYTES (256L * 1024 * 1024)
#define MAX_FIELDS 64

const char *const dp_sweep_plot_metrics[DP_SWEEP_N_PLOTS] = {"us_frac_last", "us_width_mean", "anticipations", "spill"};

/* A field for CSV: quoted when it holds a comma, a quote or a line break. */
static void put_field(FILE *f, const char *s)
{
    if (!strpbrk(s, ",\"\n\r")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

int dp_sweep_gather(const dp_sweep_t *s, const char *out_dir, dp_error_t *err)
{
    char path[PATH_CAP];
    snprintf(path, sizeof path, "%s/sweep.csv", out_dir);
    size_t missing = 0, first_missing = 0;
    for (size_t p = s->n_points; p-- > 0;)
        if (!dp_sweep_point_done(s, out_dir, p)) {
            missing++;
            first_missing = p;
        }
    if (missing) {
        char dir[PATH_CAP];
        dp_sweep_point_dir(s, out_dir, first_missing, dir, sizeof dir);
        return dp_error_set(err, "%zu of %zu points are not done (the first: %s): run them, then gather", missing,
                            s->n_points, dir);
    }
    dp_atomic_file_t a;
    if (dp_atomic_open(&a, path) != 0)
        return dp_error_set_at(err, path, 0, 0, "%s", strerror(errno));
    int rc = 0;
    fputs("point", a.f);
    for (size_t ax = 0; ax < s->n_axes; ax++) {
        fputc(',', a.f);
        put_field(a.f, s->axes[ax].key);
    }
    fprintf(a.f, ",%s\n", dp_summary_header());
    for (size_t p = 0; p < s->n_points && rc == 0; p++) {
        char dir[PATH_CAP], sum[PATH_CAP + 16];
        dp_sweep_point_dir(s, out_dir, p, dir, sizeof dir);
        snprintf(sum, sizeof sum, "%s/summary.csv", dir);
        size_t len;
        char *text = dp_file_read_all(sum, MAX_CSV_BYTES, &len);
        if (!text) {
            rc = dp_error_set_at(err, sum, 0, 0, "%s", strerror(errno));
            break;
        }
        char *nl = strchr(text, '\n');
        if (!nl || len == 0 || text[len - 1] != '\n') {
            rc = dp_error_set_at(err, sum, 0, 0, "not a summary.csv (no header line, or an unfinished last line)");
        } else {
            *nl = '\0';
            /* Every point has paint_sim's columns: the header of the library's one writer (protocol.h). */
            if (strcmp(text, dp_summary_header()) != 0)
                rc = dp_error_set_at(err, sum, 0, 0, "not paint_sim's summary.csv columns");
            for (char *row = nl + 1; rc == 0 && *row;) {
                char *end = strchr(row, '\n');
                *end = '\0';
                if (*row) {
                    fprintf(a.f, "%zu", p);
                    for (size_t ax = 0; ax < s->n_axes; ax++) {
                        fputc(',', a.f);
                        put_field(a.f, s->axes[ax].v[dp_sweep_point_value(s, p, ax)].label);
                    }
                    fprintf(a.f, ",%s\n", row);
                }
                row = end + 1;
            }
        }
        free(text);
    }
    if (rc != 0) {
        dp_atomic_abort(&a);
        return -1;
    }
    if (dp_atomic_commit(&a) != 0)
        return dp_error_set_at(err, path, 0, 0, "%s", strerror(errno));
    return 0;
}

/* ---- plots ---- */

/* Splits one CSV line in place into fields (quotes as put_field writes them). Returns the count. */
static size_t split_csv(char *line, char **fields, size_t max)
{
    size_t n = 0;
    char *p = line;
    for (;;) {
        if (n == max)
            return n;
        if (*p == '"') {
            char *w = ++p;
            fields[n++] = w;
            for (;;) {
                if (*p == '\0')
                    break;
                if (*p == '"' && p[1] == '"') {
                    *w++ = '"';
                    p += 2;
                } else if (*p == '"') {
                    p++;
                    break;
                } else {
                    *w++ = *p++;
                }
            }
            *w = '\0';
            if (*p == ',') {
                p++;
                continue;
            }
            return n;
        }
        fields[n++] = p;
        char *c = strchr(p, ',');
        if (!c)
            return n;
        *c = '\0';
        p = c + 1;
    }
}

/* What a metric's picture says: title, y label with its unit. */
typedef struct {
    const char *metric, *title, *ylabel;
} metric_text_t;

static const metric_text_t metric_texts[DP_SWEEP_N_PLOTS] = {
    {"us_frac_last", "Feedback late in the run (us_frac_last)", "share with US > 0, last third"},
    {"us_width_mean", "Length of the teacher's grasps (us_width_mean)", "mean US episode (iterations)"},
    {"anticipations", "Anticipations (anticipations)", "go-home on the CR alone, per run"},
    {"spill", "Paint outside the shape (spill)", "share of paint outside the shape"},
};

/* Running sums of one group: (value of the first axis, condition, value of the second axis). */
typedef struct {
    double n, sum, sum2;
} acc_t;

static const uint32_t group_rgb[] = {0x1F77B4, 0xD62728, 0x2CA02C, 0x9467BD, 0xFF7F0E, 0x8C564B, 0xE377C2, 0x17BECF};

typedef struct {
    size_t n_rows;
    size_t *point; /* per row */
    int *cond;     /* 0 reactive, 1 adaptive */
    double *value; /* per row and metric: value[row * N + m] */
} table_t;

static int read_sweep_csv(const dp_sweep_t *s, const char *path, table_t *t, dp_error_t *err)
{
    size_t len;
    char *text = dp_file_read_all(path, MAX_CSV_BYTES, &len);
    if (!text)
        return dp_error_set_at(err, path, 0, 0, "%s", strerror(errno));
    size_t lines = 0;
    for (size_t i = 0; i < len; i++)
        lines += text[i] == '\n';
    t->point = calloc(lines + 1, sizeof *t->point);
    t->cond = calloc(lines + 1, sizeof *t->cond);
    t->value = calloc((lines + 1) * DP_SWEEP_N_PLOTS, sizeof *t->value);
    if (!t->point || !t->cond || !t->value) {
        free(text);
        return dp_error_set(err, "out of memory");
    }
    int col[DP_SWEEP_N_PLOTS], col_cond = -1, rc = 0;
    char *line = text, *fields[MAX_FIELDS];
    for (size_t ln = 0; *line && rc == 0; ln++) {
        char *end = strchr(line, '\n');
        if (end)
            *end = '\0';
        size_t nf = split_csv(line, fields, MAX_FIELDS);
        if (ln == 0) {
            for (int m = 0; m < DP_SWEEP_N_PLOTS; m++)
                col[m] = -1;
            for (size_t f = 1 + s->n_axes; f < nf; f++) {
                if (strcmp(fields[f], "condition") == 0)
                    col_cond = (int)f;
                for (int m = 0; m < DP_SWEEP_N_PLOTS; m++)
                    if (strcmp(fields[f], dp_sweep_plot_metrics[m]) == 0)
                        col[m] = (int)f;
            }
            for (int m = 0; m < DP_SWEEP_N_PLOTS && rc == 0; m++)
                if (col[m] < 0 || col_cond < 0)
                    rc = dp_error_set_at(err, path, 0, 0, "no column '%s'",
                                         col_cond < 0 ? "condition" : dp_sweep_plot_metrics[m]);
        } else {
            size_t r = t->n_rows;
            long long pt;
            if (nf == 0 || dp_num_parse_integer(fields[0], strlen(fields[0]), &pt) != DP_NUM_OK || pt < 0 ||
                (size_t)pt >= s->n_points || nf <= (size_t)col_cond) {
                rc = dp_error_set_at(err, path, ln + 1, 0, "not a row of this sweep");
                break;
            }
            t->point[r] = (size_t)pt;
            t->cond[r] = strcmp(fields[col_cond], "adaptive") == 0;
            for (int m = 0; m < DP_SWEEP_N_PLOTS && rc == 0; m++) {
                double v;
                if ((size_t)col[m] >= nf ||
                    dp_num_parse_double(fields[col[m]], strlen(fields[col[m]]), &v) != DP_NUM_OK)
                    rc = dp_error_set_at(err, path, ln + 1, 0, "'%s' is not a number", dp_sweep_plot_metrics[m]);
                else
                    t->value[r * DP_SWEEP_N_PLOTS + (size_t)m] = v;
            }
            t->n_rows++;
        }
        line = end ? end + 1 : line + strlen(line);
    }
    free(text);
    return rc;
}

static void table_free(table_t *t)
{
    free(t->point);
    free(t->cond);
    free(t->value);
}

/* One metric's picture: groups (condition, second axis value) as lines over the first axis. */
static int plot_metric(dp_render_t *rr, const dp_sweep_t *s, const table_t *t, int m, const char *path)
{
    size_t nx = s->n_axes ? s->axes[0].n : 1, ng = s->n_axes > 1 ? s->axes[1].n : 1;
    size_t nl = 2 * ng;
    acc_t *acc = calloc(nx * nl, sizeof *acc);
    double *mean = calloc(nx * nl, sizeof *mean), *se = calloc(nx * nl, sizeof *se), *x = calloc(nx, sizeof *x);
    const char **names = calloc(nx, sizeof *names);
    dp_render_sweep_line_t *lines = calloc(nl, sizeof *lines);
    char(*labels)[160] = calloc(nl, sizeof *labels);
    int rc = -1;
    if (!acc || !mean || !se || !x || !names || !lines || !labels)
        goto out;
    for (size_t r = 0; r < t->n_rows; r++) {
        size_t xi = s->n_axes ? dp_sweep_point_value(s, t->point[r], 0) : 0;
        size_t gi = s->n_axes > 1 ? dp_sweep_point_value(s, t->point[r], 1) : 0;
        acc_t *a = &acc[(gi * 2 + (size_t)t->cond[r]) * nx + xi];
        double v = t->value[r * DP_SWEEP_N_PLOTS + (size_t)m];
        a->n += 1.0;
        a->sum += v;
        a->sum2 += v * v;
    }
    bool numeric = s->n_axes > 0;
    for (size_t i = 0; i < nx; i++) {
        double v = (double)i;
        if (numeric && !dp_sweep_axis_number(s, 0, i, &v))
            numeric = false;
        x[i] = v;
        names[i] = s->n_axes ? s->axes[0].v[i].label : "all";
    }
    if (!numeric)
        for (size_t i = 0; i < nx; i++)
            x[i] = (double)i;
    size_t used = 0;
    for (size_t gi = 0; gi < ng; gi++)
        for (int c = 0; c < 2; c++) {
            size_t l = gi * 2 + (size_t)c;
            bool any = false;
            for (size_t i = 0; i < nx; i++) {
                const acc_t *a = &acc[l * nx + i];
                if (a->n == 0) {
                    mean[l * nx + i] = NAN;
                    continue;
                }
                any = true;
                double mu = a->sum / a->n;
                double var = a->n > 1 ? fmax(0.0, (a->sum2 - a->n * mu * mu) / (a->n - 1)) : 0.0;
                mean[l * nx + i] = mu;
                se[l * nx + i] = sqrt(var / a->n);
            }
            if (!any)
                continue;
            dp_render_sweep_line_t *ln = &lines[used++];
            if (ng > 1)
                snprintf(labels[l], sizeof labels[l], "%s, %.40s = %.60s", c ? "adaptive" : "reactive", s->axes[1].key,
                         s->axes[1].v[gi].label);
            else
                snprintf(labels[l], sizeof labels[l], "%s", c ? "adaptive" : "reactive");
            ln->label = labels[l];
            /* One colour per value of the second axis; without one, the conditions' own colours. */
            ln->rgb = ng > 1 ? group_rgb[gi % (sizeof group_rgb / sizeof group_rgb[0])]
                             : (c ? DP_RENDER_RGB_ADAPTIVE : DP_RENDER_RGB_REACTIVE);
            ln->dashed = ng > 1 && c == 0;
            ln->mean = &mean[l * nx];
            ln->se = &se[l * nx];
        }
    char subtitle[300];
    snprintf(subtitle, sizeof subtitle, "mean \xc2\xb1 standard error over runs%s%s; %zu points",
             s->n_axes > 2 ? ", pooled over " : "", s->n_axes > 2 ? "the other axes" : "", s->n_points);
    dp_render_sweep_plot_t pl = {metric_texts[m].title,  subtitle, s->n_axes ? s->axes[0].key : "",
                                 metric_texts[m].ylabel, nx,       x,
                                 numeric ? NULL : names, used,     lines};
    rc = dp_render_fig_sweep(rr, &pl, path);
out:
    free(acc);
    free(mean);
    free(se);
    free(x);
    free(names);
    free(lines);
    free(labels);
    return rc;
}

int dp_sweep_plot(const dp_sweep_t *s, const char *out_dir, dp_error_t *err)
{
    char path[PATH_CAP];
    snprintf(path, sizeof path, "%s/sweep.csv", out_dir);
    table_t t = {0};
    if (read_sweep_csv(s, path, &t, err) != 0) {
        table_free(&t);
        return -1;
    }
    dp_render_t *rr = dp_render_create(1200, 700);
    if (!rr) {
        table_free(&t);
        return dp_error_set(err, "the off-screen renderer could not start: %s", strerror(errno));
    }
    int rc = 0;
    for (int m = 0; m < DP_SWEEP_N_PLOTS && rc == 0; m++) {
        snprintf(path, sizeof path, "%s/sweep_%s.png", out_dir, dp_sweep_plot_metrics[m]);
        if (plot_metric(rr, s, &t, m, path) != 0)
            rc = dp_error_set_at(err, path, 0, 0, "%s", dp_render_error(rr));
    }
    dp_render_destroy(rr);
    table_free(&t);
    return rc;
}
