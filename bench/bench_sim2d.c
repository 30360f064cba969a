/* Benchmark of the simulated arm: physics iterations (one period, 10 Box2D substeps) per second. */
#include <math.h>
#include <stdio.h>

#include "bench_util.h"
#include <time.h>

#include "dacpaint/sim2d.h"

int main(void)
{
    dp_arm2d_def_t def;
    dp_arm2d_def_default(&def);
    dp_arm2d_t *arm = dp_arm2d_create(&def);
    if (!arm) {
        fprintf(stderr, "bench_sim2d: cannot create the arm\n");
        return 1;
    }
    /* A joint-space sweep that keeps all three motors working, well inside the limits. */
    const long iters = 100000;
    double checksum = 0.0;
    double t0 = dp_bench_now_s();
    for (long k = 0; k < iters; k++) {
        double t = (double)k * def.period, q_ref[3], qdot_ref[3];
        for (int i = 0; i < 3; i++) {
            double w = 1.5 + 0.5 * i; /* rad/s */
            q_ref[i] = def.q0[i] + 0.3 * sin(w * t);
            qdot_ref[i] = 0.3 * (sin(w * t) - sin(w * (t - def.period))) / def.period;
        }
        dp_arm2d_step(arm, q_ref, qdot_ref);
        double tip[2];
        dp_arm2d_tip(arm, tip);
        checksum += tip[0];
    }
    double dt = dp_bench_now_s() - t0;
    dp_arm2d_destroy(arm);
    printf("BENCH sim2d_arm_iter_per_s %.0f iter/s\n", (double)iters / dt);
    /* The checksum keeps the loop from being optimised away and shows the run was the usual one. */
    fprintf(stderr, "bench_sim2d: %ld iterations (%d substeps each) in %.3f s, checksum %.6f\n", iters, def.substeps,
            dt, checksum);
    return 0;
}
