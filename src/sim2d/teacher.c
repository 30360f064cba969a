/* The simulated teacher of model.md §1 and the person model of docs/teacher.md: delays, pressure, compliance, stop. */
#include "dacpaint/teacher.h"

#include "dacpaint/assert.h"

#include <math.h>
#include <string.h>

void dp_teacher_params_default(dp_teacher_params_t *out)
{
    dp_teacher_params_t p;
    memset(&p, 0, sizeof p);
    p.model = DP_TEACHER_STEP;
    p.period = 0.02;
    p.delay_on[0] = 0.30;
    p.delay_on[1] = 0.08;
    p.delay_off[0] = 0.20;
    p.delay_off[1] = 0.05;
    p.intensity[0] = 0.9;
    p.intensity[1] = 0.05;
    *out = p;
}

static bool pair_finite(const double ms[2])
{
    return isfinite(ms[0]) && isfinite(ms[1]);
}

dp_status_t dp_teacher_init(dp_teacher_t *t, const dp_teacher_params_t *p, dp_rng_t *rng)
{
    DP_ASSERT(t != NULL && p != NULL);
    memset(t, 0, sizeof *t);
    if (!isfinite(p->period) || !pair_finite(p->delay_on) || !pair_finite(p->delay_off) || !pair_finite(p->intensity) ||
        !isfinite(p->miss_prob) || !isfinite(p->rise) || !isfinite(p->comply_speed) || !isfinite(p->insist))
        return DP_E_NOTFINITE;
    if (!rng || !(p->period > 0.0) || p->delay_on[1] < 0.0 || p->delay_off[1] < 0.0 || p->intensity[1] < 0.0 ||
        p->miss_prob < 0.0 || p->miss_prob > 1.0 || (p->has_stop && p->stop_at < 0) || p->rise < 0.0 ||
        p->comply_speed < 0.0 || p->insist < 0.0 || (p->model != DP_TEACHER_STEP && p->model != DP_TEACHER_PERSON))
        return DP_E_RANGE;
    t->p = *p;
    t->rng = rng;
    return DP_OK;
}

/* A delay in samples: nearest whole number of periods (unbiased on average), at least one. */
static long delay_samples(double r, double period)
{
    double n = floor(r / period + 0.5);
    if (n < 1.0)
        return 1;
    if (n > 1e15)
        return (long)1e15;
    return (long)n;
}

/* The pen moves toward home faster than comply_speed, judged from its last two positions. */
static bool moving_home(const dp_teacher_t *t, const dp_teacher_obs_t *o)
{
    if (!t->have_prev || !(t->p.comply_speed > 0.0))
        return false;
    const double to[2] = {o->home[0] - o->pen[0], o->home[1] - o->pen[1]};
    const double dist = hypot(to[0], to[1]);
    if (!(dist > 0.0))
        return false;
    const double v = ((o->pen[0] - t->prev_pen[0]) * to[0] + (o->pen[1] - t->prev_pen[1]) * to[1]) / dist;
    return v > t->p.comply_speed * t->p.period;
}

/* US of the grasp in progress at its sample `held` (0 at the grasp). */
static double pressure(const dp_teacher_t *t)
{
    if (t->p.model != DP_TEACHER_PERSON)
        return t->g;
    const double squeeze = t->g + t->boost;
    if (!(t->p.rise > 0.0))
        return squeeze;
    return squeeze * -expm1(-(double)(t->held + 1) * t->p.period / t->p.rise);
}

double dp_teacher_step(dp_teacher_t *t, const dp_teacher_obs_t *obs)
{
    DP_ASSERT(t != NULL && t->rng != NULL && obs != NULL); /* initialised with success */
    const bool person = t->p.model == DP_TEACHER_PERSON;
    const bool complies = obs->inside || (person && moving_home(t, obs));
    t->prev_pen[0] = obs->pen[0];
    t->prev_pen[1] = obs->pen[1];
    t->have_prev = true;
    long k = t->k++;
    if (t->p.has_stop && k >= t->p.stop_at)
        t->stopped = true;
    if (t->stopped) {
        t->grasping = false;
        return 0.0;
    }
    if (!t->grasping) {
        const bool committed = person && t->p.commit && t->in_run && !t->missed;
        if (obs->inside && !committed) {
            t->in_run = false;
            return 0.0;
        }
        if (!t->in_run) {
            /* Both draws always happen, so the delays do not shift when miss_prob changes. */
            double u = dp_rng_uniform(t->rng);
            double r = fmax(dp_rng_gauss(t->rng, t->p.delay_on[0], t->p.delay_on[1]), DP_TEACHER_MIN_DELAY_ON);
            t->in_run = true;
            t->missed = u < t->p.miss_prob;
            t->count = 0;
            t->wait = delay_samples(r, t->p.period);
            t->stats.crossings++;
            if (t->missed)
                t->stats.misses++;
        } else {
            t->count++;
        }
        if (!t->missed && t->count >= t->wait) {
            double g = dp_rng_gauss(t->rng, t->p.intensity[0], t->p.intensity[1]);
            t->g = g < 0.0 ? 0.0 : (g > 1.0 ? 1.0 : g);
            t->grasping = true;
            t->in_run = false;
            t->held = 0;
            t->boost = 0.0;
            t->stats.grasps++;
        }
        return t->grasping ? pressure(t) : 0.0;
    }
    t->held++;
    if (!complies) {
        t->in_run = false;
        if (person && t->p.insist > 0.0)
            t->boost += (1.0 - t->g - t->boost) * -expm1(-t->p.period / t->p.insist);
        return pressure(t);
    }
    if (!t->in_run) {
        double r = fmax(dp_rng_gauss(t->rng, t->p.delay_off[0], t->p.delay_off[1]), DP_TEACHER_MIN_DELAY_OFF);
        t->in_run = true;
        t->count = 0;
        t->wait = delay_samples(r, t->p.period);
    } else {
        t->count++;
    }
    if (t->count >= t->wait) {
        t->grasping = false;
        t->in_run = false;
        t->stats.releases++;
        return 0.0;
    }
    return pressure(t);
}

void dp_push_init(dp_push_t *p, double error_std, dp_rng_t *rng)
{
    DP_ASSERT(p && rng && error_std >= 0.0);
    p->error_std = error_std;
    p->rng = rng;
    p->error = 0.0;
    p->grasping = false;
}

double dp_push_step(dp_push_t *p, bool grasping, const double inward[2])
{
    if (grasping && !p->grasping)
        p->error = dp_rng_gauss(p->rng, 0.0, p->error_std);
    p->grasping = grasping;
    return grasping ? atan2(inward[1], inward[0]) + p->error : 0.0;
}

void dp_teacher_stop(dp_teacher_t *t)
{
    t->stopped = true;
    t->grasping = false;
}

bool dp_teacher_grasping(const dp_teacher_t *t)
{
    return t->grasping;
}

dp_teacher_stats_t dp_teacher_stats(const dp_teacher_t *t)
{
    return t->stats;
}
