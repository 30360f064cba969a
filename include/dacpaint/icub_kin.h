/* Planar 3R model of the iCub right arm: kinematics, analytic IK, area check, minimum-jerk Cartesian controller. */
#ifndef DACPAINT_ICUB_KIN_H
#define DACPAINT_ICUB_KIN_H

#include <stdbool.h>

#include "dacpaint/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Frames and conventions (docs/kinematics.md has the why):
 * - Shoulder frame: origin at the shoulder joint, x forward, y left, metres. Angles in radians,
 *   counter-clockwise seen from above.
 * - Joints q[0] shoulder (absolute angle of the upper arm), q[1] elbow and q[2] wrist (each relative
 *   to the previous link). The pen tip is the end of link 3; the hand angle phi = q0 + q1 + q2 is the
 *   absolute direction of link 3.
 * - Workspace coordinates: shoulder frame shifted so that the centre of the working area is the origin
 *   (same axes). Targets and controller outputs are given in workspace coordinates.
 */

/* The arm. Valid when dp_kin_arm_check() says so; every function below expects a valid arm. */
typedef struct {
    double links[3]; /* m: upper arm, forearm, wrist to pen tip; each in (0, 1] */
    double q_min[3]; /* rad: lower joint limits */
    double q_max[3]; /* rad: upper joint limits; elbow range inside (0, pi), the others inside (-pi, pi) */
} dp_kin_arm_t;

/* Default lengths, m (iCub right arm). */
#define DP_KIN_L1 0.152   /* upper arm */
#define DP_KIN_L2 0.141   /* forearm */
#define DP_KIN_L3 0.0625  /* wrist to palm centre, where the pen tip is */

/* Default limits, degrees (docs/kinematics.md): elbow on its one (flexion) branch; the shoulder never binds
   over the default area; the wrist bends out at most 30 degrees so that the admissible hand angles form one
   interval at every point of the area, which keeps "nearest to the previous hand angle" continuous. */
#define DP_KIN_SHOULDER_MIN_DEG (-120.0)
#define DP_KIN_SHOULDER_MAX_DEG 120.0
#define DP_KIN_ELBOW_MIN_DEG 5.5
#define DP_KIN_ELBOW_MAX_DEG 106.0
#define DP_KIN_WRIST_MIN_DEG (-30.0)
#define DP_KIN_WRIST_MAX_DEG 90.0

/* Margin, m, by which the default working area is checked to lie inside the reachable set. */
#define DP_KIN_AREA_MARGIN 0.005
/* Grid spacing, m, of dp_kin_check_area (interior); its outline is sampled at half of it. */
#define DP_KIN_AREA_CHECK_STEP 0.001

typedef enum {
    DP_KIN_OK = 0,          /* reached exactly, all joints within their limits */
    DP_KIN_UNREACHABLE = 1, /* no admissible configuration: the solution reaches the nearest reachable point */
    DP_KIN_NOTFINITE = 2,   /* NaN or infinity in the input: outputs left unchanged */
    DP_KIN_CLIPPED = 3      /* controller target outside the working area: clipped onto it */
} dp_kin_status_t;

/* The iCub right arm: DP_KIN_L1..L3 and the DP_KIN_*_DEG limits. */
void dp_kin_arm_default(dp_kin_arm_t *arm);
/* DP_OK, DP_E_NOTFINITE, or DP_E_RANGE when a length or limit is outside the ranges above. */
dp_status_t dp_kin_arm_check(const dp_kin_arm_t *arm);
/* True when every q[i] lies in [q_min[i], q_max[i]]. */
bool dp_kin_within_limits(const dp_kin_arm_t *arm, const double q[3]);

/* Pen tip position, shoulder frame, m. */
void dp_kin_fk(const dp_kin_arm_t *arm, const double q[3], double tip[2]);
/* d tip / d q, 2 x 3, m/rad: jac[row x|y][joint]. */
void dp_kin_jacobian(const dp_kin_arm_t *arm, const double q[3], double jac[2][3]);

/*
 * Analytic IK of the pen tip to target (shoulder frame, m). The redundancy is the hand angle phi: the
 * admissible set (phi for which the elbow lies on its branch within its limits and every other joint
 * within its limits) is computed in closed form as a union of arcs, and the phi in it nearest to
 * phi_prev (rad, any multiple of 2 pi) is used; phi_prev itself when admissible.
 * q_out (rad): shoulder and wrist wrapped to (-pi, pi], within the limits in every case but NOTFINITE.
 * Returns DP_KIN_OK; DP_KIN_UNREACHABLE with the configuration reaching the nearest reachable point;
 * DP_KIN_NOTFINITE (target or phi_prev not finite) with q_out untouched.
 */
dp_kin_status_t dp_kin_ik(const dp_kin_arm_t *arm, const double target[2], double phi_prev, double q_out[3]);

/*
 * Configuration-time check that the working area (centre origin, size = [depth along x, width along y],
 * shoulder frame, m) grown by margin (m) in every direction is reachable: the IK must return DP_KIN_OK on
 * a DP_KIN_AREA_CHECK_STEP grid of the grown area and along its outline (a sampled check: an unreachable
 * pocket narrower than the step could escape it). Returns DP_OK, DP_E_RANGE when some point is not
 * reachable or size <= 0 or margin < 0, DP_E_NOTFINITE on a non-finite argument.
 */
dp_status_t dp_kin_check_area(const dp_kin_arm_t *arm, const double origin[2], const double size[2], double margin);

/* Workspace coordinates <-> shoulder frame (origin: the area centre in the shoulder frame, m). */
void dp_kin_ws_to_shoulder(const double origin[2], const double ws[2], double shoulder[2]);
void dp_kin_shoulder_to_ws(const double origin[2], const double shoulder[2], double ws[2]);

/*
 * Minimum-jerk Cartesian controller (what the iCub's Cartesian module does): every target starts a
 * path of duration move_time from the current path point, at rest by default (the rest-to-rest profile
 * 10 s^3 - 15 s^4 + 6 s^5), to the target clipped to the working area. Each step advances the path and
 * maps its point through dp_kin_ik (phi nearest to the previous one) to joint references.
 * All fields are private; use the functions.
 */
typedef struct {
    dp_kin_arm_t arm;
    double origin[2];     /* area centre, shoulder frame, m */
    double half[2];       /* half the area's size, m: the area is [-half, half] in workspace coordinates */
    double move_time;     /* s */
    double p0[2], p1[2];  /* path start and end, workspace coordinates, m */
    double pos[2];        /* current path point, workspace coordinates, m */
    double t;             /* s since the path started */
    double q[3];          /* last joint references, rad */
    bool moving;          /* a path is in progress */
    bool smooth;          /* a new target keeps the path's velocity and acceleration (dp_mjc_set_smooth) */
    double v0[2], a0[2];  /* velocity (m/s) and acceleration (m/s^2) the current path started with */
    double vel[2];        /* the path's velocity at its current point, m/s */
    double acc[2];        /* and its acceleration, m/s^2 */
} dp_mjc_t;

/* One step's output. */
typedef struct {
    double pos[2];       /* path point, workspace coordinates, m */
    double vel[2];       /* its velocity, m/s */
    double acc[2];       /* its acceleration, m/s^2 */
    double q_ref[3];     /* joint references for pos, rad (dp_kin_ik) */
    double qdot_ref[3];  /* (q_ref - previous q_ref) / dt, rad/s: the constant speed that takes the joints
                            from the previous reference to this one over the step */
    dp_kin_status_t ik;  /* DP_KIN_OK, or DP_KIN_UNREACHABLE when the area exceeds the arm's reach */
    bool moving;         /* the path is still in progress after this step */
} dp_mjc_out_t;

/*
 * origin, size: the working area in the shoulder frame (centre, [depth, width]), m. move_time: s, > 0.
 * start_q: the arm's pose, rad, within the limits; the first path starts from its tip.
 * Returns DP_OK, DP_E_RANGE, or DP_E_NOTFINITE. Does not run dp_kin_check_area (call it at configuration
 * time); an area beyond the reach still yields finite references, flagged DP_KIN_UNREACHABLE.
 */
dp_status_t dp_mjc_init(dp_mjc_t *ctl, const dp_kin_arm_t *arm, const double origin[2], const double size[2],
                        double move_time, const double start_q[3]);
/*
 * Starts a new path from the current path point (at rest unless smooth, see below) to target_ws (workspace coordinates, m).
 * Returns DP_KIN_OK; DP_KIN_CLIPPED when the target was moved onto the working area (the path goes to
 * the clipped point); DP_KIN_NOTFINITE, the target ignored and the current path left running.
 */
dp_kin_status_t dp_mjc_set_target(dp_mjc_t *ctl, const double target_ws[2]);
/*
 * smooth = false (after init): every target starts a rest-to-rest path, the hand stops dead where it is.
 * smooth = true: a target given while a path runs starts a quintic from the path's current point,
 * velocity and acceleration to the target at rest in move_time (minimum jerk under those end
 * conditions), as a tracking controller such as the iCub's Cartesian one does: a new target does not
 * stop the hand (docs/teacher.md, the study). From rest both give the same path.
 */
void dp_mjc_set_smooth(dp_mjc_t *ctl, bool smooth);
/* Advances by dt (s, > 0) and fills *out. A path of move_time = n dt ends exactly at its n-th step. */
void dp_mjc_step(dp_mjc_t *ctl, double dt, dp_mjc_out_t *out);

#ifdef __cplusplus
}
#endif

#endif
