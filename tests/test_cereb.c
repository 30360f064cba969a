/* CUnit suite of the fixed-point cerebellum, held to the double-precision reference of model.md §2. */
#include <CUnit/CUnit.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/cereb.h"
#include "dacpaint/coeffs.h"
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "support/cereb_input.h"
#include "support/cereb_ref.h"
#include "support/cu_run.h"
#include "support/golden.h"
#include "support/tuned_check.h"

/* A cerebellum with its own maximum-capacity memory. */
typedef struct {
    dp_cereb_t c;
    dp_cereb_storage_t m;
} cereb_box_t;

static void box_init(cereb_box_t *b, const dp_config_t *cfg)
{
    dp_cereb_config_t fc;
    dp_error_t why;
    CU_ASSERT_FATAL(dp_config_map_cereb(cfg, &fc, &why) == DP_OK);
    CU_ASSERT_FATAL(dp_cereb_init(&b->c, &fc, dp_cereb_storage_mem(&b->m)) == DP_OK);
}

static void set_log_taus(dp_config_t *cfg, int n, double lo, double hi, double ratio)
{
    cfg->replicas = n;
    for (int j = 0; j < n; ++j) {
        cfg->tau_decay[j] = n == 1 ? lo : lo * pow(hi / lo, (double)j / (n - 1));
        cfg->tau_rise[j] = ratio * cfg->tau_decay[j];
    }
}

/* The configs every comparison runs on: the default and four others. */
enum { N_VARIANTS = 5 };
static void variant(int v, dp_config_t *cfg)
{
    dp_config_default(cfg);
    switch (v) {
    case 1: /* faster period, more replicas, other time constants, larger eta and k_noi, other delta */
        cfg->period = 0.01;
        set_log_taus(cfg, 16, 0.02, 2.0, 0.3);
        cfg->eta = 0.005;
        cfg->k_noi = 0.5;
        cfg->delta = 0.2;
        break;
    case 2: /* few replicas, no delay, small k_noi */
        set_log_taus(cfg, 4, 0.1, 1.5, 0.1);
        cfg->eta = 0.001;
        cfg->k_noi = 0.1;
        cfg->delta = 0.0;
        break;
    case 3: /* long delay, slow period, tighter weight limit */
        cfg->period = 0.04;
        set_log_taus(cfg, 8, 0.08, 3.0, 0.25);
        cfg->delta = 1.0;
        cfg->weight_limit = 0.5;
        cfg->eta = 0.01;
        break;
    case 4: /* k_noi above 1 (partial avoidance), more replicas, a larger weight limit; eta N k_noi D = 0.68 */
        set_log_taus(cfg, 12, 0.04, 1.2, 0.2);
        cfg->k_noi = 1.5;
        cfg->eta = 0.0005;
        cfg->weight_limit = 2.0;
        break;
    default:
        break;
    }
}

/*
 * Structured input: a distance that wanders in [0, 4 cm] and crosses the
 * border; US = 0.9 while the distance has stayed below 5 mm for 15
 * iterations (a crude teacher), so the CS predicts the US.
 */
typedef struct {
    double d, v;
    int below;
} walk_t;
static void input_structured(uint32_t *s, walk_t *w, const dp_cereb_config_t *fc, uint8_t *cs, double *us)
{
    w->v = 0.9 * w->v + 0.0006 * (dp_test_unif(s) - 0.5);
    w->d += w->v;
    if (w->d < 0) {
        w->d = -w->d;
        w->v = fabs(w->v);
    }
    if (w->d > 0.04) {
        w->d = 0.08 - w->d;
        w->v = -fabs(w->v);
    }
    *cs = dp_cereb_cs_from_distance(fc, dp_q24_from_double_sat(w->d));
    w->below = w->d < 0.005 ? w->below + 1 : 0;
    *us = w->below >= 15 ? 0.9 : 0.0;
}

typedef struct {
    double max_err, snr_db, max_err_e;
} cmp_t;

/* Runs core and reference side by side over `iters` iterations of one input kind. */
static cmp_t compare_run(int v, int structured, long iters, int quantised_ref)
{
    dp_config_t cfg;
    variant(v, &cfg);
    static cereb_box_t b;
    box_init(&b, &cfg);
    dp_ref_cereb_t *r = quantised_ref ? dp_ref_cereb_create_fixed(&b.c.cfg) : dp_ref_cereb_create(&cfg);
    uint32_t s = 12345u + (uint32_t)v * 7919u + (uint32_t)structured;
    walk_t w = {0.02, 0.0, 0};
    uint8_t cs = 0;
    double us = 0;
    double sig = 0, noise = 0;
    cmp_t res = {0, 0, 0};
    for (long k = 0; k < iters; ++k) {
        if (structured)
            input_structured(&s, &w, &b.c.cfg, &cs, &us);
        else
            dp_test_input_random(&s, &cs, &us);
        dp_cereb_out_t out;
        dp_cereb_step(&b.c, cs, dp_q30_from_double_sat(us), &out);
        double cr_ref, e_ref;
        dp_ref_cereb_step(r, cs, us, &cr_ref, &e_ref);
        double err = fabs(dp_q30_to_double(out.cr_q30) - cr_ref);
        double err_e = fabs(dp_q30_to_double(out.e_q30) - e_ref);
        res.max_err = err > res.max_err ? err : res.max_err;
        res.max_err_e = err_e > res.max_err_e ? err_e : res.max_err_e;
        sig += cr_ref * cr_ref;
        noise += err * err;
    }
    dp_ref_cereb_destroy(r);
    res.snr_db = noise > 0 ? 10.0 * log10(sig / noise) : 300.0;
    return res;
}

static void check_against_reference(int structured)
{
    for (int v = 0; v < N_VARIANTS; ++v) {
        cmp_t m = compare_run(v, structured, 100000, 0);
        cmp_t q = compare_run(v, structured, 100000, 1);
        printf("\n    config %d %-10s: exact-gain ref max|dCR| %.3g SNR %.1f dB; quantised-gain ref max|dCR| %.3g "
               "max|de| %.3g SNR %.1f dB",
               v, structured ? "structured" : "random", m.max_err, m.snr_db, q.max_err, q.max_err_e, q.snr_db);
        /* Issue #12 asked for 2e-3 and 50 dB; with Q31 gains (issue #22) the core holds 10 times tighter. */
        CU_ASSERT(m.max_err <= 2e-4);
        CU_ASSERT(m.snr_db >= 90.0);
        /* Against the same gains, only the arithmetic differs (the gains' quantisation is now far below it). */
        CU_ASSERT(q.max_err <= 2e-4);
        CU_ASSERT(q.snr_db >= 90.0);
    }
}

static void test_reference_random(void)
{
    check_against_reference(0);
}

static void test_reference_structured(void)
{
    check_against_reference(1);
}

/*
 * Issue #22's sweep: where the model amplifies relative errors most (k_noi > 1, many replicas, a long delay).
 * Ts 10 ms, τ_decay log-spaced over [0.03, 0.8] s, τ_rise = 0.2 τ_decay, η = 0.002, 12 000 steps of the random
 * input above, against the exact-gain double reference. On this input the double model alone moves its CR by
 * 2.4e-3 for a relative change of 1e-5 in η at k_noi 1.9, n 12, δ 0.4 s (docs/fixed-point.md, "Sensitivity").
 * The bound is 2e-3, except where the double model itself moves by more than 1e-3 when only its weight updates
 * are rounded to Q28's LSB (the resolution of any 32-bit weight): there the model is not defined to 2e-3 by
 * 32-bit weights, and the core must stay within twice that spread (docs/fixed-point.md: one config of 24,
 * k_noi 1.9, n 20, δ 0.4 s, whose amplification is about 30 times the config's).
 */
typedef struct {
    double err, spread;
} sweep_res_t;
static sweep_res_t sweep_run(double k_noi, int n, double delta)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    cfg.period = 0.01;
    set_log_taus(&cfg, n, 0.03, 0.8, 0.2);
    cfg.eta = 0.002;
    cfg.k_noi = k_noi;
    cfg.delta = delta;
    static cereb_box_t b;
    box_init(&b, &cfg);
    dp_ref_cereb_t *r = dp_ref_cereb_create(&cfg), *rq = dp_ref_cereb_create(&cfg);
    dp_ref_cereb_set_update_lsb(rq, ldexp(1.0, -28));
    uint32_t s = 12345u;
    uint8_t cs = 0;
    double us = 0;
    sweep_res_t res = {0, 0};
    for (long k = 0; k < 12000; ++k) {
        dp_test_input_random(&s, &cs, &us);
        dp_cereb_out_t out;
        dp_cereb_step(&b.c, cs, dp_q30_from_double_sat(us), &out);
        double cr_ref, cr_q, e_ref;
        dp_ref_cereb_step(r, cs, us, &cr_ref, &e_ref);
        dp_ref_cereb_step(rq, cs, us, &cr_q, &e_ref);
        res.err = fmax(res.err, fabs(dp_q30_to_double(out.cr_q30) - cr_ref));
        res.spread = fmax(res.spread, fabs(cr_q - cr_ref));
    }
    dp_ref_cereb_destroy(r);
    dp_ref_cereb_destroy(rq);
    return res;
}

static void test_sensitive_sweep(void)
{
    static const double k_nois[] = {0.5, 1.0, 1.5, 1.9}, deltas[] = {0.1, 0.4};
    static const int ns[] = {5, 12, 20};
    int ill = 0;
    for (unsigned a = 0; a < 4; ++a)
        for (unsigned b = 0; b < 3; ++b)
            for (unsigned d = 0; d < 2; ++d) {
                sweep_res_t m = sweep_run(k_nois[a], ns[b], deltas[d]);
                const int ill_here = m.spread > 1e-3;
                printf("\n    k_noi %.1f, n %2d, delta %.1f s: max|dCR| %.3g (the model with Q28 updates: %.3g)%s",
                       k_nois[a], ns[b], deltas[d], m.err, m.spread,
                       ill_here ? " ill-conditioned at 32-bit weights: bound 2x that" : "");
                CU_ASSERT(m.err <= (ill_here ? 2.0 * m.spread : 2e-3));
                ill += ill_here;
            }
    CU_ASSERT(ill <= 1);
}

/* One replica, one CS: the basis step and impulse responses against the closed form of the cascade. */
static void test_basis_closed_form(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    set_log_taus(&cfg, 3, 0.05, 1.0, 0.2);
    cfg.delta = 0.1;
    for (int impulse = 0; impulse <= 1; ++impulse) {
        static cereb_box_t b;
        box_init(&b, &cfg);
        b.c.learning = 0;
        double max_err = 0, max_err_exact = 0;
        for (int k = 0; k < 400; ++k) {
            uint8_t cs = (uint8_t)((!impulse || k == 0) ? 1u : 0u);
            dp_cereb_out_t out;
            dp_cereb_step(&b.c, cs, 0, &out);
            for (int j = 0; j < 3; ++j) {
                double a = 1.0 - ldexp(b.c.cfg.c_rise_q31[j], -31), bb = 1.0 - ldexp(b.c.cfg.c_decay_q31[j], -31);
                double ae = exp(-cfg.period / cfg.tau_rise[j]), be = exp(-cfg.period / cfg.tau_decay[j]);
                double ref, ref_exact;
                if (impulse) {
                    ref = (1 - a) * (1 - bb) * (pow(a, k + 1) - pow(bb, k + 1)) / (a - bb);
                    ref_exact = (1 - ae) * (1 - be) * (pow(ae, k + 1) - pow(be, k + 1)) / (ae - be);
                } else {
                    ref = (a * (1 - bb) * (1 - pow(a, k + 1)) - bb * (1 - a) * (1 - pow(bb, k + 1))) / (a - bb);
                    ref_exact =
                        (ae * (1 - be) * (1 - pow(ae, k + 1)) - be * (1 - ae) * (1 - pow(be, k + 1))) / (ae - be);
                }
                double p = ldexp((double)b.c.mem.basis[j].p, -29); /* the second stage is Q29 */
                max_err = fmax(max_err, fabs(p - ref));
                max_err_exact = fmax(max_err_exact, fabs(p - ref_exact));
            }
        }
        printf("\n    %s response: max |p - closed form| %.3g (quantised gains), %.3g (exact gains)",
               impulse ? "impulse" : "step", max_err, max_err_exact);
        /* Rounding loses <= 1/2 LSB per stage per step; the cascade's gain keeps the sum small. */
        CU_ASSERT(max_err < 5e-8);
        CU_ASSERT(max_err_exact < 5e-8);
    }
}

/* The delayed bank gives exactly p_{k-D} (and 0 before k = D), bit for bit, against a stored history. */
static void test_delayed_bank_equals_history(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    static cereb_box_t b;
    box_init(&b, &cfg);
    const unsigned D = b.c.cfg.delay, N = 5u * b.c.cfg.n_replicas;
    CU_ASSERT_EQUAL(D, 15u);
    static uint32_t hist[200][DP_CEREB_MAX_BASES];
    uint32_t s = 99;
    uint8_t cs = 0;
    double us = 0;
    long mismatches = 0;
    for (unsigned k = 0; k < 200; ++k) {
        dp_test_input_random(&s, &cs, &us);
        dp_cereb_out_t out;
        dp_cereb_step(&b.c, cs, dp_q30_from_double_sat(us), &out);
        for (unsigned i = 0; i < N; ++i) {
            hist[k][i] = b.c.mem.basis[i].p;
            uint32_t expect = k >= D ? hist[k - D][i] : 0u;
            mismatches += b.c.mem.basis[i].pd != expect;
        }
    }
    CU_ASSERT_EQUAL(mismatches, 0);
}

/* Repeated CS -> US pairings, US not prevented: the CR rises and leads the US onset by about delta. */
typedef struct {
    double cr[120];
} trial_t;
static void run_trials(cereb_box_t *b, int trials, double us_level, int us_on, trial_t *last)
{
    for (int t = 0; t < trials; ++t)
        for (int k = 0; k < 120; ++k) {
            uint8_t cs = (k >= 10 && k < 60) ? 0x1F : 0;
            double us = (k >= us_on && k < 60) ? us_level : 0.0;
            dp_cereb_out_t out;
            dp_cereb_step(&b->c, cs, dp_q30_from_double_sat(us), &out);
            if (last)
                last->cr[k] = dp_q30_to_double(out.cr_q30);
        }
}

/* The iteration at which a trial's CR first exceeds half its peak; -1 when it never does. */
static int half_peak_crossing(const double *cr, int n, double *peak)
{
    *peak = 0;
    for (int k = 0; k < n; ++k)
        *peak = fmax(*peak, cr[k]);
    for (int k = 0; k < n; ++k)
        if (cr[k] > 0.5 * *peak)
            return k;
    return -1;
}

/*
 * The lead, to the step: the same 402 trials through the double reference (exact gains, p_{k-D} from its own
 * history) give the lead the model predicts; the core's must be that one exactly, and its peak within 1e-2.
 * A history read one step off moves the crossing (mutations cr-history-late and -early, tests/mutants.txt).
 */
static void test_conditioning(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    cfg.eta = 0.01;
    static cereb_box_t b;
    box_init(&b, &cfg);
    /* CS from 10 to 60, US from 35 on: a US of 0.15 keeps the asymptote US/k_noi = 0.5 unsaturated. */
    const int D = b.c.cfg.delay, us_on = 10 + 25;
    trial_t first, late;
    run_trials(&b, 1, 0.15, us_on, &first);
    run_trials(&b, 400, 0.15, us_on, NULL);
    run_trials(&b, 1, 0.15, us_on, &late);
    dp_ref_cereb_t *r = dp_ref_cereb_create(&cfg);
    static double ref_cr[120];
    for (int t = 0; t < 402; ++t)
        for (int k = 0; k < 120; ++k) {
            const uint8_t cs = (k >= 10 && k < 60) ? 0x1F : 0;
            double e;
            dp_ref_cereb_step(r, cs, (k >= us_on && k < 60) ? 0.15 : 0.0, &ref_cr[k], &e);
        }
    dp_ref_cereb_destroy(r);
    double peak, ref_peak;
    const int rise = half_peak_crossing(late.cr, 120, &peak), ref_rise = half_peak_crossing(ref_cr, 120, &ref_peak);
    printf("\n    peak CR %.3f (reference %.3f); CR crosses half its peak at iteration %d (reference %d); US onset %d; "
           "lead %d (D = %d)",
           peak, ref_peak, rise, ref_rise, us_on, us_on - rise, D);
    /* Before learning nothing; after, a CR that is up before the US comes, by about D: the model's lead exactly. */
    CU_ASSERT(first.cr[us_on] < 0.05);
    CU_ASSERT(late.cr[5] < 0.01);
    CU_ASSERT(peak > 0.3);
    CU_ASSERT(us_on - rise >= D / 2 && us_on - rise <= 3 * D / 2);
    CU_ASSERT_EQUAL(rise, ref_rise);
    CU_ASSERT(fabs(peak - ref_peak) < 1e-2);
}

/* US not prevented: at equilibrium e = 0, i.e. CR_{k-D} = US_k / k_noi (unsaturated), for k_noi below and above 1. */
static void test_equilibrium(void)
{
    /* Default eta at k_noi 0.3: the delayed loop's gain eta N k_noi D = 0.45 is stable; at 1.5 eta is 5x smaller. */
    static const struct {
        double k_noi, eta, us;
    } cases[] = {{0.3, 0.002, 0.15}, {1.5, 0.0004, 0.9}};
    for (unsigned t = 0; t < sizeof cases / sizeof cases[0]; ++t) {
        dp_config_t cfg;
        dp_config_default(&cfg);
        cfg.k_noi = cases[t].k_noi;
        cfg.eta = cases[t].eta;
        static cereb_box_t b;
        box_init(&b, &cfg);
        dp_cereb_out_t out = {0, 0};
        for (int k = 0; k < 40000; ++k)
            dp_cereb_step(&b.c, 0x1F, dp_q30_from_double_sat(cases[t].us), &out);
        double cr = dp_q30_to_double(out.cr_q30), want = cases[t].us / cases[t].k_noi;
        printf("\n    CS on, US %.2f, k_noi %.1f: CR -> %.6f (US/k_noi = %.6f)", cases[t].us, cases[t].k_noi, cr, want);
        CU_ASSERT_DOUBLE_EQUAL(cr, want, 1e-3);
        CU_ASSERT(fabs(dp_q30_to_double(out.e_q30)) < 1e-3);
        CU_ASSERT_EQUAL(b.c.stats.cr_high, 0u);
    }
}

/* After learning, no US: the CR extinguishes, faster for larger k_noi. */
static int extinction_trials(double k_noi)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    cfg.eta = 0.01;
    cfg.k_noi = k_noi;
    static cereb_box_t b;
    box_init(&b, &cfg);
    run_trials(&b, 300, 1.0, 35, NULL);
    for (int t = 1; t <= 5000; ++t) {
        trial_t tr;
        run_trials(&b, 1, 0.0, 35, &tr);
        double peak = 0;
        for (int k = 0; k < 120; ++k)
            peak = fmax(peak, tr.cr[k]);
        if (peak < 0.05)
            return t;
    }
    return -1;
}

static void test_extinction(void)
{
    int slow = extinction_trials(0.2), fast = extinction_trials(0.6);
    printf("\n    trials until peak CR < 0.05 without US: k_noi 0.2 -> %d, k_noi 0.6 -> %d", slow, fast);
    CU_ASSERT(slow > 0 && fast > 0);
    CU_ASSERT(fast < slow);
}

/* Every limit: weights pinned at ±w_max, CR clamped at both ends, US outside [0, 1]; counters account for each. */
static void test_saturation(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    cfg.eta = 0.5;
    cfg.k_noi = 0.0;
    static cereb_box_t b;
    box_init(&b, &cfg);
    const int32_t wmax = b.c.cfg.w_max_q28;
    dp_cereb_out_t out;
    for (int k = 0; k < 5000; ++k)
        dp_cereb_step(&b.c, 0x1F, INT32_MAX, &out); /* US far above 1: clamped each time */
    CU_ASSERT_EQUAL(b.c.stats.us_clamp, 5000u);
    CU_ASSERT(b.c.stats.w_sat > 0);
    CU_ASSERT(b.c.stats.cr_high > 0);
    CU_ASSERT_EQUAL(out.cr_q30, DP_Q30_ONE);
    for (unsigned i = 0; i < 50; ++i)
        CU_ASSERT(b.c.mem.basis[i].w <= wmax && b.c.mem.basis[i].w >= -wmax);
    CU_ASSERT_EQUAL(b.c.mem.basis[0].w, wmax);

    /* Negative learning: with k_noi = 1 and no US the weights go negative, CR clamps at 0. */
    cfg.k_noi = 1.0;
    box_init(&b, &cfg);
    for (unsigned i = 0; i < 50; ++i)
        b.c.mem.basis[i].w = -wmax;
    for (int k = 0; k < 500; ++k)
        dp_cereb_step(&b.c, 0x1F, INT32_MIN, &out);
    CU_ASSERT_EQUAL(out.cr_q30, 0);
    CU_ASSERT_EQUAL(b.c.stats.us_clamp, 500u);
    CU_ASSERT(b.c.stats.cr_low > 0);

    /* Extreme distances. */
    CU_ASSERT_EQUAL(dp_cereb_cs_from_distance(&b.c.cfg, INT32_MIN), 0x1F);
    CU_ASSERT_EQUAL(dp_cereb_cs_from_distance(&b.c.cfg, INT32_MAX), 0);
    CU_ASSERT_EQUAL(dp_cereb_cs_from_distance(&b.c.cfg, dp_q24_from_double_sat(0.012)), 0x1C);
}

static void test_init_rejects(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    static cereb_box_t b;
    box_init(&b, &cfg);
    dp_cereb_config_t fc = b.c.cfg;
    dp_cereb_mem_t mem = {b.m.basis, 49, b.m.cs_ring, b.m.cr_ring, DP_CEREB_MAX_DELAY};
    dp_cereb_t c;
    CU_ASSERT_EQUAL(dp_cereb_init(&c, &fc, mem), DP_E_CAPACITY);
    mem.n_basis = 50;
    mem.n_ring = 14;
    CU_ASSERT_EQUAL(dp_cereb_init(&c, &fc, mem), DP_E_CAPACITY);
    mem.n_ring = 15;
    CU_ASSERT_EQUAL(dp_cereb_init(&c, &fc, mem), DP_OK);
    fc.n_replicas = 0;
    CU_ASSERT_EQUAL(dp_cereb_init(&c, &fc, mem), DP_E_RANGE);
    fc = b.c.cfg;
    fc.delay = DP_CEREB_MAX_DELAY + 1;
    CU_ASSERT_EQUAL(dp_cereb_init(&c, &fc, mem), DP_E_RANGE);
    fc = b.c.cfg;
    fc.c_decay_q31[3] = 0;
    CU_ASSERT_EQUAL(dp_cereb_init(&c, &fc, mem), DP_E_RANGE);
    fc = b.c.cfg;
    fc.k_noi_q30 = DP_CEREB_K_NOI_MAX_Q30 + 1;
    CU_ASSERT_EQUAL(dp_cereb_init(&c, &fc, mem), DP_E_RANGE);
    fc = b.c.cfg;
    fc.w_max_q28 = INT32_MAX;
    CU_ASSERT_EQUAL(dp_cereb_init(&c, &fc, mem), DP_E_RANGE);

    /* The host boundary refuses NaN, infinities and values that do not fit. */
    dp_error_t why;
    dp_cereb_config_t out;
    cfg.eta = NAN;
    CU_ASSERT_EQUAL(dp_config_map_cereb(&cfg, &out, &why), DP_E_NOTFINITE);
    dp_config_default(&cfg);
    cfg.tau_decay[2] = INFINITY;
    CU_ASSERT_NOT_EQUAL(dp_config_map_cereb(&cfg, &out, &why), DP_OK);
    dp_config_default(&cfg);
    cfg.delta = 2.1; /* 105 periods */
    CU_ASSERT_EQUAL(dp_config_map_cereb(&cfg, &out, &why), DP_E_RANGE);
    CU_ASSERT(why.message[0] != 0);
    dp_config_default(&cfg);
    cfg.tau_rise[0] = 1e-6; /* gain rounds to 2^31 */
    CU_ASSERT_EQUAL(dp_config_map_cereb(&cfg, &out, &why), DP_E_RANGE);
    /* k_noi: up to 1.95 (partial avoidance above 1), not beyond. */
    dp_config_default(&cfg);
    cfg.k_noi = 1.95;
    CU_ASSERT_EQUAL(dp_config_map_cereb(&cfg, &out, &why), DP_OK);
    CU_ASSERT_EQUAL(out.k_noi_q30, DP_CEREB_K_NOI_MAX_Q30);
    cfg.k_noi = 1.9501;
    CU_ASSERT_EQUAL(dp_config_map_cereb(&cfg, &out, &why), DP_E_RANGE);
    CU_ASSERT(strstr(why.message, "[0, 1.95]") != NULL);
}

/* Save mid-run, load into a fresh cerebellum, and both continue bit for bit; bad images are refused. */
static void test_save_load(void)
{
    for (int v = 0; v < N_VARIANTS; ++v) {
        dp_config_t cfg;
        variant(v, &cfg);
        static cereb_box_t a, b;
        box_init(&a, &cfg);
        uint32_t s = 7;
        uint8_t cs = 0;
        double us = 0;
        dp_cereb_out_t oa, ob;
        for (int k = 0; k < 3001; ++k) {
            dp_test_input_random(&s, &cs, &us);
            dp_cereb_step(&a.c, cs, dp_q30_from_double_sat(us), &oa);
        }
        static uint8_t img[8192];
        size_t n = dp_cereb_save(&a.c, img, sizeof img);
        CU_ASSERT_EQUAL_FATAL(n, dp_cereb_save_size(&a.c));
        CU_ASSERT_EQUAL(dp_cereb_save(&a.c, img, n - 1), 0u);
        box_init(&b, &cfg);
        CU_ASSERT_EQUAL_FATAL(dp_cereb_load(&b.c, img, n), DP_OK);
        long diff = 0;
        for (int k = 0; k < 3000; ++k) {
            dp_test_input_random(&s, &cs, &us);
            dp_cereb_step(&a.c, cs, dp_q30_from_double_sat(us), &oa);
            dp_cereb_step(&b.c, cs, dp_q30_from_double_sat(us), &ob);
            diff += oa.cr_q30 != ob.cr_q30 || oa.e_q30 != ob.e_q30;
        }
        CU_ASSERT_EQUAL(diff, 0);
        CU_ASSERT_EQUAL(memcmp(a.m.basis, b.m.basis, sizeof a.m.basis), 0);

        /* Refusals leave the target unchanged. */
        size_t m = dp_cereb_save(&a.c, img, sizeof img);
        static uint8_t bad[8192];
        static cereb_box_t fresh;
        box_init(&fresh, &cfg);
        memcpy(bad, img, m);
        bad[m / 2] ^= 0x40;
        CU_ASSERT_EQUAL(dp_cereb_load(&fresh.c, bad, m), DP_E_FORMAT);
        /* Another version, version 1 (Q30 second stages) and 2 (U16 gains): refused as such, whatever the rest holds.
         */
        memcpy(bad, img, m);
        bad[4] = 4;
        CU_ASSERT_EQUAL(dp_cereb_load(&fresh.c, bad, m), DP_E_VERSION);
        bad[4] = 1;
        CU_ASSERT_EQUAL(dp_cereb_load(&fresh.c, bad, m), DP_E_VERSION);
        bad[4] = 2;
        CU_ASSERT_EQUAL(dp_cereb_load(&fresh.c, bad, m), DP_E_VERSION);
        CU_ASSERT_EQUAL(dp_cereb_load(&fresh.c, img, m - 1), DP_E_FORMAT);
        bad[0] = 'X';
        CU_ASSERT_EQUAL(dp_cereb_load(&fresh.c, bad, m), DP_E_FORMAT);
        CU_ASSERT_EQUAL(fresh.c.k, 0u);
        for (unsigned i = 0; i < 5u * fresh.c.cfg.n_replicas; ++i)
            CU_ASSERT_EQUAL(fresh.m.basis[i].w, 0);
        /* Another config: refused. */
        dp_config_t other = cfg;
        other.eta *= 2;
        static cereb_box_t o;
        box_init(&o, &other);
        CU_ASSERT_EQUAL(dp_cereb_load(&o.c, img, m), DP_E_MISMATCH);
    }
}

/* The byte image is little-endian whatever the host: the header fields sit where docs/model.md says. */
static void test_save_layout(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    static cereb_box_t a;
    box_init(&a, &cfg);
    dp_cereb_out_t o;
    for (int k = 0; k < 300; ++k)
        dp_cereb_step(&a.c, (uint8_t)(k % 7), 0, &o);
    static uint8_t img[4096];
    size_t n = dp_cereb_save(&a.c, img, sizeof img);
    CU_ASSERT_EQUAL(n, 16u + 20u + 80u + 12u + 1000u + 75u + 16u + 4u);
    CU_ASSERT(memcmp(img, "DPCB", 4) == 0);
    CU_ASSERT_EQUAL(img[4] | img[5] << 8, 3);
    CU_ASSERT_EQUAL(img[6], 10);
    CU_ASSERT_EQUAL(img[8] | img[9] << 8, 15);
    CU_ASSERT_EQUAL(img[10] | img[11] << 8, 300 % 15);
    CU_ASSERT_EQUAL((uint32_t)img[12] | (uint32_t)img[13] << 8 | (uint32_t)img[14] << 16 | (uint32_t)img[15] << 24,
                    300u);
}

/*
 * The CS rule written here, not taken from the core: cs_i = 1 exactly when d < θ_i (d < 0 counts as 0). Distances
 * at each threshold and one LSB either side, so that `<` turned into `<=` (or the bits shifted) shows.
 */
static void test_cs_at_thresholds(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    cfg.thresholds[2] = 0.0; /* a zero threshold: no distance is below it */
    static cereb_box_t b;
    box_init(&b, &cfg);
    long wrong = 0, tried = 0;
    for (int i = 0; i < DP_CEREB_N_CS; ++i)
        for (int32_t off = -1; off <= 1; ++off) {
            const int32_t d = b.c.cfg.threshold_q24[i] + off, dd = d < 0 ? 0 : d;
            unsigned want = 0;
            for (int t = 0; t < DP_CEREB_N_CS; ++t)
                if (dd < b.c.cfg.threshold_q24[t])
                    want |= 1u << t;
            wrong += dp_cereb_cs_from_distance(&b.c.cfg, d) != want;
            ++tried;
        }
    CU_ASSERT_EQUAL(tried, 15);
    CU_ASSERT_EQUAL(wrong, 0);
    /* At θ_0 = 5 mm exactly: not below the first, below the other four but the zero one. */
    CU_ASSERT_EQUAL(dp_cereb_cs_from_distance(&b.c.cfg, b.c.cfg.threshold_q24[0]), 0x1Au);
    CU_ASSERT_EQUAL(dp_cereb_cs_from_distance(&b.c.cfg, b.c.cfg.threshold_q24[0] - 1), 0x1Bu);
    CU_ASSERT_EQUAL(dp_cereb_cs_from_distance(&b.c.cfg, -5), 0x1Bu);
}

/*
 * A weight update that would cross -w_max (or +w_max) stops there and is counted, once per basis per step.
 * CS 0 and 2 carry +w_max, so CR_{k-D} = 1 and e = -k_noi < 0; CS 1's weights sit one LSB above -w_max and
 * the update pushes them below; CS 3's sit one LSB below +w_max while US = 1 and k_noi = 0 push them up.
 */
static void test_update_clamped_at_w_max(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    cfg.eta = 0.5;
    cfg.k_noi = 1.0;
    static cereb_box_t b;
    box_init(&b, &cfg);
    const unsigned n = b.c.cfg.n_replicas;
    const int32_t wmax = b.c.cfg.w_max_q28;
    for (unsigned j = 0; j < n; ++j) {
        b.m.basis[0 * n + j].w = wmax;
        b.m.basis[1 * n + j].w = -wmax + 1;
        b.m.basis[2 * n + j].w = wmax;
    }
    b.c.learning = 0; /* charge the filters and fill the history with CR = 1 first */
    dp_cereb_out_t out;
    for (int k = 0; k < 40; ++k)
        dp_cereb_step(&b.c, 0x07, 0, &out);
    CU_ASSERT_EQUAL(out.cr_q30, DP_Q30_ONE);
    CU_ASSERT_EQUAL(b.c.stats.w_sat, 0u);
    b.c.learning = 1;
    for (int k = 1; k <= 2; ++k) {
        dp_cereb_step(&b.c, 0x07, 0, &out);
        CU_ASSERT(out.e_q30 < -(DP_Q30_ONE / 2));
        long at_limit = 0, inside = 0;
        for (unsigned j = 0; j < n; ++j) {
            at_limit += b.m.basis[1 * n + j].w == -wmax;
            inside += b.m.basis[0 * n + j].w < wmax && b.m.basis[0 * n + j].w > -wmax;
        }
        CU_ASSERT_EQUAL(at_limit, (long)n);
        CU_ASSERT_EQUAL(inside, (long)n);
        CU_ASSERT_EQUAL(b.c.stats.w_sat, (uint32_t)k * n); /* CS 1's n bases, each step; nothing else */
    }

    /* The upper side: US = 1, k_noi = 0, so e = 1 and CS 3's weights would pass +w_max. */
    cfg.k_noi = 0.0;
    box_init(&b, &cfg);
    for (unsigned j = 0; j < n; ++j)
        b.m.basis[3 * n + j].w = wmax - 1;
    for (int k = 0; k < 40; ++k) {
        b.c.learning = k == 39;
        dp_cereb_step(&b.c, 0x08, DP_Q30_ONE, &out);
    }
    long at_top = 0;
    for (unsigned j = 0; j < n; ++j)
        at_top += b.m.basis[3 * n + j].w == wmax;
    CU_ASSERT_EQUAL(at_top, (long)n);
    CU_ASSERT_EQUAL(b.c.stats.w_sat, n);
}

/*
 * The delay of the loop, to the step: e_k = US_k - k_noi CR_{k-D} with the CR the core itself output D steps
 * earlier. A CR that changes every step (random CS, fixed weights) makes a history read one step late or early
 * differ by far more than the rounding. Also D = 0 (e_k from CR_k) and a long delay (D = 25).
 */
static void test_error_sees_cr_exactly_d_later(void)
{
    static const int variants[] = {0, 2, 3};
    for (unsigned t = 0; t < sizeof variants / sizeof variants[0]; ++t) {
        dp_config_t cfg;
        variant(variants[t], &cfg);
        static cereb_box_t b;
        box_init(&b, &cfg);
        b.c.learning = 0;
        const unsigned N = 5u * b.c.cfg.n_replicas;
        for (unsigned i = 0; i < N; ++i)
            b.m.basis[i].w = (int32_t)((i * 2654435761u) % (uint32_t)b.c.cfg.w_max_q28) / 4;
        const int D = b.c.cfg.delay;
        const double k_noi = b.c.cfg.k_noi_q30 / 1073741824.0, us = 0.75;
        static double cr[600];
        double max_err = 0, max_shift = 0;
        uint32_t s = 4242;
        uint8_t cs = 0;
        for (int k = 0; k < 600; ++k) {
            double dummy = 0;
            dp_test_input_random(&s, &cs, &dummy);
            dp_cereb_out_t out;
            dp_cereb_step(&b.c, cs, dp_q30_from_double_sat(us), &out);
            cr[k] = dp_q30_to_double(out.cr_q30);
            const double e = dp_q30_to_double(out.e_q30);
            const double want = us - k_noi * (k >= D ? cr[k - D] : 0.0);
            max_err = fmax(max_err, fabs(e - want));
            if (k > D + 1) /* the same with the history one step off, either way */
                max_shift = fmax(max_shift, fmin(fabs(e - (us - k_noi * cr[k - D - 1])),
                                                 D > 0 ? fabs(e - (us - k_noi * cr[k - D + 1])) : INFINITY));
        }
        printf("\n    D = %2d: max |e - (US - k_noi CR_{k-D})| %.3g; one step off it would be %.3g", D, max_err,
               max_shift);
        CU_ASSERT(max_err < 1e-8);   /* two LSB of Q30 */
        CU_ASSERT(max_shift > 1e-4); /* the input does tell one step from the next */
    }
}

/*
 * The filter gains from their definition, computed here: one basis alone (w = w_max, the others 0) has CR_k =
 * w p_k, and p_k of the unit step is the closed form of the cascade with a = exp(-Ts/τr), b = exp(-Ts/τd). Another gain
 * formula (Ts/(τ+Ts), say) moves p by far more than the core's rounding.
 */
static void test_gains_from_definition(void)
{
    static const int variants[] = {0, 1, 3};
    for (unsigned t = 0; t < sizeof variants / sizeof variants[0]; ++t) {
        dp_config_t cfg;
        variant(variants[t], &cfg);
        double worst = 0;
        for (int j = 0; j < cfg.replicas; ++j) {
            static cereb_box_t b;
            box_init(&b, &cfg);
            b.c.learning = 0;
            const double w = b.c.cfg.w_max_q28 / 268435456.0; /* Q28 */
            b.m.basis[j].w = b.c.cfg.w_max_q28;               /* CS 0, replica j: w = w_max <= 1 here */
            const double a = exp(-cfg.period / cfg.tau_rise[j]), bb = exp(-cfg.period / cfg.tau_decay[j]);
            for (int k = 0; k < 300; ++k) {
                dp_cereb_out_t out;
                dp_cereb_step(&b.c, 0x01, 0, &out);
                const double p = (a * (1 - bb) * (1 - pow(a, k + 1)) - bb * (1 - a) * (1 - pow(bb, k + 1))) / (a - bb);
                worst = fmax(worst, fabs(dp_q30_to_double(out.cr_q30) - w * p));
            }
        }
        printf("\n    config %d: max |CR - w p(exact gains)| %.3g over %d replicas", variants[t], worst, cfg.replicas);
        CU_ASSERT(worst < 5e-4); /* the gains' 16 bits and the CR's truncated factor; Ts/(tau+Ts) is off by > 0.05 */
    }
}

/* The iteration counter saturates at UINT32_MAX (about 2.7 years at 50 Hz) rather than wrapping to 0. */
static void test_k_saturates(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    static cereb_box_t b;
    box_init(&b, &cfg);
    dp_cereb_out_t out;
    b.c.k = UINT32_MAX - 1u;
    dp_cereb_step(&b.c, 0, 0, &out);
    CU_ASSERT_EQUAL(b.c.k, UINT32_MAX);
    dp_cereb_step(&b.c, 0x1F, DP_Q30_ONE, &out);
    CU_ASSERT_EQUAL(b.c.k, UINT32_MAX);
    static uint8_t img[4096];
    size_t n = dp_cereb_save(&b.c, img, sizeof img);
    CU_ASSERT_FATAL(n > 16);
    CU_ASSERT_EQUAL((uint32_t)img[12] | (uint32_t)img[13] << 8 | (uint32_t)img[14] << 16 | (uint32_t)img[15] << 24,
                    UINT32_MAX);
}

/*
 * The host's tuned bases loop (x86-64: src/cereb/x86/cereb_bases_sse2.c, selected in the Makefile) against the
 * plain C (tests/support/cereb_bases_plain.c), bit for bit: the check the boards run (firmware/tuned_main.c).
 * On a host without a tuned loop both are the plain C and the check holds trivially.
 */
static void test_tuned_equals_plain(void)
{
    uint32_t saturations = 0;
    const uint32_t mismatches = dp_tuned_check(20000, &saturations);
    printf("\n    20000 cases, %u clamps, %u differences", (unsigned)saturations, (unsigned)mismatches);
    CU_ASSERT_EQUAL(mismatches, 0u);
    CU_ASSERT(saturations > 0u);
}

/* Determinism: the golden stream (the one the firmware runs too) hashes to the committed value. */
static void test_golden_hash(void)
{
    /* The firmware's const config is the host boundary's conversion of the default, field for field. */
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_cereb_config_t fc;
    CU_ASSERT_FATAL(dp_config_map_cereb(&cfg, &fc, NULL) == DP_OK);
    CU_ASSERT(memcmp(&fc, &dp_golden_cereb_config, sizeof fc) == 0);
    uint32_t h = dp_golden_cereb_hash(DP_GOLDEN_ITERATIONS);
    printf("\n    golden cerebellum hash over %d iterations: 0x%08x", DP_GOLDEN_ITERATIONS, (unsigned)h);
    CU_ASSERT_EQUAL(h, DP_GOLDEN_CEREB_HASH);
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("cereb", NULL, NULL);
    CU_add_test(s, "against the double reference, random input", test_reference_random);
    CU_add_test(s, "against the double reference, structured input", test_reference_structured);
    CU_add_test(s, "issue #22 sweep: k_noi, replicas, delta where the model amplifies", test_sensitive_sweep);
    CU_add_test(s, "basis step and impulse responses", test_basis_closed_form);
    CU_add_test(s, "delayed bank equals stored history", test_delayed_bank_equals_history);
    CU_add_test(s, "conditioning leads the US by the double model's lead, to the step", test_conditioning);
    CU_add_test(s, "equilibrium CR = US / k_noi", test_equilibrium);
    CU_add_test(s, "extinction, faster for larger k_noi", test_extinction);
    CU_add_test(s, "saturation at every limit", test_saturation);
    CU_add_test(s, "init and the host boundary reject bad configs", test_init_rejects);
    CU_add_test(s, "save, load, identical continuation", test_save_load);
    CU_add_test(s, "save image layout", test_save_layout);
    CU_add_test(s, "CS at each threshold and 1 LSB either side, against d < theta written here", test_cs_at_thresholds);
    CU_add_test(s, "a weight update crossing -w_max or +w_max is clamped there and counted",
                test_update_clamped_at_w_max);
    CU_add_test(s, "the error sees the CR exactly D iterations later (one step off fails)",
                test_error_sees_cr_exactly_d_later);
    CU_add_test(s, "filter gains 1 - exp(-Ts/tau), the exact gains computed here", test_gains_from_definition);
    CU_add_test(s, "the iteration counter k saturates at UINT32_MAX", test_k_saturates);
    CU_add_test(s, "the host's tuned bases loop equals the plain C, bit for bit", test_tuned_equals_plain);
    CU_add_test(s, "golden hash", test_golden_hash);
    return dp_cu_run();
}
