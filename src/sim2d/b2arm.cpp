// The planar 3R arm on Box2D 2.4.1: the only file that sees Box2D; it exports the dp_arm2d_* C API (its def: arm2d_def.c).
#include "dacpaint/sim2d.h"

#include "dacpaint/assert.h"

#include <box2d/box2d.h>

#include <cmath>
#include <cstring>
#include <new>

struct dp_arm2d {
    dp_arm2d_def_t def;
    b2World *world;
    b2Body *link[3];
    b2RevoluteJoint *joint[3];
    double ref_q[3]; // rad; reference at the end of the previous step
    dp_arm2d_stats_t stats;
};

/*
 * Box2D 2.4.1 times every b2World::Step for its b2Profile: 5 b2Timer constructions and 7 GetMilliseconds, 15
 * gettimeofday calls per Step, 150 per iteration at 10 substeps; on this machine's kvm-clock one costs ~25 ns of
 * CPU. Nothing here reads b2Profile, so the executable defines the timer's two out-of-line members itself: the
 * dynamic linker binds libbox2d's calls (through its PLT) to these, and the clock is never read. The physics is
 * untouched (docs/simulation.md, "The cost of Box2D's timers").
 */
void b2Timer::Reset()
{
}

float b2Timer::GetMilliseconds() const
{
    return 0.0f;
}

extern "C" {

dp_arm2d_t *dp_arm2d_create(const dp_arm2d_def_t *def)
{
    if (dp_arm2d_def_check(def) != DP_ARM2D_OK)
        return nullptr;
    dp_arm2d_t *arm = new (std::nothrow) dp_arm2d;
    if (!arm)
        return nullptr;
    std::memset(&arm->stats, 0, sizeof arm->stats);
    arm->def = *def;
    arm->world = new (std::nothrow) b2World(b2Vec2(0.0f, 0.0f));
    if (!arm->world) {
        delete arm;
        return nullptr;
    }
    // A sleeping body ignores motor speeds that do not change; the servo must always act.
    arm->world->SetAllowSleeping(false);
    // No fixtures, hence no contacts: the time-of-impact pass has nothing to do.
    arm->world->SetContinuousPhysics(false);
    arm->world->SetWarmStarting(def->warm_starting != 0);

    b2BodyDef gdef;
    gdef.type = b2_staticBody;
    gdef.position.Set(0.0f, 0.0f);
    b2Body *ground = arm->world->CreateBody(&gdef);

    // Each link's body origin is its proximal joint and its body angle the absolute link angle,
    // so every joint angle (angle B - angle A) is the kinematic q with referenceAngle = 0.
    double theta = 0.0, x = 0.0, y = 0.0;
    b2Body *prev = ground;
    double prev_len = 0.0;
    for (int i = 0; i < 3; i++) {
        const double len = def->links[i];
        const double m = def->masses[i];
        theta += def->q0[i];
        b2BodyDef bdef;
        bdef.type = b2_dynamicBody;
        bdef.position.Set(static_cast<float>(x), static_cast<float>(y));
        bdef.angle = static_cast<float>(theta);
        bdef.allowSleep = false;
        b2Body *body = arm->world->CreateBody(&bdef);

        // Thin rod: m L^2 / 12 about its centre; Box2D wants the inertia about the body origin
        // (the proximal end), hence + m (L/2)^2 = m L^2 / 3.
        b2MassData md;
        md.mass = static_cast<float>(m);
        md.center.Set(static_cast<float>(0.5 * len), 0.0f);
        md.I = static_cast<float>(m * len * len / 12.0 + m * 0.25 * len * len);
        body->SetMassData(&md);

        b2RevoluteJointDef jdef;
        jdef.bodyA = prev;
        jdef.bodyB = body;
        jdef.localAnchorA.Set(static_cast<float>(prev_len), 0.0f);
        jdef.localAnchorB.Set(0.0f, 0.0f);
        jdef.referenceAngle = 0.0f;
        jdef.collideConnected = false;
        jdef.enableLimit = true;
        jdef.lowerAngle = static_cast<float>(def->q_min[i]);
        jdef.upperAngle = static_cast<float>(def->q_max[i]);
        jdef.enableMotor = true;
        jdef.motorSpeed = 0.0f;
        jdef.maxMotorTorque = static_cast<float>(def->max_torque[i]);
        arm->joint[i] = static_cast<b2RevoluteJoint *>(arm->world->CreateJoint(&jdef));
        arm->link[i] = body;
        arm->ref_q[i] = def->q0[i];

        x += len * std::cos(theta);
        y += len * std::sin(theta);
        prev = body;
        prev_len = len;
    }
    return arm;
}

void dp_arm2d_destroy(dp_arm2d_t *arm)
{
    if (!arm)
        return;
    delete arm->world;
    delete arm;
}

void dp_arm2d_step(dp_arm2d_t *arm, const double q_ref[3], const double qdot_ref[3])
{
    DP_ASSERT(arm != nullptr && q_ref != nullptr && qdot_ref != nullptr);
    const dp_arm2d_def_t *d = &arm->def;
    const int n = d->substeps;
    const double h = d->period / n;
    const float hf = static_cast<float>(h);
    const float inv_h = static_cast<float>(1.0 / h);
    for (int s = 0; s < n; s++) {
        // Reference at the start of the substep, so that the error shrinks by (1 - kp h) per substep
        // whenever the motor reaches its speed.
        const double frac = static_cast<double>(s) / n;
        for (int i = 0; i < 3; i++) {
            double r = arm->ref_q[i] + frac * (q_ref[i] - arm->ref_q[i]);
            double ff = qdot_ref[i];
            // A reference beyond a limit is held at the limit, without feed-forward, so the motor
            // does not spend its torque against the joint stop.
            if (r < d->q_min[i] || r > d->q_max[i]) {
                r = r < d->q_min[i] ? d->q_min[i] : d->q_max[i];
                ff = 0.0;
            }
            const double q = arm->joint[i]->GetJointAngle();
            arm->joint[i]->SetMotorSpeed(static_cast<float>(ff + d->kp * (r - q)));
        }
        arm->world->Step(hf, d->velocity_iterations, d->position_iterations);
        arm->stats.substeps++;
        for (int i = 0; i < 3; i++) {
            const double tau = std::fabs(static_cast<double>(arm->joint[i]->GetMotorTorque(inv_h)));
            if (tau > arm->stats.peak_torque[i])
                arm->stats.peak_torque[i] = tau;
            if (tau >= 0.999 * d->max_torque[i])
                arm->stats.saturated[i]++;
        }
    }
    for (int i = 0; i < 3; i++)
        arm->ref_q[i] = q_ref[i];
    arm->stats.steps++;
}

void dp_arm2d_get_q(const dp_arm2d_t *arm, double q[3])
{
    for (int i = 0; i < 3; i++)
        q[i] = arm->joint[i]->GetJointAngle();
}

void dp_arm2d_get_qdot(const dp_arm2d_t *arm, double qdot[3])
{
    for (int i = 0; i < 3; i++)
        qdot[i] = arm->joint[i]->GetJointSpeed();
}

void dp_arm2d_tip(const dp_arm2d_t *arm, double xy[2])
{
    const b2Vec2 p = arm->link[2]->GetWorldPoint(b2Vec2(static_cast<float>(arm->def.links[2]), 0.0f));
    xy[0] = p.x;
    xy[1] = p.y;
}

void dp_arm2d_points(const dp_arm2d_t *arm, double xy[4][2])
{
    for (int i = 0; i < 3; i++) {
        const b2Vec2 p = arm->link[i]->GetPosition();
        xy[i][0] = p.x;
        xy[i][1] = p.y;
    }
    dp_arm2d_tip(arm, xy[3]);
}

dp_arm2d_stats_t dp_arm2d_stats(const dp_arm2d_t *arm)
{
    return arm->stats;
}

} // extern "C"
