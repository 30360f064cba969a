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

static void test_mulhi(void)
{
    const uint32_t xs[] = {0, 1, 0xFFFF, 0x10000, 0x10001, (1u << 30) - 1, 1u << 30, 0x7FFFFFFFu, 0xFFFFFFFFu};
    const uint16_t cs[] = {0, 1, 2, 0x7FFF, 0x8000, 0xFFFE, 0xFFFF};
    for (unsigned i = 0; i < sizeof xs / sizeof xs[0]; ++i)
        for (unsigned j = 0; j < sizeof cs / sizeof cs[0]; ++j) {
            uint32_t ref = (uint32_t)(((uint64_t)xs[i] * cs[j]) >> 16);
            CU_ASSERT_EQUAL(dp_mulhi_u32_u16_split(xs[i], cs[j]), ref);
            CU_ASSERT_EQUAL(dp_mulhi_u32_u16_wide(xs[i], cs[j]), ref);
            CU_ASSERT_EQUAL(dp_mulhi_u32_u16(xs[i], cs[j]), ref);
        }
    uint64_t st = 2;
    for (int n = 0; n < 500000; ++n) {
        uint32_t x = (uint32_t)(lcg(&st) >> 32);
        uint16_t c = (uint16_t)(lcg(&st) >> 48);
        uint32_t ref = (uint32_t)(((uint64_t)x * c) >> 16);
        CU_ASSERT_EQUAL_FATAL(dp_mulhi_u32_u16_split(x, c), ref);
        CU_ASSERT_EQUAL_FATAL(dp_mulhi_u32_u16_wide(x, c), ref);
    }
}

static void test_saturating(void)
{
    uint32_t sat = 0;
    CU_ASSERT_EQUAL(dp_add_sat_s32(INT32_MAX, 1, &sat), INT32_MAX);
    CU_ASSERT_EQUAL(dp_add_sat_s32(INT32_MIN, -1, &sat), INT32_MIN);
    CU_ASSERT_EQUAL(dp_add_sat_s32(INT32_MAX, INT32_MIN, &sat), -1);
    CU_ASSERT_EQUAL(dp_add_sat_s32(INT32_MAX - 1, 1, &sat), INT32_MAX);
    CU_ASSERT_EQUAL(sat, 2u);
    CU_ASSERT_EQUAL(dp_clamp_s32(5, -3, 3, &sat), 3);
    CU_ASSERT_EQUAL(dp_clamp_s32(-5, -3, 3, &sat), -3);
    CU_ASSERT_EQUAL(dp_clamp_s32(3, -3, 3, &sat), 3);
    CU_ASSERT_EQUAL(sat, 4u);
    sat = 0;
    CU_ASSERT_EQUAL(dp_mul_q30_sat(DP_Q30_ONE, DP_Q30_ONE, &sat), DP_Q30_ONE);
    CU_ASSERT_EQUAL(dp_mul_q30_sat(-DP_Q30_ONE, DP_Q30_ONE / 2, &sat), -DP_Q30_ONE / 2);
    CU_ASSERT_EQUAL(dp_mul_q30_sat(INT32_MIN, INT32_MIN, &sat), INT32_MAX); /* (-2)(-2) = 4: saturates */
    CU_ASSERT_EQUAL(dp_mul_q30_sat(INT32_MIN, INT32_MAX, &sat), INT32_MIN);
    CU_ASSERT_EQUAL(dp_mul_q30_sat(3, 1 << 29, &sat), 2);   /* 1.5 rounds half up */
    CU_ASSERT_EQUAL(dp_mul_q30_sat(-3, 1 << 29, &sat), -1); /* -1.5 rounds half up */
    CU_ASSERT_EQUAL(sat, 2u);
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
    uint16_t g = 0;
    CU_ASSERT_EQUAL(dp_u16_gain_from_tau(0.02, 1.0, &g), DP_OK);
    CU_ASSERT_EQUAL(g, 1298);
    CU_ASSERT_EQUAL(dp_u16_gain_from_tau(0.02, 1e-5, &g), DP_E_RANGE); /* rounds to 2^16 */
    CU_ASSERT_EQUAL(dp_u16_gain_from_tau(0.02, 1e6, &g), DP_E_RANGE);  /* rounds to 0 */
    CU_ASSERT_EQUAL(dp_u16_gain_from_tau(NAN, 1.0, &g), DP_E_NOTFINITE);
    CU_ASSERT_EQUAL(dp_u16_gain_from_tau(0.02, -1.0, &g), DP_E_RANGE);
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("fixed", NULL, NULL);
    CU_add_test(s, "floor and round-half-up shifts", test_floor_and_round);
    CU_add_test(s, "32 x 16 high product, both forms exact", test_mulhi);
    CU_add_test(s, "saturating add, clamp, Q30 multiply", test_saturating);
    CU_add_test(s, "double-to-fixed boundary", test_boundary);
    return dp_cu_run();
}
