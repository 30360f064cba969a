/*
 * Closed-loop speed: iterations per second of an adaptive run (physics, kinematics, core, teacher), no rendering;
 * then where an iteration's time goes, part by part (dp_run_profile), with the trace streamed to a file as
 * paint_sim does.
 */
#include <stdio.h>
#include <unistd.h>

#include "bench_util.h"
#include <time.h>

#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/experiment.h"

int main(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    const int runs = 5;
    long iters = 0;
    double run_time = 0, metrics_time = 0;
    for (int r = 0; r < runs; ++r) {
        dp_error_t err;
        dp_run_t *run = dp_run_create(&cfg, DP_COND_ADAPTIVE, (unsigned)(1 + r), &err);
        if (!run) {
            fprintf(stderr, "bench_experiment: %s\n", err.message);
            return 1;
        }
        double t0 = dp_bench_now_s();
        dp_run_execute(run, NULL, NULL);
        double t1 = dp_bench_now_s();
        dp_metrics_t m;
        dp_metrics_def_t md_;
        dp_config_map_metrics(&cfg, &md_);
        dp_metrics_compute(dp_run_trace(run), &md_, &m);
        metrics_time += dp_bench_now_s() - t1;
        run_time += t1 - t0;
        iters += (long)dp_run_trace(run)->n;
        dp_run_destroy(run);
    }
    printf("BENCH closed_loop_iterations_per_s %.0f iter/s\n", (double)iters / run_time);
    printf("BENCH closed_loop_realtime_factor %.0f x\n", (double)iters * cfg.period / run_time);
    printf("BENCH metrics_per_run_ms %.1f ms\n", 1e3 * metrics_time / runs);

    /* The parts, as paint_sim runs them: trace streamed, nothing kept. */
    char dir[] = "/tmp/dp_bench_exp_XXXXXX", path[64];
    if (!mkdtemp(dir)) {
        perror("bench_experiment: mkdtemp");
        return 1;
    }
    snprintf(path, sizeof path, "%s/trace.csv", dir);
    double parts[DP_RUN_N_PARTS] = {0};
    long n = 0;
    for (int r = 0; r < runs; ++r) {
        dp_error_t err;
        dp_run_opts_t o;
        dp_run_opts_default(&o);
        o.keep_trace = 0;
        o.trace_path = path;
        o.profile = 1;
        dp_run_t *run = dp_run_create_ex(&cfg, DP_COND_ADAPTIVE, (unsigned)(1 + r), &o, &err);
        if (!run) {
            fprintf(stderr, "bench_experiment: %s\n", err.message);
            return 1;
        }
        dp_run_execute(run, NULL, NULL);
        double t0 = dp_bench_now_s();
        int rc = dp_run_finish(run); /* the last buffer, fsync and rename count as trace output */
        parts[DP_RUN_PART_TRACE] += dp_bench_now_s() - t0;
        double p[DP_RUN_N_PARTS];
        dp_run_profile(run, p);
        for (int i = 0; i < DP_RUN_N_PARTS; ++i)
            parts[i] += p[i];
        n += cfg.iterations;
        dp_run_destroy(run);
        if (rc != 0) {
            perror("bench_experiment: trace");
            return 1;
        }
    }
    remove(path);
    rmdir(dir);
    static const char *const names[DP_RUN_N_PARTS] = {"physics", "controller", "teacher_shape", "metrics", "trace_output",
                                                      "camera"};
    for (int i = 0; i < DP_RUN_N_PARTS; ++i)
        printf("BENCH part_%s_ns_per_iter %.0f ns/iter\n", names[i], 1e9 * parts[i] / (double)n);
    return 0;
}
