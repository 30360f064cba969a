/* Minimum-jerk Cartesian controller: rest-to-rest paths in the working area, mapped to joint references by the IK. */
#include <math.h>
#include <stddef.h>

#include "dacpaint/assert.h"
#include "dacpaint/icub_kin.h"

/* Relative tolerance on the path time: the sum of n steps of dt may fall short of n dt by a few ulps,
   and a path of move_time = n dt must still end on its n-th step. */
#define MJC_TIME_EPS 1e-9

dp_status_t dp_mjc_init(dp_mjc_t *ctl, const dp_kin_arm_t *arm, const double origin[2], const double size[2],
                        double move_time, const double start_q[3])
{
    DP_ASSERT(ctl != NULL && arm != NULL && origin != NULL && size != NULL && start_q != NULL);
    dp_status_t st = dp_kin_arm_check(arm);
    if (st != DP_OK)
        return st;
    if (!isfinite(origin[0]) || !isfinite(origin[1]) || !isfinite(size[0]) || !isfinite(size[1]) ||
        !isfinite(move_time) || !isfinite(start_q[0]) || !isfinite(start_q[1]) || !isfinite(start_q[2]))
        return DP_E_NOTFINITE;
    if (!(size[0] > 0.0 && size[1] > 0.0 && move_time > 0.0) ||
        !dp_kin_within_limits(arm, start_q))
        return DP_E_RANGE;
    ctl->arm = *arm;
    for (int i = 0; i < 2; i++) {
        ctl->origin[i] = origin[i];
        ctl->half[i] = 0.5 * size[i];
    }
    ctl->move_time = move_time;
    for (int i = 0; i < 3; i++)
        ctl->q[i] = start_q[i];
    double tip[2];
    dp_kin_fk(arm, start_q, tip);
    dp_kin_shoulder_to_ws(origin, tip, ctl->pos);
    for (int i = 0; i < 2; i++) {
        ctl->p0[i] = ctl->pos[i];
        ctl->p1[i] = ctl->pos[i];
    }
    ctl->t = 0.0;
    ctl->moving = false;
    return DP_OK;
}

dp_kin_status_t dp_mjc_set_target(dp_mjc_t *ctl, const double target_ws[2])
{
    DP_ASSERT(ctl != NULL && target_ws != NULL);
    if (!isfinite(target_ws[0]) || !isfinite(target_ws[1]))
        return DP_KIN_NOTFINITE;
    /* Clipped in workspace coordinates, where the area's edges are exact: a target given on an edge
       is not flagged for a rounding of the shift to the shoulder frame. */
    double p[2] = {target_ws[0], target_ws[1]};
    dp_kin_status_t st = DP_KIN_OK;
    for (int i = 0; i < 2; i++) {
        if (p[i] < -ctl->half[i]) {
            p[i] = -ctl->half[i];
            st = DP_KIN_CLIPPED;
        } else if (p[i] > ctl->half[i]) {
            p[i] = ctl->half[i];
            st = DP_KIN_CLIPPED;
        }
    }
    for (int i = 0; i < 2; i++) {
        ctl->p0[i] = ctl->pos[i];
        ctl->p1[i] = p[i];
    }
    ctl->t = 0.0;
    ctl->moving = true;
    return st;
}

void dp_mjc_step(dp_mjc_t *ctl, double dt, dp_mjc_out_t *out)
{
    DP_ASSERT(ctl != NULL && out != NULL && dt > 0.0 && isfinite(dt));
    double vel[2] = {0.0, 0.0}, acc[2] = {0.0, 0.0};
    if (ctl->moving) {
        const double T = ctl->move_time;
        ctl->t += dt;
        if (ctl->t >= T * (1.0 - MJC_TIME_EPS)) {
            ctl->moving = false;
            ctl->pos[0] = ctl->p1[0];
            ctl->pos[1] = ctl->p1[1];
        } else {
            /* s(t) = 10 s^3 - 15 s^4 + 6 s^5: zero velocity and acceleration at both ends. */
            double s = ctl->t / T;
            double s2 = s * s, s3 = s2 * s;
            double f = s3 * (10.0 + s * (-15.0 + 6.0 * s));
            double fd = s2 * (30.0 + s * (-60.0 + 30.0 * s)) / T;
            double fdd = s * (60.0 + s * (-180.0 + 120.0 * s)) / (T * T);
            for (int i = 0; i < 2; i++) {
                double dp = ctl->p1[i] - ctl->p0[i];
                ctl->pos[i] = ctl->p0[i] + dp * f;
                vel[i] = dp * fd;
                acc[i] = dp * fdd;
            }
        }
    }
    double q[3], p[2];
    double phi_prev = ctl->q[0] + ctl->q[1] + ctl->q[2];
    dp_kin_ws_to_shoulder(ctl->origin, ctl->pos, p);
    /* p is finite and phi_prev comes from a finite configuration, so the IK fills q. */
    out->ik = dp_kin_ik(&ctl->arm, p, phi_prev, q);
    for (int i = 0; i < 3; i++) {
        out->q_ref[i] = q[i];
        out->qdot_ref[i] = (q[i] - ctl->q[i]) / dt;
        ctl->q[i] = q[i];
    }
    for (int i = 0; i < 2; i++) {
        out->pos[i] = ctl->pos[i];
        out->vel[i] = vel[i];
        out->acc[i] = acc[i];
    }
    out->moving = ctl->moving;
}
