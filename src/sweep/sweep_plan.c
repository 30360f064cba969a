/* A sweep's folder: the points' configs, jobs.txt, slurm.sh; and the local engine that runs the same jobs. */
/* realpath */
#define _XOPEN_SOURCE 700
#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dacpaint/atomic_file.h"
#include "sweep_internal.h"

#define PATH_CAP DP_SWEEP_PATH_CAP

void dp_sweep_point_dir(const dp_sweep_t *s, const char *out_dir, size_t point, char *buf, size_t len)
{
    /* A name that does not fit is cut, and then names no folder of the sweep: the callers' writes fail. */
    if (snprintf(buf, len, "%s/points/%0*zu", out_dir, s->id_width, point) >= (int)len && len > 0)
        buf[0] = '\0';
}

bool dp_sweep_point_done(const dp_sweep_t *s, const char *out_dir, size_t point)
{
    char dir[PATH_CAP], path[PATH_CAP + 16];
    dp_sweep_point_dir(s, out_dir, point, dir, sizeof dir);
    snprintf(path, sizeof path, "%s/summary.csv", dir);
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* The config as dp_config_write puts it, in a heap string (caller frees); NULL on failure. */
static char *config_text(const dp_config_t *cfg, size_t *len)
{
    char *buf = NULL;
    FILE *f = open_memstream(&buf, len);
    if (!f)
        return NULL;
    int rc = dp_config_write(cfg, f);
    if (fclose(f) != 0 || rc != 0) {
        free(buf);
        return NULL;
    }
    return buf;
}

/*
 * The point's config.yaml: written when absent; when present (a rerun) it must load to the same
 * config, or the folder holds another sweep's results and reusing them would be wrong.
 */
static int write_point_config(const dp_sweep_t *s, size_t p, const char *dir, dp_error_t *err)
{
    char path[PATH_CAP + 16];
    snprintf(path, sizeof path, "%s/config.yaml", dir);
    size_t want_len;
    char *want = config_text(&s->points[p], &want_len);
    if (!want)
        return dp_error_set(err, "point %zu: its config cannot be written", p);
    struct stat st;
    int rc = 0;
    if (stat(path, &st) == 0) {
        dp_config_t have;
        dp_config_default(&have);
        dp_error_t e;
        size_t have_len = 0;
        char *have_text = dp_config_load_file(&have, path, &e) == 0 ? config_text(&have, &have_len) : NULL;
        if (!have_text || have_len != want_len || memcmp(have_text, want, want_len) != 0)
            rc = dp_error_set_at(err, path, 0, 0,
                                 "holds another config than point %zu of this spec (another sweep's folder?): "
                                 "use a new --out or remove it",
                                 p);
        free(have_text);
    } else {
        dp_atomic_file_t a;
        if (dp_atomic_open(&a, path) != 0)
            rc = dp_error_set_at(err, path, 0, 0, "%s", strerror(errno));
        else if (fwrite(want, 1, want_len, a.f) != want_len) {
            dp_atomic_abort(&a);
            rc = dp_error_set_at(err, path, 0, 0, "%s", strerror(errno));
        } else if (dp_atomic_commit(&a) != 0)
            rc = dp_error_set_at(err, path, 0, 0, "%s", strerror(errno));
    }
    free(want);
    return rc;
}

/* 'text' quoted for sh: single quotes, each ' as '\''. */
static void put_quoted(FILE *f, const char *text)
{
    fputc('\'', f);
    for (const char *p = text; *p; p++) {
        if (*p == '\'')
            fputs("'\\''", f);
        else
            fputc(*p, f);
    }
    fputc('\'', f);
}

/* The command of a point, as argv (the strings live in bufs: 3 x PATH_CAP + 16). */
enum { ARGV_N = 12 };
static void point_argv(const dp_sweep_t *s, const char *out_abs, const char *paint_sim, size_t p,
                       char bufs[2][PATH_CAP + 16], const char *argv[ARGV_N])
{
    char dir[PATH_CAP];
    dp_sweep_point_dir(s, out_abs, p, dir, sizeof dir);
    snprintf(bufs[0], PATH_CAP + 16, "%s/config.yaml", dir);
    snprintf(bufs[1], PATH_CAP + 16, "%s", dir);
    argv[0] = paint_sim;
    argv[1] = "--config";
    argv[2] = bufs[0];
    argv[3] = "--out";
    argv[4] = bufs[1];
    argv[5] = "--no-render";
    argv[6] = "--quiet";
    argv[7] = "--jobs"; /* the sweep (or GNU parallel, or SLURM) spreads the points: one core each */
    argv[8] = "1";
    argv[9] = NULL;
    if (s->keep == DP_SWEEP_KEEP_SUMMARY) { /* `keep: summary`: no trace_*.csv (docs/sweep.md) */
        argv[9] = "--trace";
        argv[10] = "none";
        argv[11] = NULL;
    }
}

static int write_jobs(const dp_sweep_t *s, const char *out_abs, const char *paint_sim, dp_error_t *err)
{
    char path[PATH_CAP + 16];
    snprintf(path, sizeof path, "%s/jobs.txt", out_abs);
    dp_atomic_file_t a;
    if (dp_atomic_open(&a, path) != 0)
        return dp_error_set_at(err, path, 0, 0, "%s", strerror(errno));
    for (size_t p = 0; p < s->n_points; p++) {
        char bufs[2][PATH_CAP + 16], summary[PATH_CAP + 32];
        const char *argv[ARGV_N];
        point_argv(s, out_abs, paint_sim, p, bufs, argv);
        snprintf(summary, sizeof summary, "%s/summary.csv", bufs[1]);
        /* A done point is skipped, so that a rerun of the whole file finishes only the rest. */
        fputs("test -f ", a.f);
        put_quoted(a.f, summary);
        fputs(" ||", a.f);
        for (int i = 0; argv[i]; i++) {
            fputc(' ', a.f);
            if (argv[i][0] == '-' ||
                strspn(argv[i], "0123456789abcdefghijklmnopqrstuvwxyz") == strlen(argv[i])) /* options, words, counts */
                fputs(argv[i], a.f);
            else
                put_quoted(a.f, argv[i]);
        }
        fputc('\n', a.f);
    }
    if (dp_atomic_commit(&a) != 0)
        return dp_error_set_at(err, path, 0, 0, "%s", strerror(errno));
    return 0;
}

static int write_slurm(const dp_sweep_t *s, const char *out_abs, size_t chunk, dp_error_t *err)
{
    char path[PATH_CAP + 16], logs[PATH_CAP + 16], jobs[PATH_CAP + 16];
    snprintf(path, sizeof path, "%s/slurm.sh", out_abs);
    snprintf(logs, sizeof logs, "%s/slurm", out_abs);
    snprintf(jobs, sizeof jobs, "%s/jobs.txt", out_abs);
    if (dp_make_dirs(logs, NULL, 0) != 0)
        return dp_error_set_at(err, logs, 0, 0, "%s", strerror(errno));
    size_t tasks = (s->n_points + chunk - 1) / chunk;
    dp_atomic_file_t a;
    if (dp_atomic_open(&a, path) != 0)
        return dp_error_set_at(err, path, 0, 0, "%s", strerror(errno));
    fprintf(a.f,
            "#!/bin/sh\n"
            "# dacpaint sweep (paint_sweep --plan): %zu points, %zu array tasks of %zu lines of jobs.txt each.\n"
            "# Submit: sbatch [your options] %s; then paint_sweep --gather.\n"
            "#SBATCH --job-name=dacpaint-sweep\n"
            "#SBATCH --array=0-%zu\n"
            "#SBATCH --ntasks=1\n"
            "#SBATCH --cpus-per-task=1\n"
            "#SBATCH --output=%s/task_%%a.log\n"
            "set -eu\n"
            "first=$(( ${SLURM_ARRAY_TASK_ID:?run this through sbatch} * %zu + 1 ))\n"
            "last=$(( first + %zu - 1 ))\n"
            "sed -n \"${first},${last}p\" ",
            s->n_points, tasks, chunk, path, tasks - 1, logs, chunk, chunk);
    put_quoted(a.f, jobs);
    fputs(" | sh -e\n", a.f);
    if (fflush(a.f) != 0 || fchmod(fileno(a.f), 0755) != 0) {
        dp_atomic_abort(&a);
        return dp_error_set_at(err, path, 0, 0, "%s", strerror(errno));
    }
    if (dp_atomic_commit(&a) != 0)
        return dp_error_set_at(err, path, 0, 0, "%s", strerror(errno));
    return 0;
}

/* out_dir made and absolute (the jobs run from anywhere, on other machines sharing the folder). */
static int absolute_out(const char *out_dir, char *abs, dp_error_t *err)
{
    if (dp_make_dirs(out_dir, NULL, 0) != 0)
        return dp_error_set_at(err, out_dir, 0, 0, "cannot create the folder: %s", strerror(errno));
    if (!realpath(out_dir, abs))
        return dp_error_set_at(err, out_dir, 0, 0, "%s", strerror(errno));
    return 0;
}

static int plan_abs(const dp_sweep_t *s, const char *out_dir, const dp_sweep_plan_t *plan, char *out_abs,
                    char *paint_sim, dp_error_t *err)
{
    if (absolute_out(out_dir, out_abs, err))
        return -1;
    if (!plan->paint_sim || !realpath(plan->paint_sim, paint_sim) || access(paint_sim, X_OK) != 0)
        return dp_error_set_at(err, plan->paint_sim ? plan->paint_sim : "(none given)", 0, 0,
                               "not an executable paint_sim (%s)", strerror(errno));
    for (size_t p = 0; p < s->n_points; p++) {
        char dir[PATH_CAP];
        dp_sweep_point_dir(s, out_abs, p, dir, sizeof dir);
        if (dp_make_dirs(dir, NULL, 0) != 0)
            return dp_error_set_at(err, dir, 0, 0, "%s", strerror(errno));
        if (write_point_config(s, p, dir, err))
            return -1;
    }
    if (write_jobs(s, out_abs, paint_sim, err))
        return -1;
    return write_slurm(s, out_abs, plan->chunk ? plan->chunk : 1, err);
}

int dp_sweep_plan(const dp_sweep_t *s, const char *out_dir, const dp_sweep_plan_t *plan, dp_error_t *err)
{
    char out_abs[PATH_MAX], paint_sim[PATH_MAX];
    return plan_abs(s, out_dir, plan, out_abs, paint_sim, err);
}

/* One child running paint_sim for point p; its pid, or -1. */
static pid_t start_point(const dp_sweep_t *s, const char *out_abs, const char *paint_sim, size_t p)
{
    char bufs[2][PATH_CAP + 16];
    const char *argv[ARGV_N];
    point_argv(s, out_abs, paint_sim, p, bufs, argv);
    pid_t pid = fork();
    if (pid == 0) {
        execv(paint_sim, (char *const *)(void *)argv);
        fprintf(stderr, "paint_sweep: %s: %s\n", paint_sim, strerror(errno));
        _exit(127);
    }
    return pid;
}

int dp_sweep_run_local(const dp_sweep_t *s, const char *out_dir, const dp_sweep_plan_t *plan, const dp_sweep_run_t *run,
                       dp_error_t *err)
{
    char out_abs[PATH_MAX], paint_sim[PATH_MAX];
    if (plan_abs(s, out_dir, plan, out_abs, paint_sim, err))
        return -1;
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    size_t jobs = run && run->jobs > 0 ? (size_t)run->jobs : (cores > 0 ? (size_t)cores : 1);
    size_t total = s->n_points, done = 0, skipped = 0, failed = 0, next = 0, active = 0;
    pid_t *pids = calloc(jobs, sizeof *pids);
    size_t *which = calloc(jobs, sizeof *which);
    if (!pids || !which) {
        free(pids);
        free(which);
        return dp_error_set(err, "out of memory");
    }
    for (size_t p = 0; p < total; p++)
        if (dp_sweep_point_done(s, out_abs, p))
            skipped++;
    done = skipped;
    if (run && run->progress)
        run->progress(run->ctx, done, total, skipped, failed);
    size_t first_failed = (size_t)-1;
    bool stopping = false;
    for (;;) {
        if (!stopping && run && run->stop && *run->stop) {
            /* Stopped: the running points end now; they leave no summary.csv, so a rerun redoes them. */
            stopping = true;
            for (size_t k = 0; k < jobs; k++)
                if (pids[k] > 0)
                    kill(pids[k], SIGTERM);
        }
        while (!stopping && active < jobs && next < total) {
            size_t p = next++;
            if (dp_sweep_point_done(s, out_abs, p))
                continue;
            size_t slot = 0;
            while (pids[slot] > 0)
                slot++;
            pid_t pid = start_point(s, out_abs, paint_sim, p);
            if (pid < 0) {
                failed++;
                done++;
                if (first_failed == (size_t)-1)
                    first_failed = p;
                continue;
            }
            pids[slot] = pid;
            which[slot] = p;
            active++;
        }
        if (active == 0)
            break;
        int status;
        pid_t pid = waitpid(-1, &status, 0);
        if (pid < 0) {
            if (errno == EINTR)
                continue;
            break;
        }
        size_t slot = 0;
        while (slot < jobs && pids[slot] != pid)
            slot++;
        if (slot == jobs)
            continue; /* not one of ours */
        pids[slot] = 0;
        active--;
        done++;
        size_t p = which[slot];
        if (stopping) {
            if (!dp_sweep_point_done(s, out_abs, p))
                done--; /* ended by the stop: not done */
            continue;
        }
        if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0 && dp_sweep_point_done(s, out_abs, p))) {
            failed++;
            if (first_failed == (size_t)-1)
                first_failed = p;
        }
        if (run && run->progress)
            run->progress(run->ctx, done, total, skipped, failed);
    }
    free(pids);
    free(which);
    if (stopping)
        return dp_error_set(err, "stopped with %zu of %zu points done; rerun to finish the rest", done, total);
    if (failed) {
        char dir[PATH_CAP];
        dp_sweep_point_dir(s, out_abs, first_failed, dir, sizeof dir);
        return dp_error_set(err, "%zu of %zu points failed (the first: %s); rerun to retry them", failed, total, dir);
    }
    return 0;
}
