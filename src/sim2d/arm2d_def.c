/* The arm's def (defaults, check, messages) and the physics-steps rule: plain C, linked by the config without Box2D. */
#include "dacpaint/sim2d.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "dacpaint/assert.h"
#include "dacpaint/icub_kin.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0) /* rad per degree */

int dp_arm2d_substeps(double physics_rate, double period)
{
    double steps = physics_rate * period;
    if (!isfinite(steps))
        return 0;
    double whole = floor(steps + 0.5);
    if (whole < 1.0 || whole > DP_ARM2D_MAX_SUBSTEPS || fabs(steps - whole) > DP_ARM2D_SUBSTEP_TOL)
        return 0;
    return (int)whole;
}

void dp_arm2d_def_default(dp_arm2d_def_t *def)
{
    DP_ASSERT(def != NULL);
    memset(def, 0, sizeof *def);
    /* The kinematics module owns the arm's geometry and joint ranges; the physics uses the same numbers. */
    const double links[3] = {DP_KIN_L1, DP_KIN_L2, DP_KIN_L3};
    const double masses[3] = {1.10, 0.90, 0.29}; /* kg, iCub upper arm, forearm, hand */
    const double q_min[3] = {DP_KIN_SHOULDER_MIN_DEG * DEG, DP_KIN_ELBOW_MIN_DEG * DEG, DP_KIN_WRIST_MIN_DEG * DEG};
    const double q_max[3] = {DP_KIN_SHOULDER_MAX_DEG * DEG, DP_KIN_ELBOW_MAX_DEG * DEG, DP_KIN_WRIST_MAX_DEG * DEG};
    const double max_torque[3] = {12.0, 6.0, 1.5}; /* N m; docs/simulation.md says why */
    for (int i = 0; i < 3; i++) {
        def->links[i] = links[i];
        def->masses[i] = masses[i];
        def->q_min[i] = q_min[i];
        def->q_max[i] = q_max[i];
        def->q0[i] = 0.5 * (q_min[i] + q_max[i]); /* any admissible pose; callers start from the IK's */
        def->max_torque[i] = max_torque[i];
    }
    def->kp = 20.0;
    def->period = 0.02;
    def->substeps = 10;
    def->velocity_iterations = 8;
    def->position_iterations = 3;
    def->warm_starting = 1;
}

dp_arm2d_status_t dp_arm2d_def_check(const dp_arm2d_def_t *def)
{
    DP_ASSERT(def != NULL);
    for (int i = 0; i < 3; i++) {
        if (!isfinite(def->links[i]) || !(def->links[i] > 0.0) || !isfinite(def->masses[i]) || !(def->masses[i] > 0.0))
            return DP_ARM2D_ERR_GEOMETRY;
    }
    for (int i = 0; i < 3; i++) {
        if (!isfinite(def->q_min[i]) || !isfinite(def->q_max[i]) || !(def->q_min[i] < def->q_max[i]) ||
            def->q_min[i] <= -PI || def->q_max[i] >= PI)
            return DP_ARM2D_ERR_LIMITS;
    }
    for (int i = 0; i < 3; i++) {
        if (!(def->q0[i] >= def->q_min[i]) || !(def->q0[i] <= def->q_max[i]))
            return DP_ARM2D_ERR_POSE;
    }
    if (!isfinite(def->kp) || !(def->kp > 0.0) || def->kp > 1000.0)
        return DP_ARM2D_ERR_SERVO;
    for (int i = 0; i < 3; i++) {
        if (!isfinite(def->max_torque[i]) || !(def->max_torque[i] > 0.0))
            return DP_ARM2D_ERR_SERVO;
    }
    if (def->substeps < 1 || def->substeps > DP_ARM2D_MAX_SUBSTEPS)
        return DP_ARM2D_ERR_SUBSTEPS;
    if (!isfinite(def->period) || !(def->period > 0.0) || def->velocity_iterations < 1 ||
        def->velocity_iterations > 100 || def->position_iterations < 0 || def->position_iterations > 100)
        return DP_ARM2D_ERR_TIMING;
    return DP_ARM2D_OK;
}

const char *dp_arm2d_status_message(dp_arm2d_status_t status)
{
    switch (status) {
    case DP_ARM2D_OK:
        return "ok";
    case DP_ARM2D_ERR_GEOMETRY:
        return "arm link lengths and masses must be positive";
    case DP_ARM2D_ERR_LIMITS:
        return "arm joint limits must satisfy -pi < min < max < pi";
    case DP_ARM2D_ERR_POSE:
        return "arm initial pose outside the joint limits";
    case DP_ARM2D_ERR_SERVO:
        return "arm servo gain and torque bounds must be positive";
    case DP_ARM2D_ERR_TIMING:
        return "arm period or solver iterations out of range";
    case DP_ARM2D_ERR_SUBSTEPS:
        return DP_ARM2D_SUBSTEPS_RULE;
    case DP_ARM2D_ERR_NOMEM:
        return "out of memory";
    }
    return "unknown arm status";
}
