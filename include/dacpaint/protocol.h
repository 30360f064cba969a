/* The paper's protocol over a config: every run of every condition on a pool of threads, its files and its summary. */
#ifndef DACPAINT_PROTOCOL_H
#define DACPAINT_PROTOCOL_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "dacpaint/cereb.h"
#include "dacpaint/config.h"
#include "dacpaint/error.h"
#include "dacpaint/experiment.h"
#include "dacpaint/live.h"
#include "dacpaint/trace.h"
#include "dacpaint/vision.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * What to run and what to write; dp_protocol_def_default fills it. The runs are the config's: its conditions
 * (run_reactive, run_adaptive), cfg->runs of each, run i with seed cfg->seed + i, cfg->iterations long. Every
 * output is the same whatever jobs is and whatever order the runs finish in.
 */
typedef struct {
    const char *out_dir; /* NULL: no file at all; else summary.csv, config.yaml, and as below, into that folder */
    int traces;          /* 1 (default): trace_<condition>_<run>.csv of every run (with out_dir) */
    int render;          /* 1 (default): paint_<condition>_<run>.png and the figures (with out_dir) */
    int keep_traces;     /* 1: every run's trace stays in the result (forced by render); 0 (default) */
    long jobs;           /* runs at a time, 1..256; 0 (default): the machine's cores */
    const uint8_t *state; /* NULL, or a saved state (dp_run_save_state's format) every adaptive run starts from */
    size_t state_len;
    const char *state_name;  /* the state's file, named in messages */
    const char *save_state;  /* NULL, or the file the last adaptive run's state goes to ("-": stdout; atomic_file.h) */
    dp_live_t *live;         /* NULL, or the live server (live.h) pacing the one run, taught from the browser */
    const dp_ctrl_backend_t *backend; /* NULL, or the controller on a board (hil.h): the runs go one at a time */
    int progress;            /* 1: a progress bar on stderr while the runs go; 0 (default) */
    int signals;             /* 1 (default): SIGINT and SIGTERM stop every run and leave no partial file */
    /* Called once per finished run, before it is destroyed, from the thread that finishes it (concurrently for
     * different runs), with index = condition index * cfg->runs + run; NULL (default): none. */
    void (*finished)(void *ctx, long index, const dp_run_t *r);
    void *finished_ctx;
    /* cs.source camera (docs/vision.md): the first run's every frames_every-th camera frame as PNG into frames_dir
     * (NULL, default: none); with render, fig_vision.png from the first run's last frame */
    const char *frames_dir;
    long frames_every; /* >= 1; default 1 */
} dp_protocol_def_t;

void dp_protocol_def_default(dp_protocol_def_t *d);

/* What the protocol leaves; dp_protocol_result_free releases it. */
typedef struct {
    int n_conditions;
    dp_condition_t conditions[2]; /* reactive first when both run */
    long runs;                    /* per condition */
    unsigned long seed;           /* run i's seed is seed + i */
    long iterations;
    dp_metrics_t *metrics;        /* [condition index * runs + run] */
    dp_trace_t *traces;           /* the same index, with keep_traces; NULL without */
    double weights[DP_CEREB_MAX_BASES]; /* the last adaptive run's learned weights (dp_run_weights) */
    size_t n_weights;                   /* 0 without an adaptive run */
    uint8_t *state;                     /* its whole state (dp_run_save_state), state_len bytes; NULL without */
    size_t state_len;
    int signal; /* the signal that stopped the protocol (SIGINT, SIGTERM), else 0 */
    /* cs.source camera: the first run's last camera frame (vision_cfg.width x height grey bytes) and the perception's
     * config it was seen with, for fig_vision; NULL without the camera */
    uint8_t *vision_frame;
    dp_vision_config_t vision_cfg;
} dp_protocol_result_t;

/*
 * What must hold before anything is written, beyond dp_config_check and dp_run_check: d->state loads into an
 * adaptive run of cfg, and the traces the pictures keep fit the bound (2^25 rows of dp_trace_row_t; without
 * pictures nothing is kept). 0, or -1 with a one-line reason in err (no position).
 */
int dp_protocol_check(const dp_config_t *cfg, const dp_protocol_def_t *d, dp_error_t *err);

/*
 * The output folder, before any work: made (mkdir -p), a killed run's temporaries in it removed
 * (dp_atomic_remove_stale), and a probe file written and removed. 0, or -1 with a one-line reason in err (no position).
 */
int dp_protocol_prepare_dir(const char *dir, dp_error_t *err);

/*
 * Runs the protocol on d->jobs threads (the calling thread shows the progress and takes the signals), then writes
 * summary.csv, config.yaml, d->save_state and the pictures, each whole or not at all, in that order. 0; or -1 with
 * a one-line reason in err (no position), or after a signal with res->signal set (err's message empty): nothing more is written once a
 * run failed or a signal came. res holds the results in every case.
 */
int dp_protocol_run(const dp_config_t *cfg, const dp_protocol_def_t *d, dp_protocol_result_t *res, dp_error_t *err);
void dp_protocol_result_free(dp_protocol_result_t *res);

/*
 * The result in a few lines for a person (make run's last words): per condition, the mean and standard deviation
 * over runs of the share of feedback in the first and the last third, the anticipations, coverage and spill.
 * Each line starts with prog and ": ".
 */
void dp_protocol_report(FILE *f, const char *prog, const dp_protocol_result_t *res);

/* summary.csv (docs/interfaces): one row per run; the header, exactly, without its newline. */
#define DP_SUMMARY_N_COLUMNS 16
const char *dp_summary_header(void);
/* Column i's name (0..DP_SUMMARY_N_COLUMNS-1), NULL past the last: condition, run, seed, then dp_metrics_t's fields. */
const char *dp_summary_column(size_t i);
/* The header line, one run's row, or the whole file of a result; 0, or -1 on a write error. */
int dp_summary_write_header(FILE *f);
int dp_summary_write_row(FILE *f, dp_condition_t c, long run, unsigned long seed, const dp_metrics_t *m);
int dp_summary_write(FILE *f, const dp_protocol_result_t *res);

/*
 * render_trace's work: reads the trace CSVs at paths (trace_<condition>_<run>.csv, as dp_protocol_run names them) and
 * draws, with cfg's scene and picture size, each one's painting paint_<stem>.png byte for byte as paint_sim drew it and,
 * from the traces named by condition and ordered by run, the figures (dp_render_figures). Into out_dir (made when
 * absent), or the folder of the first trace when NULL. 0; DP_PROTOCOL_BAD_INPUT (a trace unreadable, or rows of a
 * second shape without a switch in cfg) or DP_PROTOCOL_NOT_WRITTEN (a folder, the renderer, a picture) with err.
 */
#define DP_PROTOCOL_BAD_INPUT (-1)
#define DP_PROTOCOL_NOT_WRITTEN (-2)
int dp_protocol_render_traces(const dp_config_t *cfg, const char *const *paths, size_t n, const char *out_dir,
                              dp_error_t *err);

/* summary.csv read back (results_md): a row per run, its condition and v[c] = column c's number (v[0] unused). */
#define DP_SUMMARY_MAX_ROWS 20000 /* paint_sim's most: 2 conditions x 10^4 runs */
typedef struct {
    dp_condition_t cond; /* "adaptive", else reactive */
    double v[DP_SUMMARY_N_COLUMNS];
} dp_summary_row_t;
typedef struct {
    dp_summary_row_t *rows; /* DP_SUMMARY_MAX_ROWS of them allocated */
    size_t n;
} dp_summary_table_t;
/*
 * Reads path (the header must be dp_summary_header's, exactly; more than DP_SUMMARY_MAX_ROWS rows is an error, never
 * a silent cut). 0, or -1 with err at FILE:LINE (nothing to free then).
 */
int dp_summary_read(const char *path, dp_summary_table_t *t, dp_error_t *err);
void dp_summary_table_free(dp_summary_table_t *t);
/*
 * Mean and sample standard deviation of column over the rows of cond whose value is >= min_valid (a -1 "none" is
 * skipped with min_valid 0). Returns the rows counted: 0 gives a NaN mean, 1 a zero std.
 */
int dp_summary_stats(const dp_summary_table_t *t, dp_condition_t cond, const char *column, double min_valid,
                     double *mean, double *sd);
/* The rows of cond. */
int dp_summary_count(const dp_summary_table_t *t, dp_condition_t cond);

#ifdef __cplusplus
}
#endif

#endif
