/* The recorded trace of one run: what the simulation writes, what the renderer and the metrics read. */
#ifndef DACPAINT_TRACE_H
#define DACPAINT_TRACE_H

#include <stddef.h>
#include <stdint.h>

#include "dacpaint/atomic_file.h"
#include "dacpaint/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Width of the painted stroke, m: the coverage metric and the paintings use the same. */
#define DP_STROKE_WIDTH_M 0.005

/* What the controller was doing in an iteration. CSV column `mode` says explore or home; `cause` tells the rest. */
typedef enum {
    DP_MODE_EXPLORE = 0,     /* exploring (or idle between movements) */
    DP_MODE_HOME_GRASP = 1,  /* going home, the go_home was triggered while US > 0 */
    DP_MODE_HOME_ANTICIP = 2 /* going home, triggered by the CR alone (US = 0): an anticipation */
} dp_mode_t;

/* One iteration. Positions in workspace coordinates (m), true pen position unless said otherwise. */
typedef struct {
    long k;
    double x, y;      /* true pen tip */
    double d;         /* distance to the shape boundary, from the measured position, m */
    int inside;       /* true pen inside the shape (the teacher's view), 0/1 */
    uint8_t cs;       /* bit i = cs_i, i = 0..4 */
    double us, cr, h; /* US_k, CR_k, h_k in [0, 1] */
    dp_mode_t mode;
    double tx, ty;   /* current movement target, workspace coordinates, m */
    double q[3];     /* joint angles, rad (shoulder, elbow, wrist) */
    int shape_index; /* 0: the first shape, 1: after the switch */
    int issued;      /* 0: no new target; 1: a new movement was issued; 2: the go_home in progress re-issued */
    /* Directional feedback (teacher.push, reactive.response correct; not in the CSV, in the Python trace): */
    double dir;       /* rad in [0, 2π), workspace: the direction given to the reactive layer (push or learned) */
    int dir_valid;    /* 1: dir is confident (a correction would follow it) */
    double skin_conf; /* the skin decoder's confidence, [0, 1); 0 without the skin */
    double d_seen;   /* with cs.source camera: the distance the camera gave the controller, m (held when unseen) */
    int seen;        /* with cs.source camera: 1 when the latest frame showed the pen */
} dp_trace_row_t;

/* A trace: rows owned by the trace, grown at creation time to the run's length. */
typedef struct {
    dp_trace_row_t *rows;
    size_t n;
    size_t cap;
    int vision; /* 1: the rows' d_seen and seen are columns of the file (cs.source camera) */
} dp_trace_t;

int dp_trace_init(dp_trace_t *t, size_t capacity); /* 0, or -1 when out of memory */
void dp_trace_free(dp_trace_t *t);
/* Appends a row; -1 when full (capacity is fixed at init so the run never allocates). */
int dp_trace_push(dp_trace_t *t, const dp_trace_row_t *row);

/*
 * CSV: header `k,x,y,d,inside,cs0,cs1,cs2,cs3,cs4,us,cr,h,mode,cause,tx,ty,q0,q1,q2,shape`
 * (mode: explore|home; cause: none|grasp|anticipation); with t->vision two more at the end, `d_seen,seen`
 * (at the end, so that the header still starts as every reader of a trace expects: docs/vision.md). Writing is atomic (atomic_file.h):
 * a temporary file in the same folder, then rename. Returns 0 or -1 (errno set).
 * Numbers read back to the same doubles (dp_num_format_csv: the shorter of %.15g and %.17g).
 * Rows the reader would refuse (non-finite, d < 0, us/cr/h outside [0, 1], k not
 * increasing, shape_index not 0/1) are refused with EINVAL and no file is written.
 */
int dp_trace_write_csv(const dp_trace_t *t, const char *path);

/*
 * The same file written row by row as a run goes, so that a run need not keep its trace: open,
 * one call per row, then commit (the file appears whole) or abort (nothing appears). A refused row
 * (as above: EINVAL) or a write error makes every later call fail and commit remove the temporary.
 * Memory: one DP_TRACE_WRITER_BUF buffer, whatever the length of the run.
 */
#define DP_TRACE_WRITER_BUF 65536
typedef struct {
    dp_atomic_file_t file;
    char *buf;   /* DP_TRACE_WRITER_BUF bytes of lines not yet written */
    size_t used; /* bytes in buf */
    long last_k; /* k of the last row; rows must follow in increasing k */
    int open;    /* between a successful open and commit or abort */
    int error;   /* errno of the first failure; 0 while all is well */
    int vision;  /* the d_seen and seen columns */
} dp_trace_writer_t;

int dp_trace_writer_open(dp_trace_writer_t *w, const char *path); /* 0, or -1 with errno (nothing was made) */
/* The same with the camera's columns d_seen and seen when vision is 1. */
int dp_trace_writer_open_cols(dp_trace_writer_t *w, const char *path, int vision);
int dp_trace_writer_row(dp_trace_writer_t *w, const dp_trace_row_t *r);
int dp_trace_writer_commit(dp_trace_writer_t *w); /* 0, or -1 with errno: then no file, the temporary removed */
void dp_trace_writer_abort(dp_trace_writer_t *w);

/* The reader's bound on a trace file: 4 GiB of text, about 2 x 10^7 rows (and 2.4 GB of rows in memory). */
#define DP_TRACE_MAX_CSV_BYTES ((size_t)4 << 30)

/*
 * Reads a CSV written by dp_trace_write_csv into an empty (zeroed) trace.
 * Returns 0, or -1 with err naming the file, the line (0 when the file could not
 * be read) and what is wrong (the trace is then left empty). Strict: one of the two headers, 21 or 23 fields, plain
 * decimals (no spaces, nan, inf or hex), \n line ends, ranges as the writer's.
 */
int dp_trace_read_csv(dp_trace_t *t, const char *path, dp_error_t *err);

#ifdef __cplusplus
}
#endif

#endif
