/* Host cost of one cerebellum step (default config): wall time here, instructions under callgrind (scripts/bench.sh).
 */
#include <stdio.h>

#include "bench_util.h"
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dacpaint/cereb.h"
#include "dacpaint/coeffs.h"
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"

int main(int argc, char **argv)
{
    const long quiet_steps = dp_bench_steps_option(argc, argv); /* callgrind: quiet, a checksum only */
    const int timing = quiet_steps == 0;
    const long steps = timing ? 2000000 : quiet_steps;
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_cereb_config_t cc;
    if (dp_config_map_cereb(&cfg, &cc, NULL) != DP_OK)
        return 1;
    static dp_cereb_storage_t storage;
    dp_cereb_mem_t mem = dp_cereb_storage_mem(&storage);
    static dp_cereb_t c;
    if (dp_cereb_init(&c, &cc, mem) != DP_OK)
        return 1;
    uint32_t s = 1, sum = 0;
    double t0 = dp_bench_now_s();
    for (long k = 0; k < steps; ++k) {
        s ^= s << 13, s ^= s >> 17, s ^= s << 5;
        uint8_t cs = (uint8_t)(0x1Fu >> (s % 6u));
        int32_t us = (s & 0x300u) == 0x300u ? 966367642 : 0;
        dp_cereb_out_t out;
        dp_cereb_step(&c, cs, us, &out);
        sum += (uint32_t)out.cr_q30;
    }
    double dt = dp_bench_now_s() - t0;
    if (timing) {
        printf("BENCH cereb_step_ns %.1f ns\n", 1e9 * dt / (double)steps);
        printf("BENCH cereb_steps_per_s %.0f steps/s\n", (double)steps / dt);
    } else {
        printf("checksum %u\n", sum);
    }
    return 0;
}
