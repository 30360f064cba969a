/* The contextual layer's golden stream: freestanding, integers only, the same on the host and every target. */
#include "golden_context.h"

static uint32_t fnv1a_u32(uint32_t h, uint32_t v)
{
    for (unsigned i = 0; i < 4; ++i) {
        h ^= (v >> (8 * i)) & 0xFFu;
        h *= 16777619u;
    }
    return h;
}

dp_status_t dp_golden_context_init(dp_golden_context_box_t *b)
{
    dp_status_t st = dp_golden_ctrl_init(&b->box);
    if (st != DP_OK)
        return st;
    const dp_context_config_t cfg = {DP_GOLDEN_CONTEXT_ABSENCE, 0};
    const dp_context_mem_t mem = {b->ltm, b->onset, DP_GOLDEN_N_BASIS};
    st = dp_context_init(&b->context, &cfg, mem, &b->box.ctrl.cereb);
    if (st == DP_OK)
        b->box.ctrl.context = &b->context;
    return st;
}

/* The step of the stream: the teacher away over [AWAY, BACK), counted in calls since the run began. */
static int away_k;

static void away_step(dp_ctrl_t *c, const dp_ctrl_in_t *in, dp_ctrl_out_t *out)
{
    dp_ctrl_in_t i2 = *in;
    if (away_k >= DP_GOLDEN_CONTEXT_AWAY && away_k < DP_GOLDEN_CONTEXT_BACK)
        i2.us_q30 = 0;
    ++away_k;
    dp_ctrl_step(c, &i2, out);
}

uint32_t dp_golden_context_run(dp_golden_context_box_t *b, int iterations)
{
    away_k = 0;
    uint32_t h = dp_golden_ctrl_run(&b->box, iterations, away_step);
    const dp_context_t *x = &b->context;
    for (unsigned i = 0; i < DP_GOLDEN_N_BASIS; ++i)
        h = fnv1a_u32(h, (uint32_t)b->ltm[i]);
    for (unsigned i = 0; i < DP_GOLDEN_N_BASIS; ++i)
        h = fnv1a_u32(h, (uint32_t)b->onset[i]);
    h = fnv1a_u32(h, x->quiet);
    h = fnv1a_u32(h, (uint32_t)x->has_memory | (uint32_t)x->absent << 8 | (uint32_t)x->us_prev << 16 |
                         (uint32_t)x->learning_own << 24);
    h = fnv1a_u32(h, x->stats.consolidations);
    h = fnv1a_u32(h, x->stats.retrievals);
    h = fnv1a_u32(h, x->stats.yields);
    return fnv1a_u32(h, x->stats.gated);
}

static dp_golden_context_box_t golden_context_box;

uint32_t dp_golden_context_hash(int iterations)
{
    if (dp_golden_context_init(&golden_context_box) != DP_OK)
        return 0;
    return dp_golden_context_run(&golden_context_box, iterations);
}

size_t dp_golden_context_save(int iterations, uint8_t *buf, size_t cap)
{
    if (dp_golden_context_init(&golden_context_box) != DP_OK)
        return 0;
    (void)dp_golden_context_run(&golden_context_box, iterations);
    return dp_context_bundle_save(&golden_context_box.box.ctrl.cereb, &golden_context_box.context, buf, cap);
}

dp_status_t dp_golden_context_hash_loaded(const uint8_t *bundle, size_t len, int iterations, uint32_t *hash)
{
    dp_status_t st = dp_golden_context_init(&golden_context_box);
    if (st != DP_OK)
        return st;
    st = dp_context_bundle_load(&golden_context_box.box.ctrl.cereb, &golden_context_box.context, bundle, len);
    if (st != DP_OK)
        return st;
    *hash = dp_golden_context_run(&golden_context_box, iterations);
    return DP_OK;
}
