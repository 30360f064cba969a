/* The experiment configuration: the one place for defaults and ranges, and the checks of a whole config. */
#include "dacpaint/config.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "config_schema.h"
#include "dacpaint/camera.h"
#include "dacpaint/cereb.h"
#include "dacpaint/coeffs.h"
#include "dacpaint/num.h"
#include "dacpaint/shape.h"
#include "dacpaint/sim2d.h"

_Static_assert(DP_CONFIG_MAX_REPLICAS == DP_CEREB_MAX_REPLICAS, "host and core replica capacities differ");
_Static_assert(DP_CONFIG_N_THRESHOLDS == DP_CEREB_N_CS, "host and core CS counts differ");

#define OFF(field) offsetof(dp_config_t, field)
#define NUM(key, sec, name, kind, field, count, lo, hi, lo_open, hi_open, comment)                                     \
    {                                                                                                                  \
        key, sec, name, kind, OFF(field), count, {lo, hi, lo_open, hi_open}, DP_CFG_NO_FLAG, comment                   \
    }
/* A camera key: given, it makes the writer write the camera section. */
#define CAM(key, name, kind, field, count, lo, hi, lo_open, hi_open, comment)                                          \
    {                                                                                                                  \
        key, "camera", name, kind, OFF(field), count, {lo, hi, lo_open, hi_open}, OFF(camera_given), comment           \
    }
#define SPECIAL(key, sec, name, kind, comment)                                                                         \
    {                                                                                                                  \
        key, sec, name, kind, 0, 0, {0, 0, false, false}, DP_CFG_NO_FLAG, comment                                      \
    }

/* In the order of the file; ranges as in config.h (those it leaves open are chosen here and in docs/config.md). */
const dp_cfg_field_t dp_cfg_fields[] = {
    NUM(DP_CFG_KEY_ITERATIONS, "experiment", "iterations", DP_CFG_LONG, iterations, 1, 1, 1e8, false, false, "per run"),
    NUM(DP_CFG_KEY_RUNS, "experiment", "runs", DP_CFG_LONG, runs, 1, 1, 1e4, false, false, "per condition"),
    NUM(DP_CFG_KEY_SEED, "experiment", "seed", DP_CFG_ULONG, seed, 1, 0, 4294967295.0, false, false,
        "run r of a condition uses seed + r"),
    SPECIAL(DP_CFG_KEY_CONDITIONS, "experiment", "conditions", DP_CFG_CONDITIONS, "reactive and/or adaptive"),
    NUM(DP_CFG_KEY_PERIOD, "experiment", "period", DP_CFG_DOUBLE, period, 1, 0.001, 0.1, false, false,
        "s, Ts, one control iteration"),
    SPECIAL(DP_CFG_KEY_SWITCH, "experiment", "switch", DP_CFG_SWITCH, "a new shape from iteration `at` on"),
    NUM(DP_CFG_KEY_WS_ORIGIN, "workspace", "origin", DP_CFG_DOUBLE, ws_origin, 2, -1, 1, false, false,
        "m, centre of the working area, shoulder frame"),
    NUM(DP_CFG_KEY_WS_SIZE, "workspace", "size", DP_CFG_DOUBLE, ws_size, 2, 0, 0.5, true, false,
        "m, depth (x), width (y)"),
    NUM(DP_CFG_KEY_HOME, "workspace", "home", DP_CFG_DOUBLE, home, 2, -1, 1, false, false,
        "m, workspace coordinates, inside the area"),
    SPECIAL(DP_CFG_KEY_SHAPE, "shape", NULL, DP_CFG_SHAPE, "workspace coordinates, m"),
    NUM(DP_CFG_KEY_THRESHOLDS, "cerebellum", "thresholds", DP_CFG_DOUBLE, thresholds, DP_CONFIG_N_THRESHOLDS, 0, 0.5,
        false, false, "m, cs_i = 1 when d < thresholds[i]"),
    NUM(DP_CFG_KEY_REPLICAS, "cerebellum", "replicas", DP_CFG_INT, replicas, 1, 1, DP_CONFIG_MAX_REPLICAS, false, false,
        "filter pairs per CS"),
    SPECIAL(DP_CFG_KEY_TAU_DECAY, "cerebellum", "tau_decay", DP_CFG_TAU_DECAY,
            "s, [lo, hi] log-spaced, or `replicas` values"),
    SPECIAL(DP_CFG_KEY_TAU_RISE_RATIO, "cerebellum", "tau_rise_ratio", DP_CFG_TAU_RATIO,
            "tau_rise = ratio * tau_decay"),
    SPECIAL(DP_CFG_KEY_TAU_RISE, "cerebellum", "tau_rise", DP_CFG_TAU_RISE, "s, `replicas` values"),
    NUM(DP_CFG_KEY_ETA, "cerebellum", "eta", DP_CFG_DOUBLE, eta, 1, 0, 0.5, false, false, "learning rate"),
    NUM(DP_CFG_KEY_K_NOI, "cerebellum", "k_noi", DP_CFG_DOUBLE, k_noi, 1, 0, 1.95, false, false,
        "nucleo-olivary inhibition gain"),
    NUM(DP_CFG_KEY_DELTA, "cerebellum", "delta", DP_CFG_DOUBLE, delta, 1, 0, 10, false, false,
        "s, learning delay, at most 100 periods"),
    NUM(DP_CFG_KEY_WEIGHT_LIMIT, "cerebellum", "weight_limit", DP_CFG_DOUBLE, weight_limit, 1, 0, 7.99, true, false,
        "w_max: weights stay in [-w_max, w_max]"),
    NUM(DP_CFG_KEY_DIRECTIONAL, "cerebellum", "directional", DP_CFG_BOOL, directional, 1, 0, 1, false, false,
        "direction-tuned microzones (adaptive condition)"),
    NUM(DP_CFG_KEY_EPSILON, "reactive", "epsilon", DP_CFG_DOUBLE, epsilon, 1, 0, 1, false, true,
        "go home when h > epsilon"),
    NUM(DP_CFG_KEY_EXPLORE_DISTANCE, "reactive", "explore_distance", DP_CFG_DOUBLE, explore_distance, 2, 0, 10, false,
        false, "mean, std, in units of explore_scale"),
    NUM(DP_CFG_KEY_EXPLORE_SCALE, "reactive", "explore_scale", DP_CFG_DOUBLE, explore_scale, 1, 0, 1, true, false, "m"),
    NUM(DP_CFG_KEY_MOVE_TIME, "reactive", "move_time", DP_CFG_DOUBLE, move_time, 1, 0, 10, true, false,
        "s, one movement, at least one period"),
    {DP_CFG_KEY_RESPONSE,
     "reactive",
     "response",
     DP_CFG_RESPONSE,
     OFF(response_correct),
     1,
     {0, 0, false, false},
     DP_CFG_NO_FLAG,
     "home | correct (along a confident direction)"},
    NUM(DP_CFG_KEY_CORRECT_DISTANCE, "reactive", "correct_distance", DP_CFG_DOUBLE, correct_distance, 1, 0, 0.3, true,
        false, "m, a correction's length at h = 1"),
    {DP_CFG_KEY_TEACHER_MODEL,
     "teacher",
     "model",
     DP_CFG_TEACHER_MODEL,
     OFF(teacher_model),
     1,
     {0, 0, false, false},
     DP_CFG_NO_FLAG,
     "step (model.md) | person (docs/teacher.md)"},
    NUM(DP_CFG_KEY_DELAY_ON, "teacher", "delay_on", DP_CFG_DOUBLE, delay_on, 2, 0, 10, false, false,
        "s, mean, std of the delay before a grasp"),
    NUM(DP_CFG_KEY_DELAY_OFF, "teacher", "delay_off", DP_CFG_DOUBLE, delay_off, 2, 0, 10, false, false,
        "s, mean, std of the delay before a release"),
    NUM(DP_CFG_KEY_INTENSITY, "teacher", "intensity", DP_CFG_DOUBLE, intensity, 2, 0, 1, false, false,
        "mean, std of the grasp intensity"),
    NUM(DP_CFG_KEY_MISS_PROB, "teacher", "miss_prob", DP_CFG_DOUBLE, miss_prob, 1, 0, 1, false, false,
        "probability that a crossing is ignored"),
    {DP_CFG_KEY_STOP_AT,
     "teacher",
     "stop_at",
     DP_CFG_LONG,
     OFF(stop_at),
     1,
     {0, 1e8, false, false},
     OFF(has_stop),
     "no feedback from this iteration on"},
    NUM(DP_CFG_KEY_TEACHER_RISE, "teacher", "rise", DP_CFG_DOUBLE, teacher_rise, 1, 0, 10, false, false,
        "s, person: time constant of the squeeze (0: a step)"),
    NUM(DP_CFG_KEY_COMPLY_SPEED, "teacher", "comply_speed", DP_CFG_DOUBLE, comply_speed, 1, 0, 10, false, false,
        "m/s, person: moving home this fast counts as complying (0: inside only)"),
    NUM(DP_CFG_KEY_TEACHER_COMMIT, "teacher", "commit", DP_CFG_BOOL, teacher_commit, 1, 0, 1, false, false,
        "person: a seen crossing is grasped even if the pen came back"),
    NUM(DP_CFG_KEY_INSIST, "teacher", "insist", DP_CFG_DOUBLE, insist, 1, 0, 10, false, false,
        "s, person: an ignored grasp grows toward 1 with this time constant (0: never)"),
    NUM(DP_CFG_KEY_PUSH, "teacher", "push", DP_CFG_BOOL, push, 1, 0, 1, false, false,
        "the hand pushes toward the shape, felt through the forearm skin"),
    NUM(DP_CFG_KEY_PUSH_ERROR, "teacher", "push_error", DP_CFG_DOUBLE, push_error, 1, 0, 180, false, false,
        "degrees, std of the push's angular error"),
    NUM(DP_CFG_KEY_SKIN_NOISE, "skin", "noise", DP_CFG_DOUBLE, skin_noise, 1, 0, 50, false, false,
        "raw units, std of the readings' noise"),
    NUM(DP_CFG_KEY_SKIN_DEAD, "skin", "dead", DP_CFG_DOUBLE, skin_dead, 1, 0, 1, false, false, "share of dead taxels"),
    NUM(DP_CFG_KEY_SKIN_DRIFT, "skin", "drift", DP_CFG_DOUBLE, skin_drift, 1, -10, 10, false, false,
        "raw units per s, baseline drift"),
    NUM(DP_CFG_KEY_LINKS, "arm", "links", DP_CFG_DOUBLE, links, 3, 0, 1, true, false, "m, upper arm, forearm, hand"),
    NUM(DP_CFG_KEY_MASSES, "arm", "masses", DP_CFG_DOUBLE, masses, 3, 0, 100, true, false, "kg"),
    NUM(DP_CFG_KEY_PHYSICS_RATE, "arm", "physics_rate", DP_CFG_DOUBLE, physics_rate, 1, 0, 20000, true, false,
        "Hz, a whole number of steps per period"),
    NUM(DP_CFG_KEY_KP, "arm", "kp", DP_CFG_DOUBLE, kp, 1, 0, 1000, true, false, "1/s, joint servo gain"),
    NUM(DP_CFG_KEY_SMOOTH_RETARGET, "arm", "smooth_retarget", DP_CFG_BOOL, smooth_retarget, 1, 0, 1, false, false,
        "a new target keeps the hand's velocity (false: it starts at rest)"),
    NUM(DP_CFG_KEY_POSITION_NOISE, "sensing", "position_noise", DP_CFG_DOUBLE, position_noise, 1, 0, 0.05, false, false,
        "m, std of the table's pen reading"),
    NUM(DP_CFG_KEY_CONTEXT_ENABLED, "context", "enabled", DP_CFG_BOOL, context_enabled, 1, 0, 1, false, false,
        "the contextual layer against extinction (adaptive condition)"),
    NUM(DP_CFG_KEY_CONTEXT_ABSENCE, "context", "absence_after", DP_CFG_DOUBLE, context_absence_after, 1, 0, 3600, true,
        false, "s, no feedback for this long: the teacher is taken to be gone"),
    NUM(DP_CFG_KEY_CONTEXT_ABSENCE_SEEN, "context", "absence_seen", DP_CFG_DOUBLE, context_absence_seen, 1, 0, 10,
        false, false, "s, the pen seen outside this long with no grasp: the teacher is gone (0: off)"),
    {DP_CFG_KEY_CS_SOURCE,
     "cs",
     "source",
     DP_CFG_CS_SOURCE,
     OFF(cs_source),
     1,
     {0, 0, false, false},
     DP_CFG_NO_FLAG,
     "geometry (the table's distance) | camera (seen: docs/vision.md)"},
    CAM(DP_CFG_KEY_CAMERA_SIZE, "size", DP_CFG_INT, camera_size, 2, 64, 160, false, false,
        "px, width, height (at most 160 x 120)"),
    CAM(DP_CFG_KEY_CAMERA_FOCAL, "focal", DP_CFG_DOUBLE, camera_focal, 1, 1, 10000, true, true, "px, fx = fy at that size"),
    CAM(DP_CFG_KEY_CAMERA_POSITION, "position", DP_CFG_DOUBLE, camera_position, 3, -2, 2, false, false,
        "m, the eye, shoulder frame, z over the table"),
    CAM(DP_CFG_KEY_CAMERA_LOOK_AT, "look_at", DP_CFG_DOUBLE, camera_look_at, 3, -2, 2, false, false,
        "m, a point on the optical axis, shoulder frame"),
    CAM(DP_CFG_KEY_CAMERA_RATE, "rate", DP_CFG_DOUBLE, camera_rate, 1, 0, 1000, true, false,
        "Hz, frames; between frames the latest is used"),
    CAM(DP_CFG_KEY_CAMERA_INK_WIDTH, "ink_width", DP_CFG_DOUBLE, camera_ink_width, 1, 0.0005, 0.02, false, false,
        "m, the border's ink line"),
    CAM(DP_CFG_KEY_CAMERA_MARKER_RADIUS, "marker_radius", DP_CFG_DOUBLE, camera_marker_radius, 1, 0.001, 0.02, false,
        false, "m, the pen tip's LED"),
    CAM(DP_CFG_KEY_CAMERA_MARKER_RADIANCE, "marker_radiance", DP_CFG_DOUBLE, camera_marker_radiance, 1, 0.5, 20, false,
        false, "the LED's brightness, in white surfaces"),
    CAM(DP_CFG_KEY_CAMERA_LIGHT, "light", DP_CFG_DOUBLE, camera_light, 1, 0, 2, true, false,
        "illumination, 1: a white surface reads full scale"),
    CAM(DP_CFG_KEY_CAMERA_GAIN, "gain", DP_CFG_DOUBLE, camera_gain, 1, 0, 4, true, false, "sensor gain"),
    CAM(DP_CFG_KEY_CAMERA_NOISE, "noise", DP_CFG_DOUBLE, camera_noise, 1, 0, 50, false, false,
        "grey levels, std of the pixel noise"),
    CAM(DP_CFG_KEY_CAMERA_ARM_HEIGHT, "arm_height", DP_CFG_DOUBLE, camera_arm_height, 1, 0, 0.5, false, false,
        "m, the arm's links over the table (they occlude)"),
    /* 4096: a 4096 x 4096 picture already peaks at 1.07 GB (4x multisampled target + OSMesa + frame; docs/config.md) */
    NUM(DP_CFG_KEY_RENDER_SIZE, "render", "size", DP_CFG_INT, render_size, 2, 64, 4096, false, false,
        "px, width, height"),
};
const size_t dp_cfg_n_fields = sizeof dp_cfg_fields / sizeof dp_cfg_fields[0];

const dp_cfg_range_t dp_cfg_range_iteration = {0, 1e8, false, false};
const dp_cfg_range_t dp_cfg_range_tau = {0, 1000, true, false};
const dp_cfg_range_t dp_cfg_range_ratio = {0, 1, true, false};
const dp_cfg_range_t dp_cfg_range_coord = {-1, 1, false, false};
const dp_cfg_range_t dp_cfg_range_size = {0, 1, true, false};

static void default_shape(dp_shape_def_t *s)
{
    memset(s, 0, sizeof *s);
    s->type = DP_SHAPE_SQUARE;
    s->size = 0.10;
}

void dp_config_default(dp_config_t *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->iterations = 3000;
    cfg->runs = 10;
    cfg->seed = 1;
    cfg->run_reactive = true;
    cfg->run_adaptive = true;
    cfg->period = 0.02;
    cfg->has_switch = false;
    cfg->has_switch_home = false;
    cfg->switch_home[0] = cfg->switch_home[1] = 0.0;
    cfg->switch_at = 0;
    default_shape(&cfg->switch_shape);

    cfg->ws_origin[0] = 0.235;
    cfg->ws_origin[1] = 0.0;
    cfg->ws_size[0] = 0.15;
    cfg->ws_size[1] = 0.30;
    cfg->home[0] = 0.0;
    cfg->home[1] = 0.0;
    default_shape(&cfg->shape);

    static const double thresholds[DP_CONFIG_N_THRESHOLDS] = {0.005, 0.010, 0.015, 0.020, 0.025};
    memcpy(cfg->thresholds, thresholds, sizeof thresholds);
    cfg->replicas = 10;
    dp_cfg_logspace(DP_CFG_TAU_DECAY_LO, DP_CFG_TAU_DECAY_HI, cfg->replicas, cfg->tau_decay);
    dp_cfg_rise_from_ratio(DP_CFG_TAU_RISE_RATIO, cfg->tau_decay, cfg->replicas, cfg->tau_rise);
    cfg->eta = 0.002;
    cfg->k_noi = 0.3;
    cfg->delta = 0.3;
    cfg->weight_limit = 1.0;

    cfg->cs_source = DP_CONFIG_CS_GEOMETRY;
    cfg->camera_given = false;
    /* The camera's keys default to the camera's own definition (camera_def.c: the iCub eye and where it is). */
    dp_camera_def_t cam;
    dp_camera_def_default(&cam);
    cfg->camera_size[0] = cam.width;
    cfg->camera_size[1] = cam.height;
    cfg->camera_focal = cam.fx;
    memcpy(cfg->camera_position, cam.position, sizeof cfg->camera_position);
    memcpy(cfg->camera_look_at, cam.look_at, sizeof cfg->camera_look_at);
    cfg->camera_rate = cam.rate;
    cfg->camera_ink_width = cam.ink_width;
    cfg->camera_marker_radius = cam.marker_radius;
    cfg->camera_marker_radiance = cam.marker_radiance;
    cfg->camera_light = cam.light;
    cfg->camera_gain = cam.gain;
    cfg->camera_noise = cam.noise;
    cfg->camera_arm_height = cam.arm_height;

    cfg->epsilon = 0.1;
    cfg->explore_distance[0] = 0.3;
    cfg->explore_distance[1] = 0.1;
    cfg->explore_scale = 0.1;
    cfg->move_time = 0.5;

    cfg->teacher_model = DP_CONFIG_TEACHER_STEP;
    cfg->delay_on[0] = 0.30;
    cfg->delay_on[1] = 0.08;
    cfg->delay_off[0] = 0.20;
    cfg->delay_off[1] = 0.05;
    cfg->intensity[0] = 0.9;
    cfg->intensity[1] = 0.05;
    cfg->miss_prob = 0.0;
    cfg->has_stop = false;
    cfg->stop_at = 0;
    cfg->teacher_rise = 0.0;
    cfg->comply_speed = 0.0;
    cfg->teacher_commit = false;
    cfg->insist = 0.0;

    cfg->links[0] = 0.152;
    cfg->links[1] = 0.141;
    cfg->links[2] = 0.0625;
    cfg->masses[0] = 1.10;
    cfg->masses[1] = 0.90;
    cfg->masses[2] = 0.29;
    cfg->physics_rate = 500.0;
    cfg->kp = 20.0;
    cfg->smooth_retarget = false;

    cfg->position_noise = 0.0005;

    cfg->context_enabled = false;
    cfg->context_absence_after = 30.0;
    cfg->correct_distance = 0.03;
    cfg->push_error = 15.0;
    cfg->skin_noise = 1.0;

    cfg->render_size[0] = 1200;
    cfg->render_size[1] = 600;
}

void dp_cfg_logspace(double lo, double hi, int n, double out[DP_CONFIG_MAX_REPLICAS])
{
    memset(out, 0, DP_CONFIG_MAX_REPLICAS * sizeof out[0]);
    for (int j = 0; j < n; j++)
        out[j] = n == 1 ? lo : lo * pow(hi / lo, (double)j / (double)(n - 1));
    if (n > 0)
        out[0] = lo;
    if (n > 1)
        out[n - 1] = hi;
}

void dp_cfg_rise_from_ratio(double ratio, const double decay[DP_CONFIG_MAX_REPLICAS], int n,
                            double rise[DP_CONFIG_MAX_REPLICAS])
{
    memset(rise, 0, DP_CONFIG_MAX_REPLICAS * sizeof rise[0]);
    for (int j = 0; j < n; j++)
        rise[j] = ratio * decay[j];
}

/*
 * Messages quote the user's keys, values and file names; an error is one line whatever they
 * hold, so control characters are written as escapes (\n, \t, \xHH), cut at the buffer's end.
 */
static void escape_controls(char *s, size_t cap)
{
    char out[512];
    size_t o = 0;
    for (const unsigned char *p = (const unsigned char *)s; *p && o + 5 < sizeof out; ++p) {
        if (*p >= 0x20 && *p != 0x7F) {
            out[o++] = (char)*p;
        } else if (*p == '\n' || *p == '\t' || *p == '\r') {
            out[o++] = '\\';
            out[o++] = *p == '\n' ? 'n' : (*p == '\t' ? 't' : 'r');
        } else {
            o += (size_t)snprintf(out + o, sizeof out - o, "\\x%02X", *p);
        }
    }
    out[o] = '\0';
    size_t n = o < cap - 1 ? o : cap - 1;
    memcpy(s, out, n);
    s[n] = '\0';
}

int dp_cfg_fail(dp_cfg_errctx_t *e, dp_cfg_mark_t where, const char *fmt, ...)
{
    dp_error_t *err = e->err;
    snprintf(err->file, sizeof err->file, "%s", e->file ? e->file : "");
    escape_controls(err->file, sizeof err->file);
    err->line = where.line;
    err->column = where.line ? where.column : 0;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
    escape_controls(err->message, sizeof err->message);
    return -1;
}

void dp_cfg_range_text(const dp_cfg_range_t *r, char *buf, size_t n)
{
    snprintf(buf, n, "%c%.10g, %.10g%c", r->lo_open ? '(' : '[', r->lo, r->hi, r->hi_open ? ')' : ']');
}

bool dp_cfg_in_range(const dp_cfg_range_t *r, double v)
{
    bool lo_ok = r->lo_open ? v > r->lo : v >= r->lo;
    bool hi_ok = r->hi_open ? v < r->hi : v <= r->hi;
    return lo_ok && hi_ok; /* NaN fails both */
}

/* The first mark that was given in the file, or "unknown". */
static dp_cfg_mark_t first_mark(const dp_cfg_mark_t *const *marks, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (marks[i]->line != 0)
            return *marks[i];
    return (dp_cfg_mark_t){0, 0};
}
#define FIRST_MARK(...)                                                                                                \
    first_mark((const dp_cfg_mark_t *const[]){__VA_ARGS__},                                                            \
               sizeof((const dp_cfg_mark_t *const[]){__VA_ARGS__}) / sizeof(const dp_cfg_mark_t *))

static int range_fail(dp_cfg_errctx_t *e, dp_cfg_mark_t where, const char *path, long index, const dp_cfg_range_t *r,
                      double v)
{
    char range[64], val[40], idx[24] = "";
    dp_cfg_range_text(r, range, sizeof range);
    dp_num_format_double(v, val, sizeof val);
    if (index >= 0)
        snprintf(idx, sizeof idx, "[%ld]", index);
    return dp_cfg_fail(e, where, "%s%s: %s is out of range %s", path, idx, val, range);
}

static const dp_cfg_shape_marks_t no_shape_marks;
static const dp_cfg_marks_t no_marks;

int dp_cfg_check_shape(const dp_shape_def_t *s, const char *path, const dp_cfg_shape_marks_t *m, dp_cfg_errctx_t *e)
{
    if (!m)
        m = &no_shape_marks;
    char sub[96];
    switch (s->type) {
    case DP_SHAPE_SQUARE:
    case DP_SHAPE_CIRCLE:
        snprintf(sub, sizeof sub, "%s.center", path);
        for (int i = 0; i < 2; i++)
            if (!dp_cfg_in_range(&dp_cfg_range_coord, s->center[i]))
                return range_fail(e, FIRST_MARK(&m->center, &m->map), sub, i, &dp_cfg_range_coord, s->center[i]);
        snprintf(sub, sizeof sub, "%s.size", path);
        if (!dp_cfg_in_range(&dp_cfg_range_size, s->size))
            return range_fail(e, FIRST_MARK(&m->size, &m->map), sub, -1, &dp_cfg_range_size, s->size);
        return 0;
    case DP_SHAPE_POLYGON: {
        if (s->n_vertices < 3 || s->n_vertices > DP_SHAPE_MAX_VERTICES)
            return dp_cfg_fail(e, FIRST_MARK(&m->vertices, &m->map),
                               "%s.vertices: a polygon needs 3 to %d vertices, got %zu", path, DP_SHAPE_MAX_VERTICES,
                               s->n_vertices);
        for (size_t i = 0; i < s->n_vertices; i++)
            for (int k = 0; k < 2; k++)
                if (!dp_cfg_in_range(&dp_cfg_range_coord, s->vertices[i][k])) {
                    snprintf(sub, sizeof sub, "%s.vertices[%zu]", path, i);
                    return range_fail(e, FIRST_MARK(&m->vertex[i], &m->vertices, &m->map), sub, k, &dp_cfg_range_coord,
                                      s->vertices[i][k]);
                }
        dp_shape_t tmp;
        dp_shape_status_t st = dp_shape_init(&tmp, s);
        if (st != DP_SHAPE_OK)
            return dp_cfg_fail(e, FIRST_MARK(&m->vertices, &m->map), "%s.vertices: %s", path,
                               dp_shape_status_message(st));
        return 0;
    }
    }
    return dp_cfg_fail(e, FIRST_MARK(&m->type, &m->map), "%s.type: unknown shape type %d", path, (int)s->type);
}

static double field_value(const dp_config_t *cfg, const dp_cfg_field_t *f, size_t i)
{
    const char *base = (const char *)cfg + f->offset;
    switch (f->kind) {
    case DP_CFG_LONG:
        return (double)((const long *)(const void *)base)[i];
    case DP_CFG_ULONG:
        return (double)((const unsigned long *)(const void *)base)[i];
    case DP_CFG_INT:
        return (double)((const int *)(const void *)base)[i];
    case DP_CFG_DOUBLE:
        return ((const double *)(const void *)base)[i];
    default:
        return 0.0;
    }
}

static const dp_cfg_field_t *numeric_field(const char *key)
{
    for (size_t i = 0; i < dp_cfg_n_fields; i++) {
        const dp_cfg_field_t *f = &dp_cfg_fields[i];
        size_t ls = strlen(f->section);
        if (f->name && strncmp(key, f->section, ls) == 0 && key[ls] == '.' && strcmp(key + ls + 1, f->name) == 0)
            return f->kind == DP_CFG_LONG || f->kind == DP_CFG_ULONG || f->kind == DP_CFG_INT ||
                           f->kind == DP_CFG_DOUBLE || f->kind == DP_CFG_BOOL
                       ? f
                       : NULL;
    }
    return NULL;
}

int dp_config_numeric_key(const char *key, dp_config_num_kind_t *kind, size_t *count)
{
    const dp_cfg_field_t *f = numeric_field(key);
    if (!f)
        return -1;
    *kind = f->kind == DP_CFG_DOUBLE ? DP_CONFIG_NUM_REAL
            : f->kind == DP_CFG_BOOL ? DP_CONFIG_NUM_BOOL
                                     : DP_CONFIG_NUM_INTEGER;
    *count = f->count;
    return 0;
}

int dp_config_number(const dp_config_t *cfg, const char *key, size_t index, double *value)
{
    const dp_cfg_field_t *f = numeric_field(key);
    if (!f || index >= f->count)
        return -1;
    if (f->kind == DP_CFG_BOOL)
        *value = ((const bool *)(const void *)((const char *)cfg + f->offset))[index] ? 1.0 : 0.0;
    else
        *value = field_value(cfg, f, index);
    return 0;
}

/* The shape stays inside the working area: every vertex, or the circle's bounding box. */
static int shape_inside(const dp_shape_def_t *s, const double half[2], const char *path, const dp_cfg_shape_marks_t *m,
                        dp_cfg_mark_t fallback, dp_cfg_errctx_t *e)
{
    if (s->type == DP_SHAPE_POLYGON) {
        for (size_t i = 0; i < s->n_vertices; i++) {
            const double *v = s->vertices[i];
            if (fabs(v[0]) > half[0] + DP_CFG_AREA_TOL || fabs(v[1]) > half[1] + DP_CFG_AREA_TOL) {
                dp_cfg_mark_t at = FIRST_MARK(&m->vertex[i], &m->vertices, &m->map, &fallback);
                return dp_cfg_fail(e, at,
                                   "%s.vertices[%zu] = [%.10g, %.10g] lies outside the working area "
                                   "(x within +-%.10g m, y within +-%.10g m)",
                                   path, i, v[0], v[1], half[0], half[1]);
            }
        }
        return 0;
    }
    double h = 0.5 * s->size;
    for (int k = 0; k < 2; k++) {
        if (s->center[k] - h < -half[k] - DP_CFG_AREA_TOL || s->center[k] + h > half[k] + DP_CFG_AREA_TOL) {
            dp_cfg_mark_t at = FIRST_MARK(&m->center, &m->size, &m->map, &fallback);
            return dp_cfg_fail(e, at,
                               "%s: the %s of size %.10g m at [%.10g, %.10g] reaches outside the working area "
                               "(x within +-%.10g m, y within +-%.10g m)",
                               path, dp_shape_type_name(s->type), s->size, s->center[0], s->center[1], half[0],
                               half[1]);
        }
    }
    return 0;
}

/*
 * Each tau within [period/10, 1000 period] (relative slack 1e-9): the range over which docs/fixed-point.md bounds
 * the error of the core's Q31 filter gains.
 */
static int check_taus(const dp_config_t *cfg, const double *tau, const char *path, const dp_cfg_mark_t *elem,
                      dp_cfg_mark_t fallback, dp_cfg_errctx_t *e)
{
    double lo = cfg->period / 10.0 * (1.0 - 1e-9);
    double hi = cfg->period * 1000.0 * (1.0 + 1e-9);
    for (int j = 0; j < cfg->replicas; j++) {
        if (!dp_cfg_in_range(&dp_cfg_range_tau, tau[j]))
            return range_fail(e, FIRST_MARK(&elem[j], &fallback), path, j, &dp_cfg_range_tau, tau[j]);
        if (tau[j] < lo || tau[j] > hi) {
            char val[40];
            dp_num_format_double(tau[j], val, sizeof val);
            return dp_cfg_fail(e, FIRST_MARK(&elem[j], &fallback),
                               "%s[%d] = %s s is outside [period/10, 1000 period] = [%.10g, %.10g] s", path, j, val,
                               cfg->period / 10.0, cfg->period * 1000.0);
        }
    }
    return 0;
}

/* Strictly inside (not on the border): a shape that fails dp_shape_init was reported before this. */
static bool home_in_shape(const dp_shape_def_t *sc, const double home[2])
{
    dp_shape_t sh;
    if (dp_shape_init(&sh, sc) != DP_SHAPE_OK)
        return true;
    return dp_shape_contains(&sh, home);
}

int dp_cfg_check(const dp_config_t *cfg, const dp_cfg_marks_t *marks, dp_cfg_errctx_t *e)
{
    const dp_cfg_marks_t *m = marks ? marks : &no_marks;
    const dp_cfg_mark_t *k = m->key;

    /* Every field on its own (a config built in C has not been through the loader). */
    for (size_t i = 0; i < dp_cfg_n_fields; i++) {
        const dp_cfg_field_t *f = &dp_cfg_fields[i];
        if (f->kind != DP_CFG_LONG && f->kind != DP_CFG_ULONG && f->kind != DP_CFG_INT && f->kind != DP_CFG_DOUBLE)
            continue;
        if (f->flag_offset != DP_CFG_NO_FLAG && !*(const bool *)(const void *)((const char *)cfg + f->flag_offset))
            continue;
        char path[64];
        snprintf(path, sizeof path, "%s.%s", f->section, f->name);
        for (size_t j = 0; j < f->count; j++) {
            double v = field_value(cfg, f, j);
            if (!dp_cfg_in_range(&f->range, v))
                return range_fail(e, k[f->key], path, f->count > 1 ? (long)j : -1, &f->range, v);
        }
    }
    if (cfg->cs_source != DP_CONFIG_CS_GEOMETRY && cfg->cs_source != DP_CONFIG_CS_CAMERA)
        return dp_cfg_fail(e, k[DP_CFG_KEY_CS_SOURCE], "cs.source: unknown source %d (geometry or camera)",
                           (int)cfg->cs_source);
    if (cfg->camera_size[1] > 120)
        return dp_cfg_fail(e, k[DP_CFG_KEY_CAMERA_SIZE], "camera.size: the height %d is above 120 px (the core's frame)",
                           cfg->camera_size[1]);
    if (!(cfg->camera_position[2] > 0.05) || !(cfg->camera_look_at[2] < cfg->camera_position[2]))
        return dp_cfg_fail(e, k[DP_CFG_KEY_CAMERA_POSITION],
                           "camera.position: the eye must be over the table (z > 0.05 m) and above look_at");
    if (cfg->camera_arm_height >= 0.5 * cfg->camera_position[2])
        return dp_cfg_fail(e, k[DP_CFG_KEY_CAMERA_ARM_HEIGHT], "camera.arm_height: must be below half the eye's height");
    if (cfg->teacher_model != DP_CONFIG_TEACHER_STEP && cfg->teacher_model != DP_CONFIG_TEACHER_PERSON)
        return dp_cfg_fail(e, k[DP_CFG_KEY_TEACHER_MODEL], "teacher.model: unknown model %d (step or person)",
                           (int)cfg->teacher_model);
    if (!cfg->run_reactive && !cfg->run_adaptive)
        return dp_cfg_fail(e, k[DP_CFG_KEY_CONDITIONS], "experiment.conditions: no condition to run");
    if (dp_cfg_check_shape(&cfg->shape, "shape", &m->shape[0], e))
        return -1;
    if (cfg->has_switch) {
        if (!dp_cfg_in_range(&dp_cfg_range_iteration, (double)cfg->switch_at))
            return range_fail(e, k[DP_CFG_KEY_SWITCH_AT], "experiment.switch.at", -1, &dp_cfg_range_iteration,
                              (double)cfg->switch_at);
        if (dp_cfg_check_shape(&cfg->switch_shape, "experiment.switch.shape", &m->shape[1], e))
            return -1;
    }

    /* Across fields. */
    const double half[2] = {0.5 * cfg->ws_size[0], 0.5 * cfg->ws_size[1]};
    if (cfg->has_switch && cfg->switch_at > cfg->iterations)
        return dp_cfg_fail(e, FIRST_MARK(&k[DP_CFG_KEY_SWITCH_AT], &k[DP_CFG_KEY_ITERATIONS]),
                           "experiment.switch.at = %ld is after the last iteration (experiment.iterations = %ld)",
                           cfg->switch_at, cfg->iterations);
    if (cfg->has_stop && cfg->stop_at > cfg->iterations)
        return dp_cfg_fail(e, FIRST_MARK(&k[DP_CFG_KEY_STOP_AT], &k[DP_CFG_KEY_ITERATIONS]),
                           "teacher.stop_at = %ld is after the last iteration (experiment.iterations = %ld)",
                           cfg->stop_at, cfg->iterations);
    if (cfg->context_absence_after < cfg->period)
        return dp_cfg_fail(e, FIRST_MARK(&k[DP_CFG_KEY_CONTEXT_ABSENCE], &k[DP_CFG_KEY_PERIOD]),
                           "context.absence_after = %.10g s is shorter than one period (experiment.period = %.10g s)",
                           cfg->context_absence_after, cfg->period);
    if (fabs(cfg->home[0]) > half[0] + DP_CFG_AREA_TOL || fabs(cfg->home[1]) > half[1] + DP_CFG_AREA_TOL)
        return dp_cfg_fail(e, FIRST_MARK(&k[DP_CFG_KEY_HOME], &k[DP_CFG_KEY_WS_SIZE]),
                           "workspace.home = [%.10g, %.10g] lies outside the working area "
                           "(x within +-%.10g m, y within +-%.10g m)",
                           cfg->home[0], cfg->home[1], half[0], half[1]);
    if (shape_inside(&cfg->shape, half, "shape", &m->shape[0], FIRST_MARK(&k[DP_CFG_KEY_SHAPE], &k[DP_CFG_KEY_WS_SIZE]),
                     e))
        return -1;
    if (cfg->has_switch &&
        shape_inside(&cfg->switch_shape, half, "experiment.switch.shape", &m->shape[1],
                     FIRST_MARK(&k[DP_CFG_KEY_SWITCH_SHAPE], &k[DP_CFG_KEY_SWITCH], &k[DP_CFG_KEY_WS_SIZE]), e))
        return -1;

    /* go_home must lead back into the shape: home lies inside each shape it serves. */
    if (!home_in_shape(&cfg->shape, cfg->home))
        return dp_cfg_fail(e, FIRST_MARK(&k[DP_CFG_KEY_HOME], &k[DP_CFG_KEY_SHAPE]),
                           "workspace.home = [%.10g, %.10g] is not inside the shape: go_home would lead the pen out "
                           "of it",
                           cfg->home[0], cfg->home[1]);
    if (cfg->has_switch) {
        const double *h2 = cfg->has_switch_home ? cfg->switch_home : cfg->home;
        if (fabs(h2[0]) > half[0] + DP_CFG_AREA_TOL || fabs(h2[1]) > half[1] + DP_CFG_AREA_TOL)
            return dp_cfg_fail(e, FIRST_MARK(&k[DP_CFG_KEY_SWITCH_HOME], &k[DP_CFG_KEY_WS_SIZE]),
                               "experiment.switch.home = [%.10g, %.10g] lies outside the working area", h2[0], h2[1]);
        if (!home_in_shape(&cfg->switch_shape, h2))
            return dp_cfg_fail(e,
                               FIRST_MARK(&k[DP_CFG_KEY_SWITCH_HOME], &k[DP_CFG_KEY_SWITCH_SHAPE], &k[DP_CFG_KEY_HOME]),
                               "the home after the switch, [%.10g, %.10g], is not inside experiment.switch.shape "
                               "(set experiment.switch.home)",
                               h2[0], h2[1]);
    }

    if (dp_arm2d_substeps(cfg->physics_rate, cfg->period) == 0)
        return dp_cfg_fail(
            e, FIRST_MARK(&k[DP_CFG_KEY_PHYSICS_RATE], &k[DP_CFG_KEY_PERIOD]),
            "arm.physics_rate * experiment.period = %.10g physics steps per iteration: " DP_ARM2D_SUBSTEPS_RULE,
            cfg->physics_rate * cfg->period);
    long delay = dp_coeffs_delay_iterations(cfg->delta, cfg->period);
    if (delay > DP_CEREB_MAX_DELAY)
        return dp_cfg_fail(e, FIRST_MARK(&k[DP_CFG_KEY_DELTA], &k[DP_CFG_KEY_PERIOD]),
                           "cerebellum.delta = %.10g s is %ld periods; the core holds at most %d", cfg->delta, delay,
                           DP_CEREB_MAX_DELAY);
    if (cfg->move_time < cfg->period)
        return dp_cfg_fail(e, FIRST_MARK(&k[DP_CFG_KEY_MOVE_TIME], &k[DP_CFG_KEY_PERIOD]),
                           "reactive.move_time = %.10g s is shorter than one period (%.10g s)", cfg->move_time,
                           cfg->period);
    if (check_taus(cfg, cfg->tau_decay, "cerebellum.tau_decay", m->tau_decay,
                   FIRST_MARK(&k[DP_CFG_KEY_TAU_DECAY], &k[DP_CFG_KEY_REPLICAS], &k[DP_CFG_KEY_PERIOD]), e))
        return -1;
    if (check_taus(cfg, cfg->tau_rise, "cerebellum.tau_rise", m->tau_rise,
                   FIRST_MARK(&k[DP_CFG_KEY_TAU_RISE], &k[DP_CFG_KEY_TAU_RISE_RATIO], &k[DP_CFG_KEY_TAU_DECAY],
                              &k[DP_CFG_KEY_REPLICAS], &k[DP_CFG_KEY_PERIOD]),
                   e))
        return -1;
    return 0;
}

int dp_config_check(const dp_config_t *cfg, dp_error_t *err)
{
    dp_error_t scratch;
    if (!err)
        err = &scratch;
    memset(err, 0, sizeof *err);
    dp_cfg_errctx_t e = {"", err};
    dp_num_locale_t guard;
    if (dp_num_locale_enter(&guard))
        return dp_cfg_fail(&e, (dp_cfg_mark_t){0, 0}, "cannot create the C locale");
    int rc = dp_cfg_check(cfg, NULL, &e);
    dp_num_locale_leave(&guard);
    return rc;
}
