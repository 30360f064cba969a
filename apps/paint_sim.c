/* paint_sim: runs the painting experiment (reactive and adaptive conditions) and writes results and pictures. */
#include <arpa/inet.h>
#include <dirent.h>
#include <errno.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "dacpaint/atomic_file.h"
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/experiment.h"
#include "dacpaint/file_read.h"
#include "dacpaint/live.h"
#include "dacpaint/num.h"
#include "dacpaint/render.h"
#include "dacpaint/trace.h"

#define PROG "paint_sim"
#define PAINT_SIM_MAX_WEIGHTS_BYTES (16u << 20) /* far above any saved cerebellum (1183 B by default) */
#define PAINT_SIM_MAX_KEPT_ROWS 33554432.0      /* 2^25 rows of 120 B: 3.75 GiB of kept traces */

static const char usage[] =
    "usage: paint_sim [--config FILE.yaml] [--out DIR] [--runs N] [--seed S]\n"
    "                 [--condition reactive|adaptive|both] [--iterations N]\n"
    "                 [--save-weights FILE] [--load-weights FILE] [--jobs N] [--trace csv|none]\n"
    "                 [--no-render] [--quiet] [--help]\n"
    "                 [--serve PORT [--speed X] [--bind ADDR [--allow-remote]]]\n"
    "Runs the paper's painting experiment; writes summary.csv, trace_<condition>_<run>.csv,\n"
    "paintings and figures (PNG) and config.yaml into DIR (default out/).\n"
    "--jobs N runs N runs at a time (default: the machine's cores); the outputs do not depend on N.\n"
    "--trace none writes no trace files.\n"
    "--save-weights FILE: '-' is stdout; a FIFO, device or symlink is written through, never replaced.\n"
    "--serve: one run (adaptive unless --condition) paced in real time (x --speed), taught by a person\n"
    "in the browser at the address printed (docs/live.md). --bind beyond loopback needs --allow-remote.\n";

typedef struct {
    const char *config, *out, *save_weights, *load_weights, *condition;
    long runs, iterations, jobs;
    long long seed;
    int has_runs, has_iterations, has_seed, no_render, quiet, no_trace;
    int serve; /* --serve given: a live run (docs/live.md) */
    dp_live_def_t live;
} options_t;

static int bad_usage(const char *fmt, const char *arg)
{
    fprintf(stderr, PROG ": ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, " (see --help)\n");
    return 2;
}

/* A whole decimal number in [lo, hi], in the config's strict syntax; checked before any work. */
static int parse_long(const char *s, long long lo, long long hi, long long *out)
{
    long long v;
    if (!s || dp_num_parse_integer(s, strlen(s), &v) != DP_NUM_OK || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

/*
 * The options of a live run: "--serve PORT", "--speed X", "--bind ADDR" (each with a value) and
 * "--allow-remote". The number of arguments taken (1 or 2), 0 when name is none of them, -1 with a
 * one-line reason in err when the value is missing or bad.
 */
static int parse_live_option(options_t *o, const char *name, const char *value, char *err, size_t err_len)
{
    dp_live_def_t *d = &o->live;
    if (!strcmp(name, "--allow-remote")) {
        d->allow_remote = 1;
        return 1;
    }
    int which = !strcmp(name, "--serve") ? 1 : !strcmp(name, "--speed") ? 2 : !strcmp(name, "--bind") ? 3 : 0;
    if (!which)
        return 0;
    if (!value) {
        snprintf(err, err_len, "%s: needs a value", name);
        return -1;
    }
    if (which == 1) {
        long long p;
        if (parse_long(value, 0, 65535, &p) != 0) {
            snprintf(err, err_len, "--serve: '%s' is not a port in 0..65535", value);
            return -1;
        }
        o->serve = 1;
        d->port = (unsigned)p;
    } else if (which == 2) {
        double v;
        if (dp_num_parse_double(value, strlen(value), &v) != DP_NUM_OK || !(v > 0.0) || v > DP_LIVE_MAX_SPEED) {
            snprintf(err, err_len, "--speed: '%s' is not a number in (0, %g]", value, DP_LIVE_MAX_SPEED);
            return -1;
        }
        d->speed = v;
    } else {
        unsigned char a[16];
        if (strlen(value) >= sizeof d->bind ||
            (inet_pton(AF_INET, value, a) != 1 && inet_pton(AF_INET6, value, a) != 1)) {
            snprintf(err, err_len, "--bind: '%s' is not a numeric IPv4 or IPv6 address", value);
            return -1;
        }
        snprintf(d->bind, sizeof d->bind, "%s", value);
    }
    return 2;
}

static int parse_options(int argc, char **argv, options_t *o)
{
    memset(o, 0, sizeof *o);
    o->out = "out";
    dp_live_def_default(&o->live);
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        long long n;
        char why[160];
        int live = parse_live_option(o, a, v, why, sizeof why);
        if (live < 0)
            return bad_usage("%s", why);
        if (live > 0) {
            i += live - 1;
        } else if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(usage, stdout);
            exit(0);
        } else if (!strcmp(a, "--no-render")) {
            o->no_render = 1;
        } else if (!strcmp(a, "--quiet")) {
            o->quiet = 1;
        } else if (!strcmp(a, "--config") || !strcmp(a, "--out") || !strcmp(a, "--save-weights") ||
                   !strcmp(a, "--load-weights") || !strcmp(a, "--condition") || !strcmp(a, "--runs") ||
                   !strcmp(a, "--seed") || !strcmp(a, "--iterations") || !strcmp(a, "--jobs") ||
                   !strcmp(a, "--trace")) {
            if (!v)
                return bad_usage("%s: needs a value", a);
            ++i;
            if (!strcmp(a, "--config"))
                o->config = v;
            else if (!strcmp(a, "--out"))
                o->out = v;
            else if (!strcmp(a, "--save-weights"))
                o->save_weights = v;
            else if (!strcmp(a, "--load-weights"))
                o->load_weights = v;
            else if (!strcmp(a, "--condition")) {
                if (strcmp(v, "reactive") && strcmp(v, "adaptive") && strcmp(v, "both"))
                    return bad_usage("--condition: '%s' is not reactive, adaptive or both", v);
                o->condition = v;
            } else if (!strcmp(a, "--runs")) {
                if (parse_long(v, 1, 10000, &n))
                    return bad_usage("--runs: '%s' is not a whole number in 1..10000", v);
                o->runs = (long)n;
                o->has_runs = 1;
            } else if (!strcmp(a, "--jobs")) {
                if (parse_long(v, 1, 256, &n))
                    return bad_usage("--jobs: '%s' is not a whole number in 1..256", v);
                o->jobs = (long)n;
            } else if (!strcmp(a, "--trace")) {
                if (strcmp(v, "csv") && strcmp(v, "none"))
                    return bad_usage("--trace: '%s' is not csv or none", v);
                o->no_trace = !strcmp(v, "none");
            } else if (!strcmp(a, "--iterations")) {
                if (parse_long(v, 1, 100000000, &n))
                    return bad_usage("--iterations: '%s' is not a whole number in 1..100000000", v);
                o->iterations = (long)n;
                o->has_iterations = 1;
            } else {
                if (parse_long(v, 0, 4294967295ll, &n))
                    return bad_usage("--seed: '%s' is not a whole number in 0..4294967295", v);
                o->seed = n;
                o->has_seed = 1;
            }
        } else {
            return bad_usage("unknown option '%s'", a);
        }
    }
    return 0;
}

/* The output folder exists and takes a file, before any work is done. */
static int prepare_out_dir(const char *dir)
{
    char path[4096];
    size_t n = strlen(dir);
    if (n == 0 || n >= sizeof path - 64) {
        fprintf(stderr, PROG ": %s: output folder name is empty or too long\n", dir);
        return 1;
    }
    /* mkdir -p */
    memcpy(path, dir, n + 1);
    for (size_t i = 1; i <= n; ++i)
        if (path[i] == '/' || path[i] == '\0') {
            char c = path[i];
            path[i] = '\0';
            if (mkdir(path, 0777) != 0 && errno != EEXIST) {
                fprintf(stderr, PROG ": %s: cannot create the output folder: %s\n", path, strerror(errno));
                return 1;
            }
            path[i] = c;
        }
    /* A killed run's temporaries go (only ours, of dead pids: atomic_file.h), so the folder holds whole results. */
    dp_atomic_remove_stale(dir);
    /* The probe is a new file of our own (mkstemp: O_EXCL, never through a link), removed only by us. */
    snprintf(path, sizeof path, "%s/.paint_sim.probe.%ld.XXXXXX", dir, (long)getpid());
    int fd = mkstemp(path);
    if (fd < 0) {
        fprintf(stderr, PROG ": %s: cannot write into the output folder: %s\n", dir, strerror(errno));
        return 1;
    }
    close(fd);
    unlink(path);
    return 0;
}

/* Set by SIGINT/SIGTERM (or a failed run): every job stops at its next check and removes its temporaries. */
static atomic_int stop_signal;
static atomic_int stop_failure;

/* Whether the next output may be written: nothing failed and no signal came (each file is whole or absent). */
static int stopped(int failed)
{
    return failed || atomic_load(&stop_signal) != 0;
}

static void on_signal(int sig)
{
    atomic_store(&stop_signal, sig);
}

/*
 * The protocol's runs, shared by the jobs: each job takes the next run not yet started, runs it
 * with its own dp_run_t (nothing is shared between runs but the read-only config), and files its
 * results under the run's index, so that every output is the same whatever the number of jobs
 * and the order in which they finish.
 */
typedef struct protocol protocol_t;

/* The thread that finishes one run (finish_one), started by the job that ran it. */
typedef struct {
    protocol_t *p;
    long idx;
    dp_run_t *run;
    pthread_t tid;
    int started; /* 1: tid is to be joined */
} finisher_t;

struct protocol {
    const dp_config_t *cfg;
    const options_t *o;
    const dp_condition_t *conds;
    const uint8_t *weights;
    size_t weights_len;
    long n_runs;           /* conditions x runs; run idx = ci * cfg->runs + run */
    atomic_long next;      /* the next run to start */
    atomic_long done_iter; /* iterations done over all runs, for the progress display */
    atomic_int jobs_left;  /* jobs still running */
    int keep_traces;       /* the pictures need every run's trace in memory */
    dp_live_t *live;       /* --serve: the one run is paced and taught from the browser */
    /* per run, written only by the job that ran it */
    dp_metrics_t *metrics;
    dp_trace_t *traces;
    char (*error)[600]; /* "" or the run's one-line failure */
    finisher_t *finishers;
    /* the last adaptive run's cerebellum (--save-weights, fig_weights) */
    double weights_last[DP_CEREB_MAX_BASES];
    size_t n_weights;
    uint8_t *saved;
    size_t saved_len;
};

static int should_stop(void)
{
    return atomic_load(&stop_signal) != 0 || atomic_load(&stop_failure) != 0;
}

/* One run's iterations; the run, or NULL with the reason in p->error[idx] (none after a stop). */
static dp_run_t *run_one(protocol_t *p, long idx)
{
    const dp_config_t *cfg = p->cfg;
    const long run = idx % cfg->runs;
    const dp_condition_t c = p->conds[idx / cfg->runs];
    const uint32_t seed = (uint32_t)(cfg->seed + (unsigned long)run);
    char *why = p->error[idx];
    char path[4200];
    snprintf(path, sizeof path, "%s/trace_%s_%ld.csv", p->o->out, dp_condition_name(c), run);
    dp_run_opts_t ro;
    dp_run_opts_default(&ro);
    ro.keep_trace = p->keep_traces;
    ro.trace_path = p->o->no_trace ? NULL : path;
    dp_error_t err;
    dp_run_t *r = dp_run_create_ex(cfg, c, seed, &ro, &err);
    if (!r) {
        snprintf(why, sizeof p->error[idx], "%s", err.message);
        return NULL;
    }
    if (c == DP_COND_ADAPTIVE && p->weights && dp_run_load_state(r, p->weights, p->weights_len) != DP_OK) {
        snprintf(why, sizeof p->error[idx], "%s: could not be loaded", p->o->load_weights);
        dp_run_destroy(r);
        return NULL;
    }
    if (p->live) {
        int sig = dp_live_execute(p->live, r);
        if (sig != 0) { /* Ctrl-C or SIGTERM (taken by the live loop) */
            atomic_store(&stop_signal, sig);
            dp_run_destroy(r);
            return NULL;
        }
        atomic_fetch_add(&p->done_iter, p->cfg->iterations);
        return r;
    }
    long k = 0;
    while (dp_run_step(r) == 0)
        if (++k % 100 == 0) {
            atomic_fetch_add(&p->done_iter, 100);
            if (should_stop()) {
                dp_run_destroy(r); /* removes the trace's temporary */
                return NULL;
            }
        }
    atomic_fetch_add(&p->done_iter, k % 100);
    return r;
}

/* A finished run to results: metrics, its trace file committed, its trace and weights kept; then destroyed. */
static int finish_one(protocol_t *p, long idx, dp_run_t *r)
{
    const long run = idx % p->cfg->runs;
    const dp_condition_t c = p->conds[idx / p->cfg->runs];
    char *why = p->error[idx];
    int failed = 0;
    if (dp_run_metrics(r, &p->metrics[idx]) != 0) {
        snprintf(why, sizeof p->error[idx], "metrics could not be computed");
        failed = 1;
    }
    if (!failed && dp_run_finish(r) != 0) {
        snprintf(why, sizeof p->error[idx], "%.500s/trace_%s_%ld.csv: %s", p->o->out, dp_condition_name(c), run,
                 strerror(errno));
        failed = 1;
    }
    if (!failed && p->keep_traces) {
        const dp_trace_t *t = dp_run_trace(r);
        if (dp_trace_init(&p->traces[idx], t->n) != 0) {
            snprintf(why, sizeof p->error[idx], "out of memory for the trace");
            failed = 1;
        } else {
            memcpy(p->traces[idx].rows, t->rows, t->n * sizeof *t->rows);
            p->traces[idx].n = t->n;
        }
    }
    if (!failed && c == DP_COND_ADAPTIVE && run == p->cfg->runs - 1) {
        p->n_weights = dp_run_weights(r, p->weights_last, DP_CEREB_MAX_BASES);
        p->saved_len = dp_run_save_state_size(r);
        p->saved = malloc(p->saved_len);
        if (!p->saved || dp_run_save_state(r, p->saved, p->saved_len) != p->saved_len) {
            snprintf(why, sizeof p->error[idx], "out of memory for the weights");
            failed = 1;
        }
    }
    dp_run_destroy(r);
    if (failed)
        atomic_store(&stop_failure, 1);
    return failed ? -1 : 0;
}

static void *finisher_main(void *arg)
{
    finisher_t *f = arg;
    (void)finish_one(f->p, f->idx, f->run);
    return NULL;
}

/*
 * A job runs one run after another. Each finished run is handed to a thread of its own, which
 * commits its trace (the fsync waits on the disk, often longer than the next run computes) while
 * the job goes on to the next run.
 */
static void *job_main(void *arg)
{
    protocol_t *p = arg;
    for (;;) {
        long idx = atomic_fetch_add(&p->next, 1);
        if (idx >= p->n_runs || should_stop())
            break;
        dp_run_t *r = run_one(p, idx);
        if (!r) {
            if (p->error[idx][0])
                atomic_store(&stop_failure, 1);
            continue;
        }
        finisher_t *f = &p->finishers[idx];
        f->p = p;
        f->idx = idx;
        f->run = r;
        f->started = pthread_create(&f->tid, NULL, finisher_main, f) == 0;
        if (!f->started)
            (void)finish_one(p, idx, r);
    }
    atomic_fetch_sub(&p->jobs_left, 1);
    return NULL;
}

static void show_progress(long now, long total, long jobs)
{
    int width = 30, fill = total > 0 ? (int)(width * now / total) : width;
    fprintf(stderr, "\r%ld job%s [%.*s%*s] %3ld%%", jobs, jobs == 1 ? " " : "s", fill, "##############################",
            width - fill, "", total > 0 ? 100 * now / total : 100);
    fflush(stderr);
}

/*
 * Runs the protocol on n_jobs threads; the calling thread only shows the progress and takes the
 * signals (the jobs block them). 0 when every run succeeded, else -1 (after a signal: stop_signal).
 */
static int run_protocol(protocol_t *p, long n_jobs, int show)
{
    if (n_jobs > p->n_runs)
        n_jobs = p->n_runs;
    pthread_t tid[256];
    sigset_t block, old;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &block, &old);
    long started = 0;
    atomic_store(&p->jobs_left, (int)n_jobs);
    for (; started < n_jobs; ++started)
        if (pthread_create(&tid[started], NULL, job_main, p) != 0)
            break;
    atomic_fetch_sub(&p->jobs_left, (int)(n_jobs - started));
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    /* Without a display, join at once: the signal handler runs in this thread while it waits. */
    const long total = p->n_runs * p->cfg->iterations;
    while (show && atomic_load(&p->jobs_left) > 0) {
        show_progress(atomic_load(&p->done_iter), total, started);
        nanosleep(&(struct timespec){0, 50 * 1000 * 1000}, NULL);
    }
    for (long j = 0; j < started; ++j)
        pthread_join(tid[j], NULL);
    for (long i = 0; i < p->n_runs; ++i) /* every job has ended: no finisher is started any more */
        if (p->finishers[i].started)
            pthread_join(p->finishers[i].tid, NULL);
    if (show) {
        show_progress(atomic_load(&p->done_iter), total, started);
        fprintf(stderr, "\n");
    }
    if (started == 0) {
        fprintf(stderr, PROG ": no job could be started\n");
        return -1;
    }
    if (atomic_load(&stop_signal))
        return -1;
    for (long i = 0; i < p->n_runs; ++i)
        if (p->error[i][0]) {
            fprintf(stderr, PROG ": %s\n", p->error[i]);
            return -1;
        }
    return atomic_load(&p->next) >= p->n_runs ? 0 : -1;
}

static int write_summary_row(FILE *f, dp_condition_t c, long run, unsigned long seed, const dp_metrics_t *m)
{
    return fprintf(f, "%s,%ld,%lu,%ld,%ld,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%ld,%ld\n", dp_condition_name(c), run,
                   seed, m->iterations, m->us_episodes, m->us_width_mean, m->us_width_std, m->us_frac, m->us_frac_first,
                   m->us_frac_last, m->outside_frac, m->coverage, m->spill, m->anticipations, m->first_anticipation) < 0
               ? -1
               : 0;
}

static int write_bytes_atomic(const char *path, const uint8_t *buf, size_t len)
{
    dp_atomic_file_t a;
    if (dp_atomic_open(&a, path) != 0)
        return -1;
    if (fwrite(buf, 1, len, a.f) != len) {
        dp_atomic_abort(&a);
        return -1;
    }
    return dp_atomic_commit(&a);
}

/* Reads a saved cerebellum and checks, on a run of cfg, that it loads; 0, or -1 after its one-line message. */
static int load_weights(const dp_config_t *cfg, const char *path, uint8_t **buf, size_t *len)
{
    if ((*buf = (uint8_t *)dp_file_read_all(path, PAINT_SIM_MAX_WEIGHTS_BYTES, len)) == NULL) {
        fprintf(stderr, PROG ": %s: cannot read: %s\n", path, strerror(errno));
        return -1;
    }
    dp_run_t *probe = dp_run_create(cfg, DP_COND_ADAPTIVE, (uint32_t)cfg->seed, NULL);
    dp_status_t st = probe ? dp_run_load_state(probe, *buf, *len) : DP_E_RANGE;
    dp_run_destroy(probe);
    if (st == DP_OK)
        return 0;
    if (st == DP_E_VERSION)
        fprintf(stderr, PROG ": %s: saved-state version %u; this build reads version %u only (save it again)\n", path,
                dp_cereb_image_version(*buf, *len), DP_CEREB_SAVE_VERSION);
    else
        fprintf(stderr, PROG ": %s: not a saved cerebellum for this config (%s)\n", path,
                st == DP_E_MISMATCH ? "made with another cerebellum config" : "bad format or checksum");
    free(*buf);
    *buf = NULL;
    return -1;
}

/* fig_context.png: the adaptive runs (with the layer) against the same runs without it, run here. 0 or 1. */
static int render_context(dp_render_t *rr, const dp_config_t *cfg, const dp_trace_t *with, const char *dir)
{
    char path[4096];
    dp_trace_t *without = calloc((size_t)cfg->runs, sizeof *without);
    int failed = !without || dp_run_without_context(cfg, without, (size_t)cfg->runs, NULL) != 0;
    snprintf(path, sizeof path, "%s/fig_context.png", dir);
    failed = failed || dp_render_set_size(rr, cfg->render_size[0], cfg->render_size[1]) != 0 ||
             dp_render_fig_context(rr, with, (size_t)cfg->runs, without, (size_t)cfg->runs, DP_RENDER_FEEDBACK_WINDOW,
                                   cfg->has_stop ? cfg->stop_at : -1, cfg->has_switch ? cfg->switch_at : -1, path) != 0;
    for (long i = 0; without && i < cfg->runs; ++i)
        dp_trace_free(&without[i]);
    free(without);
    return failed;
}

int main(int argc, char **argv)
{
    options_t o;
    int rc = parse_options(argc, argv, &o);
    if (rc)
        return rc;

    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_error_t err;
    if (o.config && dp_config_load_file(&cfg, o.config, &err) != 0) {
        dp_error_print(stderr, PROG, &err);
        return 2;
    }
    if (o.has_runs)
        cfg.runs = o.runs;
    if (o.has_iterations)
        cfg.iterations = o.iterations;
    if (o.has_seed)
        cfg.seed = (unsigned long)o.seed;
    if (o.condition) {
        cfg.run_reactive = strcmp(o.condition, "adaptive") != 0;
        cfg.run_adaptive = strcmp(o.condition, "reactive") != 0;
    }
    if (o.live.allow_remote && !o.serve)
        return bad_usage("%s", "--allow-remote: only with --serve");
    if (o.serve) { /* one run, one condition: adaptive unless said */
        if ((o.has_runs && o.runs != 1) || (o.condition && !strcmp(o.condition, "both")))
            return bad_usage("%s", "--serve: one run of one condition (no --runs, no --condition both)");
        cfg.runs = 1;
        cfg.run_reactive = o.condition && !strcmp(o.condition, "reactive");
        cfg.run_adaptive = !cfg.run_reactive;
    }
    if (dp_config_check(&cfg, &err) != 0) {
        /* The file alone was valid: the clash comes with the command-line options. */
        fprintf(stderr, PROG ": %s: %s (with the command-line options)\n", o.config ? o.config : "(built-in default)",
                err.message);
        return 2;
    }
    /* The config must also build a run (reachable area, valid shapes) before any file is written. */
    if (dp_run_check(&cfg, &err) != 0) {
        fprintf(stderr, PROG ": %s: %s\n", o.config ? o.config : "(built-in default)", err.message);
        return 2;
    }
    uint8_t *weights = NULL;
    size_t weights_len = 0;
    if (o.load_weights && load_weights(&cfg, o.load_weights, &weights, &weights_len) != 0)
        return 2;
    /* With pictures every run's trace is kept for the figures (120 B a row): bounded, so that a large --runs x
     * --iterations is refused here with a clear line instead of ending in the OOM killer midway
     * (docs/reliability.md). Without pictures nothing is kept: traces are streamed to their files. */
    const double kept_rows = (double)(cfg.run_reactive + cfg.run_adaptive) * (double)cfg.runs * (double)cfg.iterations;
    if (!o.no_render && kept_rows > PAINT_SIM_MAX_KEPT_ROWS) {
        fprintf(stderr,
                PROG
                ": conditions x runs x iterations = %.0f trace rows to keep for the pictures (%.1f GiB), more than "
                "%.0f (%.1f GiB): fewer runs or iterations, or --no-render\n",
                kept_rows, kept_rows * (double)sizeof(dp_trace_row_t) / 1073741824.0, PAINT_SIM_MAX_KEPT_ROWS,
                PAINT_SIM_MAX_KEPT_ROWS * (double)sizeof(dp_trace_row_t) / 1073741824.0);
        free(weights);
        return 2;
    }
    if (prepare_out_dir(o.out) != 0) {
        free(weights);
        return 1;
    }
    dp_live_t *live = NULL;
    if (o.serve) {
        live = dp_live_create(&o.live, &cfg, cfg.run_adaptive ? DP_COND_ADAPTIVE : DP_COND_REACTIVE, &err);
        if (!live) {
            dp_error_print(stderr, PROG, &err);
            free(weights);
            return 1;
        }
        if (o.live.allow_remote)
            fprintf(stderr,
                    PROG ": warning: --allow-remote: listening on %s, beyond this machine: anyone who can reach it "
                         "can take the seat and make the robot grasp (plain HTTP, no password; docs/live.md)\n",
                    dp_live_bound(live));
        printf(PROG ": open %s\n" PROG ": listening on %s\n", dp_live_url(live), dp_live_bound(live));
        fflush(stdout);
    }

    const int n_cond = cfg.run_reactive + cfg.run_adaptive;
    dp_condition_t conds[2];
    int nc = 0;
    if (cfg.run_reactive)
        conds[nc++] = DP_COND_REACTIVE;
    if (cfg.run_adaptive)
        conds[nc++] = DP_COND_ADAPTIVE;

    /* Every run's metrics; with pictures, every run's trace too (the figures need them all). */
    protocol_t p;
    memset(&p, 0, sizeof p);
    p.cfg = &cfg;
    p.o = &o;
    p.conds = conds;
    p.weights = weights;
    p.weights_len = weights_len;
    p.n_runs = (long)n_cond * cfg.runs;
    p.keep_traces = !o.no_render;
    p.live = live;
    p.metrics = calloc((size_t)p.n_runs, sizeof *p.metrics);
    p.traces = calloc((size_t)p.n_runs, sizeof *p.traces);
    p.error = calloc((size_t)p.n_runs, sizeof *p.error);
    p.finishers = calloc((size_t)p.n_runs, sizeof *p.finishers);
    if (!p.traces || !p.metrics || !p.error || !p.finishers) {
        fprintf(stderr, PROG ": out of memory\n");
        return 1;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    long n_jobs = live ? 1 : o.jobs;
    if (n_jobs <= 0) {
        long cores = sysconf(_SC_NPROCESSORS_ONLN);
        n_jobs = cores < 1 ? 1 : (cores > 256 ? 256 : cores);
    }
    int failed = run_protocol(&p, n_jobs, isatty(2) && !o.quiet) != 0;
    dp_metrics_t *metrics = p.metrics;
    dp_trace_t *traces = p.traces;
    const size_t n_weights = p.n_weights;
    const double *weights_last = p.weights_last;
    const uint8_t *saved = p.saved;
    const size_t saved_len = p.saved_len;
    char path[4096];

    /* config.yaml, the weights, the pictures, and summary.csv last; each written whole */
    if (!stopped(failed)) {
        dp_atomic_file_t a;
        snprintf(path, sizeof path, "%s/config.yaml", o.out);
        if (dp_atomic_open(&a, path) != 0 || dp_config_write(&cfg, a.f) != 0 || dp_atomic_commit(&a) != 0) {
            fprintf(stderr, PROG ": %s: %s\n", path, strerror(errno));
            failed = 1;
        }
    }
    if (!stopped(failed) && o.save_weights) {
        if (!saved) {
            fprintf(stderr, PROG ": --save-weights: no adaptive run to save\n");
            failed = 1;
        } else if (write_bytes_atomic(o.save_weights, saved, saved_len) != 0) {
            fprintf(stderr, PROG ": %s: %s\n", o.save_weights, strerror(errno));
            failed = 1;
        }
    }

    /* Pictures from the recorded traces. */
    if (!stopped(failed) && !o.no_render) {
        dp_render_t *rr = dp_render_create(cfg.render_size[0], cfg.render_size[1]);
        if (!rr) {
            fprintf(stderr, PROG ": the off-screen renderer could not start (use --no-render)\n");
            failed = 1;
        } else {
            dp_render_scene_t scene;
            dp_config_map_scene(&cfg, &scene);
            const dp_trace_t *rx = cfg.run_reactive ? &traces[0] : NULL;
            const dp_trace_t *ad = cfg.run_adaptive ? &traces[(size_t)(n_cond - 1) * (size_t)cfg.runs] : NULL;
            for (int ci = 0; ci < n_cond && !stopped(failed); ++ci)
                for (long run = 0; run < cfg.runs && !stopped(failed); ++run) {
                    snprintf(path, sizeof path, "%s/paint_%s_%ld.png", o.out, dp_condition_name(conds[ci]), run);
                    if (dp_render_painting(rr, &scene, &traces[(size_t)ci * (size_t)cfg.runs + (size_t)run], path) != 0)
                        failed = 1;
                }
            if (!stopped(failed) &&
                dp_render_figures(rr, &scene, cfg.render_size[0], cfg.render_size[1], rx, rx ? (size_t)cfg.runs : 0, ad,
                                  ad ? (size_t)cfg.runs : 0, o.out) != 0) {
                snprintf(path, sizeof path, "%s/fig_*.png", o.out);
                failed = 1;
            }
            if (!stopped(failed) && n_weights > 0) {
                int fw, fh;
                dp_render_picture_size(DP_RENDER_FIG_WEIGHTS, cfg.render_size[0], cfg.render_size[1], &fw, &fh);
                snprintf(path, sizeof path, "%s/fig_weights.png", o.out);
                failed = dp_render_set_size(rr, fw, fh) != 0 ||
                         dp_render_fig_weights(rr, weights_last, cfg.thresholds, DP_CONFIG_N_THRESHOLDS, cfg.tau_decay,
                                               (size_t)cfg.replicas, cfg.weight_limit, path) != 0;
            }
            if (!failed && cfg.context_enabled && ad && (failed = render_context(rr, &cfg, ad, o.out)) != 0)
                snprintf(path, sizeof path, "%s/fig_context.png", o.out);
            if (failed)
                fprintf(stderr, PROG ": %s: %s\n", path, dp_render_error(rr));
            dp_render_destroy(rr);
        }
    }

    /*
     * summary.csv last: its presence says that every other file of the run is whole, so that a sweep counts a point
     * done by it alone (a run killed before it leaves the point to be redone; docs/sweep.md, "Done, and reruns").
     */
    if (!stopped(failed)) {
        dp_atomic_file_t a;
        snprintf(path, sizeof path, "%s/summary.csv", o.out);
        if (dp_atomic_open(&a, path) != 0) {
            failed = 1;
        } else {
            fputs("condition,run,seed,iterations,us_episodes,us_width_mean,us_width_std,us_frac,us_frac_first,"
                  "us_frac_last,outside_frac,coverage,spill,anticipations,first_anticipation\n",
                  a.f);
            for (int ci = 0; ci < n_cond; ++ci)
                for (long run = 0; run < cfg.runs; ++run)
                    write_summary_row(a.f, conds[ci], run, cfg.seed + (unsigned long)run,
                                      &metrics[(size_t)ci * (size_t)cfg.runs + (size_t)run]);
            if (dp_atomic_commit(&a) != 0)
                failed = 1;
        }
        if (failed)
            fprintf(stderr, PROG ": %s: %s\n", path, strerror(errno));
    }
    for (size_t i = 0; i < (size_t)n_cond * (size_t)cfg.runs; ++i)
        dp_trace_free(&traces[i]);
    free(traces);
    free(metrics);
    free(p.error);
    free(p.finishers);
    free(weights);
    free(p.saved);
    int sig = atomic_load(&stop_signal);
    if (sig) {
        dp_live_destroy(live);
        fprintf(stderr, PROG ": interrupted by signal %d: no partial file left\n", sig);
        return 128 + sig;
    }
    dp_live_destroy(live);
    if (!failed && !o.quiet)
        fprintf(stderr, PROG ": results in %s/\n", o.out);
    return failed ? 1 : 0;
}
