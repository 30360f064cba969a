/* The bases' loop tuned for x86-64 (SSE2, the architecture's baseline): the plain C's arithmetic, bit for bit. */
#include <emmintrin.h>

#include "../cereb_bases.h"

/*
 * The plain loop (src/cereb/cereb_bases.c) compiles to about 68 instructions per basis here: the four stages
 * are four scalar 64-bit products with their sign extensions, shifts and adds. This one steps a basis's four
 * filter states as one vector [u, p, ud, pd] (the first 16 bytes of dp_cereb_basis_t), two stages per
 * PMULUDQ, which multiplies lanes 0 and 2 into two 64-bit products:
 *
 * - PMULUDQ is unsigned, the stage's d = in - 2x is signed (|d| < 2^31): d + 2^31 is its unsigned image
 *   (in [0, 2^32)), and (d + 2^31) c + K with K = 2^31 - 2^31 c is d c + 2^31 exactly (mod 2^64, and the
 *   true value is within ±2^62), so its high 32 bits are dp_smmulr_s32(d, c), the plain C's rounded stage;
 * - the rise stages (u, ud: lanes 0, 2) take in + 2^31 - 2x with in + 2^31 formed once per CS; their
 *   results are the products' high words shifted down (PSRLQ 32) and added to lanes 0, 2;
 * - the decay stages (p, pd: lanes 1, 3) take u + 2^31 - 2p, formed in lanes 0, 2 from the new u, ud and
 *   p, pd shifted down; their results are the products' high words, already in lanes 1, 3 (PAND);
 * - the CR term and the weight update are the plain C's arithmetic in scalar 64-bit code on p and pd.
 *
 * The bases are walked replica by replica, the five CSs of a replica in turn (basis i n + j), so that a
 * replica's gain vectors and the five CS inputs stay in registers; the sums are exact integers, so the
 * order does not change the result. Held to the plain C by tests/test_cereb.c (tests/support/tuned_check.c).
 */
/*
 * One basis: the four stages, then the CR term (returned) and the weight update with its clamp. p and pd are
 * read back from the stored vector: the empty asm with a memory clobber (no instruction) keeps the compiler from
 * extracting them from the register instead, which costs three instructions each (PSHUFD, MOVD, MOVSXD) against
 * one sign-extending load. The clamp is dp_cereb_update's: w + Δw (|w| <= w_max on entry, |Δw| < 2^28, so the
 * 64-bit sum is exact) leaves [-w_max, w_max] exactly when (uint64)(x + w_max) > 2 w_max, and then on Δw's side.
 */
static DP_INLINE int64_t dp_sse2_basis(dp_cereb_basis_t *s, __m128i in, __m128i gr, __m128i kr, __m128i gd, __m128i kd,
                                       __m128i odd, __m128i bias, int64_t g, int64_t w_max, uint32_t *sat)
{
    const __m128i x = _mm_loadu_si128((const __m128i *)(void *)s);
    /* u, ud: lanes 0, 2, plus 2^31 (kr carries 2^63): xb holds u + 2^31, p, ud + 2^31, pd */
    const __m128i dr = _mm_sub_epi32(in, _mm_add_epi32(x, x));
    const __m128i xb = _mm_add_epi32(x, _mm_srli_epi64(_mm_add_epi64(_mm_mul_epu32(dr, gr), kr), 32));
    /* p, pd: lanes 1, 3, from u + 2^31 - 2p in lanes 0, 2; the OR puts 2^31 in lanes 0, 2, which the add
       takes off u + 2^31 and ud + 2^31 again */
    const __m128i pp = _mm_srli_epi64(xb, 32);
    const __m128i dd = _mm_sub_epi32(xb, _mm_add_epi32(pp, pp));
    _mm_storeu_si128(
        (__m128i *)(void *)s,
        _mm_add_epi32(xb, _mm_or_si128(_mm_and_si128(_mm_add_epi64(_mm_mul_epu32(dd, gd), kd), odd), bias)));
    __asm__("" ::: "memory");
    const int64_t w = s->w, pd = (int32_t)s->pd;
    /* dp_cereb_cr_factor(p) in unsigned arithmetic (p >= 0), so that its widening is free */
    const int64_t term = w * (int64_t)(((uint32_t)s->p + 16u) >> 5);
    const int64_t dw = dp_asr_round_s64(g * pd, 32); /* dp_smmulr_s32(g, pd) */
    int64_t x_w = w + dw;
    if ((uint64_t)(x_w + w_max) > 2u * (uint64_t)w_max) {
        ++*sat;
        x_w = dw >= 0 ? w_max : -w_max;
    }
    s->w = (int32_t)x_w;
    return term;
}

int64_t dp_cereb_bases_step(dp_cereb_t *c, unsigned cs, unsigned cs_delayed, int32_t g_q31)
{
    const unsigned n = c->cfg.n_replicas;
    const __m128i odd = _mm_set_epi32(-1, 0, -1, 0), bias = _mm_set_epi32(0, INT32_MIN, 0, INT32_MIN);
    const __m128i half = _mm_set1_epi64x((int64_t)1 << 31);
    const __m128i half_r = _mm_set1_epi64x(((int64_t)1 << 31) + INT64_MIN); /* 2^31 + 2^63 (mod 2^64) */
    const int64_t g = g_q31, w_max = c->cfg.w_max_q28;
    __m128i in[DP_CEREB_N_CS];
    for (unsigned i = 0; i < DP_CEREB_N_CS; ++i, cs >>= 1, cs_delayed >>= 1) {
        const int32_t x = (cs & 1u) ? DP_CEREB_CS_ONE_Q31 : 0, xd = (cs_delayed & 1u) ? DP_CEREB_CS_ONE_Q31 : 0;
        in[i] = _mm_add_epi32(_mm_set_epi32(0, xd, 0, x), bias);
    }
    int64_t acc = 0;
    uint32_t sat = 0;
    dp_cereb_basis_t *s = c->mem.basis;
    for (unsigned j = 0; j < n; ++j, ++s) {
        /*
         * [c_r, c_d, 0, 0] by one 64-bit load; then [c, 0, c, 0] and K = 2^31 - 2^31 c per 64-bit lane, kr with
         * 2^63 more (the rise stages' results come out plus 2^31, the decay stages' input bias).
         */
        const __m128i rd = _mm_loadl_epi64((const __m128i *)(const void *)c->gain_q31[j]);
        const __m128i gr = _mm_shuffle_epi32(rd, _MM_SHUFFLE(2, 0, 2, 0)),
                      gd = _mm_shuffle_epi32(rd, _MM_SHUFFLE(2, 1, 2, 1));
        const __m128i kr = _mm_sub_epi64(half_r, _mm_slli_epi64(gr, 31));
        const __m128i kd = _mm_sub_epi64(half, _mm_slli_epi64(gd, 31));
        acc += dp_sse2_basis(s, in[0], gr, kr, gd, kd, odd, bias, g, w_max, &sat);
        acc += dp_sse2_basis(s + n, in[1], gr, kr, gd, kd, odd, bias, g, w_max, &sat);
        acc += dp_sse2_basis(s + 2 * n, in[2], gr, kr, gd, kd, odd, bias, g, w_max, &sat);
        acc += dp_sse2_basis(s + 3 * n, in[3], gr, kr, gd, kd, odd, bias, g, w_max, &sat);
        acc += dp_sse2_basis(s + 4 * n, in[4], gr, kr, gd, kd, odd, bias, g, w_max, &sat);
    }
    c->stats.w_sat += sat;
    return acc;
}
