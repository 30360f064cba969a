/* The Python package's C side (dacpaint_py.h): every call goes through the library's public functions. */
#include "dacpaint_py.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/coeffs.h"
#include "dacpaint/config_map.h"
#include "dacpaint/error.h"
#include "dacpaint/protocol.h"
#include "dacpaint/render.h"

dp_status_t pydp_cereb_init(pydp_cereb_t *p, const dp_config_t *cfg, char *err, size_t err_len)
{
    dp_cereb_config_t cc;
    dp_error_t why;
    dp_status_t st = dp_config_map_cereb(cfg, &cc, &why);
    if (st != DP_OK) {
        snprintf(err, err_len, "%s", why.message);
        return st;
    }
    st = dp_cereb_init(&p->c, &cc, dp_cereb_storage_mem(&p->mem));
    if (st != DP_OK)
        snprintf(err, err_len, "the cerebellum refused the config: %s", dp_status_message(st));
    return st;
}

void pydp_cereb_replay(pydp_cereb_t *p, const uint8_t *cs, const double *us, size_t n, double *cr, double *e)
{
    for (size_t k = 0; k < n; ++k) {
        dp_cereb_out_t out;
        dp_cereb_step(&p->c, cs[k], dp_q30_from_double_sat(us[k]), &out);
        cr[k] = dp_q30_to_double(out.cr_q30);
        e[k] = dp_q30_to_double(out.e_q30);
    }
}

void pydp_cs_pack(const uint8_t *rows, size_t n, uint8_t *masks)
{
    for (size_t k = 0; k < n; ++k) {
        unsigned m = 0;
        for (unsigned i = 0; i < DP_CEREB_N_CS; ++i)
            m |= (unsigned)(rows[k * DP_CEREB_N_CS + i] != 0) << i;
        masks[k] = (uint8_t)m;
    }
}

size_t pydp_weights(const dp_cereb_t *c, double *w, size_t cap)
{
    size_t n = (size_t)DP_CEREB_N_CS * c->cfg.n_replicas;
    for (size_t b = 0; b < n && b < cap; ++b)
        w[b] = dp_q28_to_double(c->mem.basis[b].w);
    return n;
}

int pydp_ctrl_init(pydp_ctrl_t *p, const dp_config_t *cfg, uint32_t seed, int adaptive, char *err, size_t err_len)
{
    dp_shape_status_t ss = dp_shape_init(&p->shape, &cfg->shape);
    if (ss != DP_SHAPE_OK) {
        snprintf(err, err_len, "shape: %s", dp_shape_status_message(ss));
        return -1;
    }
    dp_cereb_config_t cc;
    dp_reactive_config_t rc;
    dp_error_t why;
    if (dp_config_map_cereb(cfg, &cc, &why) != DP_OK || dp_config_map_reactive(cfg, seed, &rc, &why) != DP_OK) {
        snprintf(err, err_len, "%s", why.message);
        return -1;
    }
    dp_status_t st = dp_ctrl_init(&p->ctrl, &cc, dp_cereb_storage_mem(&p->mem), &rc, adaptive);
    if (st != DP_OK) {
        snprintf(err, err_len, "controller config refused by the core: %s", dp_status_message(st));
        return -1;
    }
    return 0;
}

dp_status_t pydp_ctrl_load(pydp_ctrl_t *p, const uint8_t *buf, size_t len)
{
    dp_status_t st = dp_cereb_load(&p->ctrl.cereb, buf, len);
    if (st == DP_OK)
        dp_cereb_reset(&p->ctrl.cereb, 1);
    return st;
}

void pydp_ctrl_step(pydp_ctrl_t *p, const double xy[2], double d, double us, dp_ctrl_out_t *out)
{
    dp_ctrl_in_t in;
    memset(&in, 0, sizeof in);
    in.x_q24[0] = dp_q24_from_double_sat(xy[0]);
    in.x_q24[1] = dp_q24_from_double_sat(xy[1]);
    in.d_q24 = dp_q24_from_double_sat(d < 0.0 ? dp_shape_distance(&p->shape, xy) : d);
    in.us_q30 = dp_q30_from_double_sat(us);
    dp_ctrl_step(&p->ctrl, &in, out);
}

int pydp_config_yaml(const dp_config_t *cfg, char **text, size_t *len)
{
    *text = NULL;
    *len = 0;
    FILE *f = open_memstream(text, len);
    if (!f)
        return -1;
    int rc = dp_config_write(cfg, f);
    if (fclose(f) != 0)
        rc = -1;
    if (rc != 0) {
        free(*text);
        *text = NULL;
        *len = 0;
    }
    return rc;
}

void pydp_free(void *p)
{
    free(p);
}

void pydp_run_result_free(pydp_run_result_t *res)
{
    dp_trace_free(&res->trace);
    free(res->saved);
    memset(res, 0, sizeof *res);
}

/* The run's cerebellum alone (what Run.state holds), taken before the protocol destroys the run. */
typedef struct {
    pydp_run_result_t *res;
    int failed;
} finished_ctx_t;

static void on_finished(void *ctx, long index, const dp_run_t *r)
{
    finished_ctx_t *f = ctx;
    (void)index;
    f->res->n_weights = dp_run_weights(r, f->res->weights, DP_CEREB_MAX_BASES);
    f->res->saved_len = dp_run_save_cereb_size(r);
    f->res->saved = malloc(f->res->saved_len ? f->res->saved_len : 1);
    f->failed = !f->res->saved || dp_run_save_cereb(r, f->res->saved, f->res->saved_len) != f->res->saved_len;
}

int pydp_run(const dp_config_t *cfg, int adaptive, uint32_t seed, const uint8_t *state, size_t state_len,
             pydp_run_result_t *res, char *err, size_t err_len)
{
    memset(res, 0, sizeof *res);
    /* paint_sim's protocol (protocol.h) with one run of one condition, no file, no thread of its own to signal. */
    dp_config_t one = *cfg;
    one.runs = 1;
    one.seed = seed;
    one.run_adaptive = adaptive != 0;
    one.run_reactive = !adaptive;
    finished_ctx_t f = {res, 0};
    dp_protocol_def_t d;
    dp_protocol_def_default(&d);
    d.keep_traces = 1;
    d.jobs = 1;
    d.signals = 0;
    d.state = state;
    d.state_len = state_len;
    d.finished = on_finished;
    d.finished_ctx = &f;
    if (state) {
        dp_error_t e;
        dp_run_t *probe = dp_run_create(&one, DP_COND_ADAPTIVE, seed, &e);
        dp_status_t st = probe ? dp_run_load_cereb(probe, state, state_len) : DP_E_RANGE;
        dp_run_destroy(probe);
        if (!probe) {
            snprintf(err, err_len, "%s", e.message);
            return -1;
        }
        if (st != DP_OK) {
            snprintf(err, err_len, "not a saved cerebellum for this config: %s", dp_status_message(st));
            return -1;
        }
    }
    dp_protocol_result_t pr;
    dp_error_t e;
    int rc = dp_protocol_run(&one, &d, &pr, &e);
    if (rc != 0)
        snprintf(err, err_len, "%s", e.message);
    if (rc == 0 && f.failed) {
        snprintf(err, err_len, "out of memory for the saved state");
        rc = -1;
    }
    if (rc == 0) {
        res->metrics = pr.metrics[0];
        res->trace = pr.traces[0]; /* the rows move to res */
        memset(&pr.traces[0], 0, sizeof pr.traces[0]);
    }
    dp_protocol_result_free(&pr);
    if (rc != 0)
        pydp_run_result_free(res);
    return rc;
}

int pydp_render_painting(const dp_config_t *cfg, const dp_trace_t *t, const char *title, const char *png_path,
                         char *err, size_t err_len)
{
    dp_render_t *rr = dp_render_create(cfg->render_size[0], cfg->render_size[1]);
    if (!rr) {
        snprintf(err, err_len, "the off-screen renderer could not start: %s", strerror(errno));
        return -1;
    }
    dp_render_scene_t scene;
    dp_config_map_scene(cfg, &scene);
    dp_render_painting_opts_t opts;
    dp_render_painting_opts_default(&opts);
    opts.title = title;
    int rc = dp_render_painting_ex(rr, &scene, t, &opts, png_path);
    if (rc != 0)
        snprintf(err, err_len, "%s: %s", png_path, dp_render_error(rr));
    dp_render_destroy(rr);
    return rc;
}

int pydp_vision_init(pydp_vision_t *p, const dp_config_t *cfg, char *err, size_t err_len)
{
    memset(p, 0, sizeof *p);
    dp_cereb_config_t cc;
    dp_error_t why;
    if (dp_config_map_cereb(cfg, &cc, &why) != DP_OK) {
        snprintf(err, err_len, "%s", why.message);
        return -1;
    }
    if (dp_shape_init(&p->shape, &cfg->shape) != DP_SHAPE_OK) {
        snprintf(err, err_len, "shape refused");
        return -1;
    }
    dp_camera_def_t d;
    dp_config_map_camera(cfg, (uint32_t)cfg->seed, &d);
    dp_error_t e;
    p->cam = dp_camera_create(&d, &e);
    if (!p->cam) {
        snprintf(err, err_len, "camera: %s", e.message);
        return -1;
    }
    uint8_t *frame = malloc((size_t)d.width * (size_t)d.height);
    const size_t m = p->shape.type == DP_SHAPE_CIRCLE ? 96 : p->shape.n;
    p->border = malloc(m * sizeof *p->border);
    dp_vision_config_t vc;
    int rc = -1;
    if (!frame || !p->border)
        snprintf(err, err_len, "out of memory for the camera");
    else if ((rc = dp_experiment_calibrate(cfg, p->cam, cc.threshold_q24, frame, &vc, &e)) != 0)
        snprintf(err, err_len, "%s", e.message);
    free(frame);
    if (rc == 0 && dp_vision_init(&p->v, &vc) != DP_OK) {
        snprintf(err, err_len, "camera: the calibration gave a config the core refuses");
        rc = -1;
    }
    if (rc != 0) {
        pydp_vision_free(p);
        return -1;
    }
    for (size_t i = 0; i < m; ++i) {
        if (p->shape.type == DP_SHAPE_CIRCLE) {
            const double a = 2.0 * 3.14159265358979323846 * (double)i / (double)m;
            p->border[i][0] = p->shape.center[0] + p->shape.radius * cos(a);
            p->border[i][1] = p->shape.center[1] + p->shape.radius * sin(a);
        } else {
            p->border[i][0] = p->shape.v[i][0];
            p->border[i][1] = p->shape.v[i][1];
        }
    }
    p->n_border = m;
    memcpy(p->ws_origin, cfg->ws_origin, sizeof p->ws_origin);
    return 0;
}

void pydp_vision_step(pydp_vision_t *p, const uint8_t *img, dp_vision_out_t *out)
{
    dp_vision_step(&p->v, img, &p->work, out);
}

int pydp_vision_frame(pydp_vision_t *p, const double pen[2], uint8_t *img)
{
    dp_camera_scene_t s;
    memset(&s, 0, sizeof s);
    memcpy(s.ws_origin, p->ws_origin, sizeof s.ws_origin);
    s.border = (const double(*)[2])p->border;
    s.n_border = p->n_border;
    s.pen[0] = pen[0];
    s.pen[1] = pen[1];
    return dp_camera_render(p->cam, &s, img);
}

void pydp_vision_free(pydp_vision_t *p)
{
    dp_camera_destroy(p->cam);
    free(p->border);
    p->cam = NULL;
    p->border = NULL;
}
