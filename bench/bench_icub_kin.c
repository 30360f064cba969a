/* Wall-clock rate of the analytic IK of the planar iCub arm over random points of the working area. */
#include <stdint.h>
#include <stdio.h>

#include "bench_util.h"
#include <stdlib.h>
#include <time.h>

#include "dacpaint/icub_kin.h"

#define N_POINTS 4096  /* distinct random targets, cycled */
#define N_SOLVES 400000

int main(void)
{
    dp_kin_arm_t arm;
    dp_kin_arm_default(&arm);
    static double pts[N_POINTS][2];
    uint64_t s = 0x2545F4914F6CDD1Dull;
    for (int i = 0; i < N_POINTS; i++)
        for (int k = 0; k < 2; k++) {
            s ^= s << 13, s ^= s >> 7, s ^= s << 17;
            double u = (double)(s >> 11) * (1.0 / 9007199254740992.0);
            /* default area: x in [0.16, 0.31], y in [-0.15, 0.15], m */
            pts[i][k] = k == 0 ? 0.16 + 0.15 * u : -0.15 + 0.30 * u;
        }
    /* The hand angle carries over from one solve to the next, as in the controller; with targets this far
       apart it is admissible about half the time; the other half takes the full search over the limit angles. */
    double q[3] = {0.0, 0.0, 0.0}, phi = 0.0, sum = 0.0;
    long fast = 0, failed = 0;
    double t0 = dp_bench_now_s();
    for (long n = 0; n < N_SOLVES; n++) {
        const double *p = pts[n % N_POINTS];
        if (dp_kin_ik(&arm, p, phi, q) != DP_KIN_OK)
            failed++;
        double phi_new = q[0] + q[1] + q[2];
        fast += phi_new == phi;
        phi = phi_new;
        sum += q[1];
    }
    double dt = dp_bench_now_s() - t0;
    printf("BENCH icub_kin_ik_per_s %.0f solves/s\n", (double)N_SOLVES / dt);
    fprintf(stderr, "bench_icub_kin: %d solves, %.1f%% kept the previous hand angle, %ld failed, checksum %.6f\n",
            N_SOLVES, 100.0 * (double)fast / N_SOLVES, failed, sum);
    return failed != 0;
}
