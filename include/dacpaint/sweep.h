/* Parameter studies: a grid of configs from a spec file, planned as paint_sim jobs, run, gathered into sweep.csv. */
#ifndef DACPAINT_SWEEP_H
#define DACPAINT_SWEEP_H

#include <signal.h>
#include <stdbool.h>
#include <stddef.h>

#include "dacpaint/config.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DP_SWEEP_MAX_AXES 16 /* grid axes, or sampled ranges */
#define DP_SWEEP_MAX_RANGES DP_SWEEP_MAX_AXES
#define DP_SWEEP_MAX_POINTS 100000

/*
 * A loaded spec (docs/sweep.md): base config, `set` overrides and either `axes`, every combination of
 * the axes' values a point, the first axis varying slowest, or `sample` over `ranges`, N drawn points.
 * Every point's merged config has been checked (dp_config_check and dp_run_check) when dp_sweep_load
 * returns it.
 */
typedef struct dp_sweep dp_sweep_t;

/* NULL with *err (FILE:LINE:COLUMN and a message naming the point and key where one is at fault). */
dp_sweep_t *dp_sweep_load(const char *spec_path, dp_error_t *err);
/*
 * dp_sweep_load with flags. DP_SWEEP_LOAD_UNCHECKED: the points are merged and dp_config_check-ed but
 * not dp_run_check-ed (what --gather of a planned sweep needs: its points were checked at plan time).
 */
#define DP_SWEEP_LOAD_UNCHECKED 1u
dp_sweep_t *dp_sweep_load_ex(const char *spec_path, unsigned flags, dp_error_t *err);
void dp_sweep_free(dp_sweep_t *s);

/* How the points are made: a grid, or drawn by one of the samplers (docs/sweep.md, "Sampling"). */
typedef enum { DP_SWEEP_GRID, DP_SWEEP_LHS, DP_SWEEP_RANDOM, DP_SWEEP_SOBOL } dp_sweep_method_t;
dp_sweep_method_t dp_sweep_method(const dp_sweep_t *s);

/* What a point keeps: its summary.csv only, or its traces as well (`keep:`; default: traces for one point). */
typedef enum { DP_SWEEP_KEEP_SUMMARY, DP_SWEEP_KEEP_TRACES } dp_sweep_keep_t;
dp_sweep_keep_t dp_sweep_keep(const dp_sweep_t *s);
/* true when `keep:` was written in the spec, false when the default was taken. */
bool dp_sweep_keep_given(const dp_sweep_t *s);

size_t dp_sweep_n_points(const dp_sweep_t *s);
size_t dp_sweep_n_axes(const dp_sweep_t *s);
const char *dp_sweep_axis_key(const dp_sweep_t *s, size_t axis);
size_t dp_sweep_axis_size(const dp_sweep_t *s, size_t axis);
/* A value as sweep.csv writes it: the scalar as written in the spec, list items joined by ';', maps as k=v. */
const char *dp_sweep_axis_label(const dp_sweep_t *s, size_t axis, size_t value);
/* true with *x when every value of the axis is a number (the plots then use it as a numeric x axis). */
bool dp_sweep_axis_number(const dp_sweep_t *s, size_t axis, size_t value, double *x);
/* Which value of axis the point has (a sampled sweep: the point itself, each point has its own values). */
size_t dp_sweep_point_value(const dp_sweep_t *s, size_t point, size_t axis);
const dp_config_t *dp_sweep_point_config(const dp_sweep_t *s, size_t point);

/* How the jobs run paint_sim. */
typedef struct {
    const char *paint_sim; /* path of the paint_sim program; made absolute */
    size_t chunk;          /* points per SLURM array task; 0 means 1 */
} dp_sweep_plan_t;

/*
 * Prepares out_dir: points/<id>/config.yaml (each point's merged config; an existing one must hold
 * the same config, else the folder belongs to another sweep and this fails), jobs.txt (one shell
 * line a point: skip it when its summary.csv exists, else run paint_sim into its folder) and
 * slurm.sh (an sbatch array script, `chunk` lines of jobs.txt a task). 0, or -1 with err.
 */
int dp_sweep_plan(const dp_sweep_t *s, const char *out_dir, const dp_sweep_plan_t *plan, dp_error_t *err);

/* The point's folder, out_dir/points/<id> (id zero-padded to the width of the largest). */
void dp_sweep_point_dir(const dp_sweep_t *s, const char *out_dir, size_t point, char *buf, size_t len);
/* A point is done when its summary.csv exists: paint_sim writes it whole, after its traces. */
bool dp_sweep_point_done(const dp_sweep_t *s, const char *out_dir, size_t point);

typedef struct {
    int jobs; /* points run at once; <= 0: the number of online cores */
    /* After the start and after every point: done (skipped included), total, skipped, failed. May be NULL. */
    void (*progress)(void *ctx, size_t done, size_t total, size_t skipped, size_t failed);
    void *ctx;
    /*
     * May be NULL. Once *stop is non-zero (a signal handler sets it; install it without SA_RESTART
     * so that the wait returns), no point starts, the running ones get SIGTERM and are waited for.
     */
    volatile sig_atomic_t *stop;
} dp_sweep_run_t;

/*
 * Runs, on this machine, the jobs of every point not done: paint_sim as a child process per point
 * (the same command as jobs.txt, without a shell), at most `jobs` at a time. Plans first. 0 when
 * every point is done afterwards; -1 with err (how many failed, or stopped) otherwise.
 */
int dp_sweep_run_local(const dp_sweep_t *s, const char *out_dir, const dp_sweep_plan_t *plan, const dp_sweep_run_t *run,
                       dp_error_t *err);

/*
 * out_dir/sweep.csv from the points' summary.csv (all must be done): `point`, one column per axis,
 * then summary.csv's columns, a row per (point, condition, run), points in order. 0 or -1 with err.
 */
int dp_sweep_gather(const dp_sweep_t *s, const char *out_dir, dp_error_t *err);

/* The metrics plotted, one picture each: out_dir/sweep_<metric>.png. */
#define DP_SWEEP_N_PLOTS 4
extern const char *const dp_sweep_plot_metrics[DP_SWEEP_N_PLOTS];

/* Draws the plots from out_dir/sweep.csv (after dp_sweep_gather). 0 or -1 with err. */
int dp_sweep_plot(const dp_sweep_t *s, const char *out_dir, dp_error_t *err);

#ifdef __cplusplus
}
#endif

#endif
