/* The simulated teacher of model.md §1: reaction delays, grasp intensity, missed crossings, stop. */
#include "dacpaint/teacher.h"

#include "dacpaint/assert.h"

#include <math.h>
#include <string.h>

void dp_teacher_params_from_config(dp_teacher_params_t *p, const dp_config_t *cfg)
{
    memset(p, 0, sizeof *p);
    p->period = cfg->period;
    p->delay_on[0] = cfg->delay_on[0];
    p->delay_on[1] = cfg->delay_on[1];
    p->delay_off[0] = cfg->delay_off[0];
    p->delay_off[1] = cfg->delay_off[1];
    p->intensity[0] = cfg->intensity[0];
    p->intensity[1] = cfg->intensity[1];
    p->miss_prob = cfg->miss_prob;
    p->has_stop = cfg->has_stop;
    p->stop_at = cfg->stop_at;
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
        !isfinite(p->miss_prob))
        return DP_E_NOTFINITE;
    if (!rng || !(p->period > 0.0) || p->delay_on[1] < 0.0 || p->delay_off[1] < 0.0 || p->intensity[1] < 0.0 ||
        p->miss_prob < 0.0 || p->miss_prob > 1.0 || (p->has_stop && p->stop_at < 0))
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

double dp_teacher_step(dp_teacher_t *t, bool inside_true)
{
    DP_ASSERT(t != NULL && t->rng != NULL); /* initialised with success */
    long k = t->k++;
    if (t->p.has_stop && k >= t->p.stop_at)
        t->stopped = true;
    if (t->stopped) {
        t->grasping = false;
        return 0.0;
    }
    if (!t->grasping) {
        if (inside_true) {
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
            t->stats.grasps++;
        }
        return t->grasping ? t->g : 0.0;
    }
    if (!inside_true) {
        t->in_run = false;
        return t->g;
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
    return t->g;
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
