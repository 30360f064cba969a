/* results_md: docs/results.md from paint_sim's summary.csv files: the paper's figures beside ours (mean ± std). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/protocol.h"

#define PROG "results_md"
#define MAX_ROWS 20000 /* paint_sim's most: 2 conditions x 10^4 runs */
#define N_COLS DP_SUMMARY_N_COLUMNS /* summary.csv's columns, header and names from the library's one writer */

typedef struct {
    int adaptive;
    double v[N_COLS]; /* v[0] unused */
} row_t;

typedef struct {
    row_t rows[MAX_ROWS];
    int n;
} summary_t;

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

static int load(const char *path, summary_t *s)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, PROG ": %s: cannot open\n", path);
        return -1;
    }
    char line[1024];
    int ln = 0;
    s->n = 0;
    while (fgets(line, sizeof line, f)) {
        ++ln;
        line[strcspn(line, "\r\n")] = '\0';
        if (ln == 1) {
            if (strcmp(line, dp_summary_header()) != 0) {
                fprintf(stderr, PROG ": %s:1: not a paint_sim summary (header differs)\n", path);
                fclose(f);
                return -1;
            }
            continue;
        }
        if (s->n >= MAX_ROWS) { /* never a silent cut: the statistics would be of part of the runs */
            fprintf(stderr, PROG ": %s:%d: more than %d rows\n", path, ln, MAX_ROWS);
            fclose(f);
            return -1;
        }
        row_t *r = &s->rows[s->n];
        char *p = line, *tok;
        int c = 0;
        while ((tok = next_field(&p)) != NULL && c < N_COLS) {
            if (c == 0)
                r->adaptive = strcmp(tok, "adaptive") == 0;
            else {
                char *end;
                r->v[c] = strtod(tok, &end);
                if (*end) {
                    fprintf(stderr, PROG ": %s:%d: column %s is not a number\n", path, ln, dp_summary_column((size_t)c));
                    fclose(f);
                    return -1;
                }
            }
            ++c;
        }
        if (c != N_COLS) {
            fprintf(stderr, PROG ": %s:%d: expected %d columns\n", path, ln, N_COLS);
            fclose(f);
            return -1;
        }
        ++s->n;
    }
    fclose(f);
    return 0;
}

static int col(const char *name)
{
    for (int c = 0; c < N_COLS; ++c)
        if (!strcmp(dp_summary_column((size_t)c), name))
            return c;
    return -1;
}

/* Mean and sample standard deviation of one column over one condition; rows with value < min_valid skipped. */
static int stats(const summary_t *s, int adaptive, const char *name, double min_valid, double *mean, double *sd)
{
    int c = col(name), n = 0;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < s->n; ++i)
        if (s->rows[i].adaptive == adaptive && s->rows[i].v[c] >= min_valid) {
            sum += s->rows[i].v[c];
            sum2 += s->rows[i].v[c] * s->rows[i].v[c];
            ++n;
        }
    *mean = n ? sum / n : NAN;
    *sd = n > 1 ? sqrt(fmax(0.0, (sum2 - sum * sum / n) / (n - 1))) : 0.0;
    return n;
}

static int count(const summary_t *s, int adaptive)
{
    int n = 0;
    for (int i = 0; i < s->n; ++i)
        n += s->rows[i].adaptive == adaptive;
    return n;
}

static void cell(const summary_t *s, int adaptive, const char *name, const char *fmt)
{
    double m, sd;
    int n = stats(s, adaptive, name, -0.5, &m, &sd);
    if (n == 0) {
        printf(" – |");
        return;
    }
    printf(" ");
    printf(fmt, m);
    printf(" ± ");
    printf(fmt, sd);
    printf(" |");
}

/* Pooled episode widths: the mean of per-run means, weighted by episodes, and the std over runs' means. */
static void metric_rows(const summary_t *s)
{
    static const struct {
        const char *col, *label, *fmt;
    } m[] = {
        {"us_episodes", "US episodes per run", "%.1f"},
        {"us_width_mean", "US episode width (iterations), mean of runs", "%.1f"},
        {"us_frac", "share of iterations with US > 0", "%.3f"},
        {"us_frac_first", "… in the first third", "%.3f"},
        {"us_frac_last", "… in the last third", "%.3f"},
        {"outside_frac", "share of iterations with the pen outside", "%.3f"},
        {"coverage", "coverage of the shape (5 mm stroke)", "%.3f"},
        {"spill", "spill: painted area outside the shape", "%.3f"},
        {"anticipations", "anticipations (go_home by the CR alone)", "%.1f"},
    };
    printf("| metric (mean ± std over runs) | reactive | adaptive |\n|---|---|---|\n");
    for (size_t i = 0; i < sizeof m / sizeof m[0]; ++i) {
        printf("| %s |", m[i].label);
        cell(s, 0, m[i].col, m[i].fmt);
        cell(s, 1, m[i].col, m[i].fmt);
        printf("\n");
    }
    double fm, fsd;
    int n = stats(s, 1, "first_anticipation", 0.0, &fm, &fsd);
    printf("| first anticipation (iteration), runs that had one | – | %.0f ± %.0f (%d of %d runs) |\n\n", fm, fsd, n,
           count(s, 1));
}

int main(int argc, char **argv)
{
    if (argc != 3 && argc != 2) {
        fprintf(stderr, "usage: results_md DEFAULT_SUMMARY.csv [SWITCH_SUMMARY.csv] > results.md\n");
        return 2;
    }
    static summary_t def, sw;
    if (load(argv[1], &def) != 0)
        return 2;
    int has_switch = argc == 3;
    if (has_switch && load(argv[2], &sw) != 0)
        return 2;

    double wr, wrs, wa, was, fr0, fr1, fa0, fa1, sd;
    stats(&def, 0, "us_width_mean", 0.5, &wr, &wrs);
    stats(&def, 1, "us_width_mean", 0.5, &wa, &was);
    stats(&def, 0, "us_frac_first", -1, &fr0, &sd);
    stats(&def, 0, "us_frac_last", -1, &fr1, &sd);
    stats(&def, 1, "us_frac_first", -1, &fa0, &sd);
    stats(&def, 1, "us_frac_last", -1, &fa1, &sd);
    double ant, ants;
    int n_ant = stats(&def, 1, "first_anticipation", 0.0, &ant, &ants);

    printf("# Results: the paper beside this simulation\n\n");
    printf("Generated by `make results` (build/bin/results_md from `out/summary.csv`%s); do not edit by hand.\n",
           has_switch ? " and `out/switch/summary.csv`" : "");
    printf("The paper's numbers are from one person and a real iCub, ours from the simulated teacher and arm\n"
           "(docs/simulation.md), %d reactive and %d adaptive runs with the default config (configs/default.yaml).\n\n",
           count(&def, 0), count(&def, 1));
    printf("Why the numbers agree where they do and differ where they do: [comparison.md](comparison.md).\n\n");
    printf("## The paper's figures (model.md §4) and ours\n\n");
    printf("| what | paper (10 runs each, real iCub) | this simulation |\n|---|---|---|\n");
    printf("| US episode width, reactive | 40.4 ± 33.0 iterations | %.1f ± %.1f iterations |\n", wr, wrs);
    printf("| US episode width, adaptive | 14.0 ± 2.6 iterations | %.1f ± %.1f iterations |\n", wa, was);
    printf("| feedback over time, reactive | flat (Fig. 4) | %.3f in the first third, %.3f in the last |\n", fr0, fr1);
    printf("| feedback over time, adaptive | decreasing (Fig. 4) | %.3f in the first third, %.3f in the last |\n", fa0,
           fa1);
    printf("| anticipation | visible from about iteration 250 (Fig. 3) | first at iteration %.0f ± %.0f "
           "(%d of %d adaptive runs) |\n",
           ant, ants, n_ant, count(&def, 1));
    if (has_switch) {
        double sr, sa, s2;
        stats(&sw, 0, "us_frac_last", -1, &sr, &s2);
        stats(&sw, 1, "us_frac_last", -1, &sa, &s2);
        printf("| shape switch | as good after the switch (Fig. 5) | feedback after the switch (last third): "
               "adaptive %.3f, reactive %.3f |\n",
               sa, sr);
    }
    printf("| asymptote | a faint US remains; without US the CR extinguishes | see the extinction test "
           "(tests/test_cereb.c) and configs/extinction.yaml |\n\n");
    printf("Widths are the mean over runs of each run's mean episode width (± their standard deviation over\n"
           "runs); the paper pools its ten executions the same way or over episodes — it does not say which.\n\n");
    printf("## All metrics, default protocol (square)\n\n");
    metric_rows(&def);
    if (has_switch) {
        printf("## All metrics, shape switch (circle, then a square elsewhere from iteration 325)\n\n");
        metric_rows(&sw);
    }
    printf("## Figures of the default run\n\n");
    printf("Fig. 3 (signals and paintings, run 0 of each condition):\n\n![fig_trace](img/fig_trace.png)\n\n");
    printf(
        "Fig. 4 (feedback over time, mean ± standard error over runs):\n\n![fig_feedback](img/fig_feedback.png)\n\n");
    if (has_switch)
        printf("Fig. 5 (before and after the shape switch, adaptive run 0):\n\n![fig_switch](img/fig_switch.png)\n\n");
    printf("Learned weights at the end of the last adaptive run:\n\n![fig_weights](img/fig_weights.png)\n\n");
    printf("Paintings, run 0: reactive ![reactive](img/paint_reactive_0.png) adaptive "
           "![adaptive](img/paint_adaptive_0.png)\n");
    return 0;
}
