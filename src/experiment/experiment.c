/* One run of the painting experiment: table, teacher, controller core, Cartesian controller and Box2D arm. */
#include "dacpaint/experiment.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dacpaint/camera.h"
#include "dacpaint/cereb.h"
#include "dacpaint/coeffs.h"
#include "dacpaint/config_map.h"
#include "dacpaint/dirzones.h"
#include "dacpaint/icub_kin.h"
#include "dacpaint/render.h"
#include "dacpaint/rng.h"
#include "dacpaint/reactable.h"
#include "dacpaint/rng.h"
#include "dacpaint/shape.h"
#include "dacpaint/sim2d.h"
#include "dacpaint/skin_sim.h"
#include "dacpaint/teacher.h"
#include "dacpaint/vision.h"

#define PI 3.14159265358979323846

struct dp_run {
    dp_config_t cfg;
    dp_condition_t cond;
    long k;
    dp_shape_t shape[2];
    dp_rng_t teacher_rng, sensor_rng;
    dp_teacher_t teacher;
    dp_kin_arm_t kin;
    dp_mjc_t mjc;
    dp_arm2d_t *arm;
    dp_ctrl_t ctrl;
    dp_cereb_storage_t cereb_mem;
    dp_context_t context; /* joined to ctrl when the config enables it (adaptive runs) */
    dp_context_storage_t context_mem;
    int32_t switch_home_q24[2]; /* home from the switch on */
    bool external;              /* dp_run_set_external_us: US comes from outside, the simulated teacher is off */
    double external_us;
    bool external_push; /* dp_run_set_external_push: the outside person pushes toward external_push_angle */
    double external_push_angle;
    /* teacher.push: the hand's push felt through the forearm skin, decoded by the core (docs/skin.md) */
    dp_rng_t skin_rng, push_rng;
    dp_push_t push;
    dp_skin_sim_t *skin; /* NULL without teacher.push */
    dp_skin_config_t skin_cfg;
    dp_skin_out_t skin_out;  /* the last step's decoding */
    dp_dirzones_t *dirzones; /* cerebellum.directional, adaptive runs */
    dp_dirzones_storage_t *dirzones_mem;
    dp_run_opts_t opts;
    int frames_failed; /* a camera frame's PNG could not be written */
    dp_trace_t trace;            /* every row with opts.keep_trace */
    dp_trace_writer_t writer;    /* the streamed CSV with opts.trace_path */
    dp_metrics_acc_t *metrics;   /* on the fly, always */
    dp_trace_row_t last;         /* the latest row, kept or not (dp_run_last_row) */
    long n_rows;                 /* rows recorded so far */
    double profile[DP_RUN_N_PARTS], profile_t; /* s per part, and the clock at the last stamp */
    /* cs.source camera (docs/vision.md): the head camera, the core's perception, what they have seen */
    dp_camera_t *camera;
    dp_vision_t vision;
    dp_vision_work_t *vision_work;
    uint8_t *frame;
    dp_vision_out_t seen;
    long frame_index;            /* the latest frame's number (k Ts rate, floored); -1 before the first */
    double (*border[2])[2];      /* each shape's outline as the table shows it */
    size_t n_border[2];
    double (*paint)[2];          /* the stroke so far, a point every PAINT_STEP_M */
    size_t n_paint;
    bool backend_started;
    bool backend_failed;
    dp_error_t backend_error; /* why, once backend_failed */
};

/* The camera's paint: a new point once the pen has moved this far (the stroke is 5 mm wide). */
#define PAINT_STEP_M 0.002
/* A circle's outline as the table draws it. */
#define CIRCLE_SIDES 96

const char *dp_condition_name(dp_condition_t c)
{
    return c == DP_COND_ADAPTIVE ? "adaptive" : "reactive";
}

/* An angle (rad) as turns x 2^32, wrapped into [0, 2^32). */
static uint32_t turn_of(double rad)
{
    double f = rad / (2.0 * PI);
    f -= floor(f);
    const double t = floor(f * 4294967296.0 + 0.5);
    return t >= 4294967296.0 ? 0u : (uint32_t)t;
}

static dp_run_t *fail(dp_run_t *r, dp_error_t *err, const char *what)
{
    dp_error_set(err, "%s", what);
    dp_run_destroy(r);
    return NULL;
}

/* The same when err already says why (a config_map call filled it). */
static dp_run_t *drop(dp_run_t *r)
{
    dp_run_destroy(r);
    return NULL;
}

void dp_run_opts_default(dp_run_opts_t *o)
{
    o->backend = NULL;
    o->keep_trace = 1;
    o->trace_path = NULL;
    o->profile = 0;
    o->frames_dir = NULL;
    o->frames_every = 1;
    o->camera_seed = 0;
}

/* With opts.profile: the time since the last stamp goes to part. */
static void stamp(dp_run_t *r, int part)
{
    if (!r->opts.profile)
        return;
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    double now = (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
    if (part >= 0)
        r->profile[part] += now - r->profile_t;
    r->profile_t = now;
}

/* A shape's outline: a polygon's vertices, a circle's CIRCLE_SIDES points; heap, freed with the run. */
static int outline(const dp_shape_t *s, double (**out)[2], size_t *n)
{
    const size_t m = s->type == DP_SHAPE_CIRCLE ? CIRCLE_SIDES : s->n;
    *out = malloc(m * sizeof **out);
    if (!*out)
        return -1;
    for (size_t i = 0; i < m; ++i) {
        if (s->type == DP_SHAPE_CIRCLE) {
            const double a = 2.0 * 3.14159265358979323846 * (double)i / (double)m;
            (*out)[i][0] = s->center[0] + s->radius * cos(a);
            (*out)[i][1] = s->center[1] + s->radius * sin(a);
        } else {
            (*out)[i][0] = s->v[i][0];
            (*out)[i][1] = s->v[i][1];
        }
    }
    *n = m;
    return 0;
}

int dp_experiment_calibrate(const dp_config_t *cfg, dp_camera_t *cam, const int32_t threshold_q24[DP_VISION_N_CS],
                            uint8_t *frame, dp_vision_config_t *vc, dp_error_t *err)
{
    dp_camera_def_t d;
    dp_config_map_camera(cfg, 0, &d);
    const double lo[2] = {-0.5 * cfg->ws_size[0], -0.5 * cfg->ws_size[1]}, hi[2] = {-lo[0], -lo[1]};
    dp_error_t e;
    double rms = 0.0;
    if (dp_camera_render_calibration(cam, cfg->ws_origin, lo, hi, frame) != 0)
        return dp_error_set(err, "camera: the calibration frame could not be drawn");
    if (dp_camera_calibrate(&d, cfg->ws_origin, frame, lo, hi, threshold_q24, vc, &rms, &e) != 0)
        return dp_error_set(err, "camera: %s", e.message);
    return 0;
}

/*
 * The camera of a run: created, shown the calibration pattern once (the arm away), calibrated, and the core's
 * perception initialised from it, with the cerebellum's thresholds. 0, or -1 with a reason.
 */
static int camera_create(dp_run_t *r, const dp_config_t *cfg, const dp_cereb_config_t *cc, dp_error_t *err)
{
    dp_camera_def_t d;
    dp_config_map_camera(cfg, r->opts.camera_seed, &d);
    dp_error_t e;
    r->camera = dp_camera_create(&d, &e);
    if (!r->camera)
        return dp_error_set(err, "camera: %s", e.message);
    r->frame = malloc((size_t)d.width * (size_t)d.height);
    r->vision_work = malloc(sizeof *r->vision_work);
    r->paint = malloc(((size_t)cfg->iterations + 1) * sizeof *r->paint);
    if (!r->frame || !r->vision_work || !r->paint || outline(&r->shape[0], &r->border[0], &r->n_border[0]) != 0 ||
        (cfg->has_switch && outline(&r->shape[1], &r->border[1], &r->n_border[1]) != 0)) {
        return dp_error_set(err, "out of memory for the camera");
    }
    dp_vision_config_t vc;
    if (dp_experiment_calibrate(cfg, r->camera, cc->threshold_q24, r->frame, &vc, err) != 0)
        return -1;
    if (dp_vision_init(&r->vision, &vc) != DP_OK) {
        return dp_error_set(err, "camera: the calibration gave a perception config the core refuses");
    }
    r->seen = r->vision.last;
    r->frame_index = -1;
    return 0;
}

/*
 * A frame when one is due (the camera's clock: frame floor(k Ts rate)), else the latest one stays: the table
 * with its border, the paint so far, the pen's LED and the arm, then the core's perception of it.
 */
static void camera_step(dp_run_t *r, int si, const double tip_ws[2], const double q[3])
{
    const dp_config_t *cfg = &r->cfg;
    if (r->n_paint == 0 || hypot(tip_ws[0] - r->paint[r->n_paint - 1][0], tip_ws[1] - r->paint[r->n_paint - 1][1]) >=
                               PAINT_STEP_M) {
        r->paint[r->n_paint][0] = tip_ws[0];
        r->paint[r->n_paint][1] = tip_ws[1];
        ++r->n_paint;
    }
    const long f = (long)floor((double)r->k * cfg->period * cfg->camera_rate + 1e-9);
    if (f == r->frame_index)
        return;
    r->frame_index = f;
    dp_camera_scene_t s;
    memset(&s, 0, sizeof s);
    memcpy(s.ws_origin, cfg->ws_origin, sizeof s.ws_origin);
    s.border = (const double(*)[2])r->border[si];
    s.n_border = r->n_border[si];
    s.paint = (const double(*)[2])r->paint;
    s.n_paint = r->n_paint;
    s.paint_width = DP_STROKE_WIDTH_M;
    s.pen[0] = tip_ws[0];
    s.pen[1] = tip_ws[1];
    double a = 0.0;
    for (int i = 0; i < 3; ++i) {
        a += q[i];
        s.joints[i + 1][0] = s.joints[i][0] + cfg->links[i] * cos(a);
        s.joints[i + 1][1] = s.joints[i][1] + cfg->links[i] * sin(a);
    }
    s.show_arm = 1;
    if (dp_camera_render(r->camera, &s, r->frame) != 0) {
        ++r->vision.unseen; /* a frame GL could not draw: nothing seen, the last value held */
        return;
    }
    dp_vision_step(&r->vision, r->frame, r->vision_work, &r->seen);
    if (r->opts.frames_dir && r->opts.frames_every > 0 && f % r->opts.frames_every == 0) {
        char path[1024];
        snprintf(path, sizeof path, "%s/frame_%06ld.png", r->opts.frames_dir, f);
        const size_t np = (size_t)cfg->camera_size[0] * (size_t)cfg->camera_size[1];
        uint8_t *rgb = malloc(np * 3);
        if (rgb) {
            for (size_t i = 0; i < np; ++i)
                rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = r->frame[i];
            if (dp_render_write_png(path, rgb, cfg->camera_size[0], cfg->camera_size[1]) != 0)
                r->frames_failed = 1;
            free(rgb);
        }
    }
}

dp_run_t *dp_run_create(const dp_config_t *cfg, dp_condition_t cond, uint32_t seed, dp_error_t *err)
{
    dp_run_opts_t o;
    dp_run_opts_default(&o);
    return dp_run_create_ex(cfg, cond, seed, &o, err);
}

dp_run_t *dp_run_create_ex(const dp_config_t *cfg, dp_condition_t cond, uint32_t seed, const dp_run_opts_t *opts,
                           dp_error_t *err)
{
    dp_run_t *r = calloc(1, sizeof *r);
    if (!r)
        return fail(NULL, err, "out of memory");
    r->cfg = *cfg;
    r->opts = *opts;
    r->opts.camera_seed = seed;
    r->cond = cond;
    char why[300];
    dp_shape_status_t ss = dp_shape_init(&r->shape[0], &cfg->shape);
    if (ss != DP_SHAPE_OK) {
        snprintf(why, sizeof why, "shape: %s", dp_shape_status_message(ss));
        return fail(r, err, why);
    }
    if (cfg->has_switch && (ss = dp_shape_init(&r->shape[1], &cfg->switch_shape)) != DP_SHAPE_OK) {
        snprintf(why, sizeof why, "experiment.switch.shape: %s", dp_shape_status_message(ss));
        return fail(r, err, why);
    }

    /* The core: cerebellum and reactive layer through the one host boundary. */
    dp_cereb_config_t cc;
    dp_reactive_config_t rc;
    if (dp_config_map_cereb(cfg, &cc, err) != DP_OK || dp_config_map_reactive(cfg, seed, &rc, err) != DP_OK)
        return drop(r);
    const double *h2 = cfg->has_switch_home ? cfg->switch_home : cfg->home;
    if (dp_q24_from_double(h2[0], &r->switch_home_q24[0]) != DP_OK ||
        dp_q24_from_double(h2[1], &r->switch_home_q24[1]) != DP_OK)
        return fail(r, err, "experiment.switch.home: not a position");
    for (int a = 0; a < 2; ++a)
        if (r->switch_home_q24[a] < rc.area_min_q24[a] || r->switch_home_q24[a] > rc.area_max_q24[a])
            return fail(r, err, "experiment.switch.home: outside the working area");
    if (dp_ctrl_init(&r->ctrl, &cc, dp_cereb_storage_mem(&r->cereb_mem), &rc, cond == DP_COND_ADAPTIVE) != DP_OK)
        return fail(r, err, "controller config refused by the core");
    if (cfg->directional && cond == DP_COND_ADAPTIVE) {
        r->dirzones = malloc(sizeof *r->dirzones);
        r->dirzones_mem = malloc(sizeof *r->dirzones_mem);
        if (!r->dirzones || !r->dirzones_mem)
            return fail(r, err, "out of memory");
        if (dp_dirzones_init(r->dirzones, &cc, r->dirzones_mem) != DP_OK)
            return fail(r, err, "cerebellum.directional: config refused by the core");
        r->ctrl.dirzones = r->dirzones;
        if (cfg->context_enabled) { /* the contextual layer's gate, on the zones */
            dp_context_config_t xc;
            if (dp_config_map_context(cfg, &xc, err) != DP_OK)
                return drop(r);
            r->dirzones->absence_iterations = xc.absence_iterations;
            r->dirzones->seen_iterations = xc.seen_iterations;
        }
    }
    if (cfg->context_enabled && cond == DP_COND_ADAPTIVE && !r->dirzones) {
        dp_context_config_t xc;
        if (dp_config_map_context(cfg, &xc, err) != DP_OK)
            return drop(r);
        if (dp_context_init(&r->context, &xc, dp_context_storage_mem(&r->context_mem), &r->ctrl.cereb) != DP_OK)
            return fail(r, err, "context: config refused by the core");
        r->ctrl.context = &r->context;
    }

    /* The person, and the table's sensor noise, on streams of their own. */
    dp_rng_seed(&r->teacher_rng, seed, DP_RNG_STREAM_TEACHER);
    dp_rng_seed(&r->sensor_rng, seed, DP_RNG_STREAM_SENSOR);
    if (cfg->push) {
        dp_rng_seed(&r->skin_rng, seed, DP_RNG_STREAM_SKIN);
        dp_rng_seed(&r->push_rng, seed, DP_RNG_STREAM_PUSH);
        dp_push_init(&r->push, cfg->push_error * (PI / 180.0), &r->push_rng);
        dp_skin_def_t sd;
        r->skin = malloc(sizeof *r->skin);
        if (!r->skin)
            return fail(r, err, "out of memory");
        if (dp_config_map_skin(cfg, &sd, &r->skin_cfg) != DP_OK ||
            dp_skin_sim_init(r->skin, &sd, &r->skin_rng) != DP_OK)
            return fail(r, err, "skin: parameters out of range");
    }
    dp_teacher_params_t tp;
    dp_config_map_teacher(cfg, &tp);
    if (dp_teacher_init(&r->teacher, &tp, &r->teacher_rng) != DP_OK)
        return fail(r, err, "teacher: parameters out of range");

    /* The arm: kinematics, a reachable area, the pen at home to start. */
    if (dp_config_map_kin(cfg, &r->kin) != DP_OK)
        return fail(r, err, "arm.links: out of range");
    double home_sh[2], q0[3];
    dp_kin_ws_to_shoulder(cfg->ws_origin, cfg->home, home_sh);
    if (dp_kin_ik(&r->kin, home_sh, 0.0, q0) != DP_KIN_OK)
        return fail(r, err, "workspace.home: not reachable");
    if (dp_mjc_init(&r->mjc, &r->kin, cfg->ws_origin, cfg->ws_size, cfg->move_time, q0) != DP_OK)
        return fail(r, err, "reactive.move_time or workspace: refused by the Cartesian controller");
    dp_mjc_set_smooth(&r->mjc, cfg->smooth_retarget);
    dp_arm2d_def_t def;
    dp_arm2d_status_t as = dp_config_map_arm2d(cfg, &def);
    memcpy(def.q_min, r->kin.q_min, sizeof def.q_min);
    memcpy(def.q_max, r->kin.q_max, sizeof def.q_max);
    memcpy(def.q0, q0, sizeof def.q0);
    if (as == DP_ARM2D_OK)
        as = dp_arm2d_def_check(&def);
    if (as != DP_ARM2D_OK) {
        snprintf(why, sizeof why, "arm: %s", dp_arm2d_status_message(as));
        return fail(r, err, why);
    }
    r->arm = dp_arm2d_create(&def);
    if (!r->arm)
        return fail(r, err, "arm: Box2D world could not be created");
    if (opts->keep_trace && dp_trace_init(&r->trace, (size_t)cfg->iterations) != 0)
        return fail(r, err, "out of memory for the trace");
    dp_metrics_def_t md;
    dp_config_map_metrics(cfg, &md);
    r->metrics = dp_metrics_acc_create(&md, cfg->iterations);
    if (!r->metrics)
        return fail(r, err, "out of memory for the metrics");
    if (cfg->cs_source == DP_CONFIG_CS_CAMERA && camera_create(r, cfg, &cc, err) != 0)
        return drop(r);
    r->trace.vision = cfg->cs_source == DP_CONFIG_CS_CAMERA;
    if (opts->trace_path &&
        dp_trace_writer_open_cols(&r->writer, opts->trace_path, cfg->cs_source == DP_CONFIG_CS_CAMERA) != 0) {
        snprintf(why, sizeof why, "%.200s: %s", opts->trace_path, strerror(errno));
        return fail(r, err, why);
    }
    r->opts.trace_path = NULL; /* the caller's string is not kept: the writer knows its file */
    return r;
}

int dp_run_check(const dp_config_t *cfg, dp_error_t *err)
{
    dp_kin_arm_t kin;
    if (dp_config_map_kin(cfg, &kin) != DP_OK)
        return dp_error_set(err, "arm.links: out of range");
    if (dp_kin_check_area(&kin, cfg->ws_origin, cfg->ws_size, DP_KIN_AREA_MARGIN) != DP_OK)
        return dp_error_set(err, "workspace: the working area is not reachable by the arm with a %.0f mm margin",
                            1e3 * DP_KIN_AREA_MARGIN);
    /* The camera's own checks (dp_camera_def_check) here; the run below is created without it (no GL). */
    dp_camera_def_t d;
    dp_config_map_camera(cfg, 0, &d);
    if (cfg->cs_source == DP_CONFIG_CS_CAMERA && dp_camera_def_check(&d, err) != 0)
        return -1;
    dp_config_t no_camera = *cfg;
    no_camera.cs_source = DP_CONFIG_CS_GEOMETRY;
    dp_run_t *r = dp_run_create(&no_camera, DP_COND_ADAPTIVE, (uint32_t)cfg->seed, err);
    if (!r)
        return -1;
    dp_run_destroy(r);
    return 0;
}

void dp_run_destroy(dp_run_t *r)
{
    if (!r)
        return;
    if (r->arm)
        dp_arm2d_destroy(r->arm);
    free(r->skin);
    free(r->dirzones);
    free(r->dirzones_mem);
    dp_camera_destroy(r->camera);
    free(r->frame);
    free(r->vision_work);
    free(r->paint);
    free(r->border[0]);
    free(r->border[1]);
    dp_trace_writer_abort(&r->writer); /* nothing when committed or never opened */
    dp_metrics_acc_destroy(r->metrics);
    dp_trace_free(&r->trace);
    free(r);
}

/* A row to memory (capacity is the run's length), to the streamed file and to the metrics. */
static void record(dp_run_t *r, const dp_trace_row_t *row)
{
    r->last = *row;
    ++r->n_rows;
    if (r->opts.keep_trace)
        (void)dp_trace_push(&r->trace, row);
    if (r->writer.open)
        (void)dp_trace_writer_row(&r->writer, row); /* an error stays in the writer: dp_run_finish reports it */
    stamp(r, DP_RUN_PART_TRACE);
    dp_metrics_acc_push(r->metrics, row);
    stamp(r, DP_RUN_PART_METRICS);
}

/* The backend's failure: the run stops where it is. */
static int backend_failed(dp_run_t *r)
{
    r->backend_failed = true;
    if (!r->backend_error.message[0])
        dp_error_set(&r->backend_error, "controller backend failed");
    return -1;
}

int dp_run_step(dp_run_t *r)
{
    if (r->backend_failed)
        return -1;
    if (r->k >= r->cfg.iterations)
        return 1;
    const dp_ctrl_backend_t *be = r->opts.backend;
    if (be && !r->backend_started) {
        if (be->start(be->ctx, &r->ctrl, &r->backend_error) != 0)
            return backend_failed(r);
        r->backend_started = true;
    }
    const dp_config_t *cfg = &r->cfg;
    const int si = (cfg->has_switch && r->k >= cfg->switch_at) ? 1 : 0;
    const dp_shape_t *shape = &r->shape[si];
    const double *home = si == 1 && cfg->has_switch_home ? cfg->switch_home : cfg->home;
    const bool new_home = si == 1 && r->k == cfg->switch_at;
    if (new_home)
        (void)dp_reactive_set_home(&r->ctrl.reactive, r->switch_home_q24); /* checked at creation */

    /* 1. the table measures the pen where physics left it */
    stamp(r, -1);
    double tip_sh[2], tip_ws[2], q[3];
    dp_arm2d_tip(r->arm, tip_sh);
    dp_arm2d_get_q(r->arm, q);
    dp_kin_shoulder_to_ws(cfg->ws_origin, tip_sh, tip_ws);
    stamp(r, DP_RUN_PART_PHYSICS);
    dp_reactable_reading_t rd;
    dp_reactable_read(shape, tip_ws, cfg->position_noise, &r->sensor_rng, &rd);
    const bool inside = dp_shape_contains(shape, tip_ws);

    /* 2. the person watches the true pen */
    const dp_teacher_obs_t obs = {inside, {tip_ws[0], tip_ws[1]}, {home[0], home[1]}};
    double us = r->external ? r->external_us : dp_teacher_step(&r->teacher, &obs);
    double push_angle = 0.0;
    if (r->skin) {
        /* The hand on the forearm: a squeeze of strength US, pushing toward the inside (docs/teacher.md); the
           robot feels the skin, and the core decodes US and the push's direction from it. */
        double out_n[2];
        (void)dp_shape_outward(shape, tip_ws, out_n);
        const double inward[2] = {-out_n[0], -out_n[1]};
        push_angle = r->external ? r->external_push_angle : dp_push_step(&r->push, us > 0.0, inward);
        const bool pushing = r->external ? r->external_push && us > 0.0 : us > 0.0;
        const double forearm = q[0] + q[1];
        dp_skin_sim_step(r->skin, us, pushing, push_angle - forearm);
        dp_skin_decode(&r->skin_cfg, &r->skin->comp, turn_of(forearm), &r->skin_out);
        us = dp_q30_to_double(r->skin_out.us_q30);
    }
    stamp(r, DP_RUN_PART_TEACHER);

    /* with the camera: its latest frame, perceived by the core, gives the distance (docs/vision.md) */
    if (r->camera) {
        camera_step(r, si, tip_ws, q);
        stamp(r, DP_RUN_PART_CAMERA);
    }

    /* 3-5. cs, cerebellum, reactive layer: the core, in its formats */
    dp_ctrl_in_t in;
    in.x_q24[0] = dp_q24_from_double_sat(rd.xy[0]);
    in.x_q24[1] = dp_q24_from_double_sat(rd.xy[1]);
    in.d_q24 = r->camera ? r->seen.d_q24 : dp_q24_from_double_sat(rd.d);
    in.us_q30 = dp_q30_from_double_sat(us);
    in.push.turn = r->skin ? r->skin_out.dir_turn : 0u;
    in.push.valid = r->skin ? r->skin_out.confident : 0u;
    double out_m[2];
    (void)dp_shape_outward(shape, rd.xy, out_m);
    in.outward_turn = turn_of(atan2(out_m[1], out_m[0]));
    in.inside = rd.inside;
    dp_ctrl_out_t out;
    if (!be && r->dirzones)
        dp_ctrl_step_directional(&r->ctrl, &in, &out);
    else if (!be)
        dp_ctrl_step(&r->ctrl, &in, &out);
    else if (be->step(be->ctx, &in, new_home ? r->switch_home_q24 : NULL, &out, &r->backend_error) != 0)
        return backend_failed(r);
    const double target[2] = {dp_q24_to_double(out.target_q24[0]), dp_q24_to_double(out.target_q24[1])};
    if (out.new_target)
        (void)dp_mjc_set_target(&r->mjc, target); /* a target outside the area is clipped there */
    stamp(r, DP_RUN_PART_CONTROLLER);

    dp_trace_row_t row;
    memset(&row, 0, sizeof row);
    row.k = r->k;
    row.x = tip_ws[0];
    row.y = tip_ws[1];
    row.d = rd.d;
    row.inside = inside;
    row.cs = out.cs;
    row.us = us;
    row.cr = dp_q30_to_double(out.cr_q30);
    row.h = dp_q30_to_double(out.h_q30);
    row.mode = out.mode != DP_RX_HOME && out.mode != DP_RX_CORRECT
                   ? DP_MODE_EXPLORE
                   : (out.cause == DP_RX_CAUSE_ANTICIP ? DP_MODE_HOME_ANTICIP : DP_MODE_HOME_GRASP);
    row.tx = target[0];
    row.ty = target[1];
    memcpy(row.q, q, sizeof row.q);
    row.shape_index = si;
    row.issued = out.new_target;
    row.dir = (double)out.dir.turn * (2.0 * PI / 4294967296.0);
    row.dir_valid = out.dir.valid;
    row.skin_conf = r->skin ? (double)r->skin_out.conf_q15 / 32768.0 : 0.0;
    if (r->camera) {
        row.d_seen = dp_q24_to_double(r->seen.d_q24);
        row.seen = r->seen.seen;
    }
    record(r, &row);

    /* 6. the Cartesian controller and the physics advance by one period */
    dp_mjc_out_t mo;
    dp_mjc_step(&r->mjc, cfg->period, &mo);
    stamp(r, DP_RUN_PART_CONTROLLER);
    dp_arm2d_step(r->arm, mo.q_ref, mo.qdot_ref);
    stamp(r, DP_RUN_PART_PHYSICS);
    ++r->k;
    if (r->camera && r->k == cfg->iterations)
        dp_camera_release(r->camera); /* the run may be finished and destroyed on another thread */
    if (be && r->k == cfg->iterations && be->finish(be->ctx, &r->ctrl, &r->backend_error) != 0)
        return backend_failed(r);
    return 0;
}

const dp_error_t *dp_run_error(const dp_run_t *r)
{
    return r->backend_failed ? &r->backend_error : NULL;
}

void dp_run_set_external_us(dp_run_t *r, double us)
{
    r->external = true;
    r->external_us = us > 1.0 ? 1.0 : (us > 0.0 ? us : 0.0); /* NaN fails both tests: 0 */
}

void dp_run_set_external_push(dp_run_t *r, int pushing, double angle)
{
    r->external_push = pushing && isfinite(angle);
    r->external_push_angle = r->external_push ? angle : 0.0;
}

int dp_run_has_skin(const dp_run_t *r)
{
    return r->skin != NULL;
}

void dp_run_execute(dp_run_t *r, void (*progress)(void *ctx, long k), void *ctx)
{
    while (dp_run_step(r) == 0)
        if (progress && r->k % 100 == 0)
            progress(ctx, r->k);
}

int dp_run_metrics(const dp_run_t *r, dp_metrics_t *m)
{
    return dp_metrics_acc_result(r->metrics, m);
}

int dp_run_finish(dp_run_t *r)
{
    const int rc = r->writer.open ? dp_trace_writer_commit(&r->writer) : 0;
    return rc != 0 || r->frames_failed ? -1 : 0;
}

int dp_run_vision(const dp_run_t *r, dp_run_vision_t *v)
{
    if (!r->camera)
        return -1;
    v->frames = r->vision.frames;
    v->unseen = r->vision.unseen;
    v->window_out_of_view = r->vision.saturations;
    v->last = r->seen;
    v->cfg = r->vision.cfg;
    v->frame = r->frame;
    v->camera = r->camera;
    return 0;
}

void dp_run_profile(const dp_run_t *r, double seconds[DP_RUN_N_PARTS])
{
    memcpy(seconds, r->profile, sizeof r->profile);
}

const dp_trace_t *dp_run_trace(const dp_run_t *r)
{
    return &r->trace;
}

void dp_run_take_trace(dp_run_t *r, dp_trace_t *out)
{
    *out = r->trace;
    memset(&r->trace, 0, sizeof r->trace);
}

const dp_trace_row_t *dp_run_last_row(const dp_run_t *r)
{
    return r->n_rows > 0 ? &r->last : NULL;
}

const dp_ctrl_t *dp_run_ctrl(const dp_run_t *r)
{
    return &r->ctrl;
}

size_t dp_run_weights(const dp_run_t *r, double *w, size_t cap)
{
    size_t n = (size_t)DP_CEREB_N_CS * r->ctrl.cereb.cfg.n_replicas;
    for (size_t b = 0; b < n && b < cap; ++b)
        w[b] = dp_q28_to_double(r->cereb_mem.basis[b].w);
    return n;
}

size_t dp_run_save_cereb_size(const dp_run_t *r)
{
    return dp_cereb_save_size(&r->ctrl.cereb);
}

size_t dp_run_save_cereb(const dp_run_t *r, uint8_t *buf, size_t cap)
{
    return dp_cereb_save(&r->ctrl.cereb, buf, cap);
}

dp_status_t dp_run_load_cereb(dp_run_t *r, const uint8_t *buf, size_t len)
{
    dp_status_t st = dp_cereb_load(&r->ctrl.cereb, buf, len);
    if (st == DP_OK)
        dp_cereb_reset(&r->ctrl.cereb, 1); /* a new run: trained weights, filters and history from zero */
    return st;
}

int dp_run_without_context(const dp_config_t *cfg, dp_trace_t *out, size_t n, dp_error_t *err)
{
    dp_config_t base = *cfg;
    base.context_enabled = false;
    for (size_t i = 0; i < n; ++i)
        out[i] = (dp_trace_t){0};
    for (size_t i = 0; i < n; ++i) {
        dp_run_t *r = dp_run_create(&base, DP_COND_ADAPTIVE, (uint32_t)(cfg->seed + i), err);
        if (!r)
            return -1;
        dp_run_execute(r, NULL, NULL);
        out[i] = r->trace; /* the trace's rows change hands: the run no longer owns them */
        r->trace = (dp_trace_t){0};
        dp_run_destroy(r);
    }
    return 0;
}

/* The run's learned state: the cerebellum's image alone without the layer, the bundle (context.h) with it. */
size_t dp_run_save_state_size(const dp_run_t *r)
{
    return r->ctrl.context ? dp_context_bundle_size(&r->ctrl.cereb, r->ctrl.context)
                           : dp_cereb_save_size(&r->ctrl.cereb);
}

size_t dp_run_save_state(const dp_run_t *r, uint8_t *buf, size_t cap)
{
    return r->ctrl.context ? dp_context_bundle_save(&r->ctrl.cereb, r->ctrl.context, buf, cap)
                           : dp_cereb_save(&r->ctrl.cereb, buf, cap);
}

dp_status_t dp_run_load_state(dp_run_t *r, const uint8_t *buf, size_t len)
{
    if (len < 4 || memcmp(buf, "DPRS", 4) != 0)
        return dp_run_load_cereb(r, buf, len); /* a cerebellum alone; a layer, if any, starts empty */
    if (!r->ctrl.context) {
        dp_context_bundle_t parts;
        const dp_status_t st = dp_context_bundle_split(buf, len, &parts);
        return st != DP_OK ? st : DP_E_MISMATCH; /* a layer's memory for a run without the layer */
    }
    const dp_status_t st = dp_context_bundle_load(&r->ctrl.cereb, r->ctrl.context, buf, len);
    if (st != DP_OK)
        return st;
    dp_cereb_reset(&r->ctrl.cereb, 1);    /* a new run: trained weights, filters and history from zero */
    dp_context_reset(r->ctrl.context, 1); /* the memory kept, the teacher taken as present */
    return DP_OK;
}
