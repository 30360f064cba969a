/* The float32 cerebellum of the comparison: what the core would be with an FPU or soft float (not part of the core). */
#include "cereb_f32.h"

#include <string.h>

void dp_f32_cereb_init(dp_f32_cereb_t *c, const dp_cereb_config_t *cfg)
{
    memset(c, 0, sizeof *c);
    c->n = cfg->n_replicas;
    c->delay = cfg->delay;
    for (unsigned j = 0; j < c->n; ++j) {
        c->c_rise[j] = (float)cfg->c_rise_q31[j] / 2147483648.0f;
        c->a_rise[j] = 1.0f - c->c_rise[j];
        c->c_decay[j] = (float)cfg->c_decay_q31[j] / 2147483648.0f;
        c->a_decay[j] = 1.0f - c->c_decay[j];
    }
    c->eta = (float)cfg->eta_q31 / 2147483648.0f;
    c->k_noi = (float)cfg->k_noi_q30 / 1073741824.0f;
    c->w_max = (float)cfg->w_max_q28 / 268435456.0f;
}

float dp_f32_cereb_step(dp_f32_cereb_t *c, uint8_t cs, float us, float *e)
{
    uint8_t cs_delayed = c->cs_ring[c->ring_pos];
    float cr_delayed = c->cr_ring[c->ring_pos];
    float err = us - c->k_noi * cr_delayed;
    float g = c->eta * err;
    float acc = 0.0f;
    dp_f32_basis_t *s = c->basis;
    for (unsigned i = 0; i < DP_CEREB_N_CS; ++i) {
        const float in = (float)(((unsigned)cs >> i) & 1u);
        const float in_d = (float)(((unsigned)cs_delayed >> i) & 1u);
        for (unsigned j = 0; j < c->n; ++j, ++s) {
            s->u = c->a_rise[j] * s->u + c->c_rise[j] * in;
            s->p = c->a_decay[j] * s->p + c->c_decay[j] * s->u;
            acc += s->w * s->p;
            s->ud = c->a_rise[j] * s->ud + c->c_rise[j] * in_d;
            s->pd = c->a_decay[j] * s->pd + c->c_decay[j] * s->ud;
            float w = s->w + g * s->pd;
            s->w = w > c->w_max ? c->w_max : (w < -c->w_max ? -c->w_max : w);
        }
    }
    float cr = acc < 0.0f ? 0.0f : (acc > 1.0f ? 1.0f : acc);
    c->cs_ring[c->ring_pos] = cs;
    c->cr_ring[c->ring_pos] = cr;
    c->ring_pos = c->ring_pos + 1u == c->delay ? 0u : c->ring_pos + 1u;
    *e = err;
    return cr;
}
