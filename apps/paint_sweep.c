/* paint_sweep: a parameter study over paint_sim, on the local cores or planned for GNU parallel and SLURM. */
/* readlink, for the paint_sim beside this program */
#define _XOPEN_SOURCE 700
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "dacpaint/num.h"
#include "dacpaint/sweep.h"

#define PROG "paint_sweep"

static const char usage[] =
    "usage: paint_sweep --spec FILE.yaml --out DIR [--jobs N] [--plan [--chunk N]] [--gather]\n"
    "                   [--paint-sim PATH] [--quiet] [--help]\n"
    "Runs every point of the spec's grid through paint_sim and gathers DIR/sweep.csv and the plots\n"
    "DIR/sweep_<metric>.png. Points already done in DIR are skipped.\n"
    "  --jobs N       points at once on this machine (default: every core)\n"
    "  --plan         only write DIR/points/*/config.yaml, DIR/jobs.txt (for sh or GNU parallel) and\n"
    "                 DIR/slurm.sh (an sbatch array, --chunk points per task, default 1), then exit\n"
    "  --gather       only merge the points' results into DIR/sweep.csv and draw the plots\n"
    "  --paint-sim P  the paint_sim program the jobs run (default: the one beside paint_sweep)\n"
    "See docs/sweep.md.\n";

typedef struct {
    const char *spec, *out, *paint_sim;
    long long jobs, chunk;
    int plan, gather, quiet;
} options_t;

static int bad_usage(const char *fmt, const char *arg)
{
    fprintf(stderr, PROG ": ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, " (see --help)\n");
    return 2;
}

static int parse_options(int argc, char **argv, options_t *o)
{
    memset(o, 0, sizeof *o);
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(usage, stdout);
            exit(0);
        } else if (!strcmp(a, "--plan")) {
            o->plan = 1;
        } else if (!strcmp(a, "--gather")) {
            o->gather = 1;
        } else if (!strcmp(a, "--quiet")) {
            o->quiet = 1;
        } else if (!strcmp(a, "--spec") || !strcmp(a, "--out") || !strcmp(a, "--paint-sim") || !strcmp(a, "--jobs") ||
                   !strcmp(a, "--chunk")) {
            if (!v)
                return bad_usage("%s: needs a value", a);
            ++i;
            if (!strcmp(a, "--spec"))
                o->spec = v;
            else if (!strcmp(a, "--out"))
                o->out = v;
            else if (!strcmp(a, "--paint-sim"))
                o->paint_sim = v;
            else {
                long long n;
                if (dp_num_parse_integer(v, strlen(v), &n) != DP_NUM_OK || n < 1 || n > 100000)
                    return bad_usage(!strcmp(a, "--jobs") ? "--jobs: '%s' is not a whole number in 1..100000"
                                                          : "--chunk: '%s' is not a whole number in 1..100000",
                                     v);
                *(!strcmp(a, "--jobs") ? &o->jobs : &o->chunk) = n;
            }
        } else {
            return bad_usage("unknown option '%s'", a);
        }
    }
    if (!o->spec || !o->out)
        return bad_usage("%s", "--spec and --out are needed");
    if (o->plan && o->gather)
        return bad_usage("%s", "--plan and --gather are two steps: give one");
    if (o->chunk && !o->plan)
        return bad_usage("%s", "--chunk goes with --plan");
    return 0;
}

/* The paint_sim in this program's own folder. */
static int beside_me(char *buf, size_t len)
{
    char self[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0)
        return -1;
    self[n] = '\0';
    char *slash = strrchr(self, '/');
    if (!slash)
        return -1;
    *slash = '\0';
    return snprintf(buf, len, "%s/paint_sim", self) < (int)len ? 0 : -1;
}

static void format_duration(char *buf, size_t len, double s)
{
    long t = (long)(s + 0.5);
    if (t >= 3600)
        snprintf(buf, len, "%ldh%02ldm", t / 3600, t / 60 % 60);
    else if (t >= 60)
        snprintf(buf, len, "%ldm%02lds", t / 60, t % 60);
    else
        snprintf(buf, len, "%lds", t);
}

typedef struct {
    struct timespec start;
    int tty;
} progress_t;

/* One line for the whole sweep: rewritten in place on a terminal, a line per point in a log. */
static void progress(void *ctx, size_t done, size_t total, size_t skipped, size_t failed)
{
    progress_t *p = ctx;
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    double el = (double)(now.tv_sec - p->start.tv_sec) + 1e-9 * (double)(now.tv_nsec - p->start.tv_nsec);
    char e[32], left[48] = "";
    format_duration(e, sizeof e, el);
    size_t ran = done - skipped;
    if (ran > 0 && done < total) {
        char l[32];
        format_duration(l, sizeof l, el / (double)ran * (double)(total - done));
        snprintf(left, sizeof left, ", about %s left", l);
    }
    char failures[32] = "";
    if (failed)
        snprintf(failures, sizeof failures, ", %zu failed", failed);
    fprintf(stderr, "%s" PROG ": %zu/%zu points done (%zu were already)%s, %s elapsed%s%s", p->tty ? "\r" : "", done,
            total, skipped, failures, e, left, p->tty ? "\033[K" : "\n");
    fflush(stderr);
}

static volatile sig_atomic_t stop_requested;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

/* SIGINT, SIGTERM, SIGHUP stop the sweep cleanly: no new point, the running ones ended and waited for. */
static void catch_stops(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; /* no SA_RESTART: the wait for the children returns at once */
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
}

int main(int argc, char **argv)
{
    options_t o;
    int rc = parse_options(argc, argv, &o);
    if (rc)
        return rc;
    dp_error_t err;
    /* A gather reads what the plan checked: the run checks (the reachable area, ~0.5 ms a point) are not redone. */
    dp_sweep_t *s = dp_sweep_load_ex(o.spec, o.gather ? DP_SWEEP_LOAD_UNCHECKED : 0, &err);
    if (!s) {
        dp_error_print(stderr, PROG, &err);
        return 2;
    }
    char paint_sim[PATH_MAX];
    dp_error_t why;
    if (!o.paint_sim) {
        if (beside_me(paint_sim, sizeof paint_sim) != 0) {
            fprintf(stderr, PROG ": cannot find the paint_sim beside this program: give --paint-sim\n");
            dp_sweep_free(s);
            return 2;
        }
        o.paint_sim = paint_sim;
    }
    dp_sweep_plan_t plan = {o.paint_sim, (size_t)o.chunk};
    if (!o.quiet && !o.gather) {
        static const char *const methods[] = {"grid", "Latin hypercube", "random", "Sobol"};
        bool summary = dp_sweep_keep(s) == DP_SWEEP_KEEP_SUMMARY;
        fprintf(stderr, PROG ": %zu points (%s); each keeps %s (%s)\n", dp_sweep_n_points(s),
                methods[dp_sweep_method(s)], summary ? "its summary.csv only" : "its summary.csv and traces",
                dp_sweep_keep_given(s) ? "keep: in the spec"
                : summary              ? "the default for more than one point; keep: traces to keep them"
                                       : "the default for one point; keep: summary to drop them");
    }
    bool plots = dp_sweep_method(s) == DP_SWEEP_GRID; /* a sample's points are scattered: sweep.csv only */
    if (o.plan) {
        rc = dp_sweep_plan(s, o.out, &plan, &why);
        if (rc == 0 && !o.quiet)
            fprintf(stderr, PROG ": %zu points planned: %s/jobs.txt, %s/slurm.sh\n", dp_sweep_n_points(s), o.out,
                    o.out);
    } else {
        if (!o.gather) {
            progress_t p = {{0, 0}, isatty(2)};
            clock_gettime(CLOCK_MONOTONIC, &p.start);
            dp_sweep_run_t run = {(int)o.jobs, o.quiet ? NULL : progress, &p, &stop_requested};
            catch_stops();
            rc = dp_sweep_run_local(s, o.out, &plan, &run, &why);
            if (!o.quiet && p.tty)
                fputc('\n', stderr);
        }
        if (rc == 0)
            rc = dp_sweep_gather(s, o.out, &why);
        if (rc == 0 && plots)
            rc = dp_sweep_plot(s, o.out, &why);
        if (rc == 0 && !o.quiet)
            fprintf(stderr, PROG ": %s/sweep.csv%s%s%s\n", o.out, plots ? " and " : "", plots ? o.out : "",
                    plots ? "/sweep_*.png" : "");
    }
    if (rc != 0)
        dp_error_print(stderr, PROG, &why);
    dp_sweep_free(s);
    return rc ? 1 : 0;
}
