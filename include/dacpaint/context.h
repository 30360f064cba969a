/* The contextual layer (docs/model.md): a consolidated memory of the taught CS→CR mapping against extinction. */
#ifndef DACPAINT_CONTEXT_H
#define DACPAINT_CONTEXT_H

#include <stddef.h>
#include <stdint.h>

#include "dacpaint/cereb.h"
#include "dacpaint/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * What it does, in one paragraph (docs/model.md, "Contextual layer", gives the reasons):
 * - consolidation: while the teacher teaches, the weights rise in each
 *   teaching episode (a US) and fall between episodes (extinction, the CR
 *   without a US). The weights at an episode's onset (the trough, where the
 *   CR had become too weak to keep the pen in) and at its end (the peak) are
 *   kept, and at the end their midpoint, the level the teaching maintains,
 *   goes into the long-term memory (LTM);
 * - absence: after absence_iterations without any US the teacher is taken
 *   to be gone: the LTM is retrieved into the cerebellum (the mapping as it
 *   was taught) and the cerebellum's learning is gated off, so that the CRs
 *   that are now never followed by a US do not extinguish it; on that step
 *   the layer recalls the teacher's correction once (recall: the controller
 *   gives the reactive layer CR = 1, a go_home to home), since the mapping
 *   acts only near the border and the pen may have strayed far from it;
 * - yield: the first US after that (the teacher is back, or teaches
 *   something else) gives learning back to the cerebellum at once, and the
 *   next episode's end re-consolidates.
 * While the teacher teaches (a US at least every absence_iterations) the
 * layer only reads: the controller is then the one without the layer.
 */

/* Its configuration in the core's formats. */
typedef struct {
    uint32_t absence_iterations; /* no US for this many iterations: the teacher is gone; 1..2^31 */
    /*
     * Also gone when the pen is seen outside the shape for this many iterations in a row without a US (what the
     * robot sees: the teacher would have grasped within its reaction time); 0: off (the default). 0..2^31.
     */
    uint32_t seen_iterations;
} dp_context_config_t;

/*
 * Caller-owned memory, one weight per basis of the cerebellum each (Q28, as dp_cereb_basis_t.w): the LTM, and
 * the weights at the onset of the episode in progress. 8 B per basis (400 B for the default 50).
 */
typedef struct {
    int32_t *w;     /* the LTM */
    int32_t *onset; /* the weights when the episode in progress began */
    size_t n;       /* entries of each */
} dp_context_mem_t;

/* Memory for the largest cerebellum (DP_CEREB_MAX_BASES weights each, 1280 B). */
typedef struct {
    int32_t w[DP_CEREB_MAX_BASES];
    int32_t onset[DP_CEREB_MAX_BASES];
} dp_context_storage_t;

static inline dp_context_mem_t dp_context_storage_mem(dp_context_storage_t *s)
{
    dp_context_mem_t m = {s->w, s->onset, DP_CEREB_MAX_BASES};
    return m;
}

typedef struct {
    uint32_t consolidations; /* teaching episodes whose end was stored in the LTM */
    uint32_t retrievals;     /* absences detected: LTM retrieved, learning gated off */
    uint32_t yields;         /* a US during an absence: learning given back */
    uint32_t gated;          /* iterations stepped with learning gated off, saturating */
} dp_context_stats_t;

typedef struct {
    dp_context_config_t cfg;
    dp_context_mem_t mem;
    uint32_t n_basis;     /* the cerebellum's 5 n, fixed at init */
    int32_t w_max_q28;    /* the cerebellum's w_max: every LTM weight lies in [-w_max, w_max] */
    uint32_t quiet;       /* iterations since the last US > 0, saturating at UINT32_MAX */
    uint8_t has_memory;   /* 1: the LTM holds a consolidated mapping */
    uint8_t absent;       /* 1: the teacher is taken to be gone (learning gated off by this layer) */
    uint8_t us_prev;      /* 1: US > 0 at the previous step (an episode in progress) */
    uint8_t learning_own; /* the cerebellum's learning flag when the layer gated it off, given back on a yield */
    uint8_t recall;       /* 1 on the step of a retrieval, and (seen rule) on each later step where the pen has been
                             seen outside seen_iterations with no US: the controller sends the pen home (CR = 1) */
    uint32_t outside_run; /* iterations the pen has been seen outside with no US, saturating (seen_iterations) */
    dp_context_stats_t stats;
} dp_context_t;

/* Checks cfg and that mem holds the cerebellum's 5 n weights; an empty LTM, the teacher taken as present. */
dp_status_t dp_context_init(dp_context_t *x, const dp_context_config_t *cfg, dp_context_mem_t mem,
                            const dp_cereb_t *cereb);

/*
 * For a new run on a trained layer: the teacher taken as present, stats zeroed; with keep_memory = 0 the LTM
 * is emptied too. The cerebellum's learning flag is not touched (a reset layer gates nothing).
 */
void dp_context_reset(dp_context_t *x, int keep_memory);

/*
 * One iteration, called before dp_cereb_step with the same US (Q30; > 0 is
 * a grasp): consolidates at an episode's end, retrieves and gates at the
 * onset of an absence, yields on a US during one. O(1) but on those events
 * (one pass over 5 n weights). While absent it holds cereb->learning at 0 (each step, so a loaded state
 * gates as the saved one did). Never fails.
 */
void dp_context_step(dp_context_t *x, dp_cereb_t *cereb, int32_t us_q30);
/*
 * The same, told also whether the table sees the pen outside the shape: with cfg.seen_iterations > 0 the teacher
 * is taken to be gone as soon as the pen has been outside that long with no US (docs/model.md, "Contextual
 * layer"). dp_context_step is this with outside 0.
 */
void dp_context_step_seen(dp_context_t *x, dp_cereb_t *cereb, int32_t us_q30, uint8_t outside);

/*
 * State as bytes, version 1, little-endian, independent of the host
 * (docs/model.md, "Saved state"): config, state, stats, LTM, onset weights, CRC-32. A load
 * into a layer initialised for another config or cerebellum size is refused.
 */
#define DP_CONTEXT_SAVE_HEADER_BYTES 12u
size_t dp_context_save_size(const dp_context_t *x);
/* Writes dp_context_save_size(x) bytes; returns the count, or 0 when cap is too small. */
size_t dp_context_save(const dp_context_t *x, uint8_t *buf, size_t cap);
/* On error x is unchanged. */
dp_status_t dp_context_load(dp_context_t *x, const uint8_t *buf, size_t len);
/* dp_context_load's checks alone: DP_OK when the image would load into x. */
dp_status_t dp_context_check(const dp_context_t *x, const uint8_t *buf, size_t len);

/*
 * The bundle: a controller's learned state with the layer, the cerebellum's image (dp_cereb_save) and the layer's
 * in one byte string (docs/model.md, "Saved state"): "DPRS", version 1 (u32), the two images' lengths (u32
 * each), then the two images, each versioned and checksummed on its own. What paint_sim --save-weights writes
 * with the layer, and what a firmware image with the layer deploys.
 */
#define DP_CONTEXT_BUNDLE_HEADER_BYTES 16u
typedef struct {
    const uint8_t *cereb, *context; /* the two images, inside the bundle */
    size_t cereb_len, context_len;
} dp_context_bundle_t;
size_t dp_context_bundle_size(const dp_cereb_t *c, const dp_context_t *x);
/* Writes dp_context_bundle_size bytes; returns the count, or 0 when cap is too small. */
size_t dp_context_bundle_save(const dp_cereb_t *c, const dp_context_t *x, uint8_t *buf, size_t cap);
/* The two images of a bundle (magic, version, lengths checked; the images are not). */
dp_status_t dp_context_bundle_split(const uint8_t *buf, size_t len, dp_context_bundle_t *parts);
/* Both images checked before either is taken: on error c and x are unchanged. */
dp_status_t dp_context_bundle_load(dp_cereb_t *c, dp_context_t *x, const uint8_t *buf, size_t len);

#ifdef __cplusplus
}
#endif

#endif
