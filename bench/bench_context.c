/* Host cost of the contextual layer's step and of the controller step with it (default config), for callgrind. */
#include <stdio.h>

#include "bench_util.h"

#include "dacpaint/coeffs.h"
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/context.h"
#include "dacpaint/ctrl.h"
#include "dacpaint/reactive.h"

/*
 * The loop of bench_reactive (a pen that follows its target an eighth of the way per step, a 10 cm square, US
 * while outside), the teacher away one step in four thousand-step blocks, so that the layer goes through
 * consolidations, retrievals and yields as in a run. Returns a checksum of h.
 */
static uint32_t run(dp_ctrl_t *c, long steps)
{
    int32_t x[2] = {0, 0};
    uint32_t sum = 0;
    for (long k = 0; k < steps; ++k) {
        int32_t ax = x[0] < 0 ? -x[0] : x[0], ay = x[1] < 0 ? -x[1] : x[1];
        int32_t m = ax > ay ? ax : ay, half = 838861; /* 5 cm, Q24 */
        const int away = (k / 4000) % 4 == 3;
        dp_ctrl_in_t in = {.x_q24 = {x[0], x[1]},
                           .d_q24 = m > half ? m - half : half - m,
                           .us_q30 = m > half && !away ? 966367642 : 0};
        dp_ctrl_out_t out;
        dp_ctrl_step(c, &in, &out);
        x[0] += (out.target_q24[0] - x[0]) / 8;
        x[1] += (out.target_q24[1] - x[1]) / 8;
        sum += (uint32_t)out.h_q30;
    }
    return sum;
}

int main(int argc, char **argv)
{
    const long quiet_steps = dp_bench_steps_option(argc, argv); /* callgrind: quiet, a checksum only */
    const int timing = quiet_steps == 0;
    const long steps = timing ? 2000000 : quiet_steps;
    dp_config_t cfg;
    dp_config_default(&cfg);
    cfg.context_enabled = true;
    dp_cereb_config_t cc;
    dp_reactive_config_t rc;
    dp_context_config_t xc;
    if (dp_config_map_cereb(&cfg, &cc, NULL) != DP_OK || dp_config_map_reactive(&cfg, 1, &rc, NULL) != DP_OK ||
        dp_config_map_context(&cfg, &xc, NULL) != DP_OK)
        return 1;
    static dp_cereb_storage_t storage;
    static dp_context_storage_t ltm;
    static dp_ctrl_t c;
    static dp_context_t x;
    double ns[2];
    uint32_t sum = 0;
    for (int with = 0; with < 2; ++with) {
        if (dp_ctrl_init(&c, &cc, dp_cereb_storage_mem(&storage), &rc, 1) != DP_OK)
            return 1;
        if (with) {
            if (dp_context_init(&x, &xc, dp_context_storage_mem(&ltm), &c.cereb) != DP_OK)
                return 1;
            c.context = &x;
        }
        if (!timing && !with)
            continue; /* callgrind counts the run with the layer */
        double t0 = dp_bench_now_s();
        sum += run(&c, steps);
        ns[with] = 1e9 * (dp_bench_now_s() - t0) / (double)steps;
    }
    if (timing) {
        printf("BENCH ctrl_step_without_context_ns %.1f ns\n", ns[0]);
        printf("BENCH ctrl_step_with_context_ns %.1f ns\n", ns[1]);
        printf("BENCH context_events %u consolidations, %u retrievals, %u yields in %ld steps\n",
               x.stats.consolidations, x.stats.retrievals, x.stats.yields, steps);
    } else {
        printf("checksum %u\n", sum);
    }
    return 0;
}
