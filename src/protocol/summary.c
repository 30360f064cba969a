/* summary.csv's one header and row writer (docs/interfaces), and the protocol's result in a few lines for a person. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dacpaint/protocol.h"

/* The columns, in the order of the header (interfaces.md): what a run is, then dp_metrics_t's fields. */
static const char *const columns[DP_SUMMARY_N_COLUMNS] = {
    "condition",     "run",          "seed",    "iterations",    "us_episodes",
    "us_width_mean", "us_width_std", "us_frac", "us_frac_first", "us_frac_last",
    "outside_frac",  "coverage",     "spill",   "anticipations", "first_anticipation",
    "rim_coverage"};

static const char header[] = "condition,run,seed,iterations,us_episodes,us_width_mean,us_width_std,us_frac,"
                             "us_frac_first,us_frac_last,outside_frac,coverage,spill,anticipations,first_anticipation,"
                             "rim_coverage";

const char *dp_summary_header(void)
{
    return header;
}

const char *dp_summary_column(size_t i)
{
    return i < DP_SUMMARY_N_COLUMNS ? columns[i] : NULL;
}

int dp_summary_write_header(FILE *f)
{
    return fprintf(f, "%s\n", header) < 0 ? -1 : 0;
}

int dp_summary_write_row(FILE *f, dp_condition_t c, long run, unsigned long seed, const dp_metrics_t *m)
{
    return fprintf(f, "%s,%ld,%lu,%ld,%ld,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%ld,%ld,%.6f\n", dp_condition_name(c),
                   run, seed, m->iterations, m->us_episodes, m->us_width_mean, m->us_width_std, m->us_frac,
                   m->us_frac_first, m->us_frac_last, m->outside_frac, m->coverage, m->spill, m->anticipations,
                   m->first_anticipation, m->rim_coverage) < 0
               ? -1
               : 0;
}

int dp_summary_write(FILE *f, const dp_protocol_result_t *res)
{
    int rc = dp_summary_write_header(f);
    for (int ci = 0; ci < res->n_conditions; ++ci)
        for (long run = 0; run < res->runs; ++run)
            rc |= dp_summary_write_row(f, res->conditions[ci], run, res->seed + (unsigned long)run,
                                       &res->metrics[(size_t)ci * (size_t)res->runs + (size_t)run]);
    return rc;
}

/* Mean and sample standard deviation (n - 1; 0 for one run) of one metric over one condition's runs. */
typedef double (*metric_fn)(const dp_metrics_t *m);
static double m_first(const dp_metrics_t *m) { return m->us_frac_first; }
static double m_last(const dp_metrics_t *m) { return m->us_frac_last; }
static double m_antic(const dp_metrics_t *m) { return (double)m->anticipations; }
static double m_cover(const dp_metrics_t *m) { return m->coverage; }
static double m_spill(const dp_metrics_t *m) { return m->spill; }

static void mean_sd(const dp_metrics_t *m, long n, metric_fn get, double *mean, double *sd)
{
    double s = 0, ss = 0;
    for (long i = 0; i < n; ++i)
        s += get(&m[i]);
    *mean = n > 0 ? s / (double)n : 0;
    for (long i = 0; i < n; ++i)
        ss += (get(&m[i]) - *mean) * (get(&m[i]) - *mean);
    *sd = n > 1 ? sqrt(ss / (double)(n - 1)) : 0;
}

/* s, then spaces up to width columns on a terminal (the "±" is two bytes, one column). */
static void padded(FILE *f, const char *s, int width)
{
    int cols = 0;
    for (const char *c = s; *c; ++c)
        cols += ((unsigned char)*c & 0xC0) != 0x80; /* a UTF-8 continuation byte adds no column */
    fprintf(f, "%s%*s", s, width > cols ? width - cols : 0, "");
}

void dp_protocol_report(FILE *f, const char *prog, const dp_protocol_result_t *res)
{
    static const struct {
        metric_fn get;
        const char *head, *fmt;
    } cols[] = {{m_first, "feedback 1st third", "%.3f ± %.3f"}, {m_last, "feedback last third", "%.3f ± %.3f"},
                {m_antic, "anticipations", "%.1f ± %.1f"},      {m_cover, "coverage", "%.3f ± %.3f"},
                {m_spill, "spill", "%.3f ± %.3f"}};
    const size_t n_cols = sizeof cols / sizeof cols[0];
    const int width = 21;
    fprintf(f, "%s: %ld run%s per condition, %ld iterations each (mean ± sd over the runs):\n", prog, res->runs,
            res->runs == 1 ? "" : "s", res->iterations);
    fprintf(f, "%s:   ", prog);
    padded(f, "", 10);
    for (size_t c = 0; c < n_cols; ++c)
        padded(f, cols[c].head, c + 1 < n_cols ? width : 0);
    fputc('\n', f);
    for (int ci = 0; ci < res->n_conditions; ++ci) {
        fprintf(f, "%s:   ", prog);
        padded(f, dp_condition_name(res->conditions[ci]), 10);
        for (size_t c = 0; c < n_cols; ++c) {
            double mean, sd;
            char cell[64];
            mean_sd(&res->metrics[(size_t)ci * (size_t)res->runs], res->runs, cols[c].get, &mean, &sd);
            snprintf(cell, sizeof cell, cols[c].fmt, mean, sd);
            padded(f, cell, c + 1 < n_cols ? width : 0);
        }
        fputc('\n', f);
    }
}
