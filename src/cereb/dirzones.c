/* Direction-tuned microzones: per-sector cerebellar cells, taught by the grasp projected on each zone's direction. */
#include "dacpaint/dirzones.h"

#include "dacpaint/assert.h"

dp_status_t dp_dirzones_init(dp_dirzones_t *z, const dp_cereb_config_t *cc, dp_dirzones_storage_t *mem)
{
    DP_ASSERT(z && cc && mem);
    for (unsigned j = 0; j < DP_DIR_ZONES; ++j) {
        z->cr_q30[j] = 0;
        z->us_q30[j] = 0;
        for (unsigned s = 0; s < DP_DIR_SECTORS; ++s) {
            const dp_status_t st = dp_cereb_init(&z->cell[j][s], cc, dp_cereb_storage_mem(&mem->cell[j][s]));
            if (st != DP_OK)
                return st;
        }
    }
    z->sector = 0;
    z->absence_iterations = z->seen_iterations = 0;
    z->quiet = z->outside_run = 0;
    z->absent = 0;
    z->recall = 0;
    z->retrievals = 0;
    return DP_OK;
}

static void set_learning(dp_dirzones_t *z, uint8_t on)
{
    for (unsigned j = 0; j < DP_DIR_ZONES; ++j)
        for (unsigned s = 0; s < DP_DIR_SECTORS; ++s)
            z->cell[j][s].learning = on;
}

/* The gate: absence by silence or by a crossing left unanswered; the first US afterwards gives learning back. */
static void gate(dp_dirzones_t *z, int32_t us_q30, uint8_t outside)
{
    z->recall = 0;
    if (z->absence_iterations == 0)
        return;
    if (us_q30 > 0) {
        z->quiet = 0;
        z->outside_run = 0;
        if (z->absent) {
            z->absent = 0;
            set_learning(z, 1);
        }
        return;
    }
    z->quiet += z->quiet != UINT32_MAX;
    z->outside_run = outside ? z->outside_run + (z->outside_run != UINT32_MAX) : 0;
    if (z->absent && z->seen_iterations > 0 && z->outside_run == z->seen_iterations)
        z->recall = 1;
    if (!z->absent &&
        (z->quiet >= z->absence_iterations || (z->seen_iterations > 0 && z->outside_run >= z->seen_iterations))) {
        z->absent = 1;
        z->recall = 1;
        ++z->retrievals;
        set_learning(z, 0);
    }
}

void dp_dirzones_step(dp_dirzones_t *z, int32_t d_q24, uint32_t outward_turn, int32_t us_q30, const dp_rx_dir_t *push,
                      int32_t *cr_q30, dp_rx_dir_t *dir, uint8_t *cs)
{
    dp_dirzones_step_seen(z, d_q24, outward_turn, us_q30, push, 0, cr_q30, dir, cs);
}

void dp_dirzones_step_seen(dp_dirzones_t *z, int32_t d_q24, uint32_t outward_turn, int32_t us_q30,
                           const dp_rx_dir_t *push, uint8_t outside, int32_t *cr_q30, dp_rx_dir_t *dir, uint8_t *cs)
{
    DP_ASSERT(z && push && cr_q30 && dir && cs);
    gate(z, us_q30, outside);
    const uint8_t c = dp_cereb_cs_from_distance(&z->cell[0][0].cfg, d_q24);
    const unsigned sector = (unsigned)((outward_turn + 0x20000000u) >> 30); /* quadrants centred on the axes */
    const int32_t us = us_q30 < 0 ? 0 : (us_q30 > DP_Q30_ONE ? DP_Q30_ONE : us_q30);
    for (unsigned j = 0; j < DP_DIR_ZONES; ++j) {
        int32_t us_j = 0;
        if (push->valid && us > 0) {
            /* US cos(push - φ_j) where positive: Q30 x Q30 -> Q30, rounded half up. */
            const int32_t cosine = dp_cos_q30(push->turn - (uint32_t)j * 0x40000000u);
            us_j = cosine > 0 ? (int32_t)dp_asr_round_s64((int64_t)us * cosine, 30) : 0;
        }
        int64_t sum = 0;
        for (unsigned s = 0; s < DP_DIR_SECTORS; ++s) {
            dp_cereb_out_t o;
            dp_cereb_step(&z->cell[j][s], s == sector ? c : 0u, us_j, &o);
            sum += o.cr_q30;
        }
        z->us_q30[j] = us_j;
        z->cr_q30[j] = sum > DP_Q30_ONE ? DP_Q30_ONE : (int32_t)sum;
    }
    /* The population vector (CR_0 - CR_2, CR_1 - CR_3), each component in [-1, 1]. */
    uint32_t turn;
    const int32_t len = dp_polar_q30(z->cr_q30[0] - z->cr_q30[2], z->cr_q30[1] - z->cr_q30[3], &turn);
    *cr_q30 = len > DP_Q30_ONE ? DP_Q30_ONE : len;
    dir->turn = turn;
    dir->valid = (uint8_t)(len > 0);
    dir->back_q24 = 0;
    z->sector = (uint8_t)sector;
    *cs = c;
}
