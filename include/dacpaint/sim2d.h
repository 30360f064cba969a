/* The simulated planar 3R arm (Box2D 2.4.1 behind a C API): velocity-servoed joints, pen tip in the shoulder frame. */
#ifndef DACPAINT_SIM2D_H
#define DACPAINT_SIM2D_H

#include <stdbool.h>

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Joint angles are the kinematic ones: q[0] the absolute angle of link 1 from the shoulder frame's
 * x axis, q[1] link 2 relative to link 1, q[2] link 3 relative to link 2 (rad, counter-clockwise
 * positive). The shoulder frame: x forward, y left, origin at the shoulder joint (m).
 */
typedef struct {
    double links[3];         /* m; lengths, each > 0; default DP_KIN_L1..L3 (0.152, 0.141, 0.0625) */
    double masses[3];        /* kg; each > 0; default 1.10, 0.90, 0.29 */
    double q_min[3];         /* rad; joint limits, -pi < q_min < q_max < pi; default the DP_KIN_*_DEG ones */
    double q_max[3];         /* rad */
    double q0[3];            /* rad; initial pose (at rest), inside the limits; default mid-range */
    double kp;               /* 1/s; servo position gain; default 20; (0, 1000] */
    double max_torque[3];    /* N m; motor torque bounds; default 12, 6, 1.5 */
    double period;           /* s; one dp_arm2d_step; default 0.02 */
    int substeps;            /* physics steps per period; default 10 (500 Hz); 1..DP_ARM2D_MAX_SUBSTEPS */
    int velocity_iterations; /* Box2D solver; default 8 */
    int position_iterations; /* Box2D solver; default 3 */
    int warm_starting;       /* 1 (default): Box2D starts each step's solver from the last impulses; 0: from none */
} dp_arm2d_def_t;

/*
 * The physics-steps rule, the one definition the config check and the arm share: a period holds
 * physics_rate * period physics steps, a whole number (within DP_ARM2D_SUBSTEP_TOL) from 1 to
 * DP_ARM2D_MAX_SUBSTEPS, the most that docs/config.md's ranges allow (arm.physics_rate <= 20000 Hz
 * times experiment.period <= 0.1 s).
 */
#define DP_ARM2D_MAX_SUBSTEPS 2000
#define DP_ARM2D_SUBSTEP_TOL 1e-9
#define DP_ARM2D_SUBSTEPS_RULE "physics_rate * period must be a whole number of physics steps from 1 to 2000"
/* The steps per period of that rule, or 0 when physics_rate * period breaks it. */
int dp_arm2d_substeps(double physics_rate, double period);

typedef enum {
    DP_ARM2D_OK = 0,
    DP_ARM2D_ERR_GEOMETRY, /* a length or mass not finite or <= 0 */
    DP_ARM2D_ERR_LIMITS,   /* q_min >= q_max, or a limit outside (-pi, pi) */
    DP_ARM2D_ERR_POSE,     /* q0 outside the limits */
    DP_ARM2D_ERR_SERVO,    /* kp or a torque bound not finite or <= 0 */
    DP_ARM2D_ERR_TIMING,   /* period <= 0 or solver iterations out of range */
    DP_ARM2D_ERR_SUBSTEPS, /* substeps outside 1..DP_ARM2D_MAX_SUBSTEPS (DP_ARM2D_SUBSTEPS_RULE) */
    DP_ARM2D_ERR_NOMEM
} dp_arm2d_status_t;

/* Counts since creation. A substep is saturated on a joint when its motor used its whole torque bound. */
typedef struct {
    long steps;            /* dp_arm2d_step calls */
    long substeps;         /* physics steps */
    long saturated[3];     /* substeps with |torque| at the bound, per joint */
    double peak_torque[3]; /* N m; largest |motor torque| seen, per joint */
} dp_arm2d_stats_t;

typedef struct dp_arm2d dp_arm2d_t;

void dp_arm2d_def_default(dp_arm2d_def_t *def);
dp_arm2d_status_t dp_arm2d_def_check(const dp_arm2d_def_t *def);
const char *dp_arm2d_status_message(dp_arm2d_status_t status);

/* NULL when the def is refused (see dp_arm2d_def_check) or memory runs out. */
dp_arm2d_t *dp_arm2d_create(const dp_arm2d_def_t *def);
void dp_arm2d_destroy(dp_arm2d_t *arm);

/*
 * Advances one period. q_ref (rad) is the joint reference at the END of this period, qdot_ref
 * (rad/s) the speed that takes the joints there from the previous reference over the period,
 * (q_ref - previous q_ref) / period, as dp_mjc_step gives it. Within the period the reference
 * r moves linearly from the previous one (q0 for the first step) to q_ref; at each substep the
 * motor speed is set to qdot_ref + kp (r - q) under the torque bound. A reference beyond a joint
 * limit is held at the limit with no feed-forward. Never fails.
 */
void dp_arm2d_step(dp_arm2d_t *arm, const double q_ref[3], const double qdot_ref[3]);

void dp_arm2d_get_q(const dp_arm2d_t *arm, double q[3]);       /* rad, the joints' angles */
void dp_arm2d_get_qdot(const dp_arm2d_t *arm, double qdot[3]); /* rad/s */
/* Pen tip (end of link 3) in the shoulder frame, m, from the simulated body. */
void dp_arm2d_tip(const dp_arm2d_t *arm, double xy[2]);
/* Shoulder, elbow, wrist and tip in the shoulder frame, m (for drawing the arm). */
void dp_arm2d_points(const dp_arm2d_t *arm, double xy[4][2]);
dp_arm2d_stats_t dp_arm2d_stats(const dp_arm2d_t *arm);

#ifdef __cplusplus
}
#endif

#endif
