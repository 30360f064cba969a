/* Closed-loop speed: iterations per second of an adaptive run (physics, kinematics, core, teacher), no rendering. */
#include <stdio.h>

#include "bench_util.h"
#include <time.h>

#include "dacpaint/config.h"
#include "dacpaint/experiment.h"

int main(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    const int runs = 5;
    long iters = 0;
    double run_time = 0, metrics_time = 0;
    for (int r = 0; r < runs; ++r) {
        char err[256];
        dp_run_t *run = dp_run_create(&cfg, DP_COND_ADAPTIVE, (unsigned)(1 + r), err, sizeof err);
        if (!run) {
            fprintf(stderr, "bench_experiment: %s\n", err);
            return 1;
        }
        double t0 = dp_bench_now_s();
        dp_run_execute(run, NULL, NULL);
        double t1 = dp_bench_now_s();
        dp_metrics_t m;
        dp_metrics_compute(dp_run_trace(run), &cfg, &m);
        metrics_time += dp_bench_now_s() - t1;
        run_time += t1 - t0;
        iters += (long)dp_run_trace(run)->n;
        dp_run_destroy(run);
    }
    printf("BENCH closed_loop_iterations_per_s %.0f iter/s\n", (double)iters / run_time);
    printf("BENCH closed_loop_realtime_factor %.0f x\n", (double)iters * cfg.period / run_time);
    printf("BENCH metrics_per_run_ms %.1f ms\n", 1e3 * metrics_time / runs);
    return 0;
}
