/* The reactive layer: go_home (or a correction) on a grasp or its anticipation, random exploration otherwise (model.md
 * §2.4). */
#include "dacpaint/reactive.h"

#include <string.h>

#include "dacpaint/assert.h"

dp_status_t dp_reactive_init(dp_reactive_t *r, const dp_reactive_config_t *cfg)
{
    DP_ASSERT(r && cfg);
    if (cfg->epsilon_q30 < 0 || cfg->epsilon_q30 >= DP_Q30_ONE)
        return DP_E_RANGE;
    if (cfg->rehome_q30 < 0 || cfg->rehome_q30 > DP_Q30_ONE)
        return DP_E_RANGE;
    if (cfg->move_iterations < 1 || cfg->explore_std_q24 < 0)
        return DP_E_RANGE;
    for (unsigned a = 0; a < 2; ++a) {
        if (cfg->area_min_q24[a] > cfg->area_max_q24[a])
            return DP_E_RANGE;
        /* The area spans at most 1 m per axis so that differences of positions never overflow. */
        if (cfg->area_min_q24[a] < -DP_Q24_ONE || cfg->area_max_q24[a] > DP_Q24_ONE)
            return DP_E_RANGE;
        if (cfg->home_q24[a] < cfg->area_min_q24[a] || cfg->home_q24[a] > cfg->area_max_q24[a])
            return DP_E_RANGE;
    }
    if (cfg->response > DP_RX_RESPONSE_CORRECT || cfg->correct_q24 < 0 || cfg->correct_q24 > DP_Q24_ONE)
        return DP_E_RANGE;
    if (cfg->explore_mean_q24 < -DP_Q24_ONE || cfg->explore_mean_q24 > DP_Q24_ONE || cfg->explore_std_q24 > DP_Q24_ONE)
        return DP_E_RANGE;
    memset(r, 0, sizeof *r);
    r->cfg = *cfg;
    dp_crng_seed(&r->rng, cfg->seed);
    r->target_q24[0] = cfg->home_q24[0];
    r->target_q24[1] = cfg->home_q24[1];
    return DP_OK;
}

dp_status_t dp_reactive_set_home(dp_reactive_t *r, const int32_t home_q24[2])
{
    DP_ASSERT(r && home_q24);
    for (unsigned a = 0; a < 2; ++a)
        if (home_q24[a] < r->cfg.area_min_q24[a] || home_q24[a] > r->cfg.area_max_q24[a])
            return DP_E_RANGE;
    r->cfg.home_q24[0] = home_q24[0];
    r->cfg.home_q24[1] = home_q24[1];
    return DP_OK;
}

static int32_t clip(int64_t v, int32_t lo, int32_t hi, uint32_t *count)
{
    if (v < lo || v > hi) {
        ++*count;
        return v < lo ? lo : hi;
    }
    return (int32_t)v;
}

/* Measured positions may lie anywhere; bring them into a ±2 m band first so that all arithmetic stays in range. */
static int32_t sane_position(int32_t v)
{
    const int32_t lim = 2 * DP_Q24_ONE;
    return v < -lim ? -lim : (v > lim ? lim : v);
}

/* target = x + h (home - x): Q24 difference x Q30 h -> Q54, rounded half up to Q24, clipped to the area. Not
   inlined into the response (its 64-bit products would widen the frame the correction's sine is called from). */
static DP_NOINLINE void issue_home(dp_reactive_t *r, const int32_t x[2], int32_t h_q30)
{
    for (unsigned a = 0; a < 2; ++a) {
        int32_t xa = sane_position(x[a]);
        int64_t diff = (int64_t)r->cfg.home_q24[a] - xa;
        int64_t t = xa + dp_asr_round_s64(diff * h_q30, 30);
        r->target_q24[a] = clip(t, r->cfg.area_min_q24[a], r->cfg.area_max_q24[a], &r->stats.home_clipped);
    }
    r->h_home_q30 = h_q30;
    r->mode = DP_RX_HOME;
    r->move_left = r->cfg.move_iterations;
    ++r->stats.go_home;
}

/*
 * target = x + (back + h correct) c, c = (cos, sin)(dir) computed by the caller: Q24 x Q30 -> Q24, times the
 * Q30 cosine -> Q24, rounded half up. Not inlined, and calling nothing that calls: the sine's polynomial is
 * evaluated one level up, so that a response's deepest stack stays that of an exploration (docs/embedded.md).
 */
static DP_NOINLINE void issue_correct(dp_reactive_t *r, const int32_t x[2], int32_t h_q30, const dp_rx_dir_t *dir,
                                      const int32_t c[2])
{
    const int32_t back = dir->back_q24 < 0 ? 0 : (dir->back_q24 > DP_Q24_ONE ? DP_Q24_ONE : dir->back_q24);
    const int64_t len = back + dp_asr_round_s64((int64_t)r->cfg.correct_q24 * h_q30, 30); /* <= 2 m */
    for (unsigned a = 0; a < 2; ++a) {
        const int64_t t = (int64_t)sane_position(x[a]) + dp_asr_round_s64(len * c[a], 30);
        r->target_q24[a] = clip(t, r->cfg.area_min_q24[a], r->cfg.area_max_q24[a], &r->stats.home_clipped);
    }
    r->h_home_q30 = h_q30;
    r->mode = DP_RX_CORRECT;
    r->move_left = r->cfg.move_iterations;
    ++r->stats.go_home;
    ++r->stats.corrections;
}

/* The response to h: a correction along a confident direction when so configured, else the go_home. */
static void issue_response(dp_reactive_t *r, const int32_t x[2], int32_t h_q30, const dp_rx_dir_t *dir)
{
    if (r->cfg.response == DP_RX_RESPONSE_CORRECT && dir && dir->valid) {
        const int32_t c[2] = {dp_cos_q30(dir->turn), dp_sin_q30(dir->turn)};
        issue_correct(r, x, h_q30, dir, c);
    } else {
        issue_home(r, x, h_q30);
    }
}

/* A step of length (mean + std z) in direction φ ~ U[0, 2π), clipped to the area (one clip counted per axis). */
static void issue_explore(dp_reactive_t *r, const int32_t x[2])
{
    int32_t z_q24 = dp_normal_q24(&r->rng);
    uint32_t phi = dp_crng_next(&r->rng);
    /* length: Q24 m + Q24 m x Q24 -> Q24 m; |length| < 8 m by the init checks */
    int64_t len = r->cfg.explore_mean_q24 + dp_asr_round_s64((int64_t)r->cfg.explore_std_q24 * z_q24, 24);
    int64_t off[2] = {dp_asr_round_s64(len * dp_cos_q30(phi), 30), dp_asr_round_s64(len * dp_sin_q30(phi), 30)};
    for (unsigned a = 0; a < 2; ++a)
        r->target_q24[a] = clip((int64_t)sane_position(x[a]) + off[a], r->cfg.area_min_q24[a], r->cfg.area_max_q24[a],
                                &r->stats.explore_clipped);
    r->mode = DP_RX_EXPLORE;
    r->cause = DP_RX_CAUSE_NONE;
    r->move_left = r->cfg.move_iterations;
    ++r->stats.explorations;
}

void dp_reactive_step(dp_reactive_t *r, const int32_t x_q24[2], int32_t us_q30, int32_t cr_q30, dp_reactive_out_t *out)
{
    dp_reactive_step_dir(r, x_q24, us_q30, cr_q30, NULL, out);
}

void dp_reactive_step_dir(dp_reactive_t *r, const int32_t x_q24[2], int32_t us_q30, int32_t cr_q30,
                          const dp_rx_dir_t *dir, dp_reactive_out_t *out)
{
    DP_ASSERT(r && x_q24 && out);
    int32_t h = dp_clamp_s32((int64_t)us_q30 + cr_q30, 0, DP_Q30_ONE, &r->stats.h_clamp);
    uint8_t issued = 0;
    const int home_running = (r->mode == DP_RX_HOME || r->mode == DP_RX_CORRECT) && r->move_left > 0;
    if (h > r->cfg.epsilon_q30) {
        if (!home_running) {
            /* A fresh go_home: it interrupts an exploration. */
            r->cause = us_q30 > 0 ? DP_RX_CAUSE_GRASP : DP_RX_CAUSE_ANTICIP;
            r->stats.anticipations += r->cause == DP_RX_CAUSE_ANTICIP;
            issue_response(r, x_q24, h, dir);
            issued = 1;
        } else if ((int64_t)h > (int64_t)r->h_home_q30 + r->cfg.rehome_q30) {
            if (us_q30 > 0)
                r->cause = DP_RX_CAUSE_GRASP;
            issue_response(r, x_q24, h, dir);
            issued = 2;
        }
    } else if (r->move_left == 0) {
        issue_explore(r, x_q24);
        issued = 1;
    }
    out->target_q24[0] = r->target_q24[0];
    out->target_q24[1] = r->target_q24[1];
    out->h_q30 = h;
    out->new_target = issued;
    out->mode = r->mode;
    out->cause = r->cause;
    if (r->move_left > 0)
        --r->move_left;
}
