/* The contextual layer: consolidation, absence detection, retrieval and yield; freestanding C99, integers only. */
#include "dacpaint/context.h"

#include <string.h>

#include "dacpaint/assert.h"

dp_status_t dp_context_init(dp_context_t *x, const dp_context_config_t *cfg, dp_context_mem_t mem,
                            const dp_cereb_t *cereb)
{
    DP_ASSERT(x != NULL && cfg != NULL && cereb != NULL);
    if (cfg->absence_iterations < 1 || cfg->absence_iterations > ((uint32_t)1 << 31) ||
        cfg->seen_iterations > ((uint32_t)1 << 31))
        return DP_E_RANGE;
    const size_t n_basis = (size_t)DP_CEREB_N_CS * cereb->cfg.n_replicas;
    if (mem.w == NULL || mem.onset == NULL || mem.n < n_basis)
        return DP_E_CAPACITY;
    memset(x, 0, sizeof *x);
    x->cfg = *cfg;
    x->mem = mem;
    x->n_basis = (uint32_t)n_basis;
    x->w_max_q28 = cereb->cfg.w_max_q28;
    memset(mem.w, 0, n_basis * sizeof *mem.w);
    memset(mem.onset, 0, n_basis * sizeof *mem.onset);
    return DP_OK;
}

/*
 * floor((a + b) / 2) without a wider type or a shift of a negative number: in offset binary (v + 2^31, the top
 * bit flipped) the floor average of two 32-bit values is (ua & ub) + ((ua ^ ub) >> 1). Truncation: the midpoint
 * is taken once per episode, nothing accumulates, and the bias is half an LSB of Q28 (2e-9). |a|, |b| <= w_max
 * keep the result within [-w_max, w_max]; a, b > INT32_MIN (so are weights) keep the negation below in range.
 */
static int32_t midpoint_s32(int32_t a, int32_t b)
{
    const uint32_t ua = (uint32_t)a ^ 0x80000000u, ub = (uint32_t)b ^ 0x80000000u;
    const uint32_t m = (ua & ub) + ((ua ^ ub) >> 1);
    return m >= 0x80000000u ? (int32_t)(m - 0x80000000u) : -(int32_t)(0x80000000u - m);
}

static void keep_onset(dp_context_t *x, const dp_cereb_t *cereb)
{
    for (uint32_t b = 0; b < x->n_basis; ++b)
        x->mem.onset[b] = cereb->mem.basis[b].w;
}

/* Consolidation: the midpoint of the episode's onset and end into the LTM. */
static void consolidate(dp_context_t *x, const dp_cereb_t *cereb)
{
    for (uint32_t b = 0; b < x->n_basis; ++b)
        x->mem.w[b] = midpoint_s32(x->mem.onset[b], cereb->mem.basis[b].w);
}

static void copy_from_ltm(const dp_context_t *x, dp_cereb_t *cereb)
{
    for (uint32_t b = 0; b < x->n_basis; ++b)
        cereb->mem.basis[b].w = x->mem.w[b];
}

void dp_context_step(dp_context_t *x, dp_cereb_t *cereb, int32_t us_q30)
{
    dp_context_step_seen(x, cereb, us_q30, 0);
}

void dp_context_step_seen(dp_context_t *x, dp_cereb_t *cereb, int32_t us_q30, uint8_t outside)
{
    DP_ASSERT(x != NULL && cereb != NULL);
    if (us_q30 > 0 || !outside)
        x->outside_run = 0;
    else if (x->outside_run != UINT32_MAX)
        ++x->outside_run;
    const int seen_gone = x->cfg.seen_iterations > 0 && x->outside_run >= x->cfg.seen_iterations;
    const uint8_t us = us_q30 > 0;
    x->recall = 0;
    if (us) {
        if (!x->us_prev)
            keep_onset(x, cereb); /* before this step's learning: the weights the teacher found */
        x->quiet = 0;
        if (x->absent) {
            /* Feedback again: whatever the teacher now teaches, the cerebellum learns it from this step on. */
            x->absent = 0;
            cereb->learning = x->learning_own;
            ++x->stats.yields;
        }
    } else {
        if (x->us_prev) {
            /* An episode just ended: the weights hold the update of its last grasped step. */
            consolidate(x, cereb);
            x->has_memory = 1;
            ++x->stats.consolidations;
        }
        if (x->quiet != UINT32_MAX)
            ++x->quiet;
        if (x->absent && x->cfg.seen_iterations > 0 && x->outside_run == x->cfg.seen_iterations) {
            /* Gone, and the pen seen out as long as the teacher took to grasp: the layer recalls that grasp. */
            x->recall = 1;
        }
        if (!x->absent && x->has_memory && (x->quiet >= x->cfg.absence_iterations || seen_gone)) {
            /* Silent for longer than a teacher ever is: hold the mapping as it was taught. */
            copy_from_ltm(x, cereb);
            x->learning_own = cereb->learning;
            x->absent = 1;
            x->recall = 1;
            ++x->stats.retrievals;
        }
    }
    x->us_prev = us;
    if (x->absent) {
        /* Every step, not only at the onset: a loaded state gates the cerebellum it is joined to as well. */
        cereb->learning = 0;
        if (x->stats.gated != UINT32_MAX)
            ++x->stats.gated;
    }
}

void dp_context_reset(dp_context_t *x, int keep_memory)
{
    DP_ASSERT(x != NULL);
    if (!keep_memory) {
        memset(x->mem.w, 0, x->n_basis * sizeof *x->mem.w);
        x->has_memory = 0;
    }
    memset(x->mem.onset, 0, x->n_basis * sizeof *x->mem.onset); /* the next US is an onset again */
    x->quiet = 0;
    x->absent = 0;
    x->us_prev = 0;
    x->learning_own = 0;
    x->recall = 0;
    x->outside_run = 0;
    memset(&x->stats, 0, sizeof x->stats);
}
