/* The controller: one iteration of cerebellum and reactive layer, the same call on a board and in the simulation. */
#include "dacpaint/ctrl.h"

#include <string.h>

#include "dacpaint/assert.h"
#include "dacpaint/dirzones.h"

dp_status_t dp_ctrl_init(dp_ctrl_t *c, const dp_cereb_config_t *cc, dp_cereb_mem_t mem, const dp_reactive_config_t *rc,
                         int adaptive)
{
    DP_ASSERT(c && cc && rc);
    dp_status_t st = dp_cereb_init(&c->cereb, cc, mem);
    if (st != DP_OK)
        return st;
    st = dp_reactive_init(&c->reactive, rc);
    if (st != DP_OK)
        return st;
    c->adaptive = adaptive ? 1u : 0u;
    c->context = NULL;
    c->dirzones = NULL;
    memset(&c->cereb_out, 0, sizeof c->cereb_out);
    memset(&c->reactive_out, 0, sizeof c->reactive_out);
    return DP_OK;
}

/* The reactive layer on h = US + CR (or the contextual layer's recall), then the step's outputs. */
/* Inlined into both steps: one frame less on the deepest path (the correction's sine, docs/embedded.md). The
 * direction is built in out->dir, the caller's memory, not in a local: a local dp_rx_dir_t put 16 B on the M0+'s
 * deepest path (issue #12's 256 B, docs/embedded.md). */
static DP_ALWAYS_INLINE void react(dp_ctrl_t *c, const dp_ctrl_in_t *in, uint8_t cs, dp_ctrl_out_t *out)
{
    dp_cereb_out_t *co = &c->cereb_out;
    dp_reactive_out_t *ro = &c->reactive_out;
    dp_rx_dir_t *dir = &out->dir;
    dir->back_q24 = in->inside ? 0 : in->d_q24; /* a correction from outside first comes back in */
    /* A retrieval by the contextual layer sends the pen home once, as a CR at its maximum would. */
    const int32_t cr_rx = c->context && c->context->recall ? DP_Q30_ONE : co->cr_q30;
    dp_reactive_step_dir(&c->reactive, in->x_q24, in->us_q30, cr_rx, dir, ro);
    out->target_q24[0] = ro->target_q24[0];
    out->target_q24[1] = ro->target_q24[1];
    out->h_q30 = ro->h_q30;
    out->cr_q30 = co->cr_q30;
    out->e_q30 = co->e_q30;
    out->cs = cs;
    out->new_target = ro->new_target;
    out->mode = ro->mode;
    out->cause = ro->cause;
    if (c->reactive.cfg.response != DP_RX_RESPONSE_CORRECT) {
        out->dir.turn = 0;
        out->dir.valid = 0;
        out->dir.back_q24 = 0;
    }
}

void dp_ctrl_step(dp_ctrl_t *c, const dp_ctrl_in_t *in, dp_ctrl_out_t *out)
{
    DP_ASSERT(c && in && out);
    const uint8_t cs = dp_cereb_cs_from_distance(&c->cereb.cfg, in->d_q24);
    dp_cereb_out_t *co = &c->cereb_out;
    co->cr_q30 = 0;
    co->e_q30 = 0;
    if (c->adaptive) {
        if (c->context)
            dp_context_step_seen(c->context, &c->cereb, in->us_q30, (uint8_t)!in->inside);
        dp_cereb_step(&c->cereb, cs, in->us_q30, co);
    }
    /* The direction a response follows (react reads it with the corrective primitive only): the skin's push during a
       grasp; a CR alone goes home. */
    if (c->reactive.cfg.response == DP_RX_RESPONSE_CORRECT) {
        if (in->us_q30 > 0) {
            out->dir = in->push;
        } else {
            out->dir.turn = 0;
            out->dir.valid = 0;
        }
    }
    react(c, in, cs, out);
}

void dp_ctrl_step_directional(dp_ctrl_t *c, const dp_ctrl_in_t *in, dp_ctrl_out_t *out)
{
    DP_ASSERT(c && in && out && c->dirzones);
    if (!c->adaptive) {
        dp_ctrl_step(c, in, out);
        return;
    }
    uint8_t cs;
    dp_cereb_out_t *co = &c->cereb_out;
    co->e_q30 = 0;
    dp_rx_dir_t learned;
    dp_dirzones_step_seen(c->dirzones, in->d_q24, in->outward_turn, in->us_q30, &in->push, (uint8_t)!in->inside,
                          &co->cr_q30, &learned, &cs);
    /* The skin's push during a grasp, the learned direction for a CR alone. */
    out->dir = in->us_q30 > 0 ? in->push : learned;
    if (c->dirzones->recall) { /* the gate stands in for the teacher: home, as a CR at its maximum */
        co->cr_q30 = DP_Q30_ONE;
        out->dir.valid = 0;
    }
    react(c, in, cs, out);
}
