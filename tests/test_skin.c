/* CUnit suite of the forearm skin: the simulated readings, the fixed-point decoder against a double reference. */
#include <CUnit/CUnit.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dacpaint/skin.h"
#include "dacpaint/skin_sim.h"
#include "support/cu_run.h"
#include "support/golden_skin.h"

#define TWO_PI 6.283185307179586

/* The decoder in doubles, from the same frame and the same Q12 module vectors. */
typedef struct {
    double us, dir_turn, conf;
    double moment; /* the larger component of M, |.| */
    unsigned n;
} ref_out_t;

static ref_out_t ref_decode(const dp_skin_config_t *c, const dp_skin_frame_t *f, double forearm_turn)
{
    ref_out_t r = {0, 0, 0, 0, 0};
    double t = 0, va = 0, vl = 0, sva = 0, svl = 0;
    for (unsigned m = 0; m < DP_SKIN_N_MODULES; ++m) {
        double s = 0;
        for (unsigned j = 0; j < DP_SKIN_MODULE_POINTS; ++j)
            if (dp_skin_is_taxel(m * DP_SKIN_MODULE_POINTS + j))
                s += dp_skin_frame_get(f, m * DP_SKIN_MODULE_POINTS + j);
        if (s < c->active_min)
            continue;
        const double a = dp_skin_module_q12[m][0] / 4096.0, l = dp_skin_module_q12[m][1] / 4096.0;
        r.n++;
        t += s;
        va += a;
        vl += l;
        sva += s * a;
        svl += s * l;
    }
    if (r.n == 0)
        return r;
    r.us = fmin(1.0, t * c->us_gain_q30 / 1073741824.0);
    const double ma = t * va - r.n * sva, ml = t * vl - r.n * svl;
    r.dir_turn = fmod(forearm_turn + atan2(ml, ma) / TWO_PI + 2.0, 1.0);
    r.conf = fmin(hypot(ma, ml) / (r.n * t), 32767.0 / 32768.0);
    r.moment = fmax(fabs(ma), fabs(ml)) * 4096.0;
    return r;
}

static double turn_diff(double a, double b)
{
    double d = fmod(a - b + 2.5, 1.0) - 0.5;
    return fabs(d);
}

/* The golden stream against the reference: direction, confidence and US within their LSB bounds. */
static void test_decoder_reference(void)
{
    static dp_skin_frame_t frame;
    uint32_t rng = 2463534242u;
    double e_dir = 0, e_conf = 0, e_us = 0;
    unsigned checked = 0, wide = 0; /* wide: frames whose moment needs more than 32 bits (the decoder's 2^-6 path) */
    for (unsigned f = 0; f < DP_GOLDEN_SKIN_FRAMES; ++f) {
        uint32_t turn;
        dp_golden_skin_frame(f, &rng, &frame, &turn);
        dp_skin_out_t o;
        dp_skin_decode(&dp_golden_skin_config, &frame, turn, &o);
        const ref_out_t r = ref_decode(&dp_golden_skin_config, &frame, turn / 4294967296.0);
        CU_ASSERT_EQUAL(o.n_active, r.n);
        e_us = fmax(e_us, fabs(o.us_q30 / 1073741824.0 - r.us));
        e_conf = fmax(e_conf, fabs(o.conf_q15 / 32768.0 - r.conf));
        if (r.n > 0 && r.conf > 1e-3) {
            e_dir = fmax(e_dir, turn_diff(o.dir_turn / 4294967296.0, r.dir_turn));
            ++checked;
        }
        wide += r.moment >= 2147483648.0;
        CU_ASSERT_EQUAL(o.confident, (uint8_t)(o.conf_q15 >= dp_golden_skin_config.conf_min_q15 &&
                                               o.n_active >= dp_golden_skin_config.modules_min));
    }
    printf("\n    skin decoder vs double: direction %.3g turn, confidence %.3g, US %.3g over %u frames (%u with "
           "|M| >= 2^31)\n",
           e_dir, e_conf, e_us, checked, wide);
    CU_ASSERT(checked >= DP_GOLDEN_SKIN_FRAMES / 2);
    CU_ASSERT(wide >= DP_GOLDEN_SKIN_FRAMES / 16);
    /* docs/skin.md, "The decoder's arithmetic": the chords of 1/d (1.2e-6 turn) and of atan (7.9e-7 turn) */
    CU_ASSERT(e_dir < 2.5e-6);
    /* truncated to Q15 (< 1 LSB), the chords of 1/d and sqrt(1 + r^2) (relative 1.53e-5 + 7.6e-6: < 1 LSB) */
    CU_ASSERT(e_conf <= 2.0 / 32768);
    CU_ASSERT(e_us <= 1.0 / 1073741824.0 + 1e-12);
}

static void test_golden_hash(void)
{
    const uint32_t h = dp_golden_skin_hash(DP_GOLDEN_SKIN_FRAMES);
    printf("\n    skin golden hash 0x%08x\n", (unsigned)h);
    CU_ASSERT_EQUAL(h, DP_GOLDEN_SKIN_HASH);
}

/* The committed Q12 table is the layout's: module means of the contact vectors, whitened, rounded. */
static void test_geometry_table(void)
{
    double v[DP_SKIN_N_MODULES][2], mean[2] = {0, 0};
    for (unsigned m = 0; m < DP_SKIN_N_MODULES; ++m) {
        v[m][0] = v[m][1] = 0;
        for (unsigned j = 0; j < DP_SKIN_MODULE_POINTS; ++j) {
            const unsigned i = m * DP_SKIN_MODULE_POINTS + j;
            if (!dp_skin_is_taxel(i))
                continue;
            double c[2];
            dp_skin_contact_vector(i, c);
            v[m][0] += c[0] / 10;
            v[m][1] += c[1] / 10;
        }
        mean[0] += v[m][0] / DP_SKIN_N_MODULES;
        mean[1] += v[m][1] / DP_SKIN_N_MODULES;
    }
    double caa = 0, cal = 0, cll = 0;
    for (unsigned m = 0; m < DP_SKIN_N_MODULES; ++m) {
        caa += (v[m][0] - mean[0]) * (v[m][0] - mean[0]) / DP_SKIN_N_MODULES;
        cal += (v[m][0] - mean[0]) * (v[m][1] - mean[1]) / DP_SKIN_N_MODULES;
        cll += (v[m][1] - mean[1]) * (v[m][1] - mean[1]) / DP_SKIN_N_MODULES;
    }
    const double det = caa * cll - cal * cal;
    for (unsigned m = 0; m < DP_SKIN_N_MODULES; ++m) {
        const double wa = (cll * v[m][0] - cal * v[m][1]) / det, wl = (-cal * v[m][0] + caa * v[m][1]) / det;
        CU_ASSERT(fabs(wa * 4096 - dp_skin_module_q12[m][0]) <= 1.0);
        CU_ASSERT(fabs(wl * 4096 - dp_skin_module_q12[m][1]) <= 1.0);
    }
}

/* The layout: 24 modules of 10 taxels on two patches, 7 cm along the forearm. */
static void test_layout(void)
{
    unsigned taxels = 0;
    for (unsigned i = 0; i < DP_SKIN_N_POINTS; ++i) {
        if (!dp_skin_is_taxel(i)) {
            CU_ASSERT(dp_skin_layout[i].axial_m == 0.0);
            continue;
        }
        ++taxels;
        CU_ASSERT(dp_skin_layout[i].axial_m > 0.02 && dp_skin_layout[i].axial_m < 0.10);
    }
    CU_ASSERT_EQUAL(taxels, DP_SKIN_N_TAXELS);
    CU_ASSERT(fabs(2 * dp_skin_axial_half_m - 0.0706) < 1e-3);
}

static dp_skin_config_t default_decoder(const dp_skin_def_t *d)
{
    dp_skin_config_t c;
    CU_ASSERT_FATAL(dp_skin_decoder_config(d, 0.15, &c) == DP_OK);
    return c;
}

/* At rest the readings sit at about 235 and the compensated values at 0: no contact decoded. */
static void test_rest(void)
{
    dp_skin_def_t d;
    dp_skin_def_default(&d);
    dp_rng_t rng;
    dp_rng_seed(&rng, 7, DP_RNG_STREAM_SKIN);
    static dp_skin_sim_t s;
    CU_ASSERT_FATAL(dp_skin_sim_init(&s, &d, &rng) == DP_OK);
    const dp_skin_config_t c = default_decoder(&d);
    double raw_sum = 0;
    unsigned contacts = 0;
    for (int k = 0; k < 500; ++k) {
        dp_skin_sim_step(&s, 0.0, 0, 0.0);
        dp_skin_out_t o;
        dp_skin_decode(&c, &s.comp, 0, &o);
        contacts += o.n_active;
        CU_ASSERT_EQUAL(o.us_q30, 0);
        for (unsigned i = 0; i < DP_SKIN_N_POINTS; ++i)
            raw_sum += s.raw[i];
    }
    CU_ASSERT_EQUAL(contacts, 0);
    CU_ASSERT(fabs(raw_sum / (500.0 * DP_SKIN_N_POINTS) - 235.0) < 0.1);
}

/* A squeeze of strength g decodes as US ~ g; a push toward psi decodes as psi, with a confidence ~ β. */
static void test_squeeze_and_push(void)
{
    dp_skin_def_t d;
    dp_skin_def_default(&d);
    dp_rng_t rng;
    dp_rng_seed(&rng, 3, DP_RNG_STREAM_SKIN);
    static dp_skin_sim_t s;
    CU_ASSERT_FATAL(dp_skin_sim_init(&s, &d, &rng) == DP_OK);
    const dp_skin_config_t c = default_decoder(&d);
    double worst_dir = 0, worst_us = 0, min_conf = 1, max_conf = 0;
    for (int k = 0; k < 64; ++k) {
        const double g = 0.5 + 0.5 * (k % 5) / 4.0, psi = TWO_PI * k / 64.0;
        const uint32_t forearm = (uint32_t)(k * 0x0b000000u);
        dp_skin_sim_step(&s, g, 1, psi);
        dp_skin_out_t o;
        dp_skin_decode(&c, &s.comp, forearm, &o);
        worst_us = fmax(worst_us, fabs(o.us_q30 / 1073741824.0 - g));
        const double want = fmod(forearm / 4294967296.0 + psi / TWO_PI, 1.0);
        worst_dir = fmax(worst_dir, turn_diff(o.dir_turn / 4294967296.0, want));
        min_conf = fmin(min_conf, o.conf_q15 / 32768.0);
        max_conf = fmax(max_conf, o.conf_q15 / 32768.0);
        CU_ASSERT(o.confident);
    }
    /* and a squeeze alone: no confident direction */
    unsigned confident = 0;
    for (int k = 0; k < 64; ++k) {
        dp_skin_sim_step(&s, 0.9, 0, 0.0);
        dp_skin_out_t o;
        dp_skin_decode(&c, &s.comp, 0, &o);
        confident += o.confident;
        CU_ASSERT(fabs(o.us_q30 / 1073741824.0 - 0.9) < 0.06);
    }
    printf("\n    push decoded within %.2f deg, US within %.3f, confidence %.2f..%.2f; squeeze alone: %u/64 "
           "confident\n",
           360 * worst_dir, worst_us, min_conf, max_conf, confident);
    CU_ASSERT(360 * worst_dir < 6.0);
    CU_ASSERT(worst_us < 0.06);
    CU_ASSERT(min_conf > 0.3 && max_conf < 0.7);
    CU_ASSERT_EQUAL(confident, 0);
}

/* Dead taxels and drift: the direction survives 10 % dead taxels, the compensation a drift of 2 units/s. */
static void test_dead_and_drift(void)
{
    dp_skin_def_t d;
    dp_skin_def_default(&d);
    d.dead = 0.1;
    d.drift = -2.0; /* readings fall: uncompensated, this would look like pressure */
    dp_rng_t rng;
    dp_rng_seed(&rng, 5, DP_RNG_STREAM_SKIN);
    static dp_skin_sim_t s;
    CU_ASSERT_FATAL(dp_skin_sim_init(&s, &d, &rng) == DP_OK);
    unsigned dead = 0;
    for (unsigned i = 0; i < DP_SKIN_N_POINTS; ++i)
        dead += s.dead[i];
    CU_ASSERT(dead > 10 && dead < 40);
    const dp_skin_config_t c = default_decoder(&d);
    unsigned contacts = 0;
    for (int k = 0; k < 3000; ++k) { /* 60 s untouched: 120 raw units of drift */
        dp_skin_sim_step(&s, 0.0, 0, 0.0);
        dp_skin_out_t o;
        dp_skin_decode(&c, &s.comp, 0, &o);
        contacts += o.n_active > 0;
    }
    CU_ASSERT(contacts < 30);
    double worst = 0;
    for (int k = 0; k < 32; ++k) {
        const double psi = TWO_PI * k / 32.0;
        dp_skin_sim_step(&s, 0.9, 1, psi);
        dp_skin_out_t o;
        dp_skin_decode(&c, &s.comp, 0, &o);
        worst = fmax(worst, turn_diff(o.dir_turn / 4294967296.0, psi / TWO_PI));
    }
    printf("\n    10 %% dead, 60 s of drift: %u contact frames at rest, push within %.1f deg\n", contacts, 360 * worst);
    CU_ASSERT(360 * worst < 20.0);

    /* Without the compensation's tracking the same drift does read as contact. */
    d.track_rate = 0.0;
    dp_rng_seed(&rng, 5, DP_RNG_STREAM_SKIN);
    CU_ASSERT_FATAL(dp_skin_sim_init(&s, &d, &rng) == DP_OK);
    contacts = 0;
    for (int k = 0; k < 3000; ++k) {
        dp_skin_sim_step(&s, 0.0, 0, 0.0);
        dp_skin_out_t o;
        dp_skin_decode(&c, &s.comp, 0, &o);
        contacts += o.n_active > 0;
    }
    CU_ASSERT(contacts > 1000);
}

static void test_ranges(void)
{
    dp_skin_config_t c = dp_golden_skin_config;
    CU_ASSERT_EQUAL(dp_skin_config_check(&c), DP_OK);
    c.active_min = 0;
    CU_ASSERT_EQUAL(dp_skin_config_check(&c), DP_E_RANGE);
    c = dp_golden_skin_config;
    c.modules_min = DP_SKIN_N_MODULES + 1;
    CU_ASSERT_EQUAL(dp_skin_config_check(&c), DP_E_RANGE);
    c = dp_golden_skin_config;
    c.us_gain_q30 = 0;
    CU_ASSERT_EQUAL(dp_skin_config_check(&c), DP_E_RANGE);
    dp_skin_def_t d;
    dp_skin_def_default(&d);
    CU_ASSERT_EQUAL(dp_skin_def_check(&d), DP_OK);
    d.noise = NAN;
    CU_ASSERT_EQUAL(dp_skin_def_check(&d), DP_E_NOTFINITE);
    dp_skin_def_default(&d);
    d.dead = 1.5;
    CU_ASSERT_EQUAL(dp_skin_def_check(&d), DP_E_RANGE);
    dp_skin_def_default(&d);
    dp_skin_config_t dc;
    CU_ASSERT_EQUAL(dp_skin_decoder_config(&d, 1.5, &dc), DP_E_RANGE);
    /* the default mapping is the golden stream's config */
    CU_ASSERT_EQUAL(dp_skin_decoder_config(&d, 0.15, &dc), DP_OK);
    CU_ASSERT(
        dc.active_min == dp_golden_skin_config.active_min && dc.us_gain_q30 == dp_golden_skin_config.us_gain_q30 &&
        dc.conf_min_q15 == dp_golden_skin_config.conf_min_q15 && dc.modules_min == dp_golden_skin_config.modules_min);
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("skin", NULL, NULL);
    if (!s)
        return 1;
    CU_add_test(s, "layout: the iCub forearm's 24 modules", test_layout);
    CU_add_test(s, "decoder: the Q12 table is the layout's", test_geometry_table);
    CU_add_test(s, "decoder: against the double reference", test_decoder_reference);
    CU_add_test(s, "decoder: golden hash", test_golden_hash);
    CU_add_test(s, "skin at rest: no contact", test_rest);
    CU_add_test(s, "squeeze and push decoded", test_squeeze_and_push);
    CU_add_test(s, "dead taxels and drift", test_dead_and_drift);
    CU_add_test(s, "ranges", test_ranges);
    return dp_cu_run();
}
