/* CUnit suite of the contextual layer: its rules, its saved state, its config, and the targets in closed loop. */
#include <CUnit/CUnit.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/context.h"
#include "dacpaint/experiment.h"
#include "dacpaint/render.h"
#include "support/cu_run.h"
#include "support/golden.h"
#include "support/golden_context.h"
#include "support/run_cmd.h"
#include "support/tmpdir.h"

#define US_Q30 966367642 /* 0.9 */

/* A cerebellum of the golden config with a layer of absence `absence` joined, outside any controller. */
typedef struct {
    dp_cereb_t c;
    dp_cereb_storage_t cm;
    dp_context_t x;
    dp_context_storage_t xm;
} rig_t;

static void rig_init(rig_t *r, uint32_t absence)
{
    memset(r, 0, sizeof *r);
    CU_ASSERT_FATAL(dp_cereb_init(&r->c, &dp_golden_cereb_config, dp_cereb_storage_mem(&r->cm)) == DP_OK);
    const dp_context_config_t xc = {absence, 0};
    CU_ASSERT_FATAL(dp_context_init(&r->x, &xc, dp_context_storage_mem(&r->xm), &r->c) == DP_OK);
}

static unsigned n_basis(const rig_t *r)
{
    return DP_CEREB_N_CS * r->c.cfg.n_replicas;
}

static void set_weights(rig_t *r, int32_t base)
{
    for (unsigned b = 0; b < n_basis(r); ++b)
        r->cm.basis[b].w = base + (int32_t)b * 1000;
}

static int weights_are(const rig_t *r, int32_t base)
{
    for (unsigned b = 0; b < n_basis(r); ++b)
        if (r->cm.basis[b].w != base + (int32_t)b * 1000)
            return 0;
    return 1;
}

static int ltm_is(const rig_t *r, int32_t base)
{
    for (unsigned b = 0; b < n_basis(r); ++b)
        if (r->xm.w[b] != base + (int32_t)b * 1000)
            return 0;
    return 1;
}

static void test_init_rejects(void)
{
    rig_t r;
    rig_init(&r, 10);
    dp_context_t x;
    dp_context_config_t bad = {0};
    CU_ASSERT_EQUAL(dp_context_init(&x, &bad, dp_context_storage_mem(&r.xm), &r.c), DP_E_RANGE);
    bad.absence_iterations = ((uint32_t)1 << 31) + 1u;
    CU_ASSERT_EQUAL(dp_context_init(&x, &bad, dp_context_storage_mem(&r.xm), &r.c), DP_E_RANGE);
    const dp_context_config_t ok = {1, 0};
    dp_context_mem_t small = {r.xm.w, r.xm.onset, n_basis(&r) - 1u}, none = {NULL, r.xm.onset, DP_CEREB_MAX_BASES},
                     no_onset = {r.xm.w, NULL, DP_CEREB_MAX_BASES};
    CU_ASSERT_EQUAL(dp_context_init(&x, &ok, small, &r.c), DP_E_CAPACITY);
    CU_ASSERT_EQUAL(dp_context_init(&x, &ok, none, &r.c), DP_E_CAPACITY);
    CU_ASSERT_EQUAL(dp_context_init(&x, &ok, no_onset, &r.c), DP_E_CAPACITY);
    dp_context_mem_t exact = {r.xm.w, r.xm.onset, n_basis(&r)};
    CU_ASSERT_EQUAL(dp_context_init(&x, &ok, exact, &r.c), DP_OK);
    CU_ASSERT_EQUAL(x.has_memory, 0);
    CU_ASSERT_EQUAL(x.absent, 0);
}

/* The end of an episode, and only that, stores the midpoint of the weights at its onset and at its end. */
static void test_consolidation(void)
{
    rig_t r;
    rig_init(&r, 100);
    set_weights(&r, 5000);
    for (int k = 0; k < 50; ++k)
        dp_context_step(&r.x, &r.c, 0); /* no episode yet: nothing to store */
    CU_ASSERT_EQUAL(r.x.has_memory, 0);
    CU_ASSERT_EQUAL(r.x.stats.consolidations, 0);
    dp_context_step(&r.x, &r.c, US_Q30);
    set_weights(&r, 7000); /* the episode's learning */
    dp_context_step(&r.x, &r.c, US_Q30);
    CU_ASSERT_EQUAL(r.x.has_memory, 0); /* still in the episode */
    dp_context_step(&r.x, &r.c, 0);
    CU_ASSERT_EQUAL(r.x.has_memory, 1);
    CU_ASSERT_EQUAL(r.x.stats.consolidations, 1);
    CU_ASSERT(ltm_is(&r, 6000)); /* onset 5000 + 1000 b, end 7000 + 1000 b */
    set_weights(&r, -3000);      /* extinction after the episode does not reach the memory */
    dp_context_step(&r.x, &r.c, 0);
    CU_ASSERT(ltm_is(&r, 6000));
    CU_ASSERT(weights_are(&r, -3000)); /* and the layer does not touch the weights before an absence */
    CU_ASSERT_EQUAL(r.c.learning, 1);
}

/* The midpoint is floor((a + b) / 2) over the whole int32 range of weights, negative halves included. */
static void test_midpoint(void)
{
    static const int32_t cases[][3] = {{-3, 0, -2},
                                       {3, 0, 1},
                                       {-1, -2, -2},
                                       {INT32_MAX, INT32_MAX, INT32_MAX},
                                       {-INT32_MAX, -INT32_MAX, -INT32_MAX},
                                       {INT32_MAX, -INT32_MAX, 0},
                                       {-INT32_MAX, 1 - INT32_MAX, -INT32_MAX},
                                       {INT32_MAX, INT32_MAX - 1, INT32_MAX - 1},
                                       {268435456, -268435455, 0}};
    for (unsigned i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        rig_t r;
        rig_init(&r, 100);
        for (unsigned b = 0; b < n_basis(&r); ++b)
            r.cm.basis[b].w = cases[i][0];
        dp_context_step(&r.x, &r.c, US_Q30);
        for (unsigned b = 0; b < n_basis(&r); ++b)
            r.cm.basis[b].w = cases[i][1];
        dp_context_step(&r.x, &r.c, 0);
        CU_ASSERT_EQUAL(r.xm.w[0], cases[i][2]);
        CU_ASSERT_EQUAL(r.xm.w[n_basis(&r) - 1u], cases[i][2]);
    }
}

/* absence_iterations quiet steps after the last US: retrieval and gating, exactly then. */
static void test_absence_retrieves_and_gates(void)
{
    const uint32_t A = 30;
    rig_t r;
    rig_init(&r, A);
    set_weights(&r, 9000);
    dp_context_step(&r.x, &r.c, US_Q30);
    dp_context_step(&r.x, &r.c, 0); /* consolidated; the first quiet step */
    set_weights(&r, 1000);
    for (uint32_t k = 1; k < A - 1u; ++k)
        dp_context_step(&r.x, &r.c, 0);
    CU_ASSERT_EQUAL(r.x.absent, 0);
    CU_ASSERT(weights_are(&r, 1000));
    CU_ASSERT_EQUAL(r.x.recall, 0);
    dp_context_step(&r.x, &r.c, 0); /* the A-th quiet step */
    CU_ASSERT_EQUAL(r.x.recall, 1);
    CU_ASSERT_EQUAL(r.x.absent, 1);
    CU_ASSERT_EQUAL(r.x.stats.retrievals, 1);
    CU_ASSERT(weights_are(&r, 9000));
    CU_ASSERT_EQUAL(r.c.learning, 0);
    for (int k = 0; k < 1000; ++k)
        dp_context_step(&r.x, &r.c, 0);
    CU_ASSERT_EQUAL(r.x.recall, 0);           /* one step only */
    CU_ASSERT_EQUAL(r.x.stats.retrievals, 1); /* one retrieval per absence */
    CU_ASSERT_EQUAL(r.x.stats.gated, 1001);
    CU_ASSERT_EQUAL(r.c.learning, 0);

    /* Without a memory there is nothing to hold: a layer that never saw an episode gates nothing. */
    rig_t e;
    rig_init(&e, 5);
    for (int k = 0; k < 100; ++k)
        dp_context_step(&e.x, &e.c, 0);
    CU_ASSERT_EQUAL(e.x.absent, 0);
    CU_ASSERT_EQUAL(e.c.learning, 1);
}

/*
 * reset: keep_memory = 0 empties the LTM (an absence then retrieves nothing and gates nothing); keep_memory = 1
 * keeps it (the next absence retrieves it). Either way the stats start again and the teacher counts as present.
 */
static void test_reset(void)
{
    for (int keep = 0; keep <= 1; ++keep) {
        rig_t r;
        rig_init(&r, 10);
        set_weights(&r, 8000);
        dp_context_step(&r.x, &r.c, US_Q30);
        for (int k = 0; k < 20; ++k) /* consolidated, then absent: gated */
            dp_context_step(&r.x, &r.c, 0);
        CU_ASSERT_EQUAL_FATAL(r.x.absent, 1);
        CU_ASSERT(ltm_is(&r, 8000));
        r.c.learning = 1; /* the cerebellum's own flag for the new run; reset does not touch it */
        dp_context_reset(&r.x, keep);
        CU_ASSERT_EQUAL(r.x.absent, 0);
        CU_ASSERT_EQUAL(r.x.quiet, 0u);
        CU_ASSERT_EQUAL(r.x.has_memory, keep);
        long nonzero = 0;
        for (unsigned b = 0; b < n_basis(&r); ++b)
            nonzero += r.xm.w[b] != 0;
        CU_ASSERT(keep ? ltm_is(&r, 8000) : nonzero == 0);
        CU_ASSERT_EQUAL(r.x.stats.consolidations, 0u);
        CU_ASSERT_EQUAL(r.x.stats.retrievals, 0u);
        CU_ASSERT_EQUAL(r.x.stats.gated, 0u);
        CU_ASSERT_EQUAL(r.c.learning, 1);
        /* The new run: no US for longer than the absence. Only a kept memory is retrieved and gates. */
        set_weights(&r, -500);
        for (int k = 0; k < 20; ++k)
            dp_context_step(&r.x, &r.c, 0);
        CU_ASSERT_EQUAL(r.x.absent, keep);
        CU_ASSERT_EQUAL(r.x.stats.retrievals, (uint32_t)keep);
        CU_ASSERT(keep ? weights_are(&r, 8000) : weights_are(&r, -500));
        CU_ASSERT_EQUAL(r.c.learning, keep ? 0 : 1);
    }
}

/* The counters that grow with time saturate at UINT32_MAX instead of wrapping: quiet (no absence detected
 * anew, no second retrieval) and gated. */
static void test_counters_saturate(void)
{
    rig_t r;
    rig_init(&r, 10);
    set_weights(&r, 3000);
    dp_context_step(&r.x, &r.c, US_Q30);
    for (int k = 0; k < 20; ++k)
        dp_context_step(&r.x, &r.c, 0);
    CU_ASSERT_EQUAL_FATAL(r.x.absent, 1);
    r.x.quiet = UINT32_MAX - 1u;
    r.x.stats.gated = UINT32_MAX - 1u;
    for (int k = 0; k < 3; ++k)
        dp_context_step(&r.x, &r.c, 0);
    CU_ASSERT_EQUAL(r.x.quiet, UINT32_MAX);
    CU_ASSERT_EQUAL(r.x.stats.gated, UINT32_MAX);
    CU_ASSERT_EQUAL(r.x.stats.retrievals, 1u);
    CU_ASSERT_EQUAL(r.x.absent, 1);
    /* A quiet count at its limit, the teacher taken as present: the absence is still detected (not after a wrap). */
    rig_t q;
    rig_init(&q, 10);
    set_weights(&q, 3000);
    dp_context_step(&q.x, &q.c, US_Q30);
    dp_context_step(&q.x, &q.c, 0);
    q.x.quiet = UINT32_MAX;
    dp_context_step(&q.x, &q.c, 0);
    CU_ASSERT_EQUAL(q.x.quiet, UINT32_MAX);
    CU_ASSERT_EQUAL(q.x.absent, 1);
}

/* A US during an absence gives the cerebellum its own learning flag back; the next episode re-consolidates. */
static void test_yield(void)
{
    for (uint8_t own = 0; own <= 1; ++own) {
        rig_t r;
        rig_init(&r, 10);
        r.c.learning = own;
        set_weights(&r, 4000);
        dp_context_step(&r.x, &r.c, US_Q30);
        for (int k = 0; k < 20; ++k)
            dp_context_step(&r.x, &r.c, 0);
        CU_ASSERT_EQUAL(r.x.absent, 1);
        CU_ASSERT_EQUAL(r.c.learning, 0);
        dp_context_step(&r.x, &r.c, 1); /* the smallest US counts */
        CU_ASSERT_EQUAL(r.x.absent, 0);
        CU_ASSERT_EQUAL(r.x.stats.yields, 1);
        CU_ASSERT_EQUAL(r.c.learning, own);
        set_weights(&r, -2000); /* what the new teaching taught, from the retrieved 4000 at its onset */
        dp_context_step(&r.x, &r.c, 0);
        CU_ASSERT(ltm_is(&r, 1000));
        CU_ASSERT_EQUAL(r.x.stats.consolidations, 2);
    }
}

/* In the controller, the retrieval's step sends the pen home from wherever it strayed, whatever the CR. */
static void test_recall_goes_home(void)
{
    static dp_golden_context_box_t b;
    CU_ASSERT_FATAL(dp_golden_context_init(&b) == DP_OK);
    b.context.has_memory = 1; /* a memory of zero weights: CR = 0, only the recall can send the pen home */
    b.context.quiet = DP_GOLDEN_CONTEXT_ABSENCE - 1u;
    const int32_t far = 2000000; /* 0.12 m, Q24: beyond the square and every CS threshold */
    dp_ctrl_in_t in = {{far, -far / 2}, far, 0, {0, 0, 0}, 0, 0};
    dp_ctrl_out_t out;
    dp_ctrl_step(&b.box.ctrl, &in, &out);
    CU_ASSERT_EQUAL(b.context.stats.retrievals, 1);
    CU_ASSERT_EQUAL(out.cr_q30, 0);
    CU_ASSERT_EQUAL(out.h_q30, DP_Q30_ONE);
    CU_ASSERT_EQUAL(out.mode, DP_RX_HOME);
    CU_ASSERT_EQUAL(out.new_target, 1);
    CU_ASSERT_EQUAL(out.target_q24[0], dp_golden_reactive_config.home_q24[0]);
    CU_ASSERT_EQUAL(out.target_q24[1], dp_golden_reactive_config.home_q24[1]);
    dp_ctrl_step(&b.box.ctrl, &in, &out);
    CU_ASSERT_EQUAL(out.h_q30, 0); /* the next step is the controller's own again */
}

/*
 * In the controller: without the layer dp_ctrl_step is what it was (the committed golden hash), and a layer whose
 * absence never comes (teacher always back in time) changes nothing either; the stream with the teacher away is
 * the committed one, and it goes through every rule of the layer.
 */
static void test_ctrl_golden(void)
{
    CU_ASSERT_EQUAL(dp_golden_ctrl_hash(DP_GOLDEN_CTRL_ITERATIONS), DP_GOLDEN_CTRL_HASH);
    static dp_golden_context_box_t b;
    CU_ASSERT_FATAL(dp_golden_context_init(&b) == DP_OK);
    b.context.cfg.absence_iterations = (uint32_t)1 << 31;
    CU_ASSERT_EQUAL(dp_golden_ctrl_run(&b.box, DP_GOLDEN_CTRL_ITERATIONS, dp_ctrl_step), DP_GOLDEN_CTRL_HASH);
    CU_ASSERT(b.context.stats.consolidations > 0);

    uint32_t h = dp_golden_context_hash(DP_GOLDEN_CONTEXT_ITERATIONS);
    printf("\n    context golden hash 0x%08x", h);
    CU_ASSERT_EQUAL(h, DP_GOLDEN_CONTEXT_HASH);
    CU_ASSERT_FATAL(dp_golden_context_init(&b) == DP_OK);
    CU_ASSERT_EQUAL(dp_golden_context_run(&b, DP_GOLDEN_CONTEXT_ITERATIONS), h);
    const dp_context_stats_t *s = &b.context.stats;
    printf(", consolidations %u, retrievals %u, yields %u, gated %u", s->consolidations, s->retrievals, s->yields,
           s->gated);
    CU_ASSERT(s->consolidations > 1);
    CU_ASSERT(s->retrievals >= 1);
    CU_ASSERT(s->yields >= 1);
    CU_ASSERT(s->gated >= DP_GOLDEN_CONTEXT_BACK - DP_GOLDEN_CONTEXT_AWAY - DP_GOLDEN_CONTEXT_ABSENCE);
}

/* ---- Saved state ---- */

static uint32_t crc32_ref(const uint8_t *p, size_t n)
{
    uint32_t crc = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; ++i) {
        crc ^= p[i];
        for (int b = 0; b < 8; ++b)
            crc = (crc & 1u) ? (crc >> 1) ^ 0xEDB88320u : crc >> 1;
    }
    return ~crc;
}

static void reseal(uint8_t *buf, size_t n)
{
    uint32_t c = crc32_ref(buf, n - 4);
    for (int i = 0; i < 4; ++i)
        buf[n - 4 + (size_t)i] = (uint8_t)(c >> (8 * i));
}

/* The golden stream saved half-way: continued from its saved cerebellum and layer, it ends as the whole one does. */
static void test_save_load_continues(void)
{
    static dp_golden_context_box_t a, b;
    CU_ASSERT_FATAL(dp_golden_context_init(&a) == DP_OK);
    (void)dp_golden_context_run(&a, 6000); /* inside the absence: the layer gating */
    CU_ASSERT_FATAL(a.context.absent == 1);
    static uint8_t cb[4096], xb[1024];
    const size_t nc = dp_cereb_save(&a.box.ctrl.cereb, cb, sizeof cb), nx = dp_context_save(&a.context, xb, sizeof xb);
    CU_ASSERT_FATAL(nc > 0 && nx == dp_context_save_size(&a.context));
    CU_ASSERT_EQUAL(nx, DP_CONTEXT_SAVE_HEADER_BYTES + 40u + 8u * DP_GOLDEN_N_BASIS);
    CU_ASSERT_EQUAL(dp_context_save(&a.context, xb, nx - 1), 0);

    CU_ASSERT_FATAL(dp_golden_context_init(&b) == DP_OK);
    CU_ASSERT_EQUAL_FATAL(dp_cereb_load(&b.box.ctrl.cereb, cb, nc), DP_OK);
    CU_ASSERT_EQUAL_FATAL(dp_context_load(&b.context, xb, nx), DP_OK);
    CU_ASSERT(memcmp(a.ltm, b.ltm, sizeof a.ltm) == 0);
    CU_ASSERT(memcmp(a.onset, b.onset, sizeof a.onset) == 0);
    CU_ASSERT_EQUAL(b.context.quiet, a.context.quiet);
    CU_ASSERT(memcmp(&b.context.stats, &a.context.stats, sizeof a.context.stats) == 0);
    uint8_t again[1024];
    CU_ASSERT_EQUAL(dp_context_save(&b.context, again, sizeof again), nx);
    CU_ASSERT(memcmp(again, xb, nx) == 0);

    /* One more step on each: the loaded layer gates the loaded cerebellum as the saved one gated its own. */
    CU_ASSERT_EQUAL(b.box.ctrl.cereb.learning, 1);
    dp_context_step(&a.context, &a.box.ctrl.cereb, 0);
    dp_context_step(&b.context, &b.box.ctrl.cereb, 0);
    CU_ASSERT_EQUAL(b.box.ctrl.cereb.learning, 0);
    CU_ASSERT(memcmp(a.ltm, b.ltm, sizeof a.ltm) == 0);
    CU_ASSERT_EQUAL(a.context.stats.gated, b.context.stats.gated);
}

/* Deployment: the bundle of the golden stream, saved inside the absence, loads and continues as committed. */
static void test_bundle_deploys(void)
{
    static uint8_t bundle[DP_GOLDEN_CONTEXT_SAVE_BYTES + 1];
    CU_ASSERT_EQUAL_FATAL(dp_golden_context_save(DP_GOLDEN_CONTEXT_SAVE_ITERATIONS, bundle, sizeof bundle),
                          DP_GOLDEN_CONTEXT_SAVE_BYTES);
    CU_ASSERT_EQUAL(dp_golden_context_save(DP_GOLDEN_CONTEXT_SAVE_ITERATIONS, bundle, DP_GOLDEN_CONTEXT_SAVE_BYTES - 1),
                    0);
    CU_ASSERT_EQUAL_FATAL(dp_golden_context_save(DP_GOLDEN_CONTEXT_SAVE_ITERATIONS, bundle, sizeof bundle),
                          DP_GOLDEN_CONTEXT_SAVE_BYTES);
    uint32_t h = 0;
    CU_ASSERT_EQUAL(
        dp_golden_context_hash_loaded(bundle, DP_GOLDEN_CONTEXT_SAVE_BYTES, DP_GOLDEN_CONTEXT_ITERATIONS, &h), DP_OK);
    printf("\n    continued from the bundle 0x%08x", h);
    CU_ASSERT_EQUAL(h, DP_GOLDEN_CONTEXT_LOAD_HASH);
    CU_ASSERT_NOT_EQUAL(h, DP_GOLDEN_CONTEXT_HASH); /* the loaded state changes the stream */
    /* A corrupt cerebellum or layer inside it, or a bad length: refused, and neither part is taken. */
    static dp_golden_context_box_t b;
    CU_ASSERT_FATAL(dp_golden_context_init(&b) == DP_OK);
    static dp_golden_context_box_t fresh;
    CU_ASSERT_FATAL(dp_golden_context_init(&fresh) == DP_OK);
    const size_t at[3] = {DP_CONTEXT_BUNDLE_HEADER_BYTES + 100u, DP_GOLDEN_CONTEXT_SAVE_BYTES - 10u, 9u};
    for (int i = 0; i < 3; ++i) {
        bundle[at[i]] ^= 1u;
        CU_ASSERT_EQUAL(dp_context_bundle_load(&b.box.ctrl.cereb, &b.context, bundle, DP_GOLDEN_CONTEXT_SAVE_BYTES),
                        DP_E_FORMAT);
        bundle[at[i]] ^= 1u;
    }
    CU_ASSERT(memcmp(b.box.basis, fresh.box.basis, sizeof b.box.basis) == 0);
    CU_ASSERT(memcmp(b.ltm, fresh.ltm, sizeof b.ltm) == 0);
    CU_ASSERT_EQUAL(b.context.has_memory, 0);
    bundle[4] = 2;
    CU_ASSERT_EQUAL(dp_context_bundle_load(&b.box.ctrl.cereb, &b.context, bundle, DP_GOLDEN_CONTEXT_SAVE_BYTES),
                    DP_E_VERSION);
}

static void test_load_rejects(void)
{
    static dp_golden_context_box_t a, b;
    CU_ASSERT_FATAL(dp_golden_context_init(&a) == DP_OK);
    (void)dp_golden_context_run(&a, 6000);
    uint8_t xb[1024], bad[1024];
    const size_t n = dp_context_save(&a.context, xb, sizeof xb);
    CU_ASSERT_FATAL(n > 0);
    CU_ASSERT_FATAL(dp_golden_context_init(&b) == DP_OK);
    const dp_context_t before = b.context;
    int32_t ltm_before[DP_GOLDEN_N_BASIS];
    memcpy(ltm_before, b.ltm, sizeof ltm_before);
    /* Every single-bit flip is refused. */
    int refused = 0;
    for (size_t i = 0; i < n; ++i)
        for (int bit = 0; bit < 8; ++bit) {
            memcpy(bad, xb, n);
            bad[i] ^= (uint8_t)(1u << bit);
            refused += dp_context_load(&b.context, bad, n) != DP_OK;
        }
    CU_ASSERT_EQUAL(refused, (int)(8 * n));
    for (size_t len = 0; len < n; ++len)
        CU_ASSERT(dp_context_load(&b.context, xb, len) != DP_OK);
    CU_ASSERT(memcmp(&b.context, &before, sizeof before) == 0);
    CU_ASSERT(memcmp(b.ltm, ltm_before, sizeof ltm_before) == 0);

    memcpy(bad, xb, n);
    bad[4] = 2;
    reseal(bad, n);
    CU_ASSERT_EQUAL(dp_context_load(&b.context, bad, n), DP_E_VERSION);
    /* Another absence, another w_max: another config. */
    memcpy(bad, xb, n);
    bad[DP_CONTEXT_SAVE_HEADER_BYTES] ^= 1u;
    reseal(bad, n);
    CU_ASSERT_EQUAL(dp_context_load(&b.context, bad, n), DP_E_MISMATCH);
    memcpy(bad, xb, n);
    bad[DP_CONTEXT_SAVE_HEADER_BYTES + 8] ^= 1u;
    reseal(bad, n);
    CU_ASSERT_EQUAL(dp_context_load(&b.context, bad, n), DP_E_MISMATCH);
    /* A flag that is not 0 or 1, an absence without a memory, a weight beyond w_max: sealed, still refused. */
    const size_t flags = DP_CONTEXT_SAVE_HEADER_BYTES + 16u, ltm = DP_CONTEXT_SAVE_HEADER_BYTES + 36u;
    memcpy(bad, xb, n);
    bad[flags + 2] = 2;
    reseal(bad, n);
    CU_ASSERT_EQUAL(dp_context_load(&b.context, bad, n), DP_E_FORMAT);
    memcpy(bad, xb, n);
    bad[flags] = 0;
    bad[flags + 1] = 1;
    reseal(bad, n);
    CU_ASSERT_EQUAL(dp_context_load(&b.context, bad, n), DP_E_FORMAT);
    memcpy(bad, xb, n);
    const uint32_t over = (uint32_t)dp_golden_cereb_config.w_max_q28 + 1u;
    for (int i = 0; i < 4; ++i)
        bad[ltm + 4u * 7u + (size_t)i] = (uint8_t)(over >> (8 * i));
    reseal(bad, n);
    CU_ASSERT_EQUAL(dp_context_load(&b.context, bad, n), DP_E_FORMAT);
    memcpy(bad, xb, n);
    for (int i = 0; i < 4; ++i)
        bad[ltm + 4u * (DP_GOLDEN_N_BASIS + 3u) + (size_t)i] = (uint8_t)((0u - over) >> (8 * i)); /* an onset weight */
    reseal(bad, n);
    CU_ASSERT_EQUAL(dp_context_load(&b.context, bad, n), DP_E_FORMAT);
    /* A layer for a smaller cerebellum. */
    dp_cereb_config_t small = dp_golden_cereb_config;
    small.n_replicas = 3;
    static dp_cereb_t c3;
    static dp_cereb_storage_t m3;
    CU_ASSERT_FATAL(dp_cereb_init(&c3, &small, dp_cereb_storage_mem(&m3)) == DP_OK);
    static dp_context_t x3;
    static dp_context_storage_t xm3;
    const dp_context_config_t xc = {DP_GOLDEN_CONTEXT_ABSENCE, 0};
    CU_ASSERT_FATAL(dp_context_init(&x3, &xc, dp_context_storage_mem(&xm3), &c3) == DP_OK);
    CU_ASSERT_EQUAL(dp_context_load(&x3, xb, n), DP_E_MISMATCH);
    CU_ASSERT(memcmp(&b.context, &before, sizeof before) == 0);
}

/* ---- The run: config, combined state, closed-loop targets ---- */

static void base_config(dp_config_t *cfg, long iterations, long runs)
{
    dp_config_default(cfg);
    cfg->iterations = iterations;
    cfg->runs = runs;
    cfg->run_reactive = false;
}

/* Shapes of this suite's own, in workspace coordinates (m); home [0, 0] lies inside each. */
static void triangle(dp_shape_def_t *s, double scale)
{
    static const double v[3][2] = {{-0.05, -0.05}, {0.05, -0.02}, {-0.03, 0.06}};
    memset(s, 0, sizeof *s);
    s->type = DP_SHAPE_POLYGON;
    s->n_vertices = 3;
    for (int i = 0; i < 3; ++i)
        for (int a = 0; a < 2; ++a)
            s->vertices[i][a] = v[i][a] * scale;
}

/* An L, concave, home in its foot. */
static void l_shape(dp_config_t *cfg)
{
    static const double v[6][2] = {{-0.05, -0.06}, {0.05, -0.06}, {0.05, -0.01},
                                   {0.0, -0.01},   {0.0, 0.06},   {-0.05, 0.06}};
    dp_shape_def_t *s = &cfg->shape;
    memset(s, 0, sizeof *s);
    s->type = DP_SHAPE_POLYGON;
    s->n_vertices = 6;
    memcpy(s->vertices, v, sizeof v);
    cfg->home[0] = -0.025;
    cfg->home[1] = -0.03;
}

static void circle(dp_shape_def_t *s, double diameter)
{
    memset(s, 0, sizeof *s);
    s->type = DP_SHAPE_CIRCLE;
    s->center[1] = 0.01;
    s->size = diameter;
}

typedef struct {
    double out[3]; /* share of iterations outside, per third, mean over runs */
    double fb_last;
    double coverage; /* shown, not a target */
} thirds_t;

/* cfg's runs, adaptive, with or without the layer: outside per third and feedback in the last third. */
static thirds_t run_set(const dp_config_t *base, int with_layer)
{
    dp_config_t cfg = *base;
    cfg.context_enabled = with_layer != 0;
    dp_error_t err;
    CU_ASSERT_FATAL(dp_config_check(&cfg, &(dp_error_t){0}) == 0);
    dp_trace_t *t = calloc((size_t)cfg.runs, sizeof *t);
    CU_ASSERT_FATAL(t != NULL);
    thirds_t r = {{0, 0, 0}, 0, 0};
    for (long i = 0; i < cfg.runs; ++i) {
        dp_run_t *run = dp_run_create(&cfg, DP_COND_ADAPTIVE, (uint32_t)(cfg.seed + (unsigned long)i), &err);
        CU_ASSERT_FATAL(run != NULL);
        dp_run_execute(run, NULL, NULL);
        const dp_trace_t *rt = dp_run_trace(run);
        CU_ASSERT_FATAL(dp_trace_init(&t[i], rt->n) == 0);
        memcpy(t[i].rows, rt->rows, rt->n * sizeof *rt->rows);
        t[i].n = rt->n;
        dp_metrics_t m;
        dp_metrics_def_t md_;
        dp_config_map_metrics(&cfg, &md_);
        CU_ASSERT_FATAL(dp_metrics_compute(rt, &md_, &m) == 0);
        r.fb_last += m.us_frac_last / (double)cfg.runs;
        r.coverage += m.coverage / (double)cfg.runs;
        dp_run_destroy(run);
    }
    double se[3];
    CU_ASSERT_EQUAL(dp_render_outside_stats(t, (size_t)cfg.runs, cfg.iterations / 3, r.out, se, 3), 3);
    for (long i = 0; i < cfg.runs; ++i)
        dp_trace_free(&t[i]);
    free(t);
    return r;
}

static void show(const char *what, const thirds_t *a, const thirds_t *b)
{
    printf("\n    %-26s outside per third %.3f %.3f %.3f -> %.3f %.3f %.3f, feedback last third %.4f -> %.4f, "
           "coverage %.3f -> %.3f",
           what, a->out[0], a->out[1], a->out[2], b->out[0], b->out[1], b->out[2], a->fb_last, b->fb_last, a->coverage,
           b->coverage);
}

/* Teacher gone at 2000 of 6000: the skill is kept (outside <= 0.15 in the last third), the taught phase as it was. */
static void test_target_extinction(void)
{
    for (int shape = 0; shape < 3; ++shape) {
        dp_config_t cfg;
        base_config(&cfg, 6000, 3);
        cfg.has_stop = true;
        cfg.stop_at = 2000;
        if (shape == 0)
            triangle(&cfg.shape, 1.0);
        else if (shape == 1)
            l_shape(&cfg);
        else
            circle(&cfg.shape, 0.09);
        thirds_t a = run_set(&cfg, 0), b = run_set(&cfg, 1);
        show(shape == 0   ? "triangle, teacher leaves"
             : shape == 1 ? "L, teacher leaves"
                          : "circle, teacher leaves",
             &a, &b);
        CU_ASSERT(a.out[2] >= 0.5); /* extinction without the layer: the scenario tests something */
        CU_ASSERT(b.out[2] <= 0.15);
        CU_ASSERT(b.out[0] - a.out[0] <= 0.03 && a.out[0] - b.out[0] <= 0.03);
    }
}

/* Teacher present throughout: feedback in the last third no more than 1.15 x without the layer. */
static void test_target_teacher_present(void)
{
    dp_config_t cfg;
    base_config(&cfg, 6000, 3);
    circle(&cfg.shape, 0.09);
    thirds_t a = run_set(&cfg, 0), b = run_set(&cfg, 1);
    show("circle, teacher stays", &a, &b);
    CU_ASSERT(a.fb_last > 0.0);
    CU_ASSERT(b.fb_last <= 1.15 * a.fb_last);
    CU_ASSERT(b.out[0] - a.out[0] <= 0.03 && a.out[0] - b.out[0] <= 0.03);
}

/* A switch to a smaller shape at 2000, teacher present: the controller still adapts (feedback <= 1.3 x). */
static void test_target_switch(void)
{
    dp_config_t cfg;
    base_config(&cfg, 6000, 3);
    triangle(&cfg.shape, 1.0);
    cfg.has_switch = true;
    cfg.switch_at = 2000;
    triangle(&cfg.switch_shape, 0.6);
    thirds_t a = run_set(&cfg, 0), b = run_set(&cfg, 1);
    show("triangle -> 0.6 x, switch", &a, &b);
    CU_ASSERT(a.fb_last > 0.0);
    CU_ASSERT(b.fb_last <= 1.3 * a.fb_last);
}

/* The run's state: a container with the layer, the bare cerebellum without; each loads where it belongs. */
static void test_run_state(void)
{
    dp_config_t cfg;
    base_config(&cfg, 600, 1);
    cfg.context_enabled = true;
    cfg.context_absence_after = 2.0;
    dp_config_t plain = cfg;
    plain.context_enabled = false;
    dp_error_t err;
    dp_run_t *r = dp_run_create(&cfg, DP_COND_ADAPTIVE, 1, &err);
    CU_ASSERT_FATAL(r != NULL);
    dp_run_execute(r, NULL, NULL);
    CU_ASSERT(dp_run_ctrl(r)->context != NULL);
    CU_ASSERT(dp_run_ctrl(r)->context->stats.consolidations > 0);
    const size_t n = dp_run_save_state_size(r);
    uint8_t *buf = malloc(n), *cb = malloc(n);
    CU_ASSERT_FATAL(buf && cb);
    CU_ASSERT_EQUAL_FATAL(dp_run_save_state(r, buf, n), n);
    CU_ASSERT_EQUAL(dp_run_save_state(r, buf, n - 1), 0);
    CU_ASSERT(memcmp(buf, "DPRS", 4) == 0);
    const size_t nc = dp_run_save_cereb(r, cb, n);
    CU_ASSERT_EQUAL(n, 16u + nc + dp_context_save_size(dp_run_ctrl(r)->context));
    CU_ASSERT(memcmp(buf + 16, cb, nc) == 0);

    dp_run_t *with = dp_run_create(&cfg, DP_COND_ADAPTIVE, 2, &err);
    dp_run_t *without = dp_run_create(&plain, DP_COND_ADAPTIVE, 2, &err);
    CU_ASSERT_FATAL(with && without);
    CU_ASSERT_EQUAL(dp_run_ctrl(without)->context, NULL);
    CU_ASSERT_EQUAL(dp_run_load_state(without, buf, n), DP_E_MISMATCH);
    CU_ASSERT_EQUAL(dp_run_load_state(without, cb, nc), DP_OK);
    CU_ASSERT_EQUAL(dp_run_load_state(with, cb, nc), DP_OK); /* a cerebellum alone: the layer starts empty */
    CU_ASSERT_EQUAL(dp_run_ctrl(with)->context->has_memory, 0);
    CU_ASSERT_EQUAL(dp_run_load_state(with, buf, n - 1), DP_E_FORMAT);
    buf[12] ^= 1u; /* the layer block's length */
    CU_ASSERT_EQUAL(dp_run_load_state(with, buf, n), DP_E_FORMAT);
    buf[12] ^= 1u;
    buf[n - 1] ^= 1u; /* the layer's CRC: nothing is taken, the cerebellum included */
    CU_ASSERT_EQUAL(dp_run_load_state(with, buf, n), DP_E_FORMAT);
    buf[n - 1] ^= 1u;
    CU_ASSERT_EQUAL(dp_run_load_state(with, buf, n), DP_OK);
    const dp_context_t *x = dp_run_ctrl(with)->context, *x0 = dp_run_ctrl(r)->context;
    CU_ASSERT_EQUAL(x->has_memory, 1);
    CU_ASSERT(memcmp(x->mem.w, x0->mem.w, x->n_basis * sizeof *x->mem.w) == 0);
    CU_ASSERT_EQUAL(x->absent, 0); /* a new run: the teacher taken as present */
    CU_ASSERT_EQUAL(x->stats.consolidations, 0);
    free(buf);
    free(cb);
    dp_run_destroy(r);
    dp_run_destroy(with);
    dp_run_destroy(without);
}

static void test_config(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    CU_ASSERT_EQUAL(cfg.context_enabled, false);
    CU_ASSERT_DOUBLE_EQUAL(cfg.context_absence_after, 30.0, 0.0);
    dp_error_t err;
    const char *good = "context:\n  enabled: true\n  absence_after: 7.5\n";
    CU_ASSERT_EQUAL_FATAL(dp_config_load_string(&cfg, good, strlen(good), "good.yaml", &err), 0);
    CU_ASSERT_EQUAL(cfg.context_enabled, true);
    CU_ASSERT_DOUBLE_EQUAL(cfg.context_absence_after, 7.5, 0.0);
    CU_ASSERT_EQUAL(dp_config_check(&cfg, &err), 0);

    /* Written and read back, the same values. */
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    CU_ASSERT_FATAL(f != NULL);
    CU_ASSERT_EQUAL(dp_config_write(&cfg, f), 0);
    fclose(f);
    CU_ASSERT(strstr(text, "context:\n  enabled: true") != NULL);
    dp_config_t back;
    dp_config_default(&back);
    CU_ASSERT_EQUAL(dp_config_load_string(&back, text, len, "back.yaml", &err), 0);
    CU_ASSERT_EQUAL(back.context_enabled, true);
    CU_ASSERT_DOUBLE_EQUAL(back.context_absence_after, 7.5, 0.0);
    free(text);

    static const struct {
        const char *yaml, *msg;
    } bad[] = {
        {"context:\n  enabled: yes\n", "bad.yaml:2:12: context.enabled: expected true or false, got 'yes'"},
        {"context:\n  enabled: 1\n", "bad.yaml:2:12: context.enabled: expected true or false, got '1'"},
        {"context:\n  enabled: [true]\n", "bad.yaml:2:12: context.enabled:"},
        {"context:\n  absence_after: 0\n", "bad.yaml:2:18: context.absence_after:"},
        {"context:\n  absence_after: 0.01\n", "bad.yaml:2:3: context.absence_after = 0.01 s is shorter than one"},
        {"context:\n  forget: 3\n", "bad.yaml:2:3:"},
    };
    for (unsigned i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        dp_config_default(&cfg);
        int rc = dp_config_load_string(&cfg, bad[i].yaml, strlen(bad[i].yaml), "bad.yaml", &err);
        if (rc == 0)
            rc = dp_config_check(&cfg, &err); /* the cross check */
        char line[sizeof err.file + sizeof err.message + 64];
        snprintf(line, sizeof line, "%s:%lu:%lu: %s", err.file, err.line, err.column, err.message);
        printf("\n    %s", line);
        CU_ASSERT_EQUAL(rc, -1);
        CU_ASSERT(strncmp(line, bad[i].msg, strlen(bad[i].msg)) == 0);
    }
}

/* The figure's numbers on a hand-made trace, and the figure itself from paint_sim when the config enables it. */
static void test_figure(void)
{
    dp_trace_t t[2];
    for (int i = 0; i < 2; ++i) {
        CU_ASSERT_FATAL(dp_trace_init(&t[i], 30) == 0);
        for (long k = 0; k < 30; ++k) {
            dp_trace_row_t row;
            memset(&row, 0, sizeof row);
            row.k = k;
            row.inside = !(k >= 10 && k < 10 + 5 * (i + 1)); /* run 0: 5 outside in window 1; run 1: 10 */
            CU_ASSERT_FATAL(dp_trace_push(&t[i], &row) == 0);
        }
    }
    double mean[4], se[4];
    CU_ASSERT_EQUAL(dp_render_outside_stats(t, 2, 10, mean, se, 4), 3);
    CU_ASSERT_DOUBLE_EQUAL(mean[0], 0.0, 1e-12);
    CU_ASSERT_DOUBLE_EQUAL(mean[1], 0.75, 1e-12);
    CU_ASSERT_DOUBLE_EQUAL(se[1], 0.25, 1e-12); /* sd of {0.5, 1} = 0.3536, / sqrt(2) */
    CU_ASSERT_DOUBLE_EQUAL(mean[2], 0.0, 1e-12);
    for (int i = 0; i < 2; ++i)
        dp_trace_free(&t[i]);

    char dir[512];
    dp_test_tmpsub(dir, sizeof dir, "figure");
    char path[1024], cmd[4096], line[512];
    snprintf(path, sizeof path, "%s/c.yaml", dir);
    FILE *f = fopen(path, "w");
    CU_ASSERT_FATAL(f != NULL);
    fputs("experiment:\n  iterations: 900\n  runs: 2\n  conditions: [adaptive]\nteacher:\n  stop_at: 300\n"
          "context:\n  enabled: true\n  absence_after: 2\n",
          f);
    fclose(f);
    snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --config %s --out %s/on --save-weights %s/s.bin", dp_test_bin(),
             path, dir, dir);
    CU_ASSERT_EQUAL(dp_test_sh(cmd, line, sizeof line, NULL), 0);
    snprintf(path, sizeof path, "%s/on/fig_context.png", dir);
    CU_ASSERT(access(path, R_OK) == 0);
    /* The saved state is the container, and it loads into the same config. */
    snprintf(path, sizeof path, "%s/s.bin", dir);
    f = fopen(path, "rb");
    char magic[4] = {0};
    CU_ASSERT(f && fread(magic, 1, 4, f) == 4 && memcmp(magic, "DPRS", 4) == 0);
    if (f)
        fclose(f);
    snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --no-render --config %s/c.yaml --out %s/re --load-weights %s",
             dp_test_bin(), dir, dir, path);
    CU_ASSERT_EQUAL(dp_test_sh(cmd, line, sizeof line, NULL), 0);
    /* Without the layer there is no fig_context. */
    snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --iterations 300 --runs 1 --condition adaptive --out %s/off",
             dp_test_bin(), dir);
    CU_ASSERT_EQUAL(dp_test_sh(cmd, line, sizeof line, NULL), 0);
    snprintf(path, sizeof path, "%s/off/fig_context.png", dir);
    CU_ASSERT(access(path, F_OK) != 0);
}

/* Absence seen: the pen outside for seen_iterations with no grasp retrieves the LTM long before the quiet rule. */
static void test_absence_seen(void)
{
    static rig_t r;
    rig_init(&r, 1000);
    r.x.cfg.seen_iterations = 25;
    /* one taught episode: onset at weights A, end at weights B -> LTM = midpoint */
    set_weights(&r, 100000);
    dp_context_step_seen(&r.x, &r.c, 1 << 29, 1);
    set_weights(&r, 300000);
    dp_context_step_seen(&r.x, &r.c, 0, 0);
    CU_ASSERT(r.x.has_memory && ltm_is(&r, 200000));
    /* outside with no grasp: 24 iterations are within a teacher's reaction, the 25th is not */
    set_weights(&r, 250000);
    for (int k = 0; k < 24; ++k)
        dp_context_step_seen(&r.x, &r.c, 0, 1);
    CU_ASSERT_EQUAL(r.x.absent, 0);
    dp_context_step_seen(&r.x, &r.c, 0, 0); /* back inside: the count starts again */
    for (int k = 0; k < 24; ++k)
        dp_context_step_seen(&r.x, &r.c, 0, 1);
    CU_ASSERT_EQUAL(r.x.absent, 0);
    dp_context_step_seen(&r.x, &r.c, 0, 1);
    CU_ASSERT_EQUAL(r.x.absent, 1);
    CU_ASSERT_EQUAL(r.x.recall, 1);
    CU_ASSERT(weights_are(&r, 200000));
    CU_ASSERT_EQUAL(r.c.learning, 0);
    CU_ASSERT_EQUAL(r.x.stats.retrievals, 1);
    /* gone: each later excursion seen for as long recalls the teacher's grasp once */
    dp_context_step_seen(&r.x, &r.c, 0, 0);
    CU_ASSERT_EQUAL(r.x.recall, 0);
    int recalls = 0;
    for (int k = 0; k < 60; ++k) {
        dp_context_step_seen(&r.x, &r.c, 0, 1);
        recalls += r.x.recall;
        if (k == 24)
            CU_ASSERT_EQUAL(r.x.recall, 1);
    }
    CU_ASSERT_EQUAL(recalls, 1);
    CU_ASSERT_EQUAL(r.x.stats.retrievals, 1);
    /* with the rule off, the same pattern keeps the teacher present */
    static rig_t q;
    rig_init(&q, 1000);
    set_weights(&q, 100000);
    dp_context_step_seen(&q.x, &q.c, 1 << 29, 1);
    dp_context_step_seen(&q.x, &q.c, 0, 0);
    for (int k = 0; k < 200; ++k)
        dp_context_step_seen(&q.x, &q.c, 0, 1);
    CU_ASSERT_EQUAL(q.x.absent, 0);
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("context", NULL, NULL);
    CU_add_test(s, "init rejects bad configs and memory", test_init_rejects);
    CU_add_test(s, "consolidation at an episode's end only", test_consolidation);
    CU_add_test(s, "absence seen: outside with no grasp", test_absence_seen);
    CU_add_test(s, "midpoint: floor over the int32 range", test_midpoint);
    CU_add_test(s, "absence: retrieval and gating, exactly on time", test_absence_retrieves_and_gates);
    CU_add_test(s, "recall: the retrieval's step sends the pen home", test_recall_goes_home);
    CU_add_test(s, "yield: a US gives learning back, re-consolidation", test_yield);
    CU_add_test(s, "reset: keep_memory 0 empties the LTM, 1 keeps it", test_reset);
    CU_add_test(s, "counters quiet and gated saturate at UINT32_MAX", test_counters_saturate);
    CU_add_test(s, "controller: unchanged without it, golden stream with it", test_ctrl_golden);
    CU_add_test(s, "saved state: continues exactly, gates after a load", test_save_load_continues);
    CU_add_test(s, "bundle: the deployment image's state, continued as committed", test_bundle_deploys);
    CU_add_test(s, "saved state: corrupt, other version, other config refused", test_load_rejects);
    CU_add_test(s, "run state: container with the layer, cerebellum alone without", test_run_state);
    CU_add_test(s, "config: context section, errors with line and column", test_config);
    CU_add_test(s, "fig_context: its numbers, written by paint_sim when enabled", test_figure);
    CU_add_test(s, "target: teacher leaves at 2000 of 6000 (3 own shapes)", test_target_extinction);
    CU_add_test(s, "target: teacher present throughout", test_target_teacher_present);
    CU_add_test(s, "target: switch to a smaller shape", test_target_switch);
    return dp_cu_run();
}
