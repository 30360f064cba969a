/* Double-precision reference of the cerebellum (model.md §2.1-2.3), with p_{k-D} taken from stored history. */
#ifndef DP_TEST_CEREB_REF_H
#define DP_TEST_CEREB_REF_H

#include <stdint.h>

#include "dacpaint/cereb.h"
#include "dacpaint/config.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct dp_ref_cereb dp_ref_cereb_t;

/* From the SI config: a = exp(-Ts/tau_rise), b = exp(-Ts/tau_decay) exactly, D = round(delta/Ts). */
dp_ref_cereb_t *dp_ref_cereb_create(const dp_config_t *cfg);
/* From the core's config: the same quantised gains the core uses (isolates the arithmetic error). */
dp_ref_cereb_t *dp_ref_cereb_create_fixed(const dp_cereb_config_t *fc);
void dp_ref_cereb_destroy(dp_ref_cereb_t *r);
/*
 * Rounds every weight update η e p_{k-D} to a multiple of lsb (0: exact, the default), the one quantisation no
 * 32-bit weight avoids (2^-28 for Q28): what the model's CR does with only that is its conditioning at the
 * weight's resolution (tests/test_cereb.c, the issue #22 sweep).
 */
void dp_ref_cereb_set_update_lsb(dp_ref_cereb_t *r, double lsb);
void dp_ref_cereb_step(dp_ref_cereb_t *r, uint8_t cs, double us, double *cr, double *e);
/* State of basis b (i*n + j) after the last step. */
double dp_ref_cereb_p(const dp_ref_cereb_t *r, int b);
double dp_ref_cereb_w(const dp_ref_cereb_t *r, int b);

#ifdef __cplusplus
}
#endif

#endif
