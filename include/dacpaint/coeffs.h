/* The host's scalar conversions from SI doubles to the core's fixed-point formats (and back, for output); config_map.h applies them to a config. */
#ifndef DACPAINT_COEFFS_H
#define DACPAINT_COEFFS_H

#include <stdint.h>

#include "dacpaint/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Scalar conversions, rounding to nearest; DP_E_NOTFINITE for NaN or
 * infinity, DP_E_RANGE when the value does not fit the format.
 */
dp_status_t dp_q30_from_double(double v, int32_t *out);
dp_status_t dp_q24_from_double(double v, int32_t *out);
dp_status_t dp_q28_from_double(double v, int32_t *out);
dp_status_t dp_q31_from_double(double v, int32_t *out);
/* A filter gain 1 - exp(-Ts/tau) in Q31; DP_E_RANGE when it rounds to 0 or to 2^31 (1). */
dp_status_t dp_q31_gain_from_tau(double period, double tau, int32_t *out);

/* Clamping conversions for measured signals (US, distances): NaN gives 0, values clamp to the format. */
int32_t dp_q30_from_double_sat(double v);
int32_t dp_q24_from_double_sat(double v);

static inline double dp_q30_to_double(int32_t v)
{
    return (double)v / (double)(1u << 30);
}
static inline double dp_q28_to_double(int32_t v)
{
    return (double)v / (double)(1u << 28);
}
static inline double dp_q24_to_double(int32_t v)
{
    return (double)v / (double)(1u << 24);
}

/* D = round(delta / period). */
long dp_coeffs_delay_iterations(double delta, double period);

#ifdef __cplusplus
}
#endif

#endif
