/* The cerebellum's per-basis arithmetic (private): one plain C definition, and the loop the tuned files replace. */
#ifndef DP_CEREB_BASES_H
#define DP_CEREB_BASES_H

#include <stdint.h>

#include "dacpaint/cereb.h"
#include "dacpaint/fixed.h"

/* The per-basis steps are always inlined (even at -Os); once-per-step code is DP_NOINLINE (fixed.h). */
#define DP_INLINE DP_ALWAYS_INLINE

/* A CS bit as the first stage's input, Q31: 1 is 1 - 2^-31, the largest Q31 value. */
#define DP_CEREB_CS_ONE_Q31 0x7FFFFFFF

/*
 * One unit-gain low-pass stage x <- x + c (in - x) whose state has half the
 * input's scale: in in Q(f+1), x in Qf, 0 <= 2x, in < 2^31. d = in - 2x is
 * the difference in Q(f+1) (|d| < 2^31) and the step round(d c / 2^32),
 * half up, with c the gain in Q31 (gain_q31: the config's c_rise_q31,
 * c_decay_q31), is Qf. That is one SMMLAR. The rounding is off the exact
 * step by <= 1/2 LSB (4.7e-10 in Q30, 9.3e-10 in Q29) per stage per step
 * and unbiased; issue #12's floor (SMMLA) lowered every state by about
 * 1/(2c) LSB, which at k_noi 1.9, 20 replicas, δ 0.4 s moved the CR by 3e-3
 * (docs/fixed-point.md, the error budget). The step never takes x past
 * in / 2 (c < 1: |d c / 2^32| < |d| / 2, so for d = 2m or 2m + 1 >= 0 the
 * rounded step is <= m, and for d < 0 it is >= d / 2): stage 1 (in = 0 or
 * 2^31 - 1) keeps u in [0, 2^30), stage 2 (in = u) p in [0, 2^29).
 */
static DP_INLINE int32_t dp_cereb_stage(int32_t x, int32_t in, int32_t c_q31)
{
    return x + dp_smmulr_s32(in - 2 * x, c_q31);
}

/*
 * The CR term's factor: p (Q29) rounded half up to Q24 (q <= 2^24), so that
 * w (Q28) x q is Q52 with |w q| < 2^55 and 160 terms stay below 2^62.4 in 64
 * bits. The rounding moves each p by <= 2^-25 (3.0e-8); Q16 (issue #12's,
 * 7.6e-6) was the second-largest error against the model at k_noi > 1
 * (docs/fixed-point.md, the error budget). The CR is recomputed every step
 * from the exact states, so this does not accumulate.
 */
static DP_INLINE int32_t dp_cereb_cr_factor(int32_t p_q29)
{
    return (p_q29 + (1 << 4)) >> 5; /* p >= 0: a shift of a nonnegative value */
}

/*
 * w + η e p_{k-D}, g = η e in Q31 (|g| <= 0.975): Δw = round(g pd / 2^32)
 * half up (SMMULR), Q31 x Q29 / 2^32 = Q28, |Δw| < 2^28 (the update is what
 * accumulates, so it is rounded, not truncated); then clamped to ±w_max
 * (counted). w + Δw can leave ±w_max only on Δw's side, and that bound minus
 * Δw cannot overflow, so no sum is formed that might.
 */
static DP_INLINE int32_t dp_cereb_update(int32_t w, int32_t g_q31, int32_t pd_q29, int32_t w_max, uint32_t *sat)
{
    const int32_t dw = dp_smmulr_s32(g_q31, pd_q29);
    if (dw >= 0 ? w > w_max - dw : w < -w_max - dw) {
        ++*sat;
        return dw >= 0 ? w_max : -w_max;
    }
    return w + dw;
}

/*
 * The bases' loop: for every basis (CS i, replica j) the two stages on cs_i,
 * the two on the delayed cs_i, the CR term with w_k, and w_{k+1} with the
 * gain g_q31 (0: the weights stay). Returns Σ w q (Q52); clamps counted in
 * c->stats.w_sat. src/cereb/cereb_bases.c is the plain C (Cortex-M3, RV32);
 * on Cortex-M4/M7 src/cereb/armv7m/cereb_bases_dsp.c replaces it, on
 * Cortex-M0/M0+ src/cereb/armv6m/cereb_bases_m0.c, on an x86-64 host
 * src/cereb/x86/cereb_bases_sse2.c (each bit for bit the same, tested by
 * tests/support/tuned_check.c: under QEMU by firmware/tuned_main.c, on the
 * host by tests/test_cereb.c).
 */
int64_t dp_cereb_bases_step(dp_cereb_t *c, unsigned cs, unsigned cs_delayed, int32_t g_q31);

#endif
