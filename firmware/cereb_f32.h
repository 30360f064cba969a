/* A float32 cerebellum step, the straightforward way: only for the instruction-count comparison with the core. */
#ifndef DP_FW_CEREB_F32_H
#define DP_FW_CEREB_F32_H

#include <stdint.h>

#include "dacpaint/cereb.h"

typedef struct {
    float u, p, ud, pd, w;
} dp_f32_basis_t;

/* The same model as dp_cereb_step (fused loop over the bases, delayed bank for p_{k-D}), in float. */
typedef struct {
    unsigned n, delay, ring_pos;
    float a_rise[DP_CEREB_MAX_REPLICAS], c_rise[DP_CEREB_MAX_REPLICAS];
    float a_decay[DP_CEREB_MAX_REPLICAS], c_decay[DP_CEREB_MAX_REPLICAS];
    float eta, k_noi, w_max;
    dp_f32_basis_t basis[DP_CEREB_MAX_BASES];
    uint8_t cs_ring[DP_CEREB_MAX_DELAY];
    float cr_ring[DP_CEREB_MAX_DELAY];
} dp_f32_cereb_t;

/* From the core's fixed-point config; zero state. */
void dp_f32_cereb_init(dp_f32_cereb_t *c, const dp_cereb_config_t *cfg);
/* One iteration (D >= 1, learning on, as the default); cs bit i = CS i, us in [0, 1]; returns CR_k, *e = e_k. */
float dp_f32_cereb_step(dp_f32_cereb_t *c, uint8_t cs, float us, float *e);

#endif
