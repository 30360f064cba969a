/*
 * Instruction-count firmware: records the golden stream's inputs, then
 * replays DP_BENCH_STEPS of them into one step function. Built twice with
 * different DP_BENCH_STEPS; the difference of the two runs' executed
 * instructions (QEMU trace, scripts/cross_bench.sh) is the cost of that
 * many steps, start-up and recording cancelling.
 * DP_BENCH_MODE: 1 dp_ctrl_step, 2 dp_cereb_step, 3 the float32 cerebellum, 4 dp_ctrl_step with the
 * contextual layer joined (its cost: mode 4 minus mode 1), 5 dp_skin_decode on grasp frames (all modules touched).
 */
#include <stdint.h>

#include "board.h"
#include "cereb_f32.h"
#include "fw_util.h"
#include "support/golden.h"
#include "support/golden_context.h"
#include "support/golden_skin.h"

#ifndef DP_BENCH_MODE
#error "DP_BENCH_MODE must be 1 (ctrl), 2 (cereb), 3 (float32 cerebellum) 4 (ctrl with the contextual layer) or 5 (the skin decoder)"
#endif
#ifndef DP_BENCH_STEPS
#error "DP_BENCH_STEPS must be given"
#endif
/* Recorded iterations: the same in every image, so that recording costs the same. */
#define BENCH_RECORD 200
#if DP_BENCH_STEPS > BENCH_RECORD
#error "DP_BENCH_STEPS exceeds the recording"
#endif

/* What the default controller reads of its input (the golden stream's push and outward normal are zero), kept
 * compact so that 200 records and the largest state (the contextual layer's, the float cerebellum's) fit the
 * 16 KiB of the smallest board (cortexm.ld): the whole dp_ctrl_in_t is 36 B since the skin's push. The
 * controller's own bench (mode 1, which fits) keeps the whole input, so its count has no copy in it. */
typedef struct {
#if DP_BENCH_MODE == 1
    dp_ctrl_in_t in; /* the controller's bench steps on the recorded input itself: no copy in its count */
#else
    int32_t x_q24[2], d_q24, us_q30;
    uint8_t inside;
#endif
    uint8_t cs;
    float us; /* the same US as a float, converted while recording */
} bench_rec_t;

static bench_rec_t rec[BENCH_RECORD];
static int n_rec;
static dp_golden_ctrl_box_t box;

static void record_step(dp_ctrl_t *c, const dp_ctrl_in_t *in, dp_ctrl_out_t *out)
{
    dp_ctrl_step(c, in, out);
    if (n_rec < BENCH_RECORD) {
#if DP_BENCH_MODE == 1
        rec[n_rec].in = *in;
#else
        rec[n_rec].x_q24[0] = in->x_q24[0];
        rec[n_rec].x_q24[1] = in->x_q24[1];
        rec[n_rec].d_q24 = in->d_q24;
        rec[n_rec].us_q30 = in->us_q30;
        rec[n_rec].inside = in->inside;
#endif
        rec[n_rec].us = (float)in->us_q30 * (1.0f / 1073741824.0f);
        rec[n_rec].cs = out->cs;
        ++n_rec;
    }
}

/* The controller's input from record k: the fields the default controller reads (a few loads and stores per step,
 * in the counts), the others zero. */
#if DP_BENCH_MODE == 4
static void input_of(const bench_rec_t *r, dp_ctrl_in_t *in)
{
    in->x_q24[0] = r->x_q24[0];
    in->x_q24[1] = r->x_q24[1];
    in->d_q24 = r->d_q24;
    in->us_q30 = r->us_q30;
    in->inside = r->inside;
}
#endif

/* Written after every step so that no step can be optimised away. */
static volatile int32_t sink;
static volatile float sink_f32;

int main(void)
{
#if DP_BENCH_MODE == 4
    static dp_ctrl_in_t in; /* zero: no push, no outward normal */
#endif
    if (dp_golden_ctrl_init(&box) != DP_OK)
        return 1;
    (void)dp_golden_ctrl_run(&box, BENCH_RECORD, record_step);
#if DP_BENCH_MODE == 1
    if (dp_golden_ctrl_init(&box) != DP_OK)
        return 1;
    for (int k = 0; k < DP_BENCH_STEPS; ++k) {
        dp_ctrl_out_t out;
        dp_ctrl_step(&box.ctrl, &rec[k].in, &out);
        sink = out.cr_q30;
    }
#elif DP_BENCH_MODE == 2
    if (dp_golden_ctrl_init(&box) != DP_OK)
        return 1;
    for (int k = 0; k < DP_BENCH_STEPS; ++k) {
        dp_cereb_out_t out;
        dp_cereb_step(&box.ctrl.cereb, rec[k].cs, rec[k].us_q30, &out);
        sink = out.cr_q30;
    }
#elif DP_BENCH_MODE == 3
    static dp_f32_cereb_t f;
    dp_f32_cereb_init(&f, &dp_golden_cereb_config);
    for (int k = 0; k < DP_BENCH_STEPS; ++k) {
        float e;
        float cr = dp_f32_cereb_step(&f, rec[k].cs, rec[k].us, &e);
        sink_f32 = cr;
        (void)e;
    }
#elif DP_BENCH_MODE == 5
    /* Eight grasp frames of the golden stream (kinds 2-5: every module touched, the decoder's longest path). */
    static dp_skin_frame_t frames[8];
    static uint32_t turns[8];
    uint32_t srng = 2463534242u;
    for (unsigned f = 0, n = 0; n < 8; ++f) {
        dp_golden_skin_frame(f, &srng, &frames[n], &turns[n]);
        if (f % 8u >= 2u && f % 8u <= 5u)
            ++n;
    }
    for (int k = 0; k < DP_BENCH_STEPS; ++k) {
        dp_skin_out_t out;
        dp_skin_decode(&dp_golden_skin_config, &frames[k & 7], turns[k & 7], &out);
        sink = (int32_t)out.dir_turn;
    }
#elif DP_BENCH_MODE == 4
    static dp_golden_context_box_t cbox;
    if (dp_golden_context_init(&cbox) != DP_OK)
        return 1;
    for (int k = 0; k < DP_BENCH_STEPS; ++k) {
        dp_ctrl_out_t out;
        input_of(&rec[k], &in);
        dp_ctrl_step(&cbox.box.ctrl, &in, &out);
        sink = out.cr_q30;
    }
#endif
    dp_fw_write("DPDONE\n");
    return 0;
}
