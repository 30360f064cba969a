/* The Python package's C side: the loops and copies it must not do per element in Python, over the public API only. */
#ifndef DACPAINT_PY_H
#define DACPAINT_PY_H

#include <stddef.h>
#include <stdint.h>

#include "dacpaint/camera.h"
#include "dacpaint/cereb.h"
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/experiment.h"
#include "dacpaint/ctrl.h"
#include "dacpaint/reactive.h"
#include "dacpaint/shape.h"
#include "dacpaint/trace.h"
#include "dacpaint/vision.h"

/* Messages for Python exceptions: one line, as the programs print them. */
#define PYDP_ERR_LEN 512

/* A cerebellum with its memory for the largest config. */
typedef struct {
    dp_cereb_t c;
    dp_cereb_storage_t mem;
} pydp_cereb_t;

/* Converts cfg's cerebellum section (dp_config_map_cereb) and initialises p; DP_OK, or a status with err filled. */
dp_status_t pydp_cereb_init(pydp_cereb_t *p, const dp_config_t *cfg, char *err, size_t err_len);
/*
 * n steps, as cereb_replay does them: cs[k] a 5-bit mask, us[k] in [0, 1] converted with
 * dp_q30_from_double_sat; cr[k] and e[k] the outputs as exact doubles (Q30 / 2^30).
 */
void pydp_cereb_replay(pydp_cereb_t *p, const uint8_t *cs, const double *us, size_t n, double *cr, double *e);
/* n rows of DP_CEREB_N_CS bytes, each 0 or 1 (cs_0..cs_4), as n 5-bit masks (bit i = cs_i). */
void pydp_cs_pack(const uint8_t *rows, size_t n, uint8_t *masks);
/* A cerebellum's weights as doubles, basis i*n + j (CS i, replica j); returns the count (5 n), writes at most cap. */
size_t pydp_weights(const dp_cereb_t *c, double *w, size_t cap);

/* The whole core for another simulator: cerebellum, reactive layer, and the config's shape for d. */
typedef struct {
    dp_ctrl_t ctrl;
    dp_cereb_storage_t mem;
    dp_shape_t shape;
} pydp_ctrl_t;

/* 0, or -1 with err filled (bad shape, controller config refused). adaptive: 1 the cerebellum runs, 0 CR = 0. */
int pydp_ctrl_init(pydp_ctrl_t *p, const dp_config_t *cfg, uint32_t seed, int adaptive, char *err, size_t err_len);
/*
 * One iteration: xy the measured pen position (workspace coordinates, m), d the distance to the
 * shape's boundary (m; a negative d: computed from the config's shape), us the grasp in [0, 1].
 */
/* A saved cerebellum into the controller's, as dp_run_load_cereb does for a run (weights kept, state from zero). */
dp_status_t pydp_ctrl_load(pydp_ctrl_t *p, const uint8_t *buf, size_t len);
void pydp_ctrl_step(pydp_ctrl_t *p, const double xy[2], double d, double us, dp_ctrl_out_t *out);

/* The configuration as the YAML dp_config_write writes; *text is malloc'ed (pydp_free). 0 or -1. */
int pydp_config_yaml(const dp_config_t *cfg, char **text, size_t *len);
void pydp_free(void *p);

/* What one closed-loop run leaves: its trace (a copy), its metrics, its learned state. */
typedef struct {
    dp_trace_t trace;
    dp_metrics_t metrics;
    double weights[DP_CEREB_MAX_BASES];
    size_t n_weights;
    uint8_t *saved; /* the cerebellum in its save format (malloc'ed), saved_len bytes */
    size_t saved_len;
} pydp_run_result_t;

/*
 * One run of cfg as paint_sim runs it: its protocol (dp_protocol_run, protocol.h) with one run of the one
 * condition and no file, the saved cerebellum state (may be NULL; checked first) loaded as --load-weights does.
 * 0, or -1 with err filled (res is then empty). pydp_run_result_free releases what res holds.
 */
int pydp_run(const dp_config_t *cfg, int adaptive, uint32_t seed, const uint8_t *state, size_t state_len,
             pydp_run_result_t *res, char *err, size_t err_len);
void pydp_run_result_free(pydp_run_result_t *res);

/* paint_sim's painting of a trace (render.size of cfg) into png_path, written whole. 0, or -1 with err. */
int pydp_render_painting(const dp_config_t *cfg, const dp_trace_t *t, const char *title, const char *png_path,
                         char *err, size_t err_len);

/*
 * The perception of the config's camera (docs/vision.md): the camera created, calibrated from its pattern, the
 * core's state initialised; frames drawn with the pen at a point of the config's shape's table. 0, or -1 with err.
 */
typedef struct {
    dp_camera_t *cam;
    dp_vision_t v;
    dp_vision_work_t work;
    dp_shape_t shape;
    double (*border)[2];
    size_t n_border;
    double ws_origin[2];
} pydp_vision_t;
int pydp_vision_init(pydp_vision_t *p, const dp_config_t *cfg, char *err, size_t err_len);
void pydp_vision_step(pydp_vision_t *p, const uint8_t *img, dp_vision_out_t *out);
int pydp_vision_frame(pydp_vision_t *p, const double pen[2], uint8_t *img);
void pydp_vision_free(pydp_vision_t *p);

#endif
