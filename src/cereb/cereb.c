/* The fixed-point cerebellum: freestanding C99, integers only, caller-owned memory, never fails in step. */
#include "dacpaint/cereb.h"

#include <string.h>

#include "dacpaint/assert.h"

/*
 * The bases' loops are functions of their own: their frames and that of the per-step scalar
 * arithmetic (64-bit products: a library call on Cortex-M0, with a frame of its own) are then
 * never on the stack together, which keeps one step within 256 B on every target.
 */
#if defined(__GNUC__)
#define DP_NOINLINE __attribute__((noinline))
#define DP_INLINE inline __attribute__((always_inline)) /* the filter stages, even at -Os */
#else
#define DP_NOINLINE
#define DP_INLINE inline
#endif

dp_status_t dp_cereb_init(dp_cereb_t *c, const dp_cereb_config_t *cfg, dp_cereb_mem_t mem)
{
    DP_ASSERT(c != NULL && cfg != NULL);
    if (cfg->n_replicas < 1 || cfg->n_replicas > DP_CEREB_MAX_REPLICAS)
        return DP_E_RANGE;
    if (cfg->delay > DP_CEREB_MAX_DELAY)
        return DP_E_RANGE;
    if (cfg->eta_q31 < 0 || cfg->eta_q31 > ((int32_t)1 << 30))
        return DP_E_RANGE;
    if (cfg->k_noi_q30 < 0 || cfg->k_noi_q30 > DP_Q30_ONE)
        return DP_E_RANGE;
    if (cfg->w_max_q28 < 1)
        return DP_E_RANGE;
    for (unsigned i = 0; i < DP_CEREB_N_CS; ++i)
        if (cfg->threshold_q24[i] < 0)
            return DP_E_RANGE;
    for (unsigned j = 0; j < cfg->n_replicas; ++j)
        if (cfg->c_rise_u16[j] == 0 || cfg->c_decay_u16[j] == 0)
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
    dp_cereb_reset(c, 0);
    return DP_OK;
}

void dp_cereb_reset(dp_cereb_t *c, int keep_weights)
{
    DP_ASSERT(c != NULL);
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
 * One unit-gain low-pass stage, x <- x + c (in - x), for x, in in Q30 [0, 1]:
 * x moves towards in by floor(c |in - x| / 2^16). Scaling: the Q30
 * difference times the U16 gain is Q46 (< 2^46); its 16 low bits are
 * truncated, so the step is short of the exact one by < 1 LSB of Q30
 * (9e-10) per stage per step, far below every tolerance. The step never
 * passes in, so x stays within [min(x, in), max(x, in)] and so in [0, 2^30].
 * One multiply per stage, unsigned: no shift of a negative number.
 */
static DP_INLINE uint32_t lowpass_q30(uint32_t x, uint32_t in_q30, uint16_t c_u16)
{
    const int up = in_q30 >= x;
    const uint32_t m = dp_mulhi_u32_u16(up ? in_q30 - x : x - in_q30, c_u16);
    return up ? x + m : x - m;
}

/*
 * lowpass_q30 for the first stage, whose input is a CS bit (in = 2^30 or 0)
 * and x <= 2^30: the direction is known, x rises while the bit is set, else
 * decays. Bit for bit lowpass_q30 with in = bit << 30.
 */
static DP_INLINE uint32_t rise_q30(uint32_t x, unsigned bit, uint16_t c_u16)
{
    return bit ? x + dp_mulhi_u32_u16((uint32_t)DP_Q30_ONE - x, c_u16) : x - dp_mulhi_u32_u16(x, c_u16);
}

/*
 * Weight update w + η e p_{k-D}, g = η e given in Q31 (|g| <= 0.5).
 * Scaling: Q31 x Q30 -> Q61 (|product| <= 2^60, exact in 64 bits), rounded
 * half up to Q28 (the update is what accumulates, so it is rounded, not
 * truncated), then clamped to ±w_max (counted).
 */
static inline int32_t weight_update_q28(int32_t w, int32_t g_q31, uint32_t pd_q30, int32_t w_max, uint32_t *sat)
{
    int64_t dw = dp_asr_round_s64((int64_t)g_q31 * (int64_t)pd_q30, 33);
    return dp_clamp_s32((int64_t)w + dw, -w_max, w_max, sat);
}

/* g = η e: Q31 x Q30 -> Q61 -> Q31, rounded half up; |η| <= 0.5 and |e| <= 1 keep it in range. */
static inline int32_t learning_gain_q31(int32_t eta_q31, int32_t e_q30)
{
    return (int32_t)dp_asr_round_s64((int64_t)eta_q31 * (int64_t)e_q30, 30);
}

/*
 * CR = clamp(Σ w p, 0, 1). Scaling: p is rounded to U16-of-one (Q16, half
 * up, |error| <= 2^-17) so that each term w (Q28) x p (Q16) is Q44, < 2^47,
 * and 160 of them stay below 2^55 in the 64-bit accumulator; the sum is
 * rounded half up to Q30. The clamp is the model's, counted apart.
 */
static inline uint32_t p_to_q16(uint32_t p_q30)
{
    return (p_q30 + (1u << 13)) >> 14;
}

static int32_t cr_from_acc_q44(int64_t acc, dp_cereb_stats_t *st)
{
    if (acc <= 0) {
        st->cr_low += acc < 0;
        return 0;
    }
    if (acc >= ((int64_t)1 << 44)) {
        st->cr_high += acc > ((int64_t)1 << 44);
        return DP_Q30_ONE;
    }
    int64_t cr = dp_asr_round_s64(acc, 14);
    return cr > DP_Q30_ONE ? DP_Q30_ONE : (int32_t)cr;
}

/* e = US - k_noi CR_{k-D}: k_noi (Q30) x CR (Q30) -> Q60, rounded half up to Q30; in [-1, 1]. */
static int32_t error_q30(int32_t us_q30, int32_t k_noi_q30, int32_t cr_delayed_q30)
{
    int64_t kc = dp_asr_round_s64((int64_t)k_noi_q30 * (int64_t)cr_delayed_q30, 30);
    return (int32_t)((int64_t)us_q30 - kc);
}

/*
 * The forms of the bases' loop below, for the microcontrollers (the results
 * are those of lowpass_q30, p_to_q16 and weight_update_q28 bit for bit,
 * for every state value in its documented range, which dp_cereb_load
 * checks):
 * - where a 64-bit product is a call (DP_MUL64_IS_CALL) the exact 16 x 16
 *   forms replace every 64-bit product of the loop (fixed.h does it for the
 *   filters' products);
 * - the CR term and the update are products of two int32 (SMLAL, SMULL).
 * tests/support/golden.c's streams hold them to those on the host and on
 * every target: the edge stream's committed hash (saturation at both
 * bounds, w_max up to 7.5) was computed with the loop written with them.
 */
/* floor(v / 2^16) of a signed v, by the bias of fixed.h. */
static inline int32_t floor16_s32(int32_t v)
{
    return (int32_t)(((uint32_t)v ^ 0x80000000u) >> 16) - 0x8000;
}

/* The Σ w q accumulator, Q44: lo + 2^16 hi; hi stays 0 where SMLAL adds w q whole. */
typedef struct {
    int64_t lo, hi;
} cr_acc_t;

/* acc += w q, q = p_to_q16(p) in [0, 2^16]; split: w = 2^16 wh + wl, and wh q, wl q are exact 32-bit products. */
static inline void cr_add(cr_acc_t *acc, int32_t w, int32_t q)
{
    if (DP_MUL64_IS_CALL) {
        acc->hi += floor16_s32(w) * q;
        acc->lo += (uint32_t)((uint32_t)w & 0xFFFFu) * (uint32_t)q;
    } else {
        acc->lo += (int64_t)w * q;
    }
}

/* The learning gain: g, and its split g = 2^16 gh + gl (gl in [0, 2^16)) for the 16 x 16 form. */
typedef struct {
    int32_t g, gh;
    uint32_t gl;
} gain_t;

/*
 * floor(g pd / 2^32) as two's complement bits. Split: pd = 2^16 ph + pl and
 * g pd = 2^32 gh ph + 2^16 (gh pl + gl ph) + gl pl; with M = gh pl + gl ph +
 * floor(gl pl / 2^16) (|M| < 2^31) the result is gh ph + floor(M / 2^16).
 */
static inline uint32_t gain_times_pd_hi(gain_t g, uint32_t pd)
{
    if (DP_MUL64_IS_CALL) {
        const int32_t ph = (int32_t)(pd >> 16);
        const uint32_t pl = pd & 0xFFFFu;
        const int32_t m = g.gh * (int32_t)pl + (int32_t)(g.gl * (uint32_t)ph) + (int32_t)((g.gl * pl) >> 16);
        return (uint32_t)(g.gh * ph) + (uint32_t)floor16_s32(m);
    }
    return (uint32_t)((uint64_t)((int64_t)g.g * (int32_t)pd) >> 32);
}

/*
 * The bases' loop in its common case (D >= 1, learning on): both filter
 * banks, the CR sum with w_k, and the update to w_{k+1}, fused in one pass
 * over the basis structs (each weight is read for the sum before it is
 * updated). Returns the CR accumulator, Q44.
 */
DP_NOINLINE static int64_t bases_step_learn(dp_cereb_t *c, uint8_t cs, uint8_t cs_delayed, int32_t g_q31)
{
    const dp_cereb_config_t *cfg = &c->cfg;
    const unsigned n = cfg->n_replicas;
    const gain_t g = {g_q31, floor16_s32(g_q31), (uint32_t)g_q31 & 0xFFFFu};
    const int32_t w_max = cfg->w_max_q28;
    cr_acc_t acc = {0, 0};
    dp_cereb_basis_t *s = c->mem.basis;
    for (unsigned i = 0; i < DP_CEREB_N_CS; ++i) {
        const unsigned bit = ((unsigned)cs >> i) & 1u, bit_d = ((unsigned)cs_delayed >> i) & 1u;
        for (unsigned j = 0; j < n; ++j, ++s) {
            const uint16_t c_r = cfg->c_rise_u16[j], c_d = cfg->c_decay_u16[j];
            const uint32_t u = rise_q30(s->u, bit, c_r);
            const uint32_t p = lowpass_q30(s->p, u, c_d);
            const uint32_t ud = rise_q30(s->ud, bit_d, c_r);
            const uint32_t pd = lowpass_q30(s->pd, ud, c_d);
            const int32_t w = s->w;
            /* p_to_q16 of a signed copy (p <= 2^30: a shift of a nonnegative value), so both factors are int32. */
            cr_add(&acc, w, ((int32_t)p + (1 << 13)) >> 14);
            /*
             * Δw = round(g pd / 2^33) = floor((hi + 1) / 2), hi = floor(g pd / 2^32): the unsigned shift of
             * hi + 1 + 2^31 gives Δw + 2^30. |Δw| <= 2^27 (|g|, pd <= 2^30) and |w| <= w_max, so w + Δw can
             * leave ±w_max only on Δw's side, and that bound minus Δw cannot overflow.
             */
            const int32_t dw = (int32_t)((gain_times_pd_hi(g, pd) + 0x80000001u) >> 1) - 0x40000000;
            int32_t wn;
            if (dw >= 0 ? w > w_max - dw : w < -w_max - dw) {
                ++c->stats.w_sat;
                wn = dw >= 0 ? w_max : -w_max;
            } else {
                wn = w + dw;
            }
            s->u = u;
            s->p = p;
            s->ud = ud;
            s->pd = pd;
            s->w = wn;
        }
    }
    return acc.lo + acc.hi * 65536;
}

/* The other cases (no delay, or learning off): the filters and the CR sum; the update, if any, follows. */
DP_NOINLINE static int64_t bases_step(dp_cereb_t *c, uint8_t cs, uint8_t cs_delayed)
{
    const dp_cereb_config_t *cfg = &c->cfg;
    const unsigned n = cfg->n_replicas;
    const int delayed_bank = cfg->delay > 0;
    int64_t acc = 0;
    dp_cereb_basis_t *s = c->mem.basis;
    for (unsigned i = 0; i < DP_CEREB_N_CS; ++i) {
        const unsigned bit = ((unsigned)cs >> i) & 1u, bit_d = ((unsigned)cs_delayed >> i) & 1u;
        for (unsigned j = 0; j < n; ++j, ++s) {
            const uint16_t c_r = cfg->c_rise_u16[j], c_d = cfg->c_decay_u16[j];
            s->u = rise_q30(s->u, bit, c_r);
            s->p = lowpass_q30(s->p, s->u, c_d);
            acc += (int64_t)s->w * (int64_t)p_to_q16(s->p);
            if (delayed_bank) {
                s->ud = rise_q30(s->ud, bit_d, c_r);
                s->pd = lowpass_q30(s->pd, s->ud, c_d);
            }
        }
    }
    return acc;
}

/* With no delay, p_{k-D} is p_k: the update follows the CR sum in a pass of its own. */
DP_NOINLINE static void bases_update_undelayed(dp_cereb_t *c, int32_t g_q31)
{
    const size_t n_basis = (size_t)DP_CEREB_N_CS * c->cfg.n_replicas;
    dp_cereb_basis_t *s = c->mem.basis;
    for (size_t b = 0; b < n_basis; ++b, ++s) {
        s->ud = s->u;
        s->pd = s->p;
        s->w = weight_update_q28(s->w, g_q31, s->pd, c->cfg.w_max_q28, &c->stats.w_sat);
    }
}

void dp_cereb_step(dp_cereb_t *c, uint8_t cs, int32_t us_q30, dp_cereb_out_t *out)
{
    DP_ASSERT(c != NULL && out != NULL);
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
    const int learn = c->learning != 0;
    const int fused = learn && D > 0;
    int32_t e_q30 = error_q30(us_q30, cfg->k_noi_q30, cr_delayed);
    int32_t g_q31 = learning_gain_q31(cfg->eta_q31, e_q30);

    int64_t acc = fused ? bases_step_learn(c, cs, cs_delayed, g_q31) : bases_step(c, cs, cs_delayed);
    int32_t cr = cr_from_acc_q44(acc, st);

    if (D == 0) {
        /* No delay: e_k needs CR_k itself, and p_{k-D} is p_k; a second pass does the update. */
        e_q30 = error_q30(us_q30, cfg->k_noi_q30, cr);
        g_q31 = learning_gain_q31(cfg->eta_q31, e_q30);
        if (learn)
            bases_update_undelayed(c, g_q31);
    } else {
        c->mem.cr_ring[c->ring_pos] = cr;
        c->ring_pos = (uint16_t)(c->ring_pos + 1u == D ? 0u : c->ring_pos + 1u);
    }
    if (c->k != UINT32_MAX)
        ++c->k;
    out->cr_q30 = cr;
    out->e_q30 = e_q30;
}
