/* The host's one boundary from SI doubles to the core's fixed-point formats. */
#include "dacpaint/coeffs.h"

#include <math.h>
#include <string.h>

/* round(v * 2^shift) into int32 [lo, hi]. */
static dp_status_t to_fixed(double v, int shift, double lo, double hi, int32_t *out)
{
    if (!isfinite(v))
        return DP_E_NOTFINITE;
    double s = ldexp(v, shift);
    double r = floor(s + 0.5);
    if (r < lo || r > hi)
        return DP_E_RANGE;
    *out = (int32_t)r;
    return DP_OK;
}

dp_status_t dp_q30_from_double(double v, int32_t *out)
{
    return to_fixed(v, 30, (double)INT32_MIN, (double)INT32_MAX, out);
}
dp_status_t dp_q24_from_double(double v, int32_t *out)
{
    return to_fixed(v, 24, (double)INT32_MIN, (double)INT32_MAX, out);
}
dp_status_t dp_q28_from_double(double v, int32_t *out)
{
    return to_fixed(v, 28, (double)INT32_MIN, (double)INT32_MAX, out);
}
dp_status_t dp_q31_from_double(double v, int32_t *out)
{
    return to_fixed(v, 31, (double)INT32_MIN, (double)INT32_MAX, out);
}

static int32_t to_fixed_sat(double v, int shift)
{
    if (isnan(v))
        return 0;
    double r = floor(ldexp(v, shift) + 0.5);
    if (r >= (double)INT32_MAX)
        return INT32_MAX;
    if (r <= (double)INT32_MIN)
        return INT32_MIN;
    return (int32_t)r;
}
int32_t dp_q30_from_double_sat(double v)
{
    return to_fixed_sat(v, 30);
}
int32_t dp_q24_from_double_sat(double v)
{
    return to_fixed_sat(v, 24);
}

dp_status_t dp_u16_gain_from_tau(double period, double tau, uint16_t *out)
{
    if (!isfinite(period) || !isfinite(tau))
        return DP_E_NOTFINITE;
    if (period <= 0.0 || tau <= 0.0)
        return DP_E_RANGE;
    double r = floor(-expm1(-period / tau) * 65536.0 + 0.5);
    if (r < 1.0 || r > 65535.0)
        return DP_E_RANGE;
    *out = (uint16_t)r;
    return DP_OK;
}

long dp_coeffs_delay_iterations(double delta, double period)
{
    return lround(delta / period);
}

dp_status_t dp_coeffs_cereb(const dp_config_t *cfg, dp_cereb_config_t *out, const char **why)
{
    static const char *const reasons[] = {
        "cerebellum.thresholds: not a distance the core can hold",
        "cerebellum.replicas: outside 1..32",
        "cerebellum.tau_rise/tau_decay: a gain 1 - exp(-Ts/tau) does not fit 16 bits (tau too small or too large)",
        "cerebellum.delta: more than 100 periods, or negative",
        "cerebellum.eta: outside [0, 0.5]",
        "cerebellum.k_noi: outside [0, 1.95]",
        "cerebellum.weight_limit: outside (0, 7.99]",
    };
    dp_cereb_config_t c;
    memset(&c, 0, sizeof c);
    dp_status_t st;
    const char *dummy;
    if (!why)
        why = &dummy;
    for (int i = 0; i < DP_CEREB_N_CS; ++i) {
        st = dp_q24_from_double(cfg->thresholds[i], &c.threshold_q24[i]);
        if (st != DP_OK || c.threshold_q24[i] < 0) {
            *why = reasons[0];
            return st != DP_OK ? st : DP_E_RANGE;
        }
    }
    if (cfg->replicas < 1 || cfg->replicas > DP_CEREB_MAX_REPLICAS) {
        *why = reasons[1];
        return DP_E_RANGE;
    }
    c.n_replicas = (uint8_t)cfg->replicas;
    for (int j = 0; j < cfg->replicas; ++j) {
        st = dp_u16_gain_from_tau(cfg->period, cfg->tau_rise[j], &c.c_rise_u16[j]);
        if (st == DP_OK)
            st = dp_u16_gain_from_tau(cfg->period, cfg->tau_decay[j], &c.c_decay_u16[j]);
        if (st != DP_OK) {
            *why = reasons[2];
            return st;
        }
    }
    if (!isfinite(cfg->delta) || !isfinite(cfg->period)) {
        *why = reasons[3];
        return DP_E_NOTFINITE;
    }
    long D = dp_coeffs_delay_iterations(cfg->delta, cfg->period);
    if (D < 0 || D > DP_CEREB_MAX_DELAY) {
        *why = reasons[3];
        return DP_E_RANGE;
    }
    c.delay = (uint16_t)D;
    st = dp_q31_from_double(cfg->eta, &c.eta_q31);
    if (st != DP_OK || c.eta_q31 < 0 || c.eta_q31 > (1 << 30)) {
        *why = reasons[4];
        return st != DP_OK ? st : DP_E_RANGE;
    }
    st = dp_q30_from_double(cfg->k_noi, &c.k_noi_q30);
    if (st != DP_OK || c.k_noi_q30 < 0 || c.k_noi_q30 > DP_CEREB_K_NOI_MAX_Q30) {
        *why = reasons[5];
        return st != DP_OK ? st : DP_E_RANGE;
    }
    st = dp_q28_from_double(cfg->weight_limit, &c.w_max_q28);
    if (st != DP_OK || c.w_max_q28 < 1 || c.w_max_q28 == INT32_MAX) {
        *why = reasons[6];
        return st != DP_OK ? st : DP_E_RANGE;
    }
    *out = c;
    return DP_OK;
}

dp_status_t dp_coeffs_reactive(const dp_config_t *cfg, uint32_t seed, dp_reactive_config_t *out, const char **why)
{
    const char *dummy;
    if (!why)
        why = &dummy;
    dp_reactive_config_t r;
    memset(&r, 0, sizeof r);
    dp_status_t st = dp_q30_from_double(cfg->epsilon, &r.epsilon_q30);
    if (st != DP_OK || r.epsilon_q30 < 0 || r.epsilon_q30 >= (1 << 30)) {
        *why = "reactive.epsilon: outside [0, 1)";
        return st != DP_OK ? st : DP_E_RANGE;
    }
    r.rehome_q30 = 107374182; /* 0.1 */
    r.response = cfg->response_correct ? DP_RX_RESPONSE_CORRECT : DP_RX_RESPONSE_HOME;
    if ((st = dp_q24_from_double(cfg->correct_distance, &r.correct_q24)) != DP_OK || r.correct_q24 < 0 ||
        r.correct_q24 > (1 << 24)) {
        *why = "reactive.correct_distance: outside [0, 1] m";
        return st != DP_OK ? st : DP_E_RANGE;
    }
    for (int a = 0; a < 2; ++a) {
        if ((st = dp_q24_from_double(-0.5 * cfg->ws_size[a], &r.area_min_q24[a])) != DP_OK ||
            (st = dp_q24_from_double(0.5 * cfg->ws_size[a], &r.area_max_q24[a])) != DP_OK || cfg->ws_size[a] <= 0.0 ||
            cfg->ws_size[a] > 1.0) {
            *why = "workspace.size: outside (0, 1] m";
            return st != DP_OK ? st : DP_E_RANGE;
        }
        if ((st = dp_q24_from_double(cfg->home[a], &r.home_q24[a])) != DP_OK || r.home_q24[a] < r.area_min_q24[a] ||
            r.home_q24[a] > r.area_max_q24[a]) {
            *why = "workspace.home: outside the working area";
            return st != DP_OK ? st : DP_E_RANGE;
        }
    }
    if ((st = dp_q24_from_double(cfg->explore_distance[0] * cfg->explore_scale, &r.explore_mean_q24)) != DP_OK ||
        (st = dp_q24_from_double(cfg->explore_distance[1] * cfg->explore_scale, &r.explore_std_q24)) != DP_OK ||
        r.explore_std_q24 < 0 || r.explore_mean_q24 > (1 << 24) || r.explore_mean_q24 < -(1 << 24) ||
        r.explore_std_q24 > (1 << 24)) {
        *why = "reactive.explore_distance x explore_scale: not within [-1, 1] m (std >= 0)";
        return st != DP_OK ? st : DP_E_RANGE;
    }
    if (!isfinite(cfg->move_time) || !isfinite(cfg->period) || cfg->period <= 0) {
        *why = "reactive.move_time: not a number";
        return DP_E_NOTFINITE;
    }
    long m = lround(cfg->move_time / cfg->period);
    if (m < 1 || m > 65535) {
        *why = "reactive.move_time: less than one period or more than 65535";
        return DP_E_RANGE;
    }
    r.move_iterations = (uint16_t)m;
    r.seed = seed;
    *out = r;
    return DP_OK;
}

dp_status_t dp_coeffs_context(const dp_config_t *cfg, dp_context_config_t *out, const char **why)
{
    const char *dummy;
    if (!why)
        why = &dummy;
    if (!isfinite(cfg->context_absence_after) || !isfinite(cfg->period) || cfg->period <= 0) {
        *why = "context.absence_after: not a number";
        return DP_E_NOTFINITE;
    }
    double n = floor(cfg->context_absence_after / cfg->period + 0.5);
    if (n < 1 || n > 2147483648.0) {
        *why = "context.absence_after: less than one period or more than 2^31 periods";
        return DP_E_RANGE;
    }
    out->absence_iterations = (uint32_t)n;
    const double seen = floor(cfg->context_absence_seen / cfg->period + 0.5);
    if (!isfinite(cfg->context_absence_seen) || seen < 0 || seen > 2147483648.0) {
        *why = "context.absence_seen: outside [0, 2^31 periods]";
        return DP_E_RANGE;
    }
    out->seen_iterations = (uint32_t)seen;
    return DP_OK;
}
