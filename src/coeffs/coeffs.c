/* The host's scalar conversions from SI doubles to the core's fixed-point formats. */
#include "dacpaint/coeffs.h"

#include <math.h>
#include <string.h>

/* round(v * 2^shift) into int32 [lo, hi]. */
static dp_status_t to_fixed(double v, int shift, double lo, double hi, int32_t *out)
{
    if (!isfinite(v))
        return DP_E_NOTFINITE;
    double s = ldexp(v, shift);
    double r = floor(s + 0.5);
    if (r < lo || r > hi)
        return DP_E_RANGE;
    *out = (int32_t)r;
    return DP_OK;
}

dp_status_t dp_q30_from_double(double v, int32_t *out)
{
    return to_fixed(v, 30, (double)INT32_MIN, (double)INT32_MAX, out);
}
dp_status_t dp_q24_from_double(double v, int32_t *out)
{
    return to_fixed(v, 24, (double)INT32_MIN, (double)INT32_MAX, out);
}
dp_status_t dp_q28_from_double(double v, int32_t *out)
{
    return to_fixed(v, 28, (double)INT32_MIN, (double)INT32_MAX, out);
}
dp_status_t dp_q31_from_double(double v, int32_t *out)
{
    return to_fixed(v, 31, (double)INT32_MIN, (double)INT32_MAX, out);
}

static int32_t to_fixed_sat(double v, int shift)
{
    if (isnan(v))
        return 0;
    double r = floor(ldexp(v, shift) + 0.5);
    if (r >= (double)INT32_MAX)
        return INT32_MAX;
    if (r <= (double)INT32_MIN)
        return INT32_MIN;
    return (int32_t)r;
}
int32_t dp_q30_from_double_sat(double v)
{
    return to_fixed_sat(v, 30);
}
int32_t dp_q24_from_double_sat(double v)
{
    return to_fixed_sat(v, 24);
}

/* 1 - exp(-Ts/tau) from expm1 (no cancellation for tau >> Ts), rounded to Q31: relative error <= 2^-32 / gain. */
dp_status_t dp_q31_gain_from_tau(double period, double tau, int32_t *out)
{
    if (!isfinite(period) || !isfinite(tau))
        return DP_E_NOTFINITE;
    if (period <= 0.0 || tau <= 0.0)
        return DP_E_RANGE;
    double r = floor(ldexp(-expm1(-period / tau), 31) + 0.5);
    if (r < 1.0 || r > (double)INT32_MAX)
        return DP_E_RANGE;
    *out = (int32_t)r;
    return DP_OK;
}

long dp_coeffs_delay_iterations(double delta, double period)
{
    return lround(delta / period);
}
