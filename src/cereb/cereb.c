/* The fixed-point cerebellum: freestanding C99, integers only, caller-owned memory, never fails in step. */
#include "dacpaint/cereb.h"

#include <string.h>

#include "cereb_bases.h"
#include "dacpaint/assert.h"

dp_status_t dp_cereb_init(dp_cereb_t *c, const dp_cereb_config_t *cfg, dp_cereb_mem_t mem)
{
    DP_ASSERT(c && cfg);
    if (cfg->n_replicas < 1 || cfg->n_replicas > DP_CEREB_MAX_REPLICAS)
        return DP_E_RANGE;
    if (cfg->delay > DP_CEREB_MAX_DELAY)
        return DP_E_RANGE;
    if (cfg->eta_q31 < 0 || cfg->eta_q31 > ((int32_t)1 << 30))
        return DP_E_RANGE;
    if (cfg->k_noi_q30 < 0 || cfg->k_noi_q30 > DP_CEREB_K_NOI_MAX_Q30)
        return DP_E_RANGE;
    if (cfg->w_max_q28 < 1 || cfg->w_max_q28 == INT32_MAX) /* the tuned update's saturating add needs one LSB */
        return DP_E_RANGE;
    for (unsigned i = 0; i < DP_CEREB_N_CS; ++i)
        if (cfg->threshold_q24[i] < 0)
            return DP_E_RANGE;
    for (unsigned j = 0; j < cfg->n_replicas; ++j)
        if (cfg->c_rise_q31[j] < 1 || cfg->c_decay_q31[j] < 1)
            return DP_E_RANGE;
    size_t n_basis = (size_t)DP_CEREB_N_CS * cfg->n_replicas;
    if (mem.basis == NULL || mem.n_basis < n_basis)
        return DP_E_CAPACITY;
    if (cfg->delay > 0 && (mem.cs_ring == NULL || mem.cr_ring == NULL || mem.n_ring < cfg->delay))
        return DP_E_CAPACITY;

    memset(c, 0, sizeof *c);
    c->cfg = *cfg;
    c->mem = mem;
    c->learning = 1;
    for (unsigned j = 0; j < cfg->n_replicas; ++j) {
        c->gain_q31[j][0] = cfg->c_rise_q31[j];
        c->gain_q31[j][1] = cfg->c_decay_q31[j];
    }
    dp_cereb_reset(c, 0);
    return DP_OK;
}

void dp_cereb_reset(dp_cereb_t *c, int keep_weights)
{
    DP_ASSERT(c);
    size_t n_basis = (size_t)DP_CEREB_N_CS * c->cfg.n_replicas;
    for (size_t b = 0; b < n_basis; ++b) {
        dp_cereb_basis_t *s = &c->mem.basis[b];
        int32_t w = keep_weights ? s->w : 0;
        memset(s, 0, sizeof *s);
        s->w = w;
    }
    if (c->cfg.delay > 0) {
        memset(c->mem.cs_ring, 0, c->cfg.delay);
        memset(c->mem.cr_ring, 0, (size_t)c->cfg.delay * sizeof(int32_t));
    }
    c->k = 0;
    c->ring_pos = 0;
    memset(&c->stats, 0, sizeof c->stats);
}

uint8_t dp_cereb_cs_from_distance(const dp_cereb_config_t *cfg, int32_t d_q24)
{
    uint8_t cs = 0;
    if (d_q24 < 0)
        d_q24 = 0;
    for (unsigned i = 0; i < DP_CEREB_N_CS; ++i)
        if (d_q24 < cfg->threshold_q24[i])
            cs = (uint8_t)(cs | (1u << i));
    return cs;
}

/*
 * round(a b / 2^30), half up, for |a b| < 2^61 (Q30 x Q30 -> Q30, Q31 x Q30 -> Q31): the error's and the
 * learning gain's one product each per step, in one function rather than inlined four times.
 */
DP_NOINLINE static int32_t mul_round_q30(int32_t a, int32_t b)
{
    return (int32_t)dp_asr_round_s64((int64_t)a * (int64_t)b, 30);
}

/* g = η e: Q31 x Q30 -> Q31, rounded half up; η <= 0.5 and |e| <= 1.95 keep |g| <= 0.975. */
static int32_t learning_gain_q31(int32_t eta_q31, int32_t e_q30)
{
    return mul_round_q30(eta_q31, e_q30);
}

/* CR = clamp(Σ w q, 0, 1) from the Q52 sum, rounded half up to Q30; the clamp is the model's, counted apart. */
static int32_t cr_from_acc_q52(int64_t acc, dp_cereb_stats_t *st)
{
    if (acc <= 0) {
        st->cr_low += acc < 0;
        return 0;
    }
    if (acc >= ((int64_t)1 << 52)) {
        st->cr_high += acc > ((int64_t)1 << 52);
        return DP_Q30_ONE;
    }
    int64_t cr = dp_asr_round_s64(acc, 22);
    return cr > DP_Q30_ONE ? DP_Q30_ONE : (int32_t)cr;
}

/* e = US - k_noi CR_{k-D}: k_noi (Q30) x CR (Q30) -> Q30, rounded half up; in [-1.95, 1]. */
static int32_t error_q30(int32_t us_q30, int32_t k_noi_q30, int32_t cr_delayed_q30)
{
    return us_q30 - mul_round_q30(k_noi_q30, cr_delayed_q30);
}

/* With no delay, p_{k-D} is p_k and e_k needs CR_k: the update follows the bases' loop in a pass of its own. */
DP_NOINLINE static void update_undelayed(dp_cereb_t *c, int32_t g_q31)
{
    const size_t n_basis = (size_t)DP_CEREB_N_CS * c->cfg.n_replicas;
    dp_cereb_basis_t *s = c->mem.basis;
    for (size_t b = 0; b < n_basis; ++b, ++s)
        s->w = dp_cereb_update(s->w, g_q31, (int32_t)s->p, c->cfg.w_max_q28, &c->stats.w_sat);
}

void dp_cereb_step(dp_cereb_t *c, uint8_t cs, int32_t us_q30, dp_cereb_out_t *out)
{
    DP_ASSERT(c && out);
    const dp_cereb_config_t *cfg = &c->cfg;
    const unsigned D = cfg->delay;
    dp_cereb_stats_t *st = &c->stats;

    if (us_q30 < 0 || us_q30 > DP_Q30_ONE) {
        ++st->us_clamp;
        us_q30 = us_q30 < 0 ? 0 : DP_Q30_ONE;
    }

    /* History: with D >= 1 both CS_{k-D} and CR_{k-D} are known before the bases are stepped. */
    uint8_t cs_delayed = cs;
    int32_t cr_delayed = 0;
    if (D > 0) {
        cs_delayed = c->mem.cs_ring[c->ring_pos];
        cr_delayed = c->mem.cr_ring[c->ring_pos];
        c->mem.cs_ring[c->ring_pos] = cs;
    }
    /*
     * One pass over the bases: filters, CR with w_k and, when D >= 1 and learning is on, the update to w_{k+1}
     * (e_k needs only US_k and CR_{k-D}, known before it). With D = 0 the delayed bank is fed the same cs and
     * stays equal to the first, and the update waits for CR_k. A zero gain leaves every weight as it is.
     */
    const int learn = c->learning != 0;
    int32_t e_q30 = error_q30(us_q30, cfg->k_noi_q30, cr_delayed);
    const int32_t g_fused = learn && D > 0 ? learning_gain_q31(cfg->eta_q31, e_q30) : 0;
    const int32_t cr = cr_from_acc_q52(dp_cereb_bases_step(c, cs, cs_delayed, g_fused), st);

    if (D == 0) {
        e_q30 = error_q30(us_q30, cfg->k_noi_q30, cr);
        if (learn)
            update_undelayed(c, learning_gain_q31(cfg->eta_q31, e_q30));
    } else {
        c->mem.cr_ring[c->ring_pos] = cr;
        c->ring_pos = (uint16_t)(c->ring_pos + 1u == D ? 0u : c->ring_pos + 1u);
    }
    if (c->k != UINT32_MAX)
        ++c->k;
    out->cr_q30 = cr;
    out->e_q30 = e_q30;
}
