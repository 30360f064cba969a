/* CUnit suite of the fixed-point helpers and the host's double-to-fixed boundary: edge tables and random sweeps. */
#include <CUnit/CUnit.h>
#include <math.h>
#include <stdint.h>

#include "dacpaint/coeffs.h"
#include "dacpaint/fixed.h"
#include "support/cu_run.h"

/* Exact floor(x / 2^s) through 128-bit arithmetic, independent of the helpers' bias trick. */
static int64_t floor_div_ref(int64_t x, unsigned s)
{
    __int128 d = (__int128)1 << s;
    __int128 q = (__int128)x / d;
    if ((__int128)x % d != 0 && x < 0)
        --q;
    return (int64_t)q;
}

static uint64_t lcg(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return *s;
}

static void test_floor_and_round(void)
{
    const int64_t edges[] = {0,
                             1,
                             -1,
                             2,
                             -2,
                             3,
                             -3,
                             (1ll << 29),
                             -(1ll << 29),
                             (1ll << 29) + 1,
                             -(1ll << 29) - 1,
                             (1ll << 30) - 1,
                             -(1ll << 30) + 1,
                             (1ll << 60),
                             -(1ll << 60),
                             (1ll << 61) - 1,
                             -(1ll << 61) + 1};
    const unsigned shifts[] = {1, 14, 30, 33, 44, 60};
    for (unsigned i = 0; i < sizeof edges / sizeof edges[0]; ++i)
        for (unsigned j = 0; j < sizeof shifts / sizeof shifts[0]; ++j) {
            unsigned s = shifts[j];
            CU_ASSERT_EQUAL(dp_asr_floor_s64(edges[i], s), floor_div_ref(edges[i], s));
            CU_ASSERT_EQUAL(dp_asr_round_s64(edges[i], s), floor_div_ref(edges[i] + (1ll << (s - 1)), s));
        }
    /* Half up, not half away from zero: -1.5 -> -1, 1.5 -> 2, -2.5 -> -2. */
    CU_ASSERT_EQUAL(dp_asr_round_s64(-3, 1), -1);
    CU_ASSERT_EQUAL(dp_asr_round_s64(3, 1), 2);
    CU_ASSERT_EQUAL(dp_asr_round_s64(-5, 1), -2);
    CU_ASSERT_EQUAL(dp_asr_floor_s64(-1, 30), -1);
    uint64_t st = 1;
    for (int n = 0; n < 200000; ++n) {
        int64_t x = (int64_t)(lcg(&st) >> 3) - (1ll << 60);
        unsigned s = 1u + (unsigned)(lcg(&st) >> 58) % 59u;
        CU_ASSERT_EQUAL_FATAL(dp_asr_floor_s64(x, s), floor_div_ref(x, s));
    }
}

/* floor(x / 2^s) of an exact 128-bit value. */
static int64_t floor128(__int128 x, unsigned s)
{
    __int128 d = (__int128)1 << s;
    __int128 q = x / d;
    if (x % d != 0 && x < 0)
        --q;
    return (int64_t)q;
}

/* SMMUL's and SMMULR's products, both forms, against 128-bit arithmetic: edges, then random operands. */
static void test_dsp_products(void)
{
    const int32_t as[] = {0,
                          1,
                          -1,
                          2,
                          -2,
                          0xFFFF,
                          -0xFFFF,
                          0x10000,
                          -0x10000,
                          0x10001,
                          -0x10001,
                          0x7FFF,
                          -0x8000,
                          (1 << 29) - 1,
                          1 << 29,
                          (1 << 30) - 1,
                          1 << 30,
                          -(1 << 30),
                          0x7FFFFFFF,
                          INT32_MIN,
                          INT32_MIN + 1,
                          0x7FFFFFFE,
                          -0x7FFFFFFE};
    /* Q31 gains (the stages) and the update's b, both anywhere in [0, 2^31). */
    const int32_t cs[] = {0,       1,       2,          0x7FFF,  0x8000,     0xFFFF,
                          0x10000, 0x10001, 0x3FFF8000, 1 << 30, 0x7FFFFFFE, 0x7FFFFFFF};
    const int32_t bs[] = {0, 1, 2, 0xFFFF, 0x10000, 0x10001, (1 << 29) - 1, 1 << 29, (1 << 30) - 1, 0x7FFFFFFF};
    for (unsigned i = 0; i < sizeof as / sizeof as[0]; ++i) {
        for (unsigned j = 0; j < sizeof cs / sizeof cs[0]; ++j) {
            int32_t ref = (int32_t)floor128((__int128)as[i] * cs[j] + ((__int128)1 << 31), 32);
            CU_ASSERT_EQUAL(dp_smmulr_s32_wide(as[i], cs[j]), ref);
            CU_ASSERT_EQUAL(dp_smmulr_s32_split(as[i], cs[j]), ref);
        }
        for (unsigned j = 0; j < sizeof bs / sizeof bs[0]; ++j) {
            int32_t ref = (int32_t)floor128((__int128)as[i] * bs[j] + ((__int128)1 << 31), 32);
            CU_ASSERT_EQUAL(dp_smmulr_s32_wide(as[i], bs[j]), ref);
            CU_ASSERT_EQUAL(dp_smmulr_s32_split(as[i], bs[j]), ref);
            CU_ASSERT_EQUAL(dp_smmulr_s32(as[i], bs[j]), ref);
        }
    }
    /* Rounding half up: 2^31 / 2^32 = 1/2 -> 1, -2^31 / 2^32 = -1/2 -> 0, -(2^31 + 1) / 2^32 -> -1. */
    CU_ASSERT_EQUAL(dp_smmulr_s32_wide(1 << 15, 1 << 16), 1);
    CU_ASSERT_EQUAL(dp_smmulr_s32_split(-(1 << 15), 1 << 16), 0);
    CU_ASSERT_EQUAL(dp_smmulr_s32_split(-(1 << 15) - 1, 1 << 16), -1);
    CU_ASSERT_EQUAL(dp_floor16_s32(-1), -1);
    CU_ASSERT_EQUAL(dp_floor16_s32(-65536), -1);
    CU_ASSERT_EQUAL(dp_floor16_s32(-65537), -2);
    CU_ASSERT_EQUAL(dp_floor16_s32(INT32_MIN), -32768);
    uint64_t st = 2;
    for (int n = 0; n < 500000; ++n) {
        int32_t a = (int32_t)(uint32_t)(lcg(&st) >> 32);
        int32_t c = (int32_t)(lcg(&st) >> 33); /* [0, 2^31) */
        int32_t b = (int32_t)(lcg(&st) >> 33);
        int32_t r1 = (int32_t)floor128((__int128)a * c + ((__int128)1 << 31), 32);
        int32_t r2 = (int32_t)floor128((__int128)a * b + ((__int128)1 << 31), 32);
        CU_ASSERT_EQUAL_FATAL(dp_smmulr_s32_wide(a, c), r1);
        CU_ASSERT_EQUAL_FATAL(dp_smmulr_s32_split(a, c), r1);
        CU_ASSERT_EQUAL_FATAL(dp_smmulr_s32_wide(a, b), r2);
        CU_ASSERT_EQUAL_FATAL(dp_smmulr_s32_split(a, b), r2);
    }
}

static void test_saturating(void)
{
    uint32_t sat = 0;
    CU_ASSERT_EQUAL(dp_clamp_s32(5, -3, 3, &sat), 3);
    CU_ASSERT_EQUAL(dp_clamp_s32(-5, -3, 3, &sat), -3);
    CU_ASSERT_EQUAL(dp_clamp_s32(3, -3, 3, &sat), 3);
    CU_ASSERT_EQUAL(sat, 2u);
    CU_ASSERT_EQUAL(dp_clamp_s32((int64_t)INT32_MAX + 1, INT32_MIN, INT32_MAX, &sat), INT32_MAX);
    CU_ASSERT_EQUAL(dp_clamp_s32((int64_t)INT32_MIN - 1, INT32_MIN, INT32_MAX, &sat), INT32_MIN);
    CU_ASSERT_EQUAL(sat, 4u);
}

static void test_boundary(void)
{
    int32_t v = 123;
    CU_ASSERT_EQUAL(dp_q30_from_double(NAN, &v), DP_E_NOTFINITE);
    CU_ASSERT_EQUAL(dp_q30_from_double(INFINITY, &v), DP_E_NOTFINITE);
    CU_ASSERT_EQUAL(dp_q30_from_double(-INFINITY, &v), DP_E_NOTFINITE);
    CU_ASSERT_EQUAL(dp_q30_from_double(2.0, &v), DP_E_RANGE);
    CU_ASSERT_EQUAL(v, 123);
    CU_ASSERT_EQUAL(dp_q30_from_double(-2.0, &v), DP_OK);
    CU_ASSERT_EQUAL(v, INT32_MIN);
    CU_ASSERT_EQUAL(dp_q30_from_double(0.5, &v), DP_OK);
    CU_ASSERT_EQUAL(v, 1 << 29);
    CU_ASSERT_EQUAL(dp_q24_from_double(-0.15, &v), DP_OK);
    CU_ASSERT(fabs(dp_q24_to_double(v) + 0.15) <= ldexp(1, -25));
    CU_ASSERT_EQUAL(dp_q24_from_double(200.0, &v), DP_E_RANGE);
    CU_ASSERT_EQUAL(dp_q30_from_double_sat(NAN), 0);
    CU_ASSERT_EQUAL(dp_q30_from_double_sat(1e300), INT32_MAX);
    CU_ASSERT_EQUAL(dp_q30_from_double_sat(-1e300), INT32_MIN);
    CU_ASSERT_EQUAL(dp_q24_from_double_sat(-INFINITY), INT32_MIN);
    int32_t g = 0;
    CU_ASSERT_EQUAL(dp_q31_gain_from_tau(0.02, 1.0, &g), DP_OK);
    CU_ASSERT_EQUAL(g, 42523025); /* round(2^31 (1 - exp(-0.02))) */
    CU_ASSERT(fabs(ldexp(g, -31) / -expm1(-0.02) - 1.0) < 2e-8);
    CU_ASSERT_EQUAL(dp_q31_gain_from_tau(0.02, 1e-5, &g), DP_E_RANGE); /* rounds to 2^31 */
    CU_ASSERT_EQUAL(dp_q31_gain_from_tau(0.02, 1e11, &g), DP_E_RANGE); /* rounds to 0 */
    CU_ASSERT_EQUAL(dp_q31_gain_from_tau(NAN, 1.0, &g), DP_E_NOTFINITE);
    CU_ASSERT_EQUAL(dp_q31_gain_from_tau(0.02, -1.0, &g), DP_E_RANGE);
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("fixed", NULL, NULL);
    CU_add_test(s, "floor and round-half-up shifts", test_floor_and_round);
    CU_add_test(s, "SMMUL and SMMULR products, both forms exact", test_dsp_products);
    CU_add_test(s, "clamp: bounds and the saturation count", test_saturating);
    CU_add_test(s, "double-to-fixed boundary", test_boundary);
    return dp_cu_run();
}
