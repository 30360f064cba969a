/* Issue #22's error budget: the double model of the cerebellum with one of the core's quantisations at a time. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../tests/support/cereb_input.h" /* the sweep's input (tests/test_cereb.c) */

/*
 * model.md §2.1-2.3 in doubles, written out here (not the Eigen reference of the tests) so that each rounding
 * of the core (docs/fixed-point.md) can be switched on alone: the CR's largest deviation from the exact model
 * over a run is that quantity's share of the error budget. The input and the configs are the issue #22 sweep's
 * (tests/test_cereb.c): random CS/US, Ts 10 ms, τ_decay in [0.03, 0.8] s, τ_rise = 0.2 τ_decay, η 0.002.
 */

enum {
    Q_GAIN_U16 = 1 << 0,    /* issue #12: the filter gains rounded to U16 */
    Q_GAIN_Q31 = 1 << 1,    /* the gains rounded to Q31 */
    Q_CRF_Q16 = 1 << 2,     /* issue #12: the CR factor p rounded to Q16 */
    Q_CRF_Q24 = 1 << 3,     /* p rounded to Q24 */
    Q_ETA = 1 << 4,         /* η in Q31 */
    Q_KNOI = 1 << 5,        /* k_noi in Q30 */
    Q_GAIN_PROD = 1 << 6,   /* g = η e rounded to Q31 */
    Q_UPDATE = 1 << 7,      /* Δw = g p_{k-D} rounded to Q28 */
    Q_STAGE_FLOOR = 1 << 8, /* issue #12: each filter step floored (u to Q30, p to Q29) */
    Q_STAGE_ROUND = 1 << 9, /* each filter step rounded half up */
    Q_CR = 1 << 10,         /* CR rounded to Q30 */
    Q_ERROR = 1 << 11,      /* k_noi CR_{k-D} rounded to Q30, US in Q30 */
    Q_CS_ONE = 1 << 12,     /* the CS input 1 as 1 - 2^-31 */
};
#define Q_CORE                                                                                                         \
    (Q_GAIN_Q31 | Q_CRF_Q24 | Q_ETA | Q_KNOI | Q_GAIN_PROD | Q_UPDATE | Q_STAGE_ROUND | Q_CR | Q_ERROR | Q_CS_ONE)
#define Q_ISSUE12                                                                                                      \
    (Q_GAIN_U16 | Q_CRF_Q16 | Q_ETA | Q_KNOI | Q_GAIN_PROD | Q_UPDATE | Q_STAGE_FLOOR | Q_CR | Q_ERROR | Q_CS_ONE)

/* Extra fraction bits for g (Q31 + b) and Δw (Q28 + b): the last table, what a wider weight would buy. */
static int g_extra_bits, dw_extra_bits;

#define MAX_N 32
#define MAX_B (5 * MAX_N)
#define MAX_D 100
#define STEPS 12000

typedef struct {
    double k_noi, delta, eta, period, w_max;
    int n;
    double rel_eta, rel_knoi, rel_gain; /* relative perturbations (sensitivity) */
    uint32_t input_seed;                /* the random input's stream (0: the sweep's, 12345) */
} model_t;

static double rnd(double v, int f)
{
    return floor(ldexp(v, f) + 0.5) / ldexp(1.0, f);
}
static double flr(double v, int f)
{
    return floor(ldexp(v, f)) / ldexp(1.0, f);
}
static double stage(double x, double c, double in, int q, int f)
{
    const double d = c * (in - x);
    return x + (q & Q_STAGE_ROUND ? rnd(d, f) : q & Q_STAGE_FLOOR ? flr(d, f) : d);
}

/* One run of STEPS steps; the CR of each step into cr. */
static void run(const model_t *m, int q, double *cr_out)
{
    static double u[MAX_B], p[MAX_B], w[MAX_B], hist_p[MAX_D][MAX_B], hist_cr[MAX_D];
    const int n = m->n, N = 5 * n, D = (int)lround(m->delta / m->period);
    memset(u, 0, sizeof u);
    memset(p, 0, sizeof p);
    memset(w, 0, sizeof w);
    memset(hist_p, 0, sizeof hist_p);
    memset(hist_cr, 0, sizeof hist_cr);
    double cr_g[MAX_N], cd_g[MAX_N];
    for (int j = 0; j < n; ++j) {
        const double td = n == 1 ? 0.03 : 0.03 * pow(0.8 / 0.03, (double)j / (n - 1));
        cd_g[j] = -expm1(-m->period / td) * (1.0 + m->rel_gain);
        cr_g[j] = -expm1(-m->period / (0.2 * td)) * (1.0 + m->rel_gain);
        if (q & Q_GAIN_U16) {
            cr_g[j] = rnd(cr_g[j], 16);
            cd_g[j] = rnd(cd_g[j], 16);
        }
        if (q & Q_GAIN_Q31) {
            cr_g[j] = rnd(cr_g[j], 31);
            cd_g[j] = rnd(cd_g[j], 31);
        }
    }
    double eta = m->eta * (1.0 + m->rel_eta), k_noi = m->k_noi * (1.0 + m->rel_knoi);
    if (q & Q_ETA)
        eta = rnd(eta, 31);
    if (q & Q_KNOI)
        k_noi = rnd(k_noi, 30);
    const double one = q & Q_CS_ONE ? 1.0 - ldexp(1.0, -31) : 1.0;
    uint32_t s = m->input_seed ? m->input_seed : 12345u;
    uint8_t cs = 0;
    double us = 0;
    int pos = 0;
    for (long k = 0; k < STEPS; ++k) {
        dp_test_input_random(&s, &cs, &us);
        const double usq = q & Q_ERROR ? rnd(us, 30) : us;
        double acc = 0;
        for (int b = 0; b < N; ++b) {
            const int j = b % n;
            u[b] = stage(u[b], cr_g[j], (cs >> (b / n)) & 1u ? one : 0.0, q, 30);
            p[b] = stage(p[b], cd_g[j], u[b], q, 29);
            const double f = q & Q_CRF_Q16 ? rnd(p[b], 16) : q & Q_CRF_Q24 ? rnd(p[b], 24) : p[b];
            acc += w[b] * f;
        }
        double cr = acc < 0 ? 0 : acc > 1 ? 1 : acc;
        if (q & Q_CR)
            cr = rnd(cr, 30);
        const double *pd = D > 0 ? hist_p[pos] : p;
        double kc = k_noi * (D > 0 ? hist_cr[pos] : cr);
        if (q & Q_ERROR)
            kc = rnd(kc, 30);
        double g = eta * (usq - kc);
        if (q & Q_GAIN_PROD)
            g = rnd(g, 31 + g_extra_bits);
        for (int b = 0; b < N; ++b) {
            double dw = g * pd[b];
            if (q & Q_UPDATE)
                dw = rnd(dw, 28 + dw_extra_bits);
            w[b] = fmin(m->w_max, fmax(-m->w_max, w[b] + dw));
        }
        if (D > 0) {
            memcpy(hist_p[pos], p, (size_t)N * sizeof p[0]);
            hist_cr[pos] = cr;
            pos = pos + 1 == D ? 0 : pos + 1;
        }
        cr_out[k] = cr;
    }
}

static double max_dev(const double *a, const double *b)
{
    double m = 0;
    for (long k = 0; k < STEPS; ++k)
        m = fmax(m, fabs(a[k] - b[k]));
    return m;
}

int main(void)
{
    static const struct {
        double k_noi, delta;
        int n;
    } configs[] = {{1.5, 0.4, 12}, {1.9, 0.4, 12}, {1.5, 0.4, 20}, {1.9, 0.4, 20}, {1.0, 0.4, 12}, {0.5, 0.1, 5}};
    enum { NC = sizeof configs / sizeof configs[0] };
    static const struct {
        const char *name, *format;
        int q;
    } rows[] = {
        {"filter gains 1 − a, 1 − b (issue #12)", "U16", Q_GAIN_U16},
        {"filter gains 1 − a, 1 − b", "Q31", Q_GAIN_Q31},
        {"CR factor q = p (issue #12)", "Q16, rounded", Q_CRF_Q16},
        {"CR factor q = p", "Q24, rounded", Q_CRF_Q24},
        {"filter steps (issue #12)", "Q30 / Q29, floor", Q_STAGE_FLOOR},
        {"filter steps", "Q30 / Q29, rounded", Q_STAGE_ROUND},
        {"η", "Q31", Q_ETA},
        {"k_noi", "Q30", Q_KNOI},
        {"US, k_noi CR_{k−D}", "Q30, rounded", Q_ERROR},
        {"learning gain g = η e", "Q31, rounded", Q_GAIN_PROD},
        {"weight update Δw = g p_{k−D}", "Q28, rounded", Q_UPDATE},
        {"CR", "Q30, rounded", Q_CR},
        {"CS input 1", "1 − 2^−31", Q_CS_ONE},
        {"**all of issue #12's arithmetic**", "", Q_ISSUE12},
        {"**all of the core's arithmetic**", "", Q_CORE},
    };
    static double base[NC][STEPS], out[STEPS];
    model_t m[NC];
    for (int c = 0; c < NC; ++c) {
        m[c] = (model_t){configs[c].k_noi, configs[c].delta, 0.002, 0.01, 1.0, configs[c].n, 0, 0, 0, 0};
        run(&m[c], 0, base[c]);
    }
    printf("Sensitivity of the double model (max |ΔCR| over %d steps for a relative change ε of one parameter):\n\n",
           STEPS);
    printf("| k_noi, n, δ | η, ε = 1e-5 | η, ε = 1e-7 | k_noi, ε = 1e-7 | all gains, ε = 1e-7 | amplification (η) |\n");
    printf("|---|---|---|---|---|---|\n");
    for (int c = 0; c < NC; ++c) {
        double r[4];
        const double eps[4] = {1e-5, 1e-7, 1e-7, 1e-7};
        for (int t = 0; t < 4; ++t) {
            model_t x = m[c];
            if (t < 2)
                x.rel_eta = eps[t];
            else if (t == 2)
                x.rel_knoi = eps[t];
            else
                x.rel_gain = eps[t];
            run(&x, 0, out);
            r[t] = max_dev(out, base[c]);
        }
        printf("| %.1f, %d, %.1f s | %.2g | %.2g | %.2g | %.2g | %.0f |\n", configs[c].k_noi, configs[c].n,
               configs[c].delta, r[0], r[1], r[2], r[3], r[1] / 1e-7);
    }
    printf("\nError budget (max |ΔCR| against the exact double model, one quantisation at a time):\n\n| quantity | "
           "format |");
    for (int c = 0; c < NC; ++c)
        printf(" %.1f, %d, %.1f s |", configs[c].k_noi, configs[c].n, configs[c].delta);
    printf("\n|---|---|");
    for (int c = 0; c < NC; ++c)
        printf("---|");
    printf("\n");
    for (size_t r = 0; r < sizeof rows / sizeof rows[0]; ++r) {
        printf("| %s | %s |", rows[r].name, rows[r].format);
        for (int c = 0; c < NC; ++c) {
            run(&m[c], rows[r].q, out);
            printf(" %.2g |", max_dev(out, base[c]));
        }
        printf("\n");
    }
    /*
     * What a wider weight would buy where the model amplifies most: g and Δw with b more fraction bits, each
     * alone and both with the rest of the core's arithmetic. The response is not monotonic in b (the model is
     * on a knife edge there: a different rounding pattern, not a smaller one, decides the largest deviation).
     */
    printf("\nExtra fraction bits b for g = η e (Q31 + b) and Δw (Q28 + b), max |ΔCR| (the core's other roundings "
           "in the last column):\n\n| b | 1.9, 12, 0.4 s: g alone | Δw alone | 1.9, 20, 0.4 s: g alone | Δw alone | "
           "g, Δw and the rest |\n|---|---|---|---|---|---|\n");
    for (int b = 0; b <= 12; ++b) {
        double r[5];
        int k = 0;
        for (int c = 1; c <= 3; c += 2) {
            g_extra_bits = b, dw_extra_bits = 0;
            run(&m[c], Q_GAIN_PROD, out);
            r[k++] = max_dev(out, base[c]);
            g_extra_bits = 0, dw_extra_bits = b;
            run(&m[c], Q_UPDATE, out);
            r[k++] = max_dev(out, base[c]);
        }
        g_extra_bits = dw_extra_bits = b;
        run(&m[3], Q_CORE, out);
        r[k++] = max_dev(out, base[3]);
        g_extra_bits = dw_extra_bits = 0;
        printf("| %d | %.2g | %.2g | %.2g | %.2g | %.2g |\n", b, r[0], r[1], r[2], r[3], r[4]);
    }
    /*
     * The same config on other random inputs (the input's seed; 12345 is the sweep's): how much the double model
     * amplifies a relative change of η depends on the input, by two orders of magnitude, and so does what any
     * fixed-point width can hold.
     */
    printf("\nk_noi 1.9, 20 replicas, δ 0.4 s on other inputs: the double model's max |ΔCR| for η (1 + ε), and the "
           "core's arithmetic with b more bits in g and Δw:\n\n| input seed | ε = 1e-8 | ε = 1e-10 | amplification | "
           "core (b = 0) | b = 3 | b = 5 |\n|---|---|---|---|---|---|---|\n");
    static const uint32_t seeds[] = {12345u, 1u, 777u, 4242u, 31337u, 99991u};
    for (size_t i = 0; i < sizeof seeds / sizeof seeds[0]; ++i) {
        model_t x = m[3];
        x.input_seed = seeds[i];
        static double ref[STEPS];
        run(&x, 0, ref);
        double r[5];
        const double eps[2] = {1e-8, 1e-10};
        for (int t = 0; t < 2; ++t) {
            model_t y = x;
            y.rel_eta = eps[t];
            run(&y, 0, out);
            r[t] = max_dev(out, ref);
        }
        const int bits[3] = {0, 3, 5};
        for (int t = 0; t < 3; ++t) {
            g_extra_bits = dw_extra_bits = bits[t];
            run(&x, Q_CORE, out);
            r[2 + t] = max_dev(out, ref);
        }
        g_extra_bits = dw_extra_bits = 0;
        printf("| %u | %.2g | %.2g | %.0f | %.2g | %.2g | %.2g |\n", seeds[i], r[0], r[1], r[1] / 1e-10, r[2], r[3],
               r[4]);
    }
    return 0;
}
