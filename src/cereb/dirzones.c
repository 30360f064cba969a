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
    return DP_OK;
}

void dp_dirzones_step(dp_dirzones_t *z, int32_t d_q24, uint32_t outward_turn, int32_t us_q30, const dp_rx_dir_t *push,
                      int32_t *cr_q30, dp_rx_dir_t *dir, uint8_t *cs)
{
    DP_ASSERT(z && push && cr_q30 && dir && cs);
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
