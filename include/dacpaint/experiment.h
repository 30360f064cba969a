/* The painting experiment: one run of the paper's protocol (model.md §2.5) and the metrics of a run (§3). */
#ifndef DACPAINT_EXPERIMENT_H
#define DACPAINT_EXPERIMENT_H

#include <stddef.h>
#include <stdint.h>

#include "dacpaint/config.h"
#include "dacpaint/ctrl.h"
#include "dacpaint/error.h"
#include "dacpaint/reactive.h"
#include "dacpaint/shape.h"
#include "dacpaint/status.h"
#include "dacpaint/teacher.h"
#include "dacpaint/trace.h"
#include "dacpaint/camera.h"
#include "dacpaint/vision.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { DP_COND_REACTIVE = 0, DP_COND_ADAPTIVE = 1 } dp_condition_t;

const char *dp_condition_name(dp_condition_t c); /* "reactive" | "adaptive" */

/* What a run reports (model.md §3); the columns of summary.csv after condition, run, seed, iterations. */
typedef struct {
    long iterations;
    long us_episodes;        /* maximal runs of iterations with US > 0 */
    double us_width_mean;    /* iterations; 0 when there is no episode */
    double us_width_std;     /* sample standard deviation (n - 1); 0 with fewer than two episodes */
    double us_frac;          /* share of iterations with US > 0 */
    double us_frac_first;    /* the same over iterations [0, n/3) */
    double us_frac_last;     /* ... over [n - n/3, n) */
    double outside_frac;     /* share of iterations with the true pen outside */
    double coverage;         /* share of the (last) shape's area under the stroke */
    double spill;            /* share of the painted area outside the shape shown at the time */
    long anticipations;      /* fresh go_home movements issued by the CR alone */
    long first_anticipation; /* iteration of the first; -1 when none */
    double rim_coverage;     /* coverage of the (last) shape's band within DP_RIM_BAND_M inside its border */
} dp_metrics_t;

/* The rim: the band of the shape within this distance of its border, m. */
#define DP_RIM_BAND_M 0.01
/* The coverage raster's cell, m: cell (i, j)'s centre is (-area/2 - DP_STROKE_WIDTH_M + i cell, likewise in y). */
#define DP_METRICS_CELL_M 0.00025

/* What the metrics need to know of a run (dp_config_map_metrics fills it from a config). */
typedef struct {
    double area_size[2];      /* m, depth and width of the working area */
    size_t n_shapes;          /* 1, or 2 when the shape switches */
    dp_shape_def_t shapes[2]; /* rows with shape_index i are judged against shapes[i] */
} dp_metrics_def_t;

/*
 * The metrics of a trace, the one function the programs and the tests use.
 * Coverage and spill rasterise the stroke (DP_STROKE_WIDTH_M wide, round
 * caps) on a 0.25 mm grid over the working area; strokes drawn while shape s
 * was shown are judged against shape s. Returns 0, -1 on a bad shape or no
 * memory. The same as pushing every row through a dp_metrics_acc_t.
 */
int dp_metrics_compute(const dp_trace_t *t, const dp_metrics_def_t *def, dp_metrics_t *m);

/*
 * The same metrics row by row, for runs that keep no trace: create with the number of rows the
 * run will have (the thirds depend on it), push each row in order, then read the result (-1 when
 * fewer or more rows were pushed). The figures equal dp_metrics_compute's bit for bit. Memory: two
 * bytes per raster cell and shape (about 0.8 MB per shape for the default area), whatever the
 * run's length; each push costs the cells of one stroke segment. NULL on a bad shape or no memory.
 */
typedef struct dp_metrics_acc dp_metrics_acc_t;
dp_metrics_acc_t *dp_metrics_acc_create(const dp_metrics_def_t *def, long n_rows);
void dp_metrics_acc_push(dp_metrics_acc_t *a, const dp_trace_row_t *r);
int dp_metrics_acc_result(const dp_metrics_acc_t *a, dp_metrics_t *m);
void dp_metrics_acc_destroy(dp_metrics_acc_t *a);
/* The (last) shape's raster cells and its rim's: the areas coverage and rim_coverage divide by, in cells. */
void dp_metrics_acc_cells(const dp_metrics_acc_t *a, long *inside, long *rim);

/* One run: everything is allocated at creation; stepping never allocates. */
typedef struct dp_run dp_run_t;

/*
 * Configuration-time check of what a run needs beyond dp_config_check: the working area reachable
 * by the arm with a DP_KIN_AREA_MARGIN margin (a sampled check, about 35 ms), and everything
 * dp_run_create checks. 0, or -1 with a one-line reason in err (no position: dp_error_t's message only). Call it once
 * per config.
 */
int dp_run_check(const dp_config_t *cfg, dp_error_t *err);

/*
 * What a run does with its rows. dp_run_create keeps the whole trace in memory (dp_run_trace); a long run can instead
 * stream it to a CSV file and keep nothing, its memory then flat in its length. Metrics are computed on the fly in
 * every case (dp_run_metrics).
 */
/*
 * The controller's seam: where a run's controller steps. Without one (NULL, the default) it is the
 * in-process dp_ctrl_step; with one, the run hands each period's inputs to it (a board over a serial
 * link: hil.h) and uses the command it returns. Each call returns 0, or -1 with the reason in err.
 */
typedef struct {
    void *ctx;
    /* Before the first step: the controller to mirror, its config and learned state as creation and any load left them. */
    int (*start)(void *ctx, const dp_ctrl_t *ctrl, dp_error_t *err);
    /* One period: the inputs, and a new home (NULL: unchanged) applied before the step, to the command. */
    int (*step)(void *ctx, const dp_ctrl_in_t *in, const int32_t *home_q24, dp_ctrl_out_t *out, dp_error_t *err);
    /* After the last step: the remote controller's learned state copied into ctrl (for saving and the figures). */
    int (*finish)(void *ctx, dp_ctrl_t *ctrl, dp_error_t *err);
} dp_ctrl_backend_t;

typedef struct {
    const dp_ctrl_backend_t *backend; /* NULL: the in-process controller */
    int keep_trace;         /* 1: every row stays in memory for dp_run_trace (cfg->iterations rows); 0: none */
    const char *trace_path; /* not NULL: the trace CSV (trace.h) written there row by row, whole at dp_run_finish */
    int profile;            /* 1: each step clocks its parts (dp_run_profile), 7 clock readings per iteration */
    const char *frames_dir; /* cs.source camera: every frames_every-th camera frame as DIR/frame_NNNNNN.png */
    long frames_every;      /* >= 1 */
    uint32_t camera_seed;   /* set by dp_run_create: the run's seed, the camera noise's stream */
} dp_run_opts_t;

void dp_run_opts_default(dp_run_opts_t *o); /* in-process controller, keep_trace 1, no file, no profile */

/* The parts of an iteration, as the profile counts them. */
typedef enum {
    DP_RUN_PART_PHYSICS = 0,    /* Box2D arm: its step, and reading its pose */
    DP_RUN_PART_CONTROLLER = 1, /* the core (dp_ctrl_step) and the Cartesian controller (dp_mjc_*) */
    DP_RUN_PART_TEACHER = 2,    /* the table (noisy reading, distance, point-in-shape) and the teacher */
    DP_RUN_PART_METRICS = 3,    /* the on-the-fly metrics */
    DP_RUN_PART_TRACE = 4,      /* the row: kept in memory and/or formatted into the streamed CSV */
    DP_RUN_PART_CAMERA = 5,     /* cs.source camera: drawing the frame and the core's perception of it */
    DP_RUN_N_PARTS = 6
} dp_run_part_t;

/*
 * NULL with a one-line reason in err (no position: dp_error_t's message only) when the config cannot run (bad shape,
 * home unreachable, controller config refused, ...). It does not repeat dp_run_check's area check: an area that is not
 * reachable everywhere is still safe (the IK reaches the nearest point), only inexact. dp_run_create is
 * dp_run_create_ex with dp_run_opts_default. With a trace_path the file's temporary is opened here (a failure is
 * reported like the others); destroying the run before dp_run_finish removes it.
 */
dp_run_t *dp_run_create(const dp_config_t *cfg, dp_condition_t cond, uint32_t seed, dp_error_t *err);
dp_run_t *dp_run_create_ex(const dp_config_t *cfg, dp_condition_t cond, uint32_t seed, const dp_run_opts_t *opts,
                           dp_error_t *err);
void dp_run_destroy(dp_run_t *r);

/*
 * One iteration in the order of model.md §2.5; records its row. Returns 0, 1 when the run is over, or -1
 * when the controller backend failed (dp_run_error says why; the run cannot go on).
 */
int dp_run_step(dp_run_t *r);
/* The backend's failure, or NULL while there is none. */
const dp_error_t *dp_run_error(const dp_run_t *r);
/*
 * An external teacher: from the next dp_run_step on, the simulated person is off for good and US is us
 * (clipped to [0, 1]; NaN counts as 0) until the next call. A live run calls it before every step.
 */
void dp_run_set_external_us(dp_run_t *r, double us);
/*
 * An external person's push (a live run with teacher.push): while the external US is > 0 and pushing is 1, the
 * hand on the simulated skin pushes toward angle (rad, workspace coordinates); the core decodes it like the
 * simulated teacher's push. Without teacher.push there is no skin and this has no effect (dp_run_has_skin).
 * The push stops with the grasp (US 0) or with pushing 0; a non-finite angle counts as no push.
 */
void dp_run_set_external_push(dp_run_t *r, int pushing, double angle);
int dp_run_has_skin(const dp_run_t *r);
/* All remaining iterations; progress(ctx, k) is called every 100 iterations when given. */
void dp_run_execute(dp_run_t *r, void (*progress)(void *ctx, long k), void *ctx);

/* The metrics of the run, accumulated as it went: 0 once all cfg->iterations rows are done, else -1. */
int dp_run_metrics(const dp_run_t *r, dp_metrics_t *m);
/*
 * Ends the run's streamed trace: the file appears whole (0), or, after a write error or a row the
 * reader would refuse, not at all (-1, errno set). 0 without a trace_path. Call it once the run is over.
 */
int dp_run_finish(dp_run_t *r);

/* With cs.source camera: what the camera did so far, and its latest frame (for fig_vision). */
typedef struct {
    uint32_t frames, unseen, window_out_of_view;
    dp_vision_out_t last;
    dp_vision_config_t cfg;
    const uint8_t *frame;       /* the latest frame, cfg.width x cfg.height grey bytes */
    const dp_camera_t *camera;  /* its colour picture: dp_camera_rgb */
} dp_run_vision_t;
/* 0 with *v filled, -1 when the run has no camera. */
int dp_run_vision(const dp_run_t *r, dp_run_vision_t *v);
/*
 * Shows cam the calibration pattern over cfg's working area (into frame, the camera's size) and fills the core's
 * perception config from it, with the given CS thresholds. 0, or -1 with a reason in *err (when not NULL).
 */
int dp_experiment_calibrate(const dp_config_t *cfg, dp_camera_t *cam, const int32_t threshold_q24[DP_VISION_N_CS],
                            uint8_t *frame, dp_vision_config_t *vc, dp_error_t *err);

/* Seconds spent in each part so far (CLOCK_MONOTONIC) with opts.profile; all 0 without. */
void dp_run_profile(const dp_run_t *r, double seconds[DP_RUN_N_PARTS]);

/* The rows kept in memory: all of them with keep_trace, none (n = 0) without. */
const dp_trace_t *dp_run_trace(const dp_run_t *r);
/* Moves the kept rows into *out (out's own rows, dp_trace_free them), leaving the run none: no copy of a long trace. */
void dp_run_take_trace(dp_run_t *r, dp_trace_t *out);
/* The latest row recorded, whether rows are kept or not (a live run streams it); NULL before the first step. */
const dp_trace_row_t *dp_run_last_row(const dp_run_t *r);
const dp_ctrl_t *dp_run_ctrl(const dp_run_t *r);
/* The learned weights as doubles, basis i*n + j (CS i, replica j); returns the count (5 n). */
size_t dp_run_weights(const dp_run_t *r, double *w, size_t cap);

/* The cerebellum's state in its save format (cereb.h); the size, or 0 when cap is too small. */
size_t dp_run_save_cereb(const dp_run_t *r, uint8_t *buf, size_t cap);
size_t dp_run_save_cereb_size(const dp_run_t *r);
/* Loads a saved state into the run's cerebellum before its first step; keeps the weights and learning state. */
dp_status_t dp_run_load_cereb(dp_run_t *r, const uint8_t *buf, size_t len);

/*
 * The comparison fig_context draws: n adaptive runs of cfg without the contextual layer, with the seeds paint_sim
 * gives its runs (seed + i), into out[0..n) (free each with dp_trace_free, also after a failure). 0, or -1 with
 * a one-line reason in err (no position: dp_error_t's message only).
 */
int dp_run_without_context(const dp_config_t *cfg, dp_trace_t *out, size_t n, dp_error_t *err);

/*
 * The run's whole learned state: the cerebellum's image alone without the contextual layer, a "DPRS"
 * container of the cerebellum's and the layer's images with it (docs/model.md, "Saved state"). The load, before
 * the first step, takes either (a cerebellum alone leaves the layer empty; a container needs a run with the
 * layer, DP_E_MISMATCH otherwise) and keeps the weights and the layer's memory, the rest starting afresh.
 */
size_t dp_run_save_state_size(const dp_run_t *r);
size_t dp_run_save_state(const dp_run_t *r, uint8_t *buf, size_t cap);
dp_status_t dp_run_load_state(dp_run_t *r, const uint8_t *buf, size_t len);

#ifdef __cplusplus
}
#endif

#endif
