/* The cerebellum's bases loop in plain C: every target without a tuned variant (Cortex-M3, RV32, other hosts). */
#include "cereb_bases.h"

int64_t dp_cereb_bases_step(dp_cereb_t *c, unsigned cs, unsigned cs_delayed, int32_t g_q31)
{
    const unsigned n = c->cfg.n_replicas;
    const int32_t w_max = c->cfg.w_max_q28;
    dp_cereb_basis_t *s = c->mem.basis;
    /*
     * The CR sum, Q52, in three parts where a 64-bit product is a call: with w = 2^16 wh + wl and q = 2^16 qh +
     * ql (q <= 2^24), w q = 2^32 wh qh + 2^16 (wh ql + wl qh) + wl ql, four exact 32-bit products summed by
     * scale; elsewhere lo takes w q whole and the others stay 0.
     */
    int64_t lo = 0, mid = 0, hi = 0;
    uint32_t sat = 0;
    for (unsigned i = 0; i < DP_CEREB_N_CS; ++i, cs >>= 1, cs_delayed >>= 1) {
        const int32_t in = (cs & 1u) ? DP_CEREB_CS_ONE_Q31 : 0, in_d = (cs_delayed & 1u) ? DP_CEREB_CS_ONE_Q31 : 0;
        for (unsigned j = 0; j < n; ++j, ++s) {
            const int32_t c_r = c->gain_q31[j][0], c_d = c->gain_q31[j][1];
            const int32_t u = dp_cereb_stage((int32_t)s->u, in, c_r);
            const int32_t p = dp_cereb_stage((int32_t)s->p, u, c_d);
            const int32_t ud = dp_cereb_stage((int32_t)s->ud, in_d, c_r);
            const int32_t pd = dp_cereb_stage((int32_t)s->pd, ud, c_d);
            const int32_t w = s->w, q = dp_cereb_cr_factor(p);
            if (DP_MUL64_IS_CALL) {
                const int32_t wh = dp_floor16_s32(w), qh = q >> 16; /* q >= 0 */
                const uint32_t wl = (uint32_t)w & 0xFFFFu, ql = (uint32_t)q & 0xFFFFu;
                hi += wh * qh;
                mid += (int64_t)(wh * (int32_t)ql) + (int32_t)(wl * (uint32_t)qh);
                lo += wl * ql;
            } else {
                lo += (int64_t)w * q;
            }
            s->u = (uint32_t)u;
            s->p = (uint32_t)p;
            s->ud = (uint32_t)ud;
            s->pd = (uint32_t)pd;
            s->w = dp_cereb_update(w, g_q31, pd, w_max, &sat);
        }
    }
    c->stats.w_sat += sat;
    return lo + mid * 65536 + hi * 4294967296;
}
