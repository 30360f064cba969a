/* The tuned bases loop against the plain C one on random states and inputs (tuned_check.h). */
#include "tuned_check.h"

#include <string.h>

#include "../../src/cereb/cereb_bases.h"
#include "golden.h"
#include "xorshift32.h"

/* src/cereb/cereb_bases.c compiled under this name (mk/cross.mk; tests/support/cereb_bases_plain.c on the host). */
int64_t dp_cereb_bases_step_plain(dp_cereb_t *c, unsigned cs, unsigned cs_delayed, int32_t g_q31);

static dp_cereb_t cereb;
static dp_cereb_storage_t storage;
static dp_cereb_basis_t plain_basis[DP_CEREB_MAX_BASES], tuned_basis[DP_CEREB_MAX_BASES];

/* A value in [0, limit), one time in eight at an end of it. */
static uint32_t pick(uint32_t *rng, uint32_t limit)
{
    uint32_t r = dp_xorshift32(rng);
    switch (r & 15u) {
    case 0:
        return 0;
    case 1:
        return limit - 1u;
    default:
        return dp_xorshift32(rng) % limit;
    }
}

uint32_t dp_tuned_check(int cases, uint32_t *saturations_out)
{
    /* w_max from 1 LSB to INT32_MAX - 1 (the largest dp_cereb_init takes), gains over all of 1..INT32_MAX. */
    static const int32_t w_maxes[] = {1, 2684355, 1 << 28, INT32_MAX - (1 << 27) - 1, 2144799293, INT32_MAX - 1};
    static const int32_t gains[] = {0, 1, -1, 1 << 30, -(1 << 30), 2093796557, -2093796557, INT32_MAX, INT32_MIN};
    uint32_t rng = 0x2545F491u, mismatches = 0, saturations = 0;
    for (int k = 0; k < cases; ++k) {
        dp_cereb_config_t cfg = dp_golden_cereb_config;
        cfg.n_replicas = (uint8_t)(1u + pick(&rng, DP_CEREB_MAX_REPLICAS));
        for (unsigned j = 0; j < cfg.n_replicas; ++j) {
            cfg.c_rise_q31[j] = (int32_t)(1u + pick(&rng, (uint32_t)INT32_MAX));
            cfg.c_decay_q31[j] = (int32_t)(1u + pick(&rng, (uint32_t)INT32_MAX));
        }
        cfg.w_max_q28 = w_maxes[dp_xorshift32(&rng) % (sizeof w_maxes / sizeof w_maxes[0])];
        if (dp_cereb_init(&cereb, &cfg, dp_cereb_storage_mem(&storage)) != DP_OK)
            return UINT32_MAX;
        const unsigned n_basis = DP_CEREB_N_CS * cfg.n_replicas;
        for (unsigned b = 0; b < n_basis; ++b) {
            dp_cereb_basis_t *s = &plain_basis[b];
            s->u = pick(&rng, 1u << 30);
            s->p = pick(&rng, 1u << 29);
            s->ud = pick(&rng, 1u << 30);
            s->pd = pick(&rng, 1u << 29);
            s->w = (int32_t)(pick(&rng, 2u * (uint32_t)cfg.w_max_q28 + 1u) - (uint32_t)cfg.w_max_q28);
        }
        memcpy(tuned_basis, plain_basis, sizeof plain_basis);
        const unsigned cs = dp_xorshift32(&rng) & 31u, cs_delayed = dp_xorshift32(&rng) & 31u;
        uint32_t r = dp_xorshift32(&rng);
        const int32_t g = (r & 3u) ? (int32_t)dp_xorshift32(&rng) : gains[(r >> 2) % (sizeof gains / sizeof gains[0])];

        cereb.stats.w_sat = 0;
        cereb.mem.basis = plain_basis;
        const int64_t acc_plain = dp_cereb_bases_step_plain(&cereb, cs, cs_delayed, g);
        const uint32_t sat_plain = cereb.stats.w_sat;
        cereb.stats.w_sat = 0;
        cereb.mem.basis = tuned_basis;
        const int64_t acc_tuned = dp_cereb_bases_step(&cereb, cs, cs_delayed, g);
        saturations += sat_plain;
        if (acc_plain != acc_tuned || sat_plain != cereb.stats.w_sat ||
            memcmp(plain_basis, tuned_basis, n_basis * sizeof plain_basis[0]) != 0)
            ++mismatches;
    }
    *saturations_out = saturations;
    return mismatches;
}
