/* Host cost of the reactive layer's step and of the whole controller step (default config), for callgrind. */
#include <stdio.h>

#include "bench_util.h"
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dacpaint/coeffs.h"
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/ctrl.h"
#include "dacpaint/reactive.h"

int main(int argc, char **argv)
{
    const long quiet_steps = dp_bench_steps_option(argc, argv); /* callgrind: quiet, a checksum only */
    const int timing = quiet_steps == 0;
    const long steps = timing ? 2000000 : quiet_steps;
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_cereb_config_t cc;
    dp_reactive_config_t rc;
    if (dp_config_map_cereb(&cfg, &cc, NULL) != DP_OK || dp_config_map_reactive(&cfg, 1, &rc, NULL) != DP_OK)
        return 1;
    static dp_cereb_storage_t storage;
    dp_cereb_mem_t mem = dp_cereb_storage_mem(&storage);
    static dp_ctrl_t c;
    if (dp_ctrl_init(&c, &cc, mem, &rc, 1) != DP_OK)
        return 1;
    /* The pen follows its target an eighth of the way per step; the distance is to a 10 cm square. */
    int32_t x[2] = {0, 0};
    uint32_t sum = 0;
    double t0 = dp_bench_now_s();
    for (long k = 0; k < steps; ++k) {
        int32_t ax = x[0] < 0 ? -x[0] : x[0], ay = x[1] < 0 ? -x[1] : x[1];
        int32_t m = ax > ay ? ax : ay, half = 838861; /* 5 cm, Q24 */
        dp_ctrl_in_t in = {
            .x_q24 = {x[0], x[1]}, .d_q24 = m > half ? m - half : half - m, .us_q30 = m > half ? 966367642 : 0};
        dp_ctrl_out_t out;
        dp_ctrl_step(&c, &in, &out);
        x[0] += (out.target_q24[0] - x[0]) / 8;
        x[1] += (out.target_q24[1] - x[1]) / 8;
        sum += (uint32_t)out.h_q30;
    }
    double dt = dp_bench_now_s() - t0;
    if (timing)
        printf("BENCH ctrl_step_ns %.1f ns\n", 1e9 * dt / (double)steps);
    else
        printf("checksum %u\n", sum);
    return 0;
}
