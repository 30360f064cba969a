/* The one mapping from the experiment config to every module's def (config_map.h). */
#include "dacpaint/config_map.h"

#include <math.h>
#include <string.h>

#include "dacpaint/coeffs.h"
#include "dacpaint/trace.h"

/* The status, with the reason in err (when not NULL): no position, the config key names the place. */
static dp_status_t refuse(dp_error_t *err, dp_status_t st, const char *why)
{
    dp_error_set(err, "%s", why);
    return st;
}

dp_status_t dp_config_map_cereb(const dp_config_t *cfg, dp_cereb_config_t *out, dp_error_t *err)
{
    static const char *const reasons[] = {
        "cerebellum.thresholds: not a distance the core can hold",
        "cerebellum.replicas: outside 1..32",
        "cerebellum.tau_rise/tau_decay: a gain 1 - exp(-Ts/tau) rounds to 0 or 1 in Q31 (tau too large or small)",
        "cerebellum.delta: more than 100 periods, or negative",
        "cerebellum.eta: outside [0, 0.5]",
        "cerebellum.k_noi: outside [0, 1.95]",
        "cerebellum.weight_limit: outside (0, 7.99]",
    };
    dp_cereb_config_t c;
    memset(&c, 0, sizeof c);
    dp_status_t st;
    for (int i = 0; i < DP_CEREB_N_CS; ++i) {
        st = dp_q24_from_double(cfg->thresholds[i], &c.threshold_q24[i]);
        if (st != DP_OK || c.threshold_q24[i] < 0) {
            return refuse(err, st != DP_OK ? st : DP_E_RANGE, reasons[0]);
        }
    }
    if (cfg->replicas < 1 || cfg->replicas > DP_CEREB_MAX_REPLICAS) {
        return refuse(err, DP_E_RANGE, reasons[1]);
    }
    c.n_replicas = (uint8_t)cfg->replicas;
    for (int j = 0; j < cfg->replicas; ++j) {
        st = dp_q31_gain_from_tau(cfg->period, cfg->tau_rise[j], &c.c_rise_q31[j]);
        if (st == DP_OK)
            st = dp_q31_gain_from_tau(cfg->period, cfg->tau_decay[j], &c.c_decay_q31[j]);
        if (st != DP_OK) {
            return refuse(err, st, reasons[2]);
        }
    }
    if (!isfinite(cfg->delta) || !isfinite(cfg->period)) {
        return refuse(err, DP_E_NOTFINITE, reasons[3]);
    }
    long D = dp_coeffs_delay_iterations(cfg->delta, cfg->period);
    if (D < 0 || D > DP_CEREB_MAX_DELAY) {
        return refuse(err, DP_E_RANGE, reasons[3]);
    }
    c.delay = (uint16_t)D;
    st = dp_q31_from_double(cfg->eta, &c.eta_q31);
    if (st != DP_OK || c.eta_q31 < 0 || c.eta_q31 > (1 << 30)) {
        return refuse(err, st != DP_OK ? st : DP_E_RANGE, reasons[4]);
    }
    st = dp_q30_from_double(cfg->k_noi, &c.k_noi_q30);
    if (st != DP_OK || c.k_noi_q30 < 0 || c.k_noi_q30 > DP_CEREB_K_NOI_MAX_Q30) {
        return refuse(err, st != DP_OK ? st : DP_E_RANGE, reasons[5]);
    }
    st = dp_q28_from_double(cfg->weight_limit, &c.w_max_q28);
    if (st != DP_OK || c.w_max_q28 < 1 || c.w_max_q28 == INT32_MAX) {
        return refuse(err, st != DP_OK ? st : DP_E_RANGE, reasons[6]);
    }
    *out = c;
    return DP_OK;
}

dp_status_t dp_config_map_reactive(const dp_config_t *cfg, uint32_t seed, dp_reactive_config_t *out, dp_error_t *err)
{
    dp_reactive_config_t r;
    memset(&r, 0, sizeof r);
    dp_status_t st = dp_q30_from_double(cfg->epsilon, &r.epsilon_q30);
    if (st != DP_OK || r.epsilon_q30 < 0 || r.epsilon_q30 >= (1 << 30)) {
        return refuse(err, st != DP_OK ? st : DP_E_RANGE, "reactive.epsilon: outside [0, 1)");
    }
    r.rehome_q30 = 107374182; /* 0.1 */
    r.response = cfg->response_correct ? DP_RX_RESPONSE_CORRECT : DP_RX_RESPONSE_HOME;
    if ((st = dp_q24_from_double(cfg->correct_distance, &r.correct_q24)) != DP_OK || r.correct_q24 < 0 ||
        r.correct_q24 > (1 << 24)) {
        return refuse(err, st != DP_OK ? st : DP_E_RANGE, "reactive.correct_distance: outside [0, 1] m");
    }
    for (int a = 0; a < 2; ++a) {
        if ((st = dp_q24_from_double(-0.5 * cfg->ws_size[a], &r.area_min_q24[a])) != DP_OK ||
            (st = dp_q24_from_double(0.5 * cfg->ws_size[a], &r.area_max_q24[a])) != DP_OK || cfg->ws_size[a] <= 0.0 ||
            cfg->ws_size[a] > 1.0) {
            return refuse(err, st != DP_OK ? st : DP_E_RANGE, "workspace.size: outside (0, 1] m");
        }
        if ((st = dp_q24_from_double(cfg->home[a], &r.home_q24[a])) != DP_OK || r.home_q24[a] < r.area_min_q24[a] ||
            r.home_q24[a] > r.area_max_q24[a]) {
            return refuse(err, st != DP_OK ? st : DP_E_RANGE, "workspace.home: outside the working area");
        }
    }
    if ((st = dp_q24_from_double(cfg->explore_distance[0] * cfg->explore_scale, &r.explore_mean_q24)) != DP_OK ||
        (st = dp_q24_from_double(cfg->explore_distance[1] * cfg->explore_scale, &r.explore_std_q24)) != DP_OK ||
        r.explore_std_q24 < 0 || r.explore_mean_q24 > (1 << 24) || r.explore_mean_q24 < -(1 << 24) ||
        r.explore_std_q24 > (1 << 24)) {
        return refuse(err, st != DP_OK ? st : DP_E_RANGE,
                      "reactive.explore_distance x explore_scale: not within [-1, 1] m (std >= 0)");
    }
    if (!isfinite(cfg->move_time) || !isfinite(cfg->period) || cfg->period <= 0) {
        return refuse(err, DP_E_NOTFINITE, "reactive.move_time: not a number");
    }
    long m = lround(cfg->move_time / cfg->period);
    if (m < 1 || m > 65535) {
        return refuse(err, DP_E_RANGE, "reactive.move_time: less than one period or more than 65535");
    }
    r.move_iterations = (uint16_t)m;
    r.seed = seed;
    *out = r;
    return DP_OK;
}

dp_status_t dp_config_map_context(const dp_config_t *cfg, dp_context_config_t *out, dp_error_t *err)
{
    if (!isfinite(cfg->context_absence_after) || !isfinite(cfg->period) || cfg->period <= 0) {
        return refuse(err, DP_E_NOTFINITE, "context.absence_after: not a number");
    }
    double n = floor(cfg->context_absence_after / cfg->period + 0.5);
    if (n < 1 || n > 2147483648.0) {
        return refuse(err, DP_E_RANGE, "context.absence_after: less than one period or more than 2^31 periods");
    }
    out->absence_iterations = (uint32_t)n;
    const double seen = floor(cfg->context_absence_seen / cfg->period + 0.5);
    if (!isfinite(cfg->context_absence_seen) || seen < 0 || seen > 2147483648.0) {
        return refuse(err, DP_E_RANGE, "context.absence_seen: outside [0, 2^31 periods]");
    }
    out->seen_iterations = (uint32_t)seen;
    return DP_OK;
}

dp_arm2d_status_t dp_config_map_arm2d(const dp_config_t *cfg, dp_arm2d_def_t *def)
{
    dp_arm2d_def_default(def);
    for (int i = 0; i < 3; i++) {
        def->links[i] = cfg->links[i];
        def->masses[i] = cfg->masses[i];
    }
    def->kp = cfg->kp;
    def->period = cfg->period;
    def->substeps = dp_arm2d_substeps(cfg->physics_rate, cfg->period);
    return dp_arm2d_def_check(def);
}

dp_status_t dp_config_map_kin(const dp_config_t *cfg, dp_kin_arm_t *kin)
{
    dp_kin_arm_default(kin);
    memcpy(kin->links, cfg->links, sizeof kin->links);
    return dp_kin_arm_check(kin);
}

void dp_config_map_teacher(const dp_config_t *cfg, dp_teacher_params_t *p)
{
    dp_teacher_params_default(p);
    p->model = cfg->teacher_model == DP_CONFIG_TEACHER_PERSON ? DP_TEACHER_PERSON : DP_TEACHER_STEP;
    p->period = cfg->period;
    memcpy(p->delay_on, cfg->delay_on, sizeof p->delay_on);
    memcpy(p->delay_off, cfg->delay_off, sizeof p->delay_off);
    memcpy(p->intensity, cfg->intensity, sizeof p->intensity);
    p->miss_prob = cfg->miss_prob;
    p->has_stop = cfg->has_stop;
    p->stop_at = cfg->stop_at;
    p->rise = cfg->teacher_rise;
    p->comply_speed = cfg->comply_speed;
    p->commit = cfg->teacher_commit;
    p->insist = cfg->insist;
}

dp_status_t dp_config_map_skin(const dp_config_t *cfg, dp_skin_def_t *def, dp_skin_config_t *decoder)
{
    dp_skin_def_default(def);
    def->period = cfg->period;
    def->noise = cfg->skin_noise;
    def->dead = cfg->skin_dead;
    def->drift = cfg->skin_drift;
    return dp_skin_decoder_config(def, DP_SKIN_CONF_MIN_DEFAULT, decoder);
}

void dp_config_map_scene(const dp_config_t *cfg, dp_render_scene_t *s)
{
    memset(s, 0, sizeof *s);
    memcpy(s->area_origin, cfg->ws_origin, sizeof s->area_origin);
    memcpy(s->area_size, cfg->ws_size, sizeof s->area_size);
    memcpy(s->home[0], cfg->home, sizeof s->home[0]);
    memcpy(s->home[1], cfg->has_switch_home ? cfg->switch_home : cfg->home, sizeof s->home[1]);
    memcpy(s->links, cfg->links, sizeof s->links);
    s->stroke_width = DP_STROKE_WIDTH_M;
    s->n_shapes = 1;
    s->shapes[0] = cfg->shape;
    if (cfg->has_switch) {
        s->n_shapes = 2;
        s->shapes[1] = cfg->switch_shape;
    }
}

void dp_config_map_metrics(const dp_config_t *cfg, dp_metrics_def_t *m)
{
    memset(m, 0, sizeof *m);
    memcpy(m->area_size, cfg->ws_size, sizeof m->area_size);
    m->n_shapes = cfg->has_switch ? 2 : 1;
    m->shapes[0] = cfg->shape;
    if (cfg->has_switch)
        m->shapes[1] = cfg->switch_shape;
}

/* The camera section (docs/vision.md gives the defaults' sources); the rest of the def keeps its defaults. */
void dp_config_map_camera(const dp_config_t *cfg, uint32_t seed, dp_camera_def_t *out)
{
    dp_camera_def_t d;
    dp_camera_def_default(&d);
    d.width = cfg->camera_size[0];
    d.height = cfg->camera_size[1];
    d.fx = d.fy = cfg->camera_focal;
    d.cx = (d.width - 1) / 2.0;
    d.cy = (d.height - 1) / 2.0;
    memcpy(d.position, cfg->camera_position, sizeof d.position);
    memcpy(d.look_at, cfg->camera_look_at, sizeof d.look_at);
    d.rate = cfg->camera_rate;
    d.ink_width = cfg->camera_ink_width;
    d.marker_radius = cfg->camera_marker_radius;
    d.marker_radiance = cfg->camera_marker_radiance;
    d.light = cfg->camera_light;
    d.gain = cfg->camera_gain;
    d.noise = cfg->camera_noise;
    d.arm_height = cfg->camera_arm_height;
    d.seed = seed;
    *out = d;
}
