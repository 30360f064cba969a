/* The controller that joins the layers: one iteration of cerebellum + reactive layer (+ the optional context). */
#ifndef DACPAINT_CTRL_H
#define DACPAINT_CTRL_H

#include <stdint.h>

#include "dacpaint/cereb.h"
#include "dacpaint/context.h"
#include "dacpaint/reactive.h"
#include "dacpaint/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    dp_cereb_t cereb;
    dp_reactive_t reactive;
    /* The layers' outputs of the last step: kept here rather than on the stack of dp_ctrl_step. */
    dp_cereb_out_t cereb_out;
    dp_reactive_out_t reactive_out;
    uint8_t adaptive; /* 1: the cerebellum runs; 0: the reactive condition, CR = 0 */
    /* The contextual layer, optional and the caller's: NULL (dp_ctrl_init's) is the controller without it. */
    dp_context_t *context;
    /* The direction-tuned microzones (dirzones.h), optional and the caller's: dp_ctrl_step_directional's. */
    struct dp_dirzones *dirzones;
} dp_ctrl_t;

typedef struct {
    int32_t x_q24[2]; /* measured pen position, workspace coordinates */
    int32_t d_q24;    /* measured distance to the shape boundary */
    int32_t us_q30;   /* the teacher's grasp, [0, 1] */
    /* Read only by the corrective primitive, the microzones and the contextual layer's seen rule; zero otherwise. */
    dp_rx_dir_t push;      /* the skin's decoded push (dp_skin_decode's dir_turn and confident) */
    uint32_t outward_turn; /* the outward normal at the border point nearest the measured pen, turns x 2^32 */
    uint8_t inside;        /* the table reports the measured pen inside the shape */
} dp_ctrl_in_t;

typedef struct {
    int32_t target_q24[2];
    int32_t h_q30, cr_q30, e_q30;
    uint8_t cs;         /* bit i = cs_i */
    uint8_t new_target; /* 0, 1 (a new movement) or 2 (the go_home re-issued), as in dp_reactive_out_t */
    uint8_t mode;       /* dp_rx_mode_t */
    uint8_t cause;      /* dp_rx_cause_t */
    dp_rx_dir_t dir;    /* the direction given to the reactive layer (push or learned); valid 0 when none */
} dp_ctrl_out_t;

dp_status_t dp_ctrl_init(dp_ctrl_t *c, const dp_cereb_config_t *cc, dp_cereb_mem_t mem, const dp_reactive_config_t *rc,
                         int adaptive);
/* One iteration of the controller; c->dirzones is not used here (a controller without them links none of their code).
 */
void dp_ctrl_step(dp_ctrl_t *c, const dp_ctrl_in_t *in, dp_ctrl_out_t *out);
/*
 * The same with the direction-tuned microzones joined (c->dirzones set): in adaptive runs they take the
 * cerebellum's place (its weights stay as they are) and give the direction of an anticipatory correction; in the
 * reactive condition this is dp_ctrl_step.
 */
void dp_ctrl_step_directional(dp_ctrl_t *c, const dp_ctrl_in_t *in, dp_ctrl_out_t *out);

#ifdef __cplusplus
}
#endif

#endif
