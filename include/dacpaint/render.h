/* Pictures of recorded runs, drawn off-screen with GL and written as PNG: paintings and the paper's figures. */
#ifndef DACPAINT_RENDER_H
#define DACPAINT_RENDER_H

#include "dacpaint/shape.h"
#include "dacpaint/trace.h"
#include "dacpaint/vision.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/*
 * A renderer owns one off-screen GL context of one size, reused by every picture of that size.
 * Each picture function draws a whole frame, keeps it (dp_render_frame) and, when png_path is
 * not NULL, writes it as an 8-bit RGB PNG, atomically. They return 0, or -1 with
 * dp_render_error(r) saying why. The renderer reads traces and scenes only; it never runs the
 * simulation. Not thread-safe: one renderer per thread.
 */
typedef struct dp_render dp_render_t;

/* What a painting shows besides the trace (the render's def; dp_config_map_scene fills it from a config); workspace coordinates (m). */
typedef struct {
    double area_origin[2]; /* m, centre of the working area in the shoulder frame; the shoulder is at -area_origin */
    double area_size[2];   /* m, depth (x, forward) and width (y, the robot's left) of the working area */
    double home[2][2];     /* m, workspace coordinates of home while shapes[i] is shown */
    double links[3];       /* m, upper arm, forearm, wrist to pen */
    double stroke_width;   /* m, width of the painted stroke; DP_STROKE_WIDTH_M (trace.h) */
    size_t n_shapes;       /* 1, or 2 when the shape switches: rows with shape_index i belong to shapes[i] */
    dp_shape_def_t shapes[2];
} dp_render_scene_t;

typedef struct {
    const char *title; /* above the painting; NULL for none */
    int shape_index;   /* -1: every row, every shape; 0 or 1: only the rows and the outline of that shape */
    bool show_arm;     /* the arm in the last pose of the rows drawn */
} dp_render_painting_opts_t;

/* title NULL, shape_index -1, show_arm true. */
void dp_render_painting_opts_default(dp_render_painting_opts_t *o);

/*
 * Where workspace points land in a painting: px = ox - y * scale, py = oy - x * scale, in
 * pixels from the top left corner (pixel (i, j) covers [i, i+1) x [j, j+1)). The robot sits
 * at the bottom, facing up; its left (+y) is on the left.
 */
typedef struct {
    double ox, oy; /* px, where workspace (0, 0) lands */
    double scale;  /* px per m */
} dp_render_xform_t;

void dp_render_xform_apply(const dp_render_xform_t *xf, double x, double y, double *px, double *py);

/* Colours (0xRRGGBB) of the pictures; docs/pictures.md explains them. */
#define DP_RENDER_RGB_BACKGROUND 0xFFFFFFu   /* outside the working area */
#define DP_RENDER_RGB_AREA 0xF3F1EAu         /* the working area (the table) */
#define DP_RENDER_RGB_SHAPE 0x111111u        /* the shape's outline */
#define DP_RENDER_RGB_EXPLORE 0x4C72B0u      /* stroke while exploring */
#define DP_RENDER_RGB_HOME_GRASP 0x2CA02Cu   /* stroke while going home after a grasp (US) */
#define DP_RENDER_RGB_HOME_ANTICIP 0xFF7F0Eu /* stroke while going home on the CR alone */
#define DP_RENDER_RGB_GRASP_MARK 0xB2182Bu   /* ring where a grasp began */
#define DP_RENDER_RGB_CS 0x1F4FBFu           /* fig_trace: CS level */
#define DP_RENDER_RGB_US 0x2CA02Cu           /* fig_trace: US bars */
#define DP_RENDER_RGB_CR 0xFF7F0Eu           /* fig_trace: CR */
#define DP_RENDER_RGB_REACTIVE 0xD62728u     /* fig_feedback */
#define DP_RENDER_RGB_ADAPTIVE 0x1F77B4u     /* fig_feedback */
#define DP_RENDER_RGB_NO_CONTEXT 0x7F7F7Fu   /* fig_context: without the contextual layer */
#define DP_RENDER_RGB_CONTEXT 0x9467BDu      /* fig_context: with it */

/* w x h px, each 64..8192. NULL on failure (errno: EINVAL for the size, ENOMEM, or ENODEV without GL). */
dp_render_t *dp_render_create(int w, int h);
void dp_render_destroy(dp_render_t *r);
/* The pictures, for dp_render_picture_size. */
typedef enum {
    DP_RENDER_PAINTING = 0,
    DP_RENDER_FIG_TRACE = 1,
    DP_RENDER_FIG_FEEDBACK = 2,
    DP_RENDER_FIG_SWITCH = 3,
    DP_RENDER_FIG_WEIGHTS = 4
} dp_render_picture_t;

/*
 * The size a picture reads best at when paintings are w x h (config render.size): paintings,
 * fig_feedback and fig_weights w x h; fig_trace 4/3 w x 5/3 h (1600 x 1000 from 1200 x 600);
 * fig_switch 4/3 w x 0.9 h. Clamped to 64..8192. Every picture draws at any size, but text
 * and panels are laid out for these.
 */
void dp_render_picture_size(dp_render_picture_t p, int w, int h, int *out_w, int *out_h);

/* Later pictures are w x h; a new size makes a new context. 0 or -1. */
int dp_render_set_size(dp_render_t *r, int w, int h);
void dp_render_size(const dp_render_t *r, int *w, int *h);
/* The last picture drawn: h rows of w RGB pixels (3 bytes), top row first; NULL before the first. */
const uint8_t *dp_render_frame(const dp_render_t *r);
/* Why the last picture or resize failed, one line; "" after a picture that succeeded. */
const char *dp_render_error(const dp_render_t *r);

/*
 * A painting: the working area to scale with cm ticks and a scale bar, the shape, the pen's
 * stroke (scene->stroke_width wide) coloured by mode, rings where the teacher's grasps began
 * (rows where US rises from 0), home, and the arm in its last pose: its part over the area
 * and, in an inset, the whole robot from above.
 */
int dp_render_painting(dp_render_t *r, const dp_render_scene_t *scene, const dp_trace_t *t, const char *png_path);
int dp_render_painting_ex(dp_render_t *r, const dp_render_scene_t *scene, const dp_trace_t *t,
                          const dp_render_painting_opts_t *opts, const char *png_path);
/* Where dp_render_painting_ex at w x h puts workspace points. */
void dp_render_painting_xform(const dp_render_scene_t *scene, const dp_render_painting_opts_t *opts, int w, int h,
                              dp_render_xform_t *xf);

/*
 * The paper's Fig. 3, one row per condition: CS level (active thresholds / 5), US bars and CR
 * over the iterations, and the painting. Either trace may be NULL (one row); not both.
 */
int dp_render_fig_trace(dp_render_t *r, const dp_render_scene_t *scene, const dp_trace_t *reactive,
                        const dp_trace_t *adaptive, const char *png_path);

/*
 * The paper's Fig. 4: per window of `window` iterations, the share of iterations with US > 0,
 * mean and standard error across the runs of each condition (arrays of n traces).
 */
int dp_render_fig_feedback(dp_render_t *r, const dp_trace_t *reactive, size_t n_reactive, const dp_trace_t *adaptive,
                           size_t n_adaptive, long window, const char *png_path);

/*
 * The numbers fig_feedback draws: for windows w = 0.. of iterations [w * window, (w + 1) * window)
 * present in every run, mean[w] and se[w] (sample standard deviation / sqrt(n); 0 for one run)
 * of the share of rows with US > 0. Returns the number of windows (at most max_windows).
 */
size_t dp_render_feedback_stats(const dp_trace_t *runs, size_t n_runs, long window, double *mean, double *se,
                                size_t max_windows);

/* The paper's Fig. 5: the painting before the switch (shape_index 0) and after it (shape_index 1). */
int dp_render_fig_switch(dp_render_t *r, const dp_render_scene_t *scene, const dp_trace_t *t, const char *png_path);

/*
 * Learned weights as a grid, a row per CS threshold and a column per time constant:
 * w[i * n_tau + j] for threshold i (m) and tau_decay j (s), in a diverging map from -L (blue)
 * through 0 (white) to +L (red), with a colour bar: L is the largest |w| rounded up to 1, 2,
 * 2.5 or 5 x 10^k, at most w_limit when w_limit > 0.
 */
int dp_render_fig_weights(dp_render_t *r, const double *w, const double *thresholds, size_t n_thresholds,
                          const double *tau_decay, size_t n_tau, double w_limit, const char *png_path);

/*
 * The compact record fig_feedback needs of one run instead of its trace: per window of `window` rows, the
 * rows with US > 0 (hits[w], w < the returned count = t->n / window, at most max_windows).
 */
size_t dp_render_feedback_hits(const dp_trace_t *t, long window, uint32_t *hits, size_t max_windows);
/* One run's hits (dp_render_feedback_hits): its windows and how many. */
typedef struct {
    const uint32_t *hits;
    size_t n_windows;
} dp_render_hits_t;
/* fig_feedback from the runs' hits: the same picture, byte for byte, as dp_render_fig_feedback of their traces. */
int dp_render_fig_feedback_hits(dp_render_t *r, const dp_render_hits_t *reactive, size_t n_reactive,
                                const dp_render_hits_t *adaptive, size_t n_adaptive, long window, const char *png_path);

/* Iterations per point of fig_feedback, as paint_sim and render_trace draw it. */
#define DP_RENDER_FEEDBACK_WINDOW 100

/*
 * The figures of a set of runs, into dir: fig_trace.png (run 0 of each condition given),
 * fig_feedback.png, and fig_switch.png when the scene has two shapes (from adaptive run 0, else
 * reactive run 0). Each at dp_render_picture_size of w x h (config render.size); the renderer is
 * left at its last size. Either condition may be absent (NULL, 0). 0, or -1 with dp_render_error.
 */
int dp_render_figures(dp_render_t *r, const dp_render_scene_t *scene, int w, int h, const dp_trace_t *reactive,
                      size_t n_reactive, const dp_trace_t *adaptive, size_t n_adaptive, const char *dir);

/*
 * fig_context (docs/model.md, "Contextual layer"): per window of `window` iterations, the share of rows with the pen
 * outside, mean and standard error across the runs with the contextual layer and across those
 * without it (arrays of n traces, both needed), with the teacher's departure (stop_at) and the
 * shape's switch (switch_at) marked where >= 0. Drawn at w x h as paintings are.
 */
int dp_render_fig_context(dp_render_t *r, const dp_trace_t *with, size_t n_with, const dp_trace_t *without,
                          size_t n_without, long window, long stop_at, long switch_at, const char *png_path);
/* The numbers fig_context draws for one set of runs, as dp_render_feedback_stats does for US > 0. */
size_t dp_render_outside_stats(const dp_trace_t *runs, size_t n_runs, long window, double *mean, double *se,
                               size_t max_windows);

/* One line of a parameter-study plot: mean and standard error at each x of the plot. */
typedef struct {
    const char *label;       /* in the legend */
    uint32_t rgb;            /* 0xRRGGBB */
    bool dashed;             /* dashed instead of solid */
    const double *mean, *se; /* n_x each; a NaN mean: no data at that x (the line breaks there) */
} dp_render_sweep_line_t;

typedef struct {
    const char *title, *subtitle; /* subtitle may be NULL */
    const char *xlabel, *ylabel;  /* with units */
    size_t n_x;
    const double *x;            /* the x values, in the order the lines join them */
    const char *const *x_names; /* NULL: x is numeric (ticks); else a name per x, shown at x */
    size_t n_lines;
    const dp_render_sweep_line_t *lines;
} dp_render_sweep_plot_t;

/*
 * A parameter study's metric against one parameter: per line, markers at the means joined in x
 * order, error bars of +- one standard error, a legend. The y axis starts at 0 when every value
 * is >= 0. 0, or -1 with dp_render_error.
 */
int dp_render_fig_sweep(dp_render_t *r, const dp_render_sweep_plot_t *p, const char *png_path);

/*
 * fig_vision (docs/vision.md): a camera frame (cfg.width x cfg.height grey bytes) as the core perceives it, in three
 * panels: the frame with the ink it finds and the pen's centroid; the whole image's distance to the ink (the
 * core's distance transform on it); the window on the table around the pen with its distances, the nearest ink
 * ring and the values the controller gets. 0, or -1 with dp_render_error.
 */
int dp_render_fig_vision(dp_render_t *r, const dp_vision_config_t *cfg, const uint8_t *frame, const char *png_path);

/* Writes h rows of w RGB pixels (top row first) as a PNG, atomically. 0, or -1 with errno. */
int dp_render_write_png(const char *path, const uint8_t *rgb, int w, int h);
/*
 * The same PNG encoded into out (dp_atomic_open on path), left uncommitted: the caller commits it when the
 * picture may appear, or aborts it (nothing appears). 0, or -1 with errno (nothing left open).
 */
int dp_render_png_stage(const char *path, const uint8_t *rgb, int w, int h, dp_atomic_file_t *out);

/*
 * Lets another thread use r next: r's GL context is made current in no thread (dp_render_begin makes it current
 * in the calling thread again). The caller serialises the threads that share r.
 */
void dp_render_release(dp_render_t *r);

#ifdef __cplusplus
}
#endif

#endif
