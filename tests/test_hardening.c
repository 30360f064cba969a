/* CUnit suite of hardening: the controller soaked with adversarial inputs, the host boundary fed NaN and infinities, and the programs under abuse. */
#include <CUnit/CUnit.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "dacpaint/cereb.h"
#include "dacpaint/coeffs.h"
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/num.h"
#include "dacpaint/ctrl.h"
#include "dacpaint/reactive.h"
#include "dacpaint/replay.h"
#include "support/cu_run.h"
#include "support/run_cmd.h"
#include "support/tmpdir.h"

/* Controller steps over all soak configs: fewer under ASan, whose build runs every suite again. */
#if defined(__SANITIZE_ADDRESS__)
#define DP_SOAK_STEPS 1000000L
#else
#define DP_SOAK_STEPS 10000000L
#endif

static char bin[512];     /* $DP_BIN */
static char tmp_root[64]; /* this run's scratch folder (support/tmpdir.h); short: the paths below add to it */

/* ---- A test-local generator (not the core's, so that inputs do not follow its stream) ---- */

static uint64_t rng_next(uint64_t *s)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return *s * 2685821657736338717ull;
}

/* Uniform in 0..n-1. */
static uint32_t rnd(uint64_t *s, uint32_t n)
{
    return (uint32_t)(((rng_next(s) >> 32) * (uint64_t)n) >> 32);
}

/* Uniform in [lo, hi]. */
static int32_t rnd_range(uint64_t *s, int32_t lo, int32_t hi)
{
    return (int32_t)((int64_t)lo + (int64_t)rnd(s, (uint32_t)((int64_t)hi - lo + 1)));
}

/* ---- 1. The controller soak ---- */

typedef struct {
    const char *name;
    void (*tweak)(dp_config_t *cfg);
    int saturates; /* the drive regime must push weights into ±w_max (and w_sat count it) */
} soak_case_t;

static void t_default(dp_config_t *c)
{
    (void)c;
}
static void t_equal_thresholds(dp_config_t *c)
{
    for (int i = 0; i < DP_CONFIG_N_THRESHOLDS; ++i)
        c->thresholds[i] = 0.01;
}
static void t_zero_thresholds(dp_config_t *c)
{
    for (int i = 0; i < DP_CONFIG_N_THRESHOLDS; ++i)
        c->thresholds[i] = 0.0; /* no CS ever: d < 0 is never true after the clamp of d to 0 */
}
static void t_delta_zero(dp_config_t *c)
{
    c->delta = 0.0;
}
static void t_delta_capacity(dp_config_t *c)
{
    c->delta = DP_CEREB_MAX_DELAY * c->period;
}
static void t_eta_zero(dp_config_t *c)
{
    c->eta = 0.0;
}
static void t_eta_max(dp_config_t *c)
{
    c->eta = 0.5;
}
static void t_knoi_zero(dp_config_t *c)
{
    c->k_noi = 0.0;
    c->epsilon = 0.0;
}
static void t_knoi_one(dp_config_t *c)
{
    c->k_noi = 1.0;
    c->epsilon = 0.999;
}
static void t_wmax_tiny(dp_config_t *c)
{
    c->weight_limit = ldexp(1.0, -28); /* one LSB of Q28 */
}
static void t_wmax_max(dp_config_t *c)
{
    c->weight_limit = 7.99;
    c->eta = 0.5;
}
static void t_replicas_max(dp_config_t *c)
{
    /* 160 bases at 7.99 each: the largest sum the CR accumulator has to hold. */
    c->replicas = DP_CONFIG_MAX_REPLICAS;
    for (int j = 0; j < c->replicas; ++j) {
        c->tau_decay[j] = 0.05 * pow(20.0, j / (double)(c->replicas - 1));
        c->tau_rise[j] = 0.2 * c->tau_decay[j];
    }
    c->weight_limit = 7.99;
    c->eta = 0.5;
    c->k_noi = 1.0;
    c->delta = DP_CEREB_MAX_DELAY * c->period;
    c->move_time = c->period; /* a new movement every iteration */
}
static void t_replicas_one(dp_config_t *c)
{
    c->replicas = 1;
    c->tau_decay[0] = 0.3;
    c->tau_rise[0] = 0.06;
    c->delta = 0.0;
}

/*
 * Without learning (eta 0, or no CS ever on) the weights stay 0. With k_noi = 1 and a small eta
 * the error US - CR_{k-D} falls to 0 once CR reaches 1, before any weight reaches w_max: no clamp.
 */
static const soak_case_t soak_cases[] = {
    {"default", t_default, 1},
    {"equal thresholds", t_equal_thresholds, 1},
    {"zero thresholds", t_zero_thresholds, 0},
    {"delta 0", t_delta_zero, 1},
    {"delta at capacity", t_delta_capacity, 1},
    {"eta 0", t_eta_zero, 0},
    {"eta 0.5", t_eta_max, 1},
    {"k_noi 0, epsilon 0", t_knoi_zero, 1},
    {"k_noi 1, epsilon 0.999", t_knoi_one, 0},
    {"w_max 1 LSB", t_wmax_tiny, 1},
    {"w_max 7.99, eta 0.5", t_wmax_max, 1},
    {"32 replicas, all at max", t_replicas_max, 1},
    {"1 replica, delta 0", t_replicas_one, 1},
};
#define N_SOAK_CASES (sizeof soak_cases / sizeof soak_cases[0])

typedef struct {
    dp_ctrl_t ctrl;
    dp_cereb_basis_t basis[DP_CEREB_MAX_BASES];
    uint8_t cs_ring[DP_CEREB_MAX_DELAY];
    int32_t cr_ring[DP_CEREB_MAX_DELAY];
} ctrl_box_t;

/* Everything the soak counts on its own, to hold the core's counters against. */
typedef struct {
    long steps;
    uint32_t us_out, h_out, go_home, explorations, anticipations;
    long viol[12];
    char first[256];
    uint32_t hash;
    int32_t w_max_seen;
} soak_tally_t;

enum {
    V_CR,      /* CR outside [0, 1] */
    V_H,       /* h not clamp(US + CR, 0, 1) */
    V_E,       /* e not US - k_noi CR_{k-D} */
    V_W,       /* a weight outside ±w_max or a filter state outside [0, 1] */
    V_TARGET,  /* a target outside the working area */
    V_CS,      /* cs not (max(d, 0) < θ_i) */
    V_MODE,    /* mode, cause or new_target not a valid value */
    V_CLIP,    /* a clip counted with no movement issued, more than 2 per movement, or a home clip from inside */
    V_FROZEN,  /* eta 0 and yet a weight moved */
    V_COUNTER, /* a counter went down */
    V_N
};

static const char *const viol_names[V_N] = {"CR range", "h", "e", "weights/filters", "target", "cs", "mode",
                                           "clip count", "frozen weights", "counter monotony"};

static void violation(soak_tally_t *t, int kind, long k, const char *fmt, long long a, long long b)
{
    if (t->viol[kind]++ == 0 && t->first[0] == '\0') {
        char what[160];
        snprintf(what, sizeof what, fmt, a, b);
        snprintf(t->first, sizeof t->first, "step %ld: %s: %s", k, viol_names[kind], what);
    }
}

static uint32_t fnv1a(uint32_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; ++i) {
        h ^= b[i];
        h *= 16777619u;
    }
    return h;
}

/* The inputs of one step, drawn from the current regime. */
typedef struct {
    int regime;
    long left;         /* steps left in the regime */
    int32_t d_walk;    /* realistic regime: a wandering distance, Q24 */
    int below;         /* iterations under the first threshold */
} soak_gen_t;

enum { R_CHAOS, R_DRIVE, R_SILENCE, R_REAL, R_FAR, R_UNLEARN, R_N };

static int32_t adversarial_distance(uint64_t *s, const dp_cereb_config_t *cc)
{
    static const double huge[] = {1e300, -1e300, 1e9, -1e9, INFINITY, -INFINITY, NAN, 5e-324};
    switch (rnd(s, 10)) {
    case 0:
        return 0;
    case 1:
        return -rnd_range(s, 1, DP_Q24_ONE);
    case 2:
        return INT32_MIN;
    case 3:
        return INT32_MAX;
    case 4:
        return dp_q24_from_double_sat(huge[rnd(s, 8)]);
    case 5: {
        int32_t th = cc->threshold_q24[rnd(s, DP_CEREB_N_CS)];
        return th + rnd_range(s, -1, 1); /* on a threshold and one LSB either side */
    }
    case 6:
        return (int32_t)(uint32_t)rng_next(s);
    default:
        return rnd_range(s, -DP_Q24_ONE / 100, DP_Q24_ONE / 25); /* -1 cm .. 4 cm */
    }
}

static int32_t adversarial_us(uint64_t *s)
{
    static const double odd[] = {NAN, INFINITY, -INFINITY, 1e300, -1e300, 1.0000001, -1e-12, 2.0};
    switch (rnd(s, 10)) {
    case 0:
        return 0;
    case 1:
        return DP_Q30_ONE;
    case 2:
        return DP_Q30_ONE + 1;
    case 3:
        return -1;
    case 4:
        return INT32_MIN;
    case 5:
        return INT32_MAX;
    case 6:
        return (int32_t)(uint32_t)rng_next(s);
    case 7:
        return dp_q30_from_double_sat(odd[rnd(s, 8)]);
    default:
        return rnd_range(s, 0, DP_Q30_ONE);
    }
}

static int32_t adversarial_position(uint64_t *s, const dp_reactive_config_t *rc, unsigned a)
{
    int32_t lo = rc->area_min_q24[a], hi = rc->area_max_q24[a];
    switch (rnd(s, 10)) {
    case 0:
        return lo;
    case 1:
        return hi;
    case 2:
        return lo - 1;
    case 3:
        return hi + 1;
    case 4:
        return INT32_MIN;
    case 5:
        return INT32_MAX;
    case 6:
        return rnd(s, 2) ? 2 * DP_Q24_ONE + 1 : -2 * DP_Q24_ONE - 1; /* just past the core's ±2 m band */
    case 7:
        return (int32_t)(uint32_t)rng_next(s);
    default:
        return rnd_range(s, lo, hi);
    }
}

static void soak_inputs(soak_gen_t *g, uint64_t *s, const dp_cereb_config_t *cc, const dp_reactive_config_t *rc,
                        dp_ctrl_in_t *in)
{
    if (g->left-- <= 0) {
        g->regime = (int)rnd(s, R_N);
        g->left = 1 + (long)rnd(s, 6000);
    }
    for (unsigned a = 0; a < 2; ++a)
        in->x_q24[a] = rnd_range(s, rc->area_min_q24[a], rc->area_max_q24[a]);
    switch (g->regime) {
    case R_CHAOS:
        in->d_q24 = adversarial_distance(s, cc);
        in->us_q30 = adversarial_us(s);
        for (unsigned a = 0; a < 2; ++a)
            in->x_q24[a] = adversarial_position(s, rc, a);
        break;
    case R_DRIVE: /* every CS on, US at or above 1: the weights grow to +w_max */
        in->d_q24 = rnd(s, 4) ? 0 : -rnd_range(s, 1, INT32_MAX);
        in->us_q30 = rnd(s, 8) ? DP_Q30_ONE : (rnd(s, 2) ? INT32_MAX : DP_Q30_ONE + rnd_range(s, 1, 1000));
        break;
    case R_SILENCE:
        in->d_q24 = rnd(s, 2) ? INT32_MAX : dp_q24_from_double_sat(1e6);
        in->us_q30 = 0;
        break;
    case R_REAL: {
        g->d_walk += rnd_range(s, -DP_Q24_ONE / 500, DP_Q24_ONE / 500);
        if (g->d_walk < 0)
            g->d_walk = -g->d_walk;
        if (g->d_walk > DP_Q24_ONE / 25)
            g->d_walk = DP_Q24_ONE / 25 - (g->d_walk - DP_Q24_ONE / 25);
        in->d_q24 = g->d_walk;
        g->below = in->d_q24 < cc->threshold_q24[0] ? g->below + 1 : 0;
        in->us_q30 = g->below >= 12 ? rnd_range(s, DP_Q30_ONE / 10 * 6, DP_Q30_ONE / 100 * 95) : 0;
        break;
    }
    case R_FAR: /* positions at the extremes, ordinary signals */
        in->d_q24 = rnd_range(s, 0, DP_Q24_ONE / 25);
        in->us_q30 = rnd_range(s, 0, DP_Q30_ONE);
        for (unsigned a = 0; a < 2; ++a)
            in->x_q24[a] = adversarial_position(s, rc, a);
        break;
    default: /* every CS on, US at or below 0: the error is -k_noi CR, the weights fall */
        in->d_q24 = 0;
        in->us_q30 = rnd(s, 4) ? 0 : (rnd(s, 2) ? INT32_MIN : -rnd_range(s, 1, DP_Q30_ONE));
        break;
    }
}

static int inside_area(const dp_reactive_config_t *rc, const int32_t x[2])
{
    for (unsigned a = 0; a < 2; ++a)
        if (x[a] < rc->area_min_q24[a] || x[a] > rc->area_max_q24[a])
            return 0;
    return 1;
}

/* Runs `steps` controller steps of one case, checking every output and counting what the core should count. */
static void soak_run(const dp_config_t *cfg, uint64_t seed, long steps, ctrl_box_t *box, soak_tally_t *t)
{
    memset(t, 0, sizeof *t);
    dp_cereb_config_t cc;
    dp_reactive_config_t rc;
    dp_error_t why;
    CU_ASSERT_EQUAL_FATAL(dp_config_map_cereb(cfg, &cc, &why), DP_OK);
    CU_ASSERT_EQUAL_FATAL(dp_config_map_reactive(cfg, (uint32_t)seed, &rc, &why), DP_OK);
    dp_cereb_mem_t mem = {box->basis, DP_CEREB_MAX_BASES, box->cs_ring, box->cr_ring, DP_CEREB_MAX_DELAY};
    CU_ASSERT_EQUAL_FATAL(dp_ctrl_init(&box->ctrl, &cc, mem, &rc, 1), DP_OK);
    CU_ASSERT_EQUAL_FATAL(box->ctrl.cereb.learning, 1);

    const size_t nb = (size_t)DP_CEREB_N_CS * cc.n_replicas;
    const unsigned D = cc.delay;
    int32_t cr_hist[DP_CEREB_MAX_DELAY + 1] = {0}; /* our own CR_{k-D} */
    unsigned hist_pos = 0;
    const dp_cereb_stats_t *cs_st = &box->ctrl.cereb.stats;
    const dp_reactive_stats_t *rx_st = &box->ctrl.reactive.stats;
    dp_cereb_stats_t prev_c = *cs_st;
    dp_reactive_stats_t prev_r = *rx_st;
    soak_gen_t gen = {0, 0, DP_Q24_ONE / 50, 0};
    uint64_t s = seed * 0x9E3779B97F4A7C15ull + 1u;
    uint32_t h = 2166136261u;

    for (long k = 0; k < steps; ++k) {
        dp_ctrl_in_t in;
        soak_inputs(&gen, &s, &cc, &rc, &in);
        dp_ctrl_out_t out;
        dp_ctrl_step(&box->ctrl, &in, &out);
        h = fnv1a(h, &out, sizeof out);

        const int us_bad = in.us_q30 < 0 || in.us_q30 > DP_Q30_ONE;
        t->us_out += (uint32_t)us_bad;
        const int32_t us_c = in.us_q30 < 0 ? 0 : (in.us_q30 > DP_Q30_ONE ? DP_Q30_ONE : in.us_q30);
        const int64_t hs = (int64_t)in.us_q30 + out.cr_q30;
        t->h_out += (uint32_t)(hs < 0 || hs > DP_Q30_ONE);
        const int32_t h_ref = hs < 0 ? 0 : (hs > DP_Q30_ONE ? DP_Q30_ONE : (int32_t)hs);

        if (out.cr_q30 < 0 || out.cr_q30 > DP_Q30_ONE)
            violation(t, V_CR, k, "CR %lld (Q30), us %lld", out.cr_q30, in.us_q30);
        if (out.h_q30 != h_ref)
            violation(t, V_H, k, "h %lld, expected %lld", out.h_q30, h_ref);
        /* e = US - round(k_noi CR_{k-D}); with D = 0 the CR of this very step. */
        int32_t cr_delayed = D == 0 ? out.cr_q30 : cr_hist[hist_pos];
        int64_t e_ref = (int64_t)us_c - (((int64_t)cc.k_noi_q30 * cr_delayed + ((int64_t)1 << 29)) >> 30);
        if (out.e_q30 != e_ref)
            violation(t, V_E, k, "e %lld, expected %lld", out.e_q30, e_ref);
        if (D > 0) {
            cr_hist[hist_pos] = out.cr_q30;
            hist_pos = hist_pos + 1 == D ? 0 : hist_pos + 1;
        }
        uint8_t cs_ref = 0;
        for (unsigned i = 0; i < DP_CEREB_N_CS; ++i)
            if ((in.d_q24 < 0 ? 0 : in.d_q24) < cc.threshold_q24[i])
                cs_ref = (uint8_t)(cs_ref | 1u << i);
        if (out.cs != cs_ref)
            violation(t, V_CS, k, "cs 0x%llx, expected 0x%llx", out.cs, cs_ref);
        for (unsigned a = 0; a < 2; ++a)
            if (out.target_q24[a] < rc.area_min_q24[a] || out.target_q24[a] > rc.area_max_q24[a])
                violation(t, V_TARGET, k, "target %lld on axis %lld", out.target_q24[a], a);
        for (size_t b = 0; b < nb; ++b) {
            const dp_cereb_basis_t *sb = &box->basis[b];
            const int32_t aw = sb->w < 0 ? -sb->w : sb->w;
            if (aw > t->w_max_seen)
                t->w_max_seen = aw;
            if (aw > cc.w_max_q28 || sb->u > (uint32_t)DP_Q30_ONE || sb->p > (uint32_t)DP_Q30_ONE ||
                sb->ud > (uint32_t)DP_Q30_ONE || sb->pd > (uint32_t)DP_Q30_ONE)
                violation(t, V_W, k, "basis %lld: w %lld", (long long)b, sb->w);
            if (cc.eta_q31 == 0 && sb->w != 0)
                violation(t, V_FROZEN, k, "basis %lld: w %lld", (long long)b, sb->w);
        }
        if (out.mode != DP_RX_EXPLORE && out.mode != DP_RX_HOME)
            violation(t, V_MODE, k, "mode %lld, new_target %lld", out.mode, out.new_target);
        if (out.new_target > 2 || out.cause > DP_RX_CAUSE_ANTICIP)
            violation(t, V_MODE, k, "new_target %lld, cause %lld", out.new_target, out.cause);

        /* Movements, and the clips that belong to them. */
        const uint32_t d_home = rx_st->home_clipped - prev_r.home_clipped;
        const uint32_t d_expl = rx_st->explore_clipped - prev_r.explore_clipped;
        const int home_issued = out.new_target != 0 && out.mode == DP_RX_HOME;
        const int expl_issued = out.new_target == 1 && out.mode == DP_RX_EXPLORE;
        t->go_home += (uint32_t)home_issued;
        t->explorations += (uint32_t)expl_issued;
        t->anticipations += (uint32_t)(out.new_target == 1 && home_issued && out.cause == DP_RX_CAUSE_ANTICIP);
        if ((!home_issued && d_home) || d_home > 2 || (!expl_issued && d_expl) || d_expl > 2)
            violation(t, V_CLIP, k, "home clips +%lld, exploration clips +%lld", d_home, d_expl);
        /* From inside the area, x + h (home - x) with h in [0, 1] lies between x and home: nothing to clip. */
        if (home_issued && d_home && inside_area(&rc, in.x_q24))
            violation(t, V_CLIP, k, "a go_home from inside the area was clipped (h %lld, %lld)", out.h_q30, 0);
        if (cs_st->w_sat < prev_c.w_sat || cs_st->cr_low < prev_c.cr_low || cs_st->cr_high < prev_c.cr_high ||
            cs_st->us_clamp < prev_c.us_clamp || rx_st->h_clamp < prev_r.h_clamp)
            violation(t, V_COUNTER, k, "%lld %lld", 0, 0);
        prev_c = *cs_st;
        prev_r = *rx_st;
    }
    h = fnv1a(h, box->basis, nb * sizeof box->basis[0]);
    h = fnv1a(h, cs_st, sizeof *cs_st);
    h = fnv1a(h, rx_st, sizeof *rx_st);
    t->hash = h;
    t->steps = steps;
}

static void test_soak(void)
{
    static ctrl_box_t box;
    const long per_case = DP_SOAK_STEPS / (long)N_SOAK_CASES;
    long total = 0;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    printf("\n    %-26s %9s %9s %9s %9s %9s %9s %8s %8s %8s %8s", "case", "us_clamp", "h_clamp", "w_sat", "cr_low",
           "cr_high", "go_home", "antic", "expl", "x_clip", "h_clip");
    for (size_t i = 0; i < N_SOAK_CASES; ++i) {
        dp_config_t cfg;
        dp_config_default(&cfg);
        soak_cases[i].tweak(&cfg);
        dp_error_t err;
        if (dp_config_check(&cfg, &err) != 0)
            printf("\n    %s: config check: %s", soak_cases[i].name, err.message);
        CU_ASSERT_EQUAL(dp_config_check(&cfg, &err), 0);
        soak_tally_t t;
        soak_run(&cfg, 1000u + i, per_case, &box, &t);
        total += t.steps;
        const dp_cereb_stats_t *cs = &box.ctrl.cereb.stats;
        const dp_reactive_stats_t *rs = &box.ctrl.reactive.stats;
        printf("\n    %-26s %9u %9u %9u %9u %9u %9u %8u %8u %8u %8u", soak_cases[i].name, cs->us_clamp, rs->h_clamp,
               cs->w_sat, cs->cr_low, cs->cr_high, rs->go_home, rs->anticipations, rs->explorations,
               rs->explore_clipped, rs->home_clipped);
        long bad = 0;
        for (int v = 0; v < V_N; ++v)
            bad += t.viol[v];
        if (bad)
            printf("\n      %ld violations; first: %s", bad, t.first);
        CU_ASSERT_EQUAL(bad, 0);
        /* Every clamp accounted for. */
        CU_ASSERT_EQUAL(cs->us_clamp, t.us_out);
        CU_ASSERT_EQUAL(rs->h_clamp, t.h_out);
        CU_ASSERT_EQUAL(rs->go_home, t.go_home);
        CU_ASSERT_EQUAL(rs->explorations, t.explorations);
        CU_ASSERT_EQUAL(rs->anticipations, t.anticipations);
        CU_ASSERT(rs->explore_clipped <= 2u * rs->explorations);
        CU_ASSERT(rs->home_clipped <= 2u * rs->go_home);
        CU_ASSERT(t.us_out > 0 && t.h_out > 0);
        CU_ASSERT(rs->explore_clipped > 0); /* the extreme positions did reach the clips */
        /* A go_home clips only with h < 1 (h = 1 leads home exactly): not with epsilon 0.999. */
        if (cfg.epsilon < 0.99)
            CU_ASSERT(rs->home_clipped > 0);
        CU_ASSERT_EQUAL(box.ctrl.cereb.k, (uint32_t)per_case);
        const int learns = box.ctrl.cereb.cfg.eta_q31 > 0 && box.ctrl.cereb.cfg.threshold_q24[DP_CEREB_N_CS - 1] > 0;
        if (soak_cases[i].saturates) {
            /* The drive regime pushed the weights into +w_max, and every clamp is counted. */
            CU_ASSERT(cs->w_sat > 0);
            CU_ASSERT_EQUAL(t.w_max_seen, box.ctrl.cereb.cfg.w_max_q28);
        } else {
            CU_ASSERT_EQUAL(cs->w_sat, 0);
        }
        if (!learns) {
            /* CR stays 0, so h leaves [0, 1] exactly when US does. */
            CU_ASSERT_EQUAL(t.w_max_seen, 0);
            CU_ASSERT_EQUAL(cs->cr_high, 0);
            CU_ASSERT_EQUAL(rs->h_clamp, cs->us_clamp);
        }
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double sec = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    printf("\n    %ld controller steps in %.2f s (%.0f ns per step, checks included)", total, sec, 1e9 * sec / (double)total);
    CU_ASSERT(total >= DP_SOAK_STEPS - (long)N_SOAK_CASES);
}

/* Same config, same inputs: the same outputs, weights and counters; another seed: another stream. */
static void test_soak_determinism(void)
{
    static ctrl_box_t box;
    dp_config_t cfg;
    dp_config_default(&cfg);
    soak_tally_t a, b, c;
    soak_run(&cfg, 77, 200000, &box, &a);
    soak_run(&cfg, 77, 200000, &box, &b);
    soak_run(&cfg, 78, 200000, &box, &c);
    printf("\n    hash of 2 x 200000 steps: 0x%08x 0x%08x; another seed: 0x%08x", a.hash, b.hash, c.hash);
    CU_ASSERT_EQUAL(a.hash, b.hash);
    CU_ASSERT_NOT_EQUAL(a.hash, c.hash);
}

/* ---- 2. The host boundary: NaN and infinities in every double of the config ---- */

enum { U_CEREB = 1, U_REACT = 2, U_CHECK = 4, U_PER_REPLICA = 8 };

typedef struct {
    const char *name;
    size_t offset, count;
    unsigned use;
} double_field_t;

#define DF(field, n, use) {#field, offsetof(dp_config_t, field), (n), (use)}

/* Every double of dp_config_t; use says who must refuse a non-finite value there (nobody: nothing reads it). */
static const double_field_t double_fields[] = {
    DF(period, 1, U_CEREB | U_REACT | U_CHECK),
    DF(ws_origin, 2, U_CHECK),
    DF(ws_size, 2, U_REACT | U_CHECK),
    DF(home, 2, U_REACT | U_CHECK),
    DF(shape.center, 2, U_CHECK),
    DF(shape.size, 1, U_CHECK),
    DF(shape.vertices, 2 * DP_SHAPE_MAX_VERTICES, 0), /* a square has none */
    DF(switch_shape.center, 2, 0),                     /* no switch */
    DF(switch_shape.size, 1, 0),
    DF(switch_shape.vertices, 2 * DP_SHAPE_MAX_VERTICES, 0),
    DF(switch_home, 2, 0),
    DF(thresholds, DP_CONFIG_N_THRESHOLDS, U_CEREB | U_CHECK),
    DF(tau_decay, DP_CONFIG_MAX_REPLICAS, U_CEREB | U_CHECK | U_PER_REPLICA),
    DF(tau_rise, DP_CONFIG_MAX_REPLICAS, U_CEREB | U_CHECK | U_PER_REPLICA),
    DF(eta, 1, U_CEREB | U_CHECK),
    DF(k_noi, 1, U_CEREB | U_CHECK),
    DF(delta, 1, U_CEREB | U_CHECK),
    DF(weight_limit, 1, U_CEREB | U_CHECK),
    DF(epsilon, 1, U_REACT | U_CHECK),
    DF(explore_distance, 2, U_REACT | U_CHECK),
    DF(explore_scale, 1, U_REACT | U_CHECK),
    DF(move_time, 1, U_REACT | U_CHECK),
    DF(delay_on, 2, U_CHECK),
    DF(delay_off, 2, U_CHECK),
    DF(intensity, 2, U_CHECK),
    DF(miss_prob, 1, U_CHECK),
    DF(links, 3, U_CHECK),
    DF(masses, 3, U_CHECK),
    DF(physics_rate, 1, U_CHECK),
    DF(kp, 1, U_CHECK),
    DF(position_noise, 1, U_CHECK),
};

static void test_boundary_not_finite(void)
{
    static const double bad[] = {NAN, INFINITY, -INFINITY};
    dp_config_t base;
    dp_config_default(&base);
    dp_cereb_config_t cc0, cc;
    dp_reactive_config_t rc0, rc;
    dp_error_t why;
    CU_ASSERT_EQUAL_FATAL(dp_config_map_cereb(&base, &cc0, &why), DP_OK);
    CU_ASSERT_EQUAL_FATAL(dp_config_map_reactive(&base, 1, &rc0, &why), DP_OK);
    long tried = 0, refused_c = 0, refused_r = 0, refused_check = 0, failures = 0;
    size_t covered = 0;
    for (size_t f = 0; f < sizeof double_fields / sizeof double_fields[0]; ++f) {
        const double_field_t *fd = &double_fields[f];
        covered += fd->count * sizeof(double);
        for (size_t i = 0; i < fd->count; ++i) {
            const int used = !(fd->use & U_PER_REPLICA) || (int)i < base.replicas;
            for (size_t v = 0; v < 3; ++v) {
                dp_config_t cfg = base;
                memcpy((char *)&cfg + fd->offset + i * sizeof(double), &bad[v], sizeof(double));
                ++tried;
                memset(&cc, 0xA5, sizeof cc);
                memset(&rc, 0xA5, sizeof rc);
                dp_cereb_config_t cc_fill = cc;
                dp_reactive_config_t rc_fill = rc;
                dp_error_t why_c = {0}, why_r = {0};
                dp_status_t sc = dp_config_map_cereb(&cfg, &cc, &why_c);
                dp_status_t sr = dp_config_map_reactive(&cfg, 1, &rc, &why_r);
                dp_error_t err;
                int chk = dp_config_check(&cfg, &err);
                int ok = 1;
                if (used && (fd->use & U_CEREB)) {
                    ok &= sc == DP_E_NOTFINITE && why_c.message[0] && memcmp(&cc, &cc_fill, sizeof cc) == 0;
                    refused_c += sc == DP_E_NOTFINITE;
                } else {
                    ok &= sc == DP_OK && memcmp(&cc, &cc0, sizeof cc) == 0;
                }
                if (used && (fd->use & U_REACT)) {
                    ok &= sr == DP_E_NOTFINITE && why_r.message[0] && memcmp(&rc, &rc_fill, sizeof rc) == 0;
                    refused_r += sr == DP_E_NOTFINITE;
                } else {
                    ok &= sr == DP_OK && memcmp(&rc, &rc0, sizeof rc) == 0;
                }
                if (used && (fd->use & U_CHECK)) {
                    ok &= chk != 0 && err.message[0] != '\0';
                    refused_check += chk != 0;
                }
                if (!ok) {
                    ++failures;
                    printf("\n    %s[%zu] = %g: coeffs_cereb %d (%s), coeffs_reactive %d (%s), check %d (%s)", fd->name,
                           i, bad[v], (int)sc, why_c.message[0] ? why_c.message : "-", (int)sr, why_r.message[0] ? why_r.message : "-", chk,
                           chk ? err.message : "-");
                }
            }
        }
    }
    printf("\n    %ld non-finite values in %zu doubles: refused by coeffs_cereb %ld, coeffs_reactive %ld, "
           "config_check %ld; %ld wrong",
           tried, covered / sizeof(double), refused_c, refused_r, refused_check, failures);
    CU_ASSERT_EQUAL(failures, 0);
    CU_ASSERT(refused_c > 0 && refused_r > 0);
}

/* ---- 3. The programs under abuse ---- */

typedef struct {
    int status; /* exit code; 128 + signal when killed */
    char err[8192];
    size_t err_len;
    int err_lines;
    size_t out_len;
} run_t;

static size_t slurp(const char *path, char *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        if (cap)
            buf[0] = '\0';
        return 0;
    }
    size_t n = fread(buf, 1, cap ? cap - 1 : 0, f);
    if (cap)
        buf[n] = '\0';
    fclose(f);
    return n;
}

static long file_size(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

/* Runs "bin/prog args" with stdin from in_path (or /dev/null); stdout to out_path (or a scratch file). */
static void run_prog(const char *prog, const char *args, const char *in_path, const char *out_path, run_t *r)
{
    char err_path[128], scratch_out[128], cmd[4096];
    snprintf(err_path, sizeof err_path, "%s/stderr", tmp_root);
    snprintf(scratch_out, sizeof scratch_out, "%s/stdout", tmp_root);
    if (!out_path)
        out_path = scratch_out;
    snprintf(cmd, sizeof cmd, "%s/%s %s < %s > %s 2> %s", bin, prog, args, in_path ? in_path : "/dev/null", out_path,
             err_path);
    int st = system(cmd);
    r->status = WIFEXITED(st) ? WEXITSTATUS(st) : (WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1);
    r->err_len = slurp(err_path, r->err, sizeof r->err);
    r->err_lines = 0;
    for (size_t i = 0; i < r->err_len; ++i)
        r->err_lines += r->err[i] == '\n';
    if (r->err_len > 0 && r->err[r->err_len - 1] != '\n')
        ++r->err_lines;
    long n = file_size(out_path);
    r->out_len = n > 0 ? (size_t)n : 0;
}

/* stderr is exactly one line, "prog: FILE:LINE:COLUMN: message" with a message; gives line and column. */
static int is_config_error(const run_t *r, const char *prog, const char *file, unsigned long *line,
                           unsigned long *column, const char **message)
{
    if (r->err_lines != 1 || r->err_len == 0 || r->err[r->err_len - 1] != '\n')
        return 0;
    char prefix[1200];
    snprintf(prefix, sizeof prefix, "%s: %s:", prog, file);
    size_t n = strlen(prefix);
    if (strncmp(r->err, prefix, n) != 0)
        return 0;
    const char *p = r->err + n;
    char *end;
    if (*p == ' ' && p[1] != '\n') { /* "PROG: FILE: message": no position, said by the form, never a fake 0:0 */
        *line = *column = 0;
        *message = p + 1;
        return 1;
    }
    if (*p < '0' || *p > '9')
        return 0;
    *line = strtoul(p, &end, 10);
    if (*end != ':' || end[1] < '0' || end[1] > '9')
        return 0;
    *column = strtoul(end + 1, &end, 10);
    if (strncmp(end, ": ", 2) != 0 || end[2] == '\n')
        return 0;
    *message = end + 2;
    return 1;
}

static int one_line_with_prefix(const run_t *r, const char *prefix)
{
    return r->err_lines == 1 && r->err[r->err_len - 1] == '\n' && strncmp(r->err, prefix, strlen(prefix)) == 0 &&
           r->err_len > strlen(prefix) + 1;
}

static void show(const char *what, const char *args, const run_t *r)
{
    printf("\n    %s: '%s' -> exit %d, %d stderr lines: %.300s", what, args, r->status, r->err_lines, r->err);
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static void test_paint_sim_bad_options(void)
{
    static const char *const bad[] = {
        /* missing values */
        "--config", "--out", "--runs", "--seed", "--iterations", "--condition", "--save-weights", "--load-weights",
        /* unknown */
        "--bogus", "-x", "stray", "--runs=3", "--no-render=1", "-", "--", "--RUNS 3",
        /* out of range or not a number */
        "--runs 0", "--runs 10001", "--runs -1", "--runs abc", "--runs 1.5", "--runs ''", "--runs 3x", "--runs 1e3",
        "--iterations 0", "--iterations 100000001", "--iterations -5", "--iterations 99999999999999999999",
        "--seed -1", "--seed 4294967296", "--seed 99999999999999999999999", "--seed 0x10", "--condition fast",
        "--condition ''", "--condition Reactive",
        /* files that are not what they should be */
        "--config /nonexistent/x.yaml", "--config /", "--load-weights /nonexistent.bin",
        "--load-weights configs/default.yaml",
    };
    char out[160], args[512];
    snprintf(out, sizeof out, "%s/never", tmp_root);
    int failures = 0;
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        snprintf(args, sizeof args, "--no-render --quiet --out %s %s", out, bad[i]);
        run_t r;
        run_prog("paint_sim", args, NULL, NULL, &r);
        int ok = r.status == 2 && one_line_with_prefix(&r, "paint_sim: ") && !exists(out) && r.out_len == 0;
        if (!ok) {
            show("paint_sim", bad[i], &r);
            ++failures;
        }
    }
    printf("\n    %zu bad command lines, %d not refused with exit 2 and one line", sizeof bad / sizeof bad[0], failures);
    CU_ASSERT_EQUAL(failures, 0);

    /* A file that is valid alone but not with an option: "FILE: message" names the file (no position), exit 2. */
    run_t r;
    snprintf(args, sizeof args, "--no-render --quiet --out %s --config configs/switch.yaml --iterations 100", out);
    run_prog("paint_sim", args, NULL, NULL, &r);
    unsigned long line = 99, column = 99;
    const char *msg = NULL;
    CU_ASSERT_EQUAL(r.status, 2);
    CU_ASSERT(is_config_error(&r, "paint_sim", "configs/switch.yaml", &line, &column, &msg));
    CU_ASSERT(line == 0 && column == 0);
    if (r.status != 2 || line != 0)
        show("paint_sim", args, &r);

    /* An output folder that cannot be made: another failure, exit 1, one line. */
    /* (A folder under a regular file: ENOTDIR even for root, and no system path named as an output.) */
    char plain[100], bad_out[300];
    snprintf(plain, sizeof plain, "%s/plain_file", tmp_root);
    FILE *pf = fopen(plain, "w");
    CU_ASSERT_FATAL(pf != NULL);
    fclose(pf);
    snprintf(bad_out, sizeof bad_out, "--no-render --quiet --iterations 10 --runs 1 --out %s/x", plain);
    run_prog("paint_sim", bad_out, NULL, NULL, &r);
    CU_ASSERT_EQUAL(r.status, 1);
    CU_ASSERT(one_line_with_prefix(&r, "paint_sim: "));
    if (r.status != 1 || r.err_lines != 1)
        show("paint_sim", bad_out, &r);
}

static void test_cereb_replay_bad_options(void)
{
    static const char *const bad[] = {"--config", "--bogus", "stray", "-", "--config=configs/default.yaml"};
    int failures = 0;
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        run_t r;
        run_prog("cereb_replay", bad[i], NULL, NULL, &r);
        if (!(r.status == 2 && one_line_with_prefix(&r, "cereb_replay: ") && r.out_len == 0)) {
            show("cereb_replay", bad[i], &r);
            ++failures;
        }
    }
    CU_ASSERT_EQUAL(failures, 0);
    run_t r;
    unsigned long line = 9, column = 9;
    const char *msg = NULL;
    run_prog("cereb_replay", "--config /nonexistent/x.yaml", NULL, NULL, &r);
    CU_ASSERT_EQUAL(r.status, 2);
    CU_ASSERT(is_config_error(&r, "cereb_replay", "/nonexistent/x.yaml", &line, &column, &msg) && line == 0);
}

/* Names in dir with the given prefix and suffix, sorted; returns the count (at most cap). */
static int list_dir(const char *dir, const char *prefix, const char *suffix, char names[][128], int cap)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL && n < cap) {
        size_t len = strlen(e->d_name), ls = strlen(suffix);
        if (strncmp(e->d_name, prefix, strlen(prefix)) != 0 || len < ls || strcmp(e->d_name + len - ls, suffix) != 0 ||
            len >= 128)
            continue;
        snprintf(names[n++], 128, "%s", e->d_name);
    }
    closedir(d);
    for (int i = 1; i < n; ++i)
        for (int j = i; j > 0 && strcmp(names[j - 1], names[j]) > 0; --j) {
            char t[128];
            memcpy(t, names[j], 128);
            memcpy(names[j], names[j - 1], 128);
            memcpy(names[j - 1], t, 128);
        }
    return n;
}

/*
 * Every config the loader refuses (the bad ones of the fuzz corpus: each error kind) is refused by
 * both programs with exit 2 and the loader's own place and message on one line; nothing is written.
 */
static void test_programs_bad_configs(void)
{
    static char names[512][128];
    const char *dir = "fuzz/corpus/config";
    int n = list_dir(dir, "", ".yaml", names, 512);
    CU_ASSERT_FATAL(n > 0);
    char out[160];
    snprintf(out, sizeof out, "%s/never", tmp_root);
    int refused = 0, accepted = 0, failures = 0;
    for (int i = 0; i < n; ++i) {
        char path[300], args[800], expect[DP_ERROR_MESSAGE_LEN + 2];
        snprintf(path, sizeof path, "%.40s/%.127s", dir, names[i]);
        dp_config_t cfg;
        dp_config_default(&cfg);
        dp_error_t err;
        int lib_rc = dp_config_load_file(&cfg, path, &err);
        run_t r;
        if (lib_rc == 0) {
            /* A valid config: cereb_replay takes it (paint_sim's runs are the experiment suite's). */
            ++accepted;
            snprintf(args, sizeof args, "--config %s", path);
            run_prog("cereb_replay", args, "fuzz/corpus/replay/ok_short.csv", NULL, &r);
            if (r.status != 0 || r.err_len != 0) {
                show("cereb_replay", args, &r);
                ++failures;
            }
            continue;
        }
        ++refused;
        const char *progs[2] = {"paint_sim", "cereb_replay"};
        for (int p = 0; p < 2; ++p) {
            snprintf(args, sizeof args, p == 0 ? "--no-render --quiet --out %s --config %s" : "%.0s--config %s", out,
                     path);
            run_prog(progs[p], args, "fuzz/corpus/replay/ok_short.csv", NULL, &r);
            unsigned long line = 0, column = 0;
            const char *msg = NULL;
            snprintf(expect, sizeof expect, "%s\n", err.message);
            int ok = r.status == 2 && is_config_error(&r, progs[p], path, &line, &column, &msg) &&
                     line == err.line && column == err.column && strcmp(msg, expect) == 0 && r.out_len == 0 &&
                     !exists(out);
            if (!ok) {
                show(progs[p], args, &r);
                ++failures;
            }
        }
    }
    printf("\n    %d configs: %d refused (each by both programs), %d valid; %d wrong", n, refused, accepted, failures);
    CU_ASSERT(refused >= 40);
    CU_ASSERT_EQUAL(failures, 0);
}

/*
 * cereb_replay on every CSV of the fuzz corpus: the first line the library refuses (header, row,
 * or longer than DP_REPLAY_MAX_LINE) is the one the program names, with the library's reason, on
 * one line, and stdout stays empty; a good file gives one output row per input row.
 */
static void test_replay_bad_rows(void)
{
    static char names[256][128];
    const char *dir = "fuzz/corpus/replay";
    int n = list_dir(dir, "", ".csv", names, 256);
    CU_ASSERT_FATAL(n > 0);
    static char text[1 << 20];
    int bad_files = 0, good_files = 0, failures = 0;
    for (int i = 0; i < n; ++i) {
        char path[300];
        snprintf(path, sizeof path, "%.40s/%.127s", dir, names[i]);
        size_t len = slurp(path, text, sizeof text);
        /* The library's verdict, line by line. */
        long bad_line = 0, rows = 0;
        char why[160] = "";
        size_t start = 0;
        long ln = 0;
        dp_num_locale_t g;
        CU_ASSERT_FATAL(dp_num_locale_enter(&g) == 0);
        if (len == 0) {
            bad_line = 1;
            snprintf(why, sizeof why, "no header (empty input)");
        }
        while (start < len && !bad_line) {
            const char *nl = memchr(text + start, '\n', len - start);
            size_t end = nl ? (size_t)(nl - text) : len;
            ++ln;
            if (end - start > DP_REPLAY_MAX_LINE) {
                bad_line = ln;
                snprintf(why, sizeof why, "line too long");
            } else if (ln == 1) {
                dp_error_t e;
                if (dp_replay_check_header(text + start, end - start, &e) != 0) {
                    bad_line = 1;
                    snprintf(why, sizeof why, "%.150s", e.message);
                }
            } else {
                dp_replay_row_t row;
                dp_error_t e;
                if (dp_replay_parse_row(text + start, end - start, &row, &e) != 0) {
                    bad_line = ln;
                    snprintf(why, sizeof why, "%.150s", e.message);
                }
                else
                    ++rows;
            }
            start = end + 1;
        }
        dp_num_locale_leave(&g);
        run_t r;
        run_prog("cereb_replay", "", path, NULL, &r);
        if (bad_line) {
            ++bad_files;
            char prefix[220];
            snprintf(prefix, sizeof prefix, "cereb_replay: line %ld: %s", bad_line, why);
            /* "line too long" is the program's own wording, the rest the library's. */
            int ok = r.status == 2 && r.out_len == 0 && one_line_with_prefix(&r, "cereb_replay: ") &&
                     strncmp(r.err, prefix, strlen(prefix)) == 0;
            if (!ok) {
                show("cereb_replay <", path, &r);
                printf(" (expected '%s')", prefix);
                ++failures;
            }
        } else {
            ++good_files;
            char out_path[160], out_text[1 << 16];
            snprintf(out_path, sizeof out_path, "%s/replay.out", tmp_root);
            run_prog("cereb_replay", "", path, out_path, &r);
            size_t ol = slurp(out_path, out_text, sizeof out_text);
            long out_lines = 0;
            for (size_t k = 0; k < ol; ++k)
                out_lines += out_text[k] == '\n';
            int ok = r.status == 0 && r.err_len == 0 && out_lines == rows + 1 &&
                     strncmp(out_text, DP_REPLAY_OUT_HEADER "\n", strlen(DP_REPLAY_OUT_HEADER) + 1) == 0;
            if (!ok) {
                show("cereb_replay <", path, &r);
                ++failures;
            }
        }
    }
    printf("\n    %d CSV files: %d refused at the right line, %d replayed; %d wrong", n, bad_files, good_files, failures);
    CU_ASSERT(bad_files >= 20 && good_files >= 4);
    CU_ASSERT_EQUAL(failures, 0);
}

/* A config at every limit at once still runs the whole pipeline, and its trace keeps CR and h in [0, 1]. */
static void test_paint_sim_extreme_config(void)
{
    char cfg_path[160], out[160], args[600];
    snprintf(cfg_path, sizeof cfg_path, "%s/extreme.yaml", tmp_root);
    snprintf(out, sizeof out, "%s/extreme", tmp_root);
    FILE *f = fopen(cfg_path, "w");
    CU_ASSERT_FATAL(f != NULL);
    fputs("cerebellum:\n  thresholds: [0.01, 0.01, 0.01, 0.01, 0.01]\n  replicas: 32\n  eta: 0.5\n  k_noi: 1\n"
          "  delta: 2.0\n  weight_limit: 7.99\nreactive:\n  epsilon: 0\n  move_time: 0.02\n",
          f);
    fclose(f);
    snprintf(args, sizeof args, "--no-render --quiet --config %s --out %s --iterations 400 --runs 1 --condition adaptive",
             cfg_path, out);
    run_t r;
    run_prog("paint_sim", args, NULL, NULL, &r);
    CU_ASSERT_EQUAL(r.status, 0);
    if (r.status != 0)
        show("paint_sim", args, &r);
    char trace[200], line[1024];
    snprintf(trace, sizeof trace, "%s/trace_adaptive_0.csv", out);
    FILE *t = fopen(trace, "r");
    CU_ASSERT_FATAL(t != NULL);
    CU_ASSERT_FATAL(fgets(line, sizeof line, t) != NULL);
    /* The columns cr and h by name (the header's order is fixed up to mode). */
    int col_cr = -1, col_h = -1, col = 0;
    for (char *tok = strtok(line, ",\n"); tok; tok = strtok(NULL, ",\n"), ++col) {
        if (!strcmp(tok, "cr"))
            col_cr = col;
        if (!strcmp(tok, "h"))
            col_h = col;
    }
    CU_ASSERT_FATAL(col_cr >= 0 && col_h >= 0);
    long rows = 0, out_of_range = 0;
    double cr_max = 0;
    while (fgets(line, sizeof line, t)) {
        col = 0;
        for (char *tok = strtok(line, ",\n"); tok; tok = strtok(NULL, ",\n"), ++col)
            if (col == col_cr || col == col_h) {
                double v = strtod(tok, NULL);
                out_of_range += !(v >= 0.0 && v <= 1.0);
                if (col == col_cr && v > cr_max)
                    cr_max = v;
            }
        ++rows;
    }
    fclose(t);
    printf("\n    extreme config: %ld trace rows, max CR %.3f, %ld values of CR or h outside [0, 1]", rows, cr_max,
           out_of_range);
    CU_ASSERT_EQUAL(rows, 400);
    CU_ASSERT_EQUAL(out_of_range, 0);
}

/* A temporary of process pid: "<name>.tmp.<pid>" (dp_atomic_open) or ".paint_sim.probe.<pid>.XXXXXX". */
static int is_temporary_of(const char *name, long pid)
{
    char tail[40];
    snprintf(tail, sizeof tail, ".tmp.%ld", pid);
    size_t n = strlen(name), t = strlen(tail);
    if (n > t && strcmp(name + n - t, tail) == 0)
        return 1;
    snprintf(tail, sizeof tail, ".paint_sim.probe.%ld.", pid);
    return strncmp(name, tail, strlen(tail)) == 0;
}

/*
 * The guarantee: a file under its final name is whole, whenever the program dies. A SIGKILL can
 * leave its temporaries (<name>.tmp.<pid>) behind: nothing can remove them then; they never carry a
 * final name. A later run into the same folder replaces every result whole.
 */
static void test_paint_sim_killed(void)
{
    static char names_ref[256][128], names_dir[256][128];
    char cfg_path[160], ref[160], dir[160], args[700];
    snprintf(cfg_path, sizeof cfg_path, "%s/small.yaml", tmp_root);
    snprintf(ref, sizeof ref, "%s/fresh", tmp_root);
    snprintf(dir, sizeof dir, "%s/killed", tmp_root);
    FILE *f = fopen(cfg_path, "w");
    CU_ASSERT_FATAL(f != NULL);
    fputs("render:\n  size: [64, 64]\n", f);
    fclose(f);
    const char *common = "--quiet --runs 8 --iterations 2500 --seed 5";

    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    snprintf(args, sizeof args, "%s --config %s --out %s", common, cfg_path, ref);
    run_t r;
    run_prog("paint_sim", args, NULL, NULL, &r);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double full = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    CU_ASSERT_EQUAL_FATAL(r.status, 0);
    int n_ref = list_dir(ref, "", "", names_ref, 256);
    n_ref -= 2; /* . and .. sort first */
    CU_ASSERT_FATAL(n_ref > 10);

    /* The same run again, killed midway. */
    char prog[600], out_arg[200], cfg_arg[200];
    snprintf(prog, sizeof prog, "%s/paint_sim", bin);
    snprintf(out_arg, sizeof out_arg, "%s", dir);
    snprintf(cfg_arg, sizeof cfg_arg, "%s", cfg_path);
    pid_t pid = fork();
    CU_ASSERT_FATAL(pid >= 0);
    if (pid == 0) {
        FILE *devnull = freopen("/dev/null", "w", stderr);
        (void)devnull;
        execl(prog, prog, "--quiet", "--runs", "8", "--iterations", "2500", "--seed", "5", "--config", cfg_arg,
              "--out", out_arg, (char *)NULL);
        _exit(127);
    }
    /* About 1 s in, or earlier on a machine where the whole run takes less than 2 s. */
    double delay = full * 0.55 < 1.0 ? full * 0.55 : 1.0;
    struct timespec wait = {(time_t)delay, (long)((delay - (double)(time_t)delay) * 1e9)};
    nanosleep(&wait, NULL);
    kill(pid, SIGKILL);
    int st = 0;
    waitpid(pid, &st, 0);
    int was_killed = WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL;

    static char names_k[256][128];
    int n_k = list_dir(dir, "", "", names_k, 256);
    int whole = 0, temporaries = 0, partial = 0;
    for (int i = 0; i < n_k; ++i) {
        if (!strcmp(names_k[i], ".") || !strcmp(names_k[i], ".."))
            continue;
        char a[400], b[400];
        snprintf(a, sizeof a, "%.200s/%.127s", dir, names_k[i]);
        snprintf(b, sizeof b, "%.200s/%.127s", ref, names_k[i]);
        if (is_temporary_of(names_k[i], (long)pid)) {
            ++temporaries;
        } else if (exists(b) && dp_test_files_equal(a, b)) {
            ++whole;
        } else {
            ++partial;
            printf("\n    after the kill: %s is not the fresh run's file", names_k[i]);
        }
    }
    printf("\n    a full run takes %.2f s (%d files); killed at %.2f s (%s): %d whole files, %d temporaries, %d partial",
           full, n_ref, delay, was_killed ? "by SIGKILL" : "it had finished", whole, temporaries, partial);
    CU_ASSERT(was_killed);
    CU_ASSERT_EQUAL(partial, 0);

    /* A second, complete run into the same folder: the fresh run's files, byte for byte. */
    snprintf(args, sizeof args, "%s --config %s --out %s", common, cfg_path, dir);
    run_prog("paint_sim", args, NULL, NULL, &r);
    CU_ASSERT_EQUAL_FATAL(r.status, 0);
    int n_dir = list_dir(dir, "", "", names_dir, 256);
    int finals = 0, differ = 0, left = 0;
    for (int i = 0; i < n_dir; ++i) {
        if (!strcmp(names_dir[i], ".") || !strcmp(names_dir[i], ".."))
            continue;
        if (is_temporary_of(names_dir[i], (long)pid)) {
            ++left;
            continue;
        }
        char a[400], b[400];
        snprintf(a, sizeof a, "%.200s/%.127s", dir, names_dir[i]);
        snprintf(b, sizeof b, "%.200s/%.127s", ref, names_dir[i]);
        ++finals;
        if (!dp_test_files_equal(a, b)) {
            ++differ;
            printf("\n    after the second run: %s differs from the fresh run's", names_dir[i]);
        }
    }
    printf("\n    second run: %d files, %d differ from a fresh run; %d temporaries of the killed run remain", finals,
           differ, left);
    CU_ASSERT_EQUAL(finals, n_ref);
    CU_ASSERT_EQUAL(differ, 0);
}

static int suite_init(void)
{
    return snprintf(tmp_root, sizeof tmp_root, "%s", dp_test_tmpdir()) < (int)sizeof tmp_root ? 0 : -1;
}


int main(void)
{
    const char *b = getenv("DP_BIN");
    snprintf(bin, sizeof bin, "%s", b ? b : "build/bin");
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("hardening", suite_init, NULL);
    CU_add_test(s, "controller soak: adversarial inputs, 13 configs, every clamp counted", test_soak);
    CU_add_test(s, "controller soak is deterministic", test_soak_determinism);
    CU_add_test(s, "host boundary refuses NaN and infinities in every field", test_boundary_not_finite);
    CU_add_test(s, "paint_sim: bad options exit 2 with one line", test_paint_sim_bad_options);
    CU_add_test(s, "cereb_replay: bad options exit 2 with one line", test_cereb_replay_bad_options);
    CU_add_test(s, "both programs: every bad config kind, FILE:LINE:COLUMN on one line", test_programs_bad_configs);
    CU_add_test(s, "cereb_replay: bad rows name their line", test_replay_bad_rows);
    CU_add_test(s, "paint_sim: a config at every limit runs", test_paint_sim_extreme_config);
    CU_add_test(s, "paint_sim: killed midway leaves no partial file; a rerun replaces all", test_paint_sim_killed);
    return dp_cu_run();
}
