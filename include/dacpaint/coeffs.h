/* The host's one boundary from SI doubles to the core's fixed-point formats (and back, for output). */
#ifndef DACPAINT_COEFFS_H
#define DACPAINT_COEFFS_H

#include <stdint.h>

#include "dacpaint/cereb.h"
#include "dacpaint/config.h"
#include "dacpaint/context.h"
#include "dacpaint/reactive.h"
#include "dacpaint/status.h"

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

/*
 * The cerebellum section of cfg (with experiment.period) in the core's
 * formats. Returns DP_OK, or a status with a one-line reason in why.
 */
dp_status_t dp_coeffs_cereb(const dp_config_t *cfg, dp_cereb_config_t *out, const char **why);

/*
 * The reactive section of cfg (with the working area, home and the period)
 * in the core's formats; positions in workspace coordinates, the area
 * centred on 0. The re-issue rise is model.md's 0.1.
 */
dp_status_t dp_coeffs_reactive(const dp_config_t *cfg, uint32_t seed, dp_reactive_config_t *out, const char **why);

/* The context section: absence_iterations = round(absence_after / period), 1..2^31. */
dp_status_t dp_coeffs_context(const dp_config_t *cfg, dp_context_config_t *out, const char **why);

#endif
