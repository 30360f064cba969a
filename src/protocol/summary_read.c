/* summary.csv read back (results_md): every run's condition and numbers, and the mean and spread of a column. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/protocol.h"

/* The next comma-separated field of *p (NULL after the last), cut in place. */
static char *next_field(char **p)
{
    char *start = *p;
    if (!start)
        return NULL;
    char *comma = strchr(start, ',');
    if (comma) {
        *comma = '\0';
        *p = comma + 1;
    } else {
        *p = NULL;
    }
    return start;
}

/* One data line into r; 0, or -1 with err at path:ln. */
static int parse_row(char *line, const char *path, int ln, dp_summary_row_t *r, dp_error_t *err)
{
    char *p = line, *tok;
    int c = 0;
    while ((tok = next_field(&p)) != NULL && c < DP_SUMMARY_N_COLUMNS) {
        if (c == 0) {
            r->v[0] = 0.0;
            r->cond = strcmp(tok, "adaptive") == 0 ? DP_COND_ADAPTIVE : DP_COND_REACTIVE;
        } else {
            char *end;
            r->v[c] = strtod(tok, &end);
            if (*end)
                return dp_error_set_at(err, path, (unsigned long)ln, 0, "column %s is not a number",
                                       dp_summary_column((size_t)c));
        }
        ++c;
    }
    if (c != DP_SUMMARY_N_COLUMNS)
        return dp_error_set_at(err, path, (unsigned long)ln, 0, "expected %d columns", DP_SUMMARY_N_COLUMNS);
    return 0;
}

int dp_summary_read(const char *path, dp_summary_table_t *t, dp_error_t *err)
{
    t->n = 0;
    t->rows = malloc(DP_SUMMARY_MAX_ROWS * sizeof *t->rows);
    if (!t->rows)
        return dp_error_set_at(err, path, 0, 0, "out of memory");
    FILE *f = fopen(path, "r");
    if (!f) {
        dp_summary_table_free(t);
        return dp_error_set_at(err, path, 0, 0, "cannot open");
    }
    char line[1024];
    int ln = 0, rc = 0;
    while (rc == 0 && fgets(line, sizeof line, f)) {
        ++ln;
        line[strcspn(line, "\r\n")] = '\0';
        if (ln == 1) {
            if (strcmp(line, dp_summary_header()) != 0)
                rc = dp_error_set_at(err, path, 1, 0, "not a paint_sim summary (header differs)");
        } else if (t->n >= DP_SUMMARY_MAX_ROWS) { /* never a silent cut: the statistics would be of part of the runs */
            rc = dp_error_set_at(err, path, (unsigned long)ln, 0, "more than %d rows", DP_SUMMARY_MAX_ROWS);
        } else if ((rc = parse_row(line, path, ln, &t->rows[t->n], err)) == 0) {
            ++t->n;
        }
    }
    fclose(f);
    if (rc != 0)
        dp_summary_table_free(t);
    return rc;
}

void dp_summary_table_free(dp_summary_table_t *t)
{
    free(t->rows);
    t->rows = NULL;
    t->n = 0;
}

static int column_index(const char *name)
{
    for (int c = 0; c < DP_SUMMARY_N_COLUMNS; ++c)
        if (!strcmp(dp_summary_column((size_t)c), name))
            return c;
    return -1;
}

int dp_summary_stats(const dp_summary_table_t *t, dp_condition_t cond, const char *column, double min_valid,
                     double *mean, double *sd)
{
    int c = column_index(column), n = 0;
    double sum = 0, sum2 = 0;
    for (size_t i = 0; c > 0 && i < t->n; ++i)
        if (t->rows[i].cond == cond && t->rows[i].v[c] >= min_valid) {
            sum += t->rows[i].v[c];
            sum2 += t->rows[i].v[c] * t->rows[i].v[c];
            ++n;
        }
    *mean = n ? sum / n : NAN;
    *sd = n > 1 ? sqrt(fmax(0.0, (sum2 - sum * sum / n) / (n - 1))) : 0.0;
    return n;
}

int dp_summary_count(const dp_summary_table_t *t, dp_condition_t cond)
{
    int n = 0;
    for (size_t i = 0; i < t->n; ++i)
        n += t->rows[i].cond == cond;
    return n;
}
