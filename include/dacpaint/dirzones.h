/* Direction-tuned microzones (docs/model.md, "Directional learning"): the cerebellum learns where to correct, not only
 * when. */
#ifndef DACPAINT_DIRZONES_H
#define DACPAINT_DIRZONES_H

#include <stdint.h>

#include "dacpaint/cereb.h"
#include "dacpaint/reactive.h"
#include "dacpaint/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * DP_DIR_ZONES microzones, zone j preferring the correction direction j/4 turn (+x, +y, -x, -y of the
 * workspace). The CS of model.md §2.1 is split by where the border lies: sector s holds cs_i when the outward
 * normal at the nearest border point lies within 1/8 turn of s/4 turn, else 0. Zone j is a cerebellum per sector
 * (the same config, bases and learning rule), its CR the sum over sectors; its US is the grasp projected on its
 * preferred direction, US max(0, cos(push - j/4 turn)), taught only by a confident push. The learned correction is
 * the population vector Σ_j CR_j e_j: its length is the CR the reactive layer gets, its angle the direction.
 */
#define DP_DIR_ZONES 4
#define DP_DIR_SECTORS 4

/* Memory for the largest cerebellum config, per zone and sector (59 KiB). */
typedef struct {
    dp_cereb_storage_t cell[DP_DIR_ZONES][DP_DIR_SECTORS];
} dp_dirzones_storage_t;

typedef struct dp_dirzones {
    dp_cereb_t cell[DP_DIR_ZONES][DP_DIR_SECTORS];
    int32_t cr_q30[DP_DIR_ZONES]; /* CR_j of the last step, Q30, [0, 1] */
    int32_t us_q30[DP_DIR_ZONES]; /* US_j of the last step */
    uint8_t sector;               /* the last step's sector */
    /*
     * The contextual layer's gate for the zones (docs/model.md): with absence rules set, the teacher is taken to be
     * gone after absence_iterations without a US, or seen_iterations with the pen outside and no US (0: that rule
     * off); every cell's learning is then off, so that the unanswered CRs do not extinguish what was taught, until
     * the next US. absence_iterations 0: no gate (the default).
     */
    uint32_t absence_iterations, seen_iterations;
    uint32_t quiet, outside_run;
    uint8_t absent;
    uint8_t recall; /* 1 on the step the gate closes, and while closed whenever the pen has been seen outside
                       seen_iterations: the controller sends the pen home (CR = 1, no direction) */
    uint32_t retrievals;
} dp_dirzones_t;

/* Every cell initialised with cc and its part of mem (dp_cereb_init's checks). */
dp_status_t dp_dirzones_init(dp_dirzones_t *z, const dp_cereb_config_t *cc, dp_dirzones_storage_t *mem);

/*
 * One iteration: cs from d (bit i = d < θ_i, returned in *cs), the sector from outward_turn, every cell stepped
 * (the inactive sectors with cs 0, so their bases decay), US_j from us and push. *cr: |Σ CR_j e_j| clamped to
 * [0, 1]; *dir: its angle, valid when the length is not 0. Never fails.
 */
void dp_dirzones_step(dp_dirzones_t *z, int32_t d_q24, uint32_t outward_turn, int32_t us_q30, const dp_rx_dir_t *push,
                      int32_t *cr_q30, dp_rx_dir_t *dir, uint8_t *cs);
/* The same with the gate's input: outside = the table sees the pen outside the shape. */
void dp_dirzones_step_seen(dp_dirzones_t *z, int32_t d_q24, uint32_t outward_turn, int32_t us_q30,
                           const dp_rx_dir_t *push, uint8_t outside, int32_t *cr_q30, dp_rx_dir_t *dir, uint8_t *cs);

#ifdef __cplusplus
}
#endif

#endif
