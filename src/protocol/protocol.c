/* The protocol runner: the runs on a pool of threads, stopped by a signal, then the output folder (protocol.h). */
#include "dacpaint/protocol.h"

#include <errno.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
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
#include "dacpaint/config_map.h"
#include "dacpaint/error.h"
#include "dacpaint/render.h"

#define MAX_JOBS 256
#define MAX_KEPT_ROWS 33554432.0 /* 2^25 rows of 120 B: 3.75 GiB of kept traces */
#define ERR_LEN DP_ERROR_MESSAGE_LEN
#define TRIM_ROWS 100000 /* a painting of this many rows or more gives its driver buffers back */

/*
 * Set by SIGINT/SIGTERM while a protocol with def.signals runs: a signal handler reaches nothing but a
 * process-wide flag, so one such protocol runs at a time. Every job stops at its next check and removes its
 * temporaries.
 */
static atomic_int protocol_signal;

static void on_signal(int sig)
{
    atomic_store(&protocol_signal, sig);
}

void dp_protocol_def_default(dp_protocol_def_t *d)
{
    memset(d, 0, sizeof *d);
    d->traces = 1;
    d->render = 1;
    d->signals = 1;
    d->frames_every = 1;
}

int dp_protocol_check(const dp_config_t *cfg, const dp_protocol_def_t *d, dp_error_t *err)
{
    if (d->state) {
        dp_run_t *probe = dp_run_create(cfg, DP_COND_ADAPTIVE, (uint32_t)cfg->seed, NULL);
        dp_status_t st = probe ? dp_run_load_state(probe, d->state, d->state_len) : DP_E_RANGE;
        dp_run_destroy(probe);
        const char *name = d->state_name ? d->state_name : "the saved state";
        if (st == DP_E_VERSION)
            return dp_error_set(err, "%s: saved-state version %u; this build reads version %u only (save it again)",
                                name, dp_cereb_image_version(d->state, d->state_len), DP_CEREB_SAVE_VERSION);
        if (st != DP_OK)
            return dp_error_set(err, "%s: not a saved cerebellum for this config (%s)", name,
                        st == DP_E_MISMATCH ? "made with another cerebellum config" : "bad format or checksum");
    }
    /* With pictures every run's trace is kept for the figures (120 B a row): bounded, so that a large runs x
     * iterations is refused here with a clear line instead of ending in the OOM killer midway
     * (docs/reliability.md). Without pictures nothing is kept: traces are streamed to their files. */
    const double kept_rows = (double)(cfg->run_reactive + cfg->run_adaptive) * (double)cfg->runs * (double)cfg->iterations;
    if (d->out_dir && d->render && kept_rows > MAX_KEPT_ROWS)
        return dp_error_set(err,
                            "conditions x runs x iterations = %.0f trace rows to keep for the pictures (%.1f GiB), more "
                            "than %.0f (%.1f GiB): fewer runs or iterations, or --no-render",
                            kept_rows, kept_rows * (double)sizeof(dp_trace_row_t) / 1073741824.0, MAX_KEPT_ROWS,
                            MAX_KEPT_ROWS * (double)sizeof(dp_trace_row_t) / 1073741824.0);
    return 0;
}

int dp_protocol_prepare_dir(const char *dir, dp_error_t *err)
{
    char path[4096];
    size_t n = strlen(dir);
    if (n == 0 || n >= sizeof path - 64)
        return dp_error_set(err, "%s: output folder name is empty or too long", dir);
    if (dp_make_dirs(dir, path, sizeof path) != 0)
        return dp_error_set(err, "%s: cannot create the output folder: %s", path, strerror(errno));
    /* A killed run's temporaries go (only ours, of dead pids: atomic_file.h), so the folder holds whole results. */
    dp_atomic_remove_stale(dir);
    /* The probe is a new file of our own (mkstemp: O_EXCL, never through a link), removed only by us. */
    snprintf(path, sizeof path, "%s/.paint_sim.probe.%ld.XXXXXX", dir, (long)getpid());
    int fd = mkstemp(path);
    if (fd < 0)
        return dp_error_set(err, "%s: cannot write into the output folder: %s", dir, strerror(errno));
    close(fd);
    unlink(path);
    return 0;
}

/*
 * The protocol's runs, shared by the jobs: each job takes the next run not yet started, runs it with its own
 * dp_run_t (nothing is shared between runs but the read-only config), and files its results under the run's
 * index, so that every output is the same whatever the number of jobs and the order in which they finish.
 */
typedef struct protocol protocol_t;

/*
 * The pictures as the runs go: each run's painting is drawn by the thread that finishes it (one renderer, taken
 * in turn under a lock; the PNG is encoded outside the lock, so on every core) into a temporary committed after
 * summary.csv, and the run leaves the figures its compact record (fig_feedback's hits per window). Only the
 * traces a figure draws row by row are kept: run 0 of each condition (fig_trace, fig_switch), and the adaptive
 * runs when fig_context is drawn (docs/pictures.md).
 */
typedef struct {
    dp_render_t *rr;
    pthread_mutex_t lock; /* rr is used by one finisher at a time */
    dp_render_scene_t scene;
    dp_atomic_file_t *painting; /* per run: its painting's PNG, staged */
    int *staged;                /* per run: 1 when painting[i] is open */
    uint32_t *hits;             /* per run, n_windows_max each */
    dp_render_hits_t *runs;     /* per run: its hits */
    size_t n_windows_max;
    dp_trace_t *kept; /* per run: the trace of the runs a figure draws row by row, else empty */
} pictures_t;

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
    const dp_protocol_def_t *d;
    dp_protocol_result_t *res;
    long n_runs;           /* conditions x runs; run idx = ci * cfg->runs + run */
    atomic_long next;      /* the next run to start */
    atomic_long done_iter; /* iterations done over all runs, for the progress display */
    atomic_int jobs_left;  /* jobs still running */
    atomic_int failure;    /* a run failed: the others stop */
    int keep_traces;       /* the caller asked for every run's trace (res->traces) */
    pictures_t *pic;       /* with pictures: what the runs leave for them as they finish; else NULL */
    char (*error)[ERR_LEN]; /* per run, written only by the job that ran it: "" or the run's one-line failure */
    finisher_t *finishers;
};

static int should_stop(protocol_t *p)
{
    return atomic_load(&protocol_signal) != 0 || atomic_load(&p->failure) != 0;
}

/* One run's iterations; the run, or NULL with the reason in p->error[idx] (none after a stop). */
static dp_run_t *run_one(protocol_t *p, long idx)
{
    const dp_config_t *cfg = p->cfg;
    const long run = idx % cfg->runs;
    const dp_condition_t c = p->res->conditions[idx / cfg->runs];
    const uint32_t seed = (uint32_t)(cfg->seed + (unsigned long)run);
    char *why = p->error[idx];
    char path[4200];
    dp_run_opts_t ro;
    dp_run_opts_default(&ro);
    ro.keep_trace = p->keep_traces || p->pic != NULL;
    if (idx == 0 && p->d->frames_dir) {
        ro.frames_dir = p->d->frames_dir;
        ro.frames_every = p->d->frames_every > 0 ? p->d->frames_every : 1;
    }
    ro.backend = p->d->backend;
    if (p->d->out_dir && p->d->traces) {
        snprintf(path, sizeof path, "%s/trace_%s_%ld.csv", p->d->out_dir, dp_condition_name(c), run);
        ro.trace_path = path;
    } else {
        ro.trace_path = NULL;
    }
    dp_error_t e;
    dp_run_t *r = dp_run_create_ex(cfg, c, seed, &ro, &e);
    if (!r) {
        snprintf(why, ERR_LEN, "%s", e.message);
        return NULL;
    }
    if (c == DP_COND_ADAPTIVE && p->d->state && dp_run_load_state(r, p->d->state, p->d->state_len) != DP_OK) {
        snprintf(why, ERR_LEN, "%s: could not be loaded", p->d->state_name ? p->d->state_name : "the saved state");
        dp_run_destroy(r);
        return NULL;
    }
    if (p->d->live) {
        int sig = dp_live_execute(p->d->live, r);
        if (sig != 0) { /* Ctrl-C or SIGTERM (taken by the live loop): its number */
            atomic_store(&protocol_signal, sig);
            dp_run_destroy(r);
            return NULL;
        }
        atomic_fetch_add(&p->done_iter, cfg->iterations);
        return r;
    }
    long k = 0;
    while (dp_run_step(r) == 0)
        if (++k % 100 == 0) {
            atomic_fetch_add(&p->done_iter, 100);
            if (should_stop(p)) {
                dp_run_destroy(r); /* removes the trace's temporary */
                return NULL;
            }
        }
    atomic_fetch_add(&p->done_iter, k % 100);
    if (dp_run_error(r)) { /* the board failed: the run stops here, its trace's temporary removed */
        dp_error_format(dp_run_error(r), why, ERR_LEN);
        dp_run_destroy(r);
        return NULL;
    }
    return r;
}

static int copy_trace(const dp_trace_t *t, dp_trace_t *to)
{
    if (dp_trace_init(to, t->n) != 0)
        return -1;
    memcpy(to->rows, t->rows, t->n * sizeof *t->rows);
    to->n = t->n;
    return 0;
}

/* Whether a figure draws run idx's rows: run 0 of each condition, and with fig_context every adaptive run. */
static int figure_needs_trace(const protocol_t *p, long idx)
{
    return idx % p->cfg->runs == 0 ||
           (p->cfg->context_enabled && p->res->conditions[idx / p->cfg->runs] == DP_COND_ADAPTIVE);
}

/* Run idx's part of the pictures (pictures_t): its painting staged and its hits. */
static int picture_of_run(protocol_t *p, long idx, const dp_run_t *r, char *why)
{
    pictures_t *pic = p->pic;
    const dp_config_t *cfg = p->cfg;
    const dp_trace_t *t = dp_run_trace(r);
    const long run = idx % cfg->runs;
    const dp_condition_t c = p->res->conditions[idx / cfg->runs];
    pic->runs[idx].hits = pic->hits + (size_t)idx * pic->n_windows_max;
    pic->runs[idx].n_windows =
        dp_render_feedback_hits(t, DP_RENDER_FEEDBACK_WINDOW, pic->hits + (size_t)idx * pic->n_windows_max,
                                pic->n_windows_max);
    char path[4200];
    snprintf(path, sizeof path, "%s/paint_%s_%ld.png", p->d->out_dir, dp_condition_name(c), run);
    const int w = cfg->render_size[0], h = cfg->render_size[1];
    uint8_t *rgb = malloc((size_t)w * (size_t)h * 3);
    if (!rgb) {
        snprintf(why, ERR_LEN, "%.500s: out of memory", path);
        return -1;
    }
    pthread_mutex_lock(&pic->lock);
    int failed = dp_render_set_size(pic->rr, w, h) != 0 || dp_render_painting(pic->rr, &pic->scene, t, NULL) != 0;
    if (failed)
        snprintf(why, ERR_LEN, "%.500s: %s", path, dp_render_error(pic->rr));
    else
        memcpy(rgb, dp_render_frame(pic->rr), (size_t)w * (size_t)h * 3);
    dp_render_release(pic->rr);
#ifdef __GLIBC__
    /* The driver's buffers for a long painting were taken from this thread's malloc arena; give them back, or the
     * next picture, drawn from another thread's arena, stacks its own on top (a 2 x 10^5-iteration run: 379 MB).
     * Short paintings' buffers are small and reused: trimming them only costs page faults. */
    if (t->n >= TRIM_ROWS)
        malloc_trim(0);
#endif
    pthread_mutex_unlock(&pic->lock);
    if (!failed && dp_render_png_stage(path, rgb, w, h, &pic->painting[idx]) != 0) {
        snprintf(why, ERR_LEN, "%.500s: %s", path, strerror(errno));
        failed = 1;
    }
    pic->staged[idx] = !failed;
    free(rgb);
    return failed ? -1 : 0;
}

/* A finished run to results: metrics, its trace file committed, its trace and weights kept; then destroyed. */
static int finish_one(protocol_t *p, long idx, dp_run_t *r)
{
    const dp_config_t *cfg = p->cfg;
    dp_protocol_result_t *res = p->res;
    const long run = idx % cfg->runs;
    const dp_condition_t c = res->conditions[idx / cfg->runs];
    char *why = p->error[idx];
    int failed = 0;
    dp_run_vision_t v;
    if (idx == 0 && dp_run_vision(r, &v) == 0) {
        const size_t n = (size_t)v.cfg.width * v.cfg.height;
        res->vision_frame = malloc(n); /* written by this run's finisher only */
        if (res->vision_frame) {
            memcpy(res->vision_frame, v.frame, n);
            res->vision_cfg = v.cfg;
        }
    }
    if (dp_run_metrics(r, &res->metrics[idx]) != 0) {
        snprintf(why, ERR_LEN, "metrics could not be computed");
        failed = 1;
    }
    if (!failed && dp_run_finish(r) != 0) {
        snprintf(why, ERR_LEN, "%.500s/trace_%s_%ld.csv: %s", p->d->out_dir, dp_condition_name(c), run,
                 strerror(errno));
        failed = 1;
    }
    if (!failed && p->keep_traces && copy_trace(dp_run_trace(r), &res->traces[idx]) != 0) {
        snprintf(why, ERR_LEN, "out of memory for the trace");
        failed = 1;
    }
    if (!failed && p->pic && picture_of_run(p, idx, r, why) != 0)
        failed = 1;
    if (!failed && c == DP_COND_ADAPTIVE && run == cfg->runs - 1) {
        res->n_weights = dp_run_weights(r, res->weights, DP_CEREB_MAX_BASES);
        res->state_len = dp_run_save_state_size(r);
        res->state = malloc(res->state_len);
        if (!res->state || dp_run_save_state(r, res->state, res->state_len) != res->state_len) {
            snprintf(why, ERR_LEN, "out of memory for the weights");
            failed = 1;
        }
    }
    if (!failed && p->d->finished)
        p->d->finished(p->d->finished_ctx, idx, r);
    if (!failed && p->pic && !p->keep_traces && figure_needs_trace(p, idx))
        dp_run_take_trace(r, &p->pic->kept[idx]); /* the figures' rows, moved out of the run */
    dp_run_destroy(r);
    if (failed)
        atomic_store(&p->failure, 1);
    return failed ? -1 : 0;
}

static void *finisher_main(void *arg)
{
    finisher_t *f = arg;
    (void)finish_one(f->p, f->idx, f->run);
    return NULL;
}

/*
 * A job runs one run after another. Each finished run is handed to a thread of its own, which commits its trace
 * (the fsync waits on the disk, often longer than the next run computes) while the job goes on to the next run.
 */
static void *job_main(void *arg)
{
    protocol_t *p = arg;
    for (;;) {
        long idx = atomic_fetch_add(&p->next, 1);
        if (idx >= p->n_runs || should_stop(p))
            break;
        dp_run_t *r = run_one(p, idx);
        if (!r) {
            if (p->error[idx][0])
                atomic_store(&p->failure, 1);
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

/* Runs the runs on n_jobs threads; the calling thread only shows the progress and takes the signals (the jobs
 * block them). 0 when every run succeeded, else -1 with err (empty after a signal). */
static int run_all(protocol_t *p, long n_jobs, dp_error_t *err)
{
    if (n_jobs > p->n_runs)
        n_jobs = p->n_runs;
    pthread_t tid[MAX_JOBS];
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
    const int show = p->d->progress;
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
    if (started == 0)
        return dp_error_set(err, "no job could be started");
    if (atomic_load(&protocol_signal))
        return -1;
    for (long i = 0; i < p->n_runs; ++i)
        if (p->error[i][0])
            return dp_error_set(err, "%s", p->error[i]);
    return atomic_load(&p->next) >= p->n_runs ? 0 : -1;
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

/* Whether the next output may be written: nothing failed and no signal came (each file is whole or absent). */
static int stopped(int failed)
{
    return failed || atomic_load(&protocol_signal) != 0;
}

/* config.yaml and the saved state, each whole; 0 or -1 with err. */
static int write_results(const dp_config_t *cfg, const dp_protocol_def_t *d, const dp_protocol_result_t *res,
                         dp_error_t *err)
{
    char path[4096];
    dp_atomic_file_t a;
    snprintf(path, sizeof path, "%s/config.yaml", d->out_dir);
    if (dp_atomic_open(&a, path) != 0 || dp_config_write(cfg, a.f) != 0 || dp_atomic_commit(&a) != 0)
        return dp_error_set(err, "%s: %s", path, strerror(errno));
    if (stopped(0) || !d->save_state)
        return stopped(0) ? -1 : 0;
    if (!res->state)
        return dp_error_set(err, "--save-weights: no adaptive run to save");
    if (write_bytes_atomic(d->save_state, res->state, res->state_len) != 0)
        return dp_error_set(err, "%s: %s", d->save_state, strerror(errno));
    return 0;
}

/*
 * summary.csv, whole, after every other file of the run: its presence says they are all whole, so that a sweep
 * counts a point done by it alone (a run killed before it leaves the point to be redone; docs/sweep.md, "Done,
 * and reruns"). 0 or -1 with err.
 */
static int write_summary(const dp_protocol_def_t *d, const dp_protocol_result_t *res, dp_error_t *err)
{
    char path[4096];
    dp_atomic_file_t a;
    snprintf(path, sizeof path, "%s/summary.csv", d->out_dir);
    if (dp_atomic_open(&a, path) != 0)
        return dp_error_set(err, "%s: %s", path, strerror(errno));
    (void)dp_summary_write(a.f, res);
    if (dp_atomic_commit(&a) != 0)
        return dp_error_set(err, "%s: %s", path, strerror(errno));
    return 0;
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

static int sized(dp_render_t *r, dp_render_picture_t which, const dp_config_t *cfg)
{
    int w, h;
    dp_render_picture_size(which, cfg->render_size[0], cfg->render_size[1], &w, &h);
    return dp_render_set_size(r, w, h);
}

/*
 * The paintings staged by the runs committed, then the figures from the runs' records (the same pictures, in the
 * same order, as dp_render_figures draws from every trace); 0 or -1 with err.
 */
static int write_pictures(const dp_config_t *cfg, const dp_protocol_def_t *d, const dp_protocol_result_t *res,
                          pictures_t *pic, dp_error_t *err)
{
    dp_render_t *rr = pic->rr;
    char path[4096];
    int failed = 0;
    const int n_cond = res->n_conditions;
    const size_t runs = (size_t)cfg->runs;
    const dp_trace_t *traces = res->traces ? res->traces : pic->kept;
    const size_t ad_first = (size_t)(n_cond - 1) * runs;
    const dp_trace_t *rx = cfg->run_reactive ? &traces[0] : NULL;
    const dp_trace_t *ad = cfg->run_adaptive ? &traces[ad_first] : NULL;
    for (size_t i = 0; i < (size_t)n_cond * runs && !stopped(failed); ++i) {
        snprintf(path, sizeof path, "%s/paint_%s_%ld.png", d->out_dir, dp_condition_name(res->conditions[i / runs]),
                 (long)(i % runs));
        pic->staged[i] = 0;
        if (dp_atomic_commit(&pic->painting[i]) != 0)
            return dp_error_set(err, "%s: %s", path, strerror(errno));
    }
    snprintf(path, sizeof path, "%s/fig_trace.png", d->out_dir);
    failed = failed || stopped(0) || sized(rr, DP_RENDER_FIG_TRACE, cfg) != 0 ||
             dp_render_fig_trace(rr, &pic->scene, rx, ad, path) != 0;
    if (!failed && !stopped(0)) {
        snprintf(path, sizeof path, "%s/fig_feedback.png", d->out_dir);
        failed = sized(rr, DP_RENDER_FIG_FEEDBACK, cfg) != 0 ||
                 dp_render_fig_feedback_hits(rr, pic->runs, rx ? runs : 0, pic->runs + ad_first, ad ? runs : 0,
                                             DP_RENDER_FEEDBACK_WINDOW, path) != 0;
    }
    if (!failed && !stopped(0) && pic->scene.n_shapes == 2) {
        snprintf(path, sizeof path, "%s/fig_switch.png", d->out_dir);
        failed = sized(rr, DP_RENDER_FIG_SWITCH, cfg) != 0 ||
                 dp_render_fig_switch(rr, &pic->scene, ad ? ad : rx, path) != 0;
    }
    if (!failed && !stopped(0) && res->n_weights > 0) {
        snprintf(path, sizeof path, "%s/fig_weights.png", d->out_dir);
        failed = sized(rr, DP_RENDER_FIG_WEIGHTS, cfg) != 0 ||
                 dp_render_fig_weights(rr, res->weights, cfg->thresholds, DP_CONFIG_N_THRESHOLDS, cfg->tau_decay,
                                       (size_t)cfg->replicas, cfg->weight_limit, path) != 0;
    }
    if (!failed && !stopped(0) && cfg->context_enabled && ad && (failed = render_context(rr, cfg, ad, d->out_dir)) != 0)
        snprintf(path, sizeof path, "%s/fig_context.png", d->out_dir);
    if (!failed && res->vision_frame) {
        snprintf(path, sizeof path, "%s/fig_vision.png", d->out_dir);
        failed = dp_render_set_size(rr, 960, 400) != 0 ||
                 dp_render_fig_vision(rr, &res->vision_cfg, res->vision_frame, path) != 0;
    }
    if (failed)
        dp_error_set(err, "%s: %s", path, dp_render_error(rr));
    return failed || stopped(0) ? -1 : 0;
}

/* Every painting not committed is removed (a failure or a signal: nothing more appears). Also the way out of a
 * pictures_create that failed part way (any array may be NULL, nothing staged, no renderer). */
static void pictures_destroy(pictures_t *pic, long n_runs)
{
    if (!pic)
        return;
    for (long i = 0; pic->staged && pic->kept && i < n_runs; ++i) {
        if (pic->staged[i])
            dp_atomic_abort(&pic->painting[i]);
        dp_trace_free(&pic->kept[i]);
    }
    dp_render_destroy(pic->rr);
    free(pic->painting);
    free(pic->staged);
    free(pic->hits);
    free(pic->runs);
    free(pic->kept);
    pthread_mutex_destroy(&pic->lock);
    free(pic);
}

/* What the pictures need, before the runs: the renderer (released, for the finishers' threads) and the records. */
static pictures_t *pictures_create(const dp_config_t *cfg, long n_runs, dp_error_t *err)
{
    pictures_t *pic = calloc(1, sizeof *pic);
    if (!pic) {
        dp_error_set(err, "out of memory");
        return NULL;
    }
    pic->n_windows_max = (size_t)cfg->iterations / DP_RENDER_FEEDBACK_WINDOW;
    pic->painting = calloc((size_t)n_runs, sizeof *pic->painting);
    pic->staged = calloc((size_t)n_runs, sizeof *pic->staged);
    pic->hits = calloc((size_t)n_runs * pic->n_windows_max + 1, sizeof *pic->hits);
    pic->runs = calloc((size_t)n_runs, sizeof *pic->runs);
    pic->kept = calloc((size_t)n_runs, sizeof *pic->kept);
    pthread_mutex_init(&pic->lock, NULL);
    dp_config_map_scene(cfg, &pic->scene);
    if (!pic->painting || !pic->staged || !pic->hits || !pic->runs || !pic->kept)
        dp_error_set(err, "out of memory");
    else if (!(pic->rr = dp_render_create(cfg->render_size[0], cfg->render_size[1])))
        dp_error_set(err, "the off-screen renderer could not start (use --no-render)");
    else {
        dp_render_release(pic->rr);
        return pic;
    }
    pictures_destroy(pic, n_runs);
    return NULL;
}

int dp_protocol_run(const dp_config_t *cfg, const dp_protocol_def_t *d, dp_protocol_result_t *res, dp_error_t *err)
{
    memset(res, 0, sizeof *res);
    dp_error_set(err, "%s", "");
    if (cfg->run_reactive)
        res->conditions[res->n_conditions++] = DP_COND_REACTIVE;
    if (cfg->run_adaptive)
        res->conditions[res->n_conditions++] = DP_COND_ADAPTIVE;
    res->runs = cfg->runs;
    res->seed = cfg->seed;
    res->iterations = cfg->iterations;

    protocol_t p;
    memset(&p, 0, sizeof p);
    p.cfg = cfg;
    p.d = d;
    p.res = res;
    p.n_runs = (long)res->n_conditions * cfg->runs;
    p.keep_traces = d->keep_traces;
    if (d->out_dir && d->render && !(p.pic = pictures_create(cfg, p.n_runs, err)))
        return -1;
    res->metrics = calloc((size_t)p.n_runs, sizeof *res->metrics);
    res->traces = p.keep_traces ? calloc((size_t)p.n_runs, sizeof *res->traces) : NULL;
    p.error = calloc((size_t)p.n_runs, sizeof *p.error);
    p.finishers = calloc((size_t)p.n_runs, sizeof *p.finishers);
    if (!res->metrics || (p.keep_traces && !res->traces) || !p.error || !p.finishers) {
        free(p.error);
        free(p.finishers);
        pictures_destroy(p.pic, p.n_runs);
        return dp_error_set(err, "out of memory");
    }

    struct sigaction sa, old_int, old_term;
    if (d->signals) {
        atomic_store(&protocol_signal, 0);
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_signal;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGINT, &sa, &old_int);
        sigaction(SIGTERM, &sa, &old_term);
    }
    long n_jobs = d->live || d->backend ? 1 : d->jobs; /* one person, one board: one run at a time */
    if (n_jobs <= 0) {
        long cores = sysconf(_SC_NPROCESSORS_ONLN);
        n_jobs = cores < 1 ? 1 : (cores > MAX_JOBS ? MAX_JOBS : cores);
    }
    int rc = run_all(&p, n_jobs > MAX_JOBS ? MAX_JOBS : n_jobs, err);
    free(p.error);
    free(p.finishers);
    if (rc == 0 && d->out_dir && !stopped(0))
        rc = write_results(cfg, d, res, err);
    if (rc == 0 && p.pic && !stopped(0))
        rc = write_pictures(cfg, d, res, p.pic, err);
    pictures_destroy(p.pic, p.n_runs);
    if (rc == 0 && d->out_dir && !stopped(0))
        rc = write_summary(d, res, err);
    res->signal = atomic_load(&protocol_signal);
    if (d->signals) {
        sigaction(SIGINT, &old_int, NULL);
        sigaction(SIGTERM, &old_term, NULL);
        atomic_store(&protocol_signal, 0);
    }
    if (res->signal) {
        dp_error_set(err, "%s", "");
        return -1;
    }
    return rc;
}

void dp_protocol_result_free(dp_protocol_result_t *res)
{
    if (!res)
        return;
    for (long i = 0; res->traces && i < (long)res->n_conditions * res->runs; ++i)
        dp_trace_free(&res->traces[i]);
    free(res->traces);
    free(res->metrics);
    free(res->state);
    free(res->vision_frame);
    memset(res, 0, sizeof *res);
}
