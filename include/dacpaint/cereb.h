/* The fixed-point cerebellum (model.md §2.1-2.3): CS from distance, cortical bases, CR, error, learning. */
#ifndef DACPAINT_CEREB_H
#define DACPAINT_CEREB_H

#include <stddef.h>
#include <stdint.h>

#include "dacpaint/fixed.h"
#include "dacpaint/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Capacities: the limits a config is checked against; buffers are the caller's (see dp_cereb_mem_t). */
#define DP_CEREB_N_CS 5                                            /* CS thresholds */
#define DP_CEREB_MAX_REPLICAS 32                                   /* n, replicas per CS */
#define DP_CEREB_MAX_BASES (DP_CEREB_N_CS * DP_CEREB_MAX_REPLICAS) /* 5 n */
#define DP_CEREB_MAX_DELAY 100                                     /* D, iterations (2 s at 50 Hz) */

/* k_noi's largest value, 1.95 in Q30: e = US - k_noi CR stays in [-1.95, 1] and η e in Q31. */
#define DP_CEREB_K_NOI_MAX_Q30 2093796557

/*
 * The cerebellum's configuration in the core's formats. The host fills it
 * from SI values in one place (dp_config_map_cereb, coeffs.h); a firmware image
 * may keep a const copy.
 */
typedef struct {
    int32_t threshold_q24[DP_CEREB_N_CS];       /* θ_i, m, Q24; each >= 0 */
    uint8_t n_replicas;                         /* n, 1..DP_CEREB_MAX_REPLICAS */
    int32_t c_rise_q31[DP_CEREB_MAX_REPLICAS];  /* 1 - a_j = 1 - exp(-Ts/τr_j), Q31, 1..INT32_MAX */
    int32_t c_decay_q31[DP_CEREB_MAX_REPLICAS]; /* 1 - b_j = 1 - exp(-Ts/τd_j), Q31, 1..INT32_MAX */
    uint16_t delay;                             /* D = round(δ/Ts), 0..DP_CEREB_MAX_DELAY */
    int32_t eta_q31;                            /* η, Q31, 0..2^30 (η <= 0.5) */
    int32_t k_noi_q30;                          /* k_noi, Q30, 0..DP_CEREB_K_NOI_MAX_Q30 (1.95) */
    int32_t w_max_q28;                          /* w_max, Q28, 1..INT32_MAX - 1 */
} dp_cereb_config_t;

/*
 * One basis: the filter pair on cs, the same pair on cs delayed by D (giving
 * p_{k-D}), and its weight. The first stage's state is Q30, the second's
 * Q29: each stage is then one SMMLA of the difference "input - 2 state", in
 * the input's format, by the gain (docs/fixed-point.md).
 */
typedef struct {
    uint32_t u, p;   /* u: Q30 in [0, 2^30); p: Q29 in [0, 2^29) */
    uint32_t ud, pd; /* the same formats: u_{k-D}, p_{k-D} */
    int32_t w;       /* Q28, [-w_max, w_max] */
} dp_cereb_basis_t;

/* Caller-owned memory. Sizes: 5·n bases (20 B each) and D history entries (1 + 4 B each). */
typedef struct {
    dp_cereb_basis_t *basis; /* DP_CEREB_N_CS * n_replicas entries; basis i*n + j is CS i, replica j */
    size_t n_basis;
    uint8_t *cs_ring; /* D entries: cs masks of the last D iterations (NULL allowed when D = 0) */
    int32_t *cr_ring; /* D entries: CR of the last D iterations, Q30 */
    size_t n_ring;
} dp_cereb_mem_t;

/*
 * Memory for the largest config (DP_CEREB_MAX_*, 3.7 KiB), for a host that does not size it per
 * config; a firmware image declares just what its config needs instead.
 */
typedef struct {
    dp_cereb_basis_t basis[DP_CEREB_MAX_BASES];
    uint8_t cs_ring[DP_CEREB_MAX_DELAY];
    int32_t cr_ring[DP_CEREB_MAX_DELAY];
} dp_cereb_storage_t;

static inline dp_cereb_mem_t dp_cereb_storage_mem(dp_cereb_storage_t *s)
{
    dp_cereb_mem_t m = {s->basis, DP_CEREB_MAX_BASES, s->cs_ring, s->cr_ring, DP_CEREB_MAX_DELAY};
    return m;
}

/* Saturation and clamp counters: every clamp the core makes is counted in exactly one of these. */
typedef struct {
    uint32_t w_sat;    /* weight updates clamped to ±w_max */
    uint32_t cr_low;   /* Σ w p < 0, CR clamped to 0 (part of the model) */
    uint32_t cr_high;  /* Σ w p > 1, CR clamped to 1 (part of the model) */
    uint32_t us_clamp; /* US input outside [0, 1], clamped */
} dp_cereb_stats_t;

typedef struct {
    dp_cereb_config_t cfg;
    /*
     * Per replica, the rise and decay gains (the config's Q31 values) side by side, as the tuned loop walks
     * them; row n_replicas is 0, which no gain is: it ends the tuned loop's walk over the replicas.
     */
    int32_t gain_q31[DP_CEREB_MAX_REPLICAS + 1][2];
    dp_cereb_mem_t mem;
    uint32_t k;        /* iterations stepped so far, saturating at UINT32_MAX */
    uint16_t ring_pos; /* k mod D */
    uint8_t learning;  /* 1: weights are updated (default); 0: frozen */
    dp_cereb_stats_t stats;
} dp_cereb_t;

typedef struct {
    int32_t cr_q30; /* CR_k, Q30, [0, 1] */
    int32_t e_q30;  /* e_k = US_k - k_noi CR_{k-D}, Q30, [-1.95, 1] */
} dp_cereb_out_t;

/* Checks cfg (ranges above) and mem (large enough), zeroes the state and the weights. */
dp_status_t dp_cereb_init(dp_cereb_t *c, const dp_cereb_config_t *cfg, dp_cereb_mem_t mem);

/* Zeroes filters, history, k and stats; with keep_weights = 0 the weights too. */
void dp_cereb_reset(dp_cereb_t *c, int keep_weights);

/* cs_i = (d < θ_i), bit i of the result. d in m, Q24 (a negative d counts as 0). */
uint8_t dp_cereb_cs_from_distance(const dp_cereb_config_t *cfg, int32_t d_q24);

/*
 * One iteration (model.md §2.5 step 4): bases from cs (bit i = cs_i), CR_k
 * with w_k, e_k from us and CR_{k-D}, then w_{k+1} unless learning is off.
 * us in Q30, clamped to [0, 1] (counted). Never fails.
 */
void dp_cereb_step(dp_cereb_t *c, uint8_t cs, int32_t us_q30, dp_cereb_out_t *out);

/*
 * Learned state as bytes: version 3, little-endian, independent of the host
 * (docs/model.md, "Saved state"). Holds the fixed-point config (a load into
 * another config is refused), k, the weights, the filter states and the
 * history, and a CRC-32: a loaded controller continues exactly. An image of
 * version 1 (Q30 second stages) or 2 (U16 gains, issue #22) is refused with
 * DP_E_VERSION: its states and gains cannot be converted without changing
 * what the controller does next (docs/model.md).
 */
#define DP_CEREB_SAVE_HEADER_BYTES 16u
#define DP_CEREB_SAVE_VERSION 3u
/* The version field of a saved image (for an error message), 0 when buf does not start like one. */
unsigned dp_cereb_image_version(const uint8_t *buf, size_t len);
size_t dp_cereb_save_size(const dp_cereb_t *c);
/* Writes dp_cereb_save_size(c) bytes; returns the count, or 0 when cap is too small. */
size_t dp_cereb_save(const dp_cereb_t *c, uint8_t *buf, size_t cap);
/* Loads into a cerebellum initialised with the same config; on error c is unchanged. */
dp_status_t dp_cereb_load(dp_cereb_t *c, const uint8_t *buf, size_t len);

#ifdef __cplusplus
}
#endif

#endif
