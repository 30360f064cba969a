/* One-off study of issue #22.3: the tracking error of test_sim2d's protocol for one Box2D setting (argv), for scripts/study_physics.sh. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "dacpaint/icub_kin.h"
#include "dacpaint/rng.h"
#include "dacpaint/sim2d.h"

/*
 * test_sim2d's tracking protocol (test_arm_tracks_min_jerk): 12 seeds x 12 random targets in the working area,
 * 0.5 s minimum-jerk moves then 15 iterations at rest; the tip against the path point of the same iteration.
 * Prints the worst error while moving and at rest, in mm, and the dp_arm2d_step calls made.
 */
int main(int argc, char **argv)
{
    if (argc != 5) {
        fprintf(stderr, "usage: study_physics SUBSTEPS VELOCITY_ITERATIONS POSITION_ITERATIONS WARM_STARTING\n");
        return 2;
    }
    const double origin[2] = {0.235, 0.0}, size[2] = {0.15, 0.30};
    const double dt = 0.02, move_time = 0.5;
    const int rest = 15;
    double worst_move = 0.0, worst_rest = 0.0;
    long steps = 0;
    for (uint32_t seed = 1; seed <= 12; seed++) {
        dp_kin_arm_t kin;
        dp_kin_arm_default(&kin);
        double q0[3], home[2] = {0.235, 0.0};
        if (dp_kin_ik(&kin, home, 0.0, q0) != DP_KIN_OK)
            return 1;
        dp_arm2d_def_t d;
        dp_arm2d_def_default(&d);
        for (int i = 0; i < 3; i++) {
            d.links[i] = kin.links[i];
            d.q_min[i] = kin.q_min[i];
            d.q_max[i] = kin.q_max[i];
            d.q0[i] = q0[i];
        }
        d.substeps = atoi(argv[1]);
        d.period = dt;
        d.velocity_iterations = atoi(argv[2]);
        d.position_iterations = atoi(argv[3]);
        d.warm_starting = atoi(argv[4]);
        dp_arm2d_t *arm = dp_arm2d_create(&d);
        dp_mjc_t mjc;
        if (!arm || dp_mjc_init(&mjc, &kin, origin, size, move_time, q0) != DP_OK) {
            fprintf(stderr, "study_physics: the setting is refused\n");
            return 1;
        }
        dp_rng_t r;
        dp_rng_seed(&r, seed, 21u);
        for (int k = 0; k < 12; k++) {
            double target[2] = {(dp_rng_uniform(&r) - 0.5) * size[0], (dp_rng_uniform(&r) - 0.5) * size[1]};
            if (dp_mjc_set_target(&mjc, target) != DP_KIN_OK)
                return 1;
            for (int i = 0; i < 25 + rest; i++) {
                dp_mjc_out_t out;
                dp_mjc_step(&mjc, dt, &out);
                dp_arm2d_step(arm, out.q_ref, out.qdot_ref);
                steps++;
                double tip[2], want[2];
                dp_arm2d_tip(arm, tip);
                dp_kin_ws_to_shoulder(origin, out.pos, want);
                double e = hypot(tip[0] - want[0], tip[1] - want[1]);
                if (i < 25)
                    worst_move = fmax(worst_move, e);
                else
                    worst_rest = fmax(worst_rest, e);
            }
        }
        dp_arm2d_destroy(arm);
    }
    printf("%s %s %s %s %.3f %.4f %ld\n", argv[1], argv[2], argv[3], argv[4], 1e3 * worst_move, 1e3 * worst_rest, steps);
    return 0;
}
