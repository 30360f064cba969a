/* The simulated forearm skin: a hand's pressure pattern, the iCub's raw readings and the skinManager's compensation. */
#include "dacpaint/skin_sim.h"

#include <math.h>
#include <string.h>

#include "dacpaint/assert.h"

void dp_skin_def_default(dp_skin_def_t *def)
{
    dp_skin_def_t d;
    memset(&d, 0, sizeof d);
    d.period = 0.02;
    d.rest = 235.0;
    d.full = 100.0;
    d.push_gain = 0.5;
    d.noise = 1.0;
    d.threshold = 4.0;
    d.track_rate = 1.0;
    *def = d;
}

dp_status_t dp_skin_def_check(const dp_skin_def_t *d)
{
    DP_ASSERT(d);
    const double v[] = {d->period, d->rest,  d->full,      d->push_gain, d->noise,
                        d->dead,   d->drift, d->threshold, d->track_rate};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; ++i)
        if (!isfinite(v[i]))
            return DP_E_NOTFINITE;
    if (!(d->period > 0.0) || d->rest < 0.0 || d->rest > 255.0 || d->full < 0.0 || d->full > 255.0 ||
        d->push_gain < 0.0 || d->push_gain > 1.0 || d->noise < 0.0 || d->noise > 50.0 || d->dead < 0.0 ||
        d->dead > 1.0 || fabs(d->drift) > 10.0 || d->threshold < 0.0 || d->threshold > 255.0 || d->track_rate < 0.0 ||
        d->track_rate > 100.0)
        return DP_E_RANGE;
    return DP_OK;
}

void dp_skin_contact_vector(unsigned point, double v[2])
{
    DP_ASSERT(point < DP_SKIN_N_POINTS);
    v[0] = (dp_skin_axial_centre_m - dp_skin_layout[point].axial_m) / dp_skin_axial_half_m;
    v[1] = cos(dp_skin_layout[point].normal_angle);
}

dp_status_t dp_skin_sim_init(dp_skin_sim_t *s, const dp_skin_def_t *d, dp_rng_t *rng)
{
    DP_ASSERT(s && d && rng);
    memset(s, 0, sizeof *s);
    const dp_status_t st = dp_skin_def_check(d);
    if (st != DP_OK)
        return st;
    s->def = *d;
    s->rng = rng;
    for (unsigned i = 0; i < DP_SKIN_N_POINTS; ++i) {
        /* Both draws for every point, so that changing one share does not move the other's draws. */
        const double u_dead = dp_rng_uniform(rng), u_drift = dp_rng_uniform(rng);
        const int taxel = dp_skin_is_taxel(i);
        s->dead[i] = (uint8_t)(taxel && u_dead < d->dead);
        s->drift[i] = d->drift * (0.5 + u_drift);
        s->estimate[i] = d->rest; /* the skinManager calibrates at start-up, the hand away */
        dp_skin_contact_vector(i, s->contact[i]);
        s->raw[i] = (uint8_t)lround(d->rest);
    }
    return DP_OK;
}

static uint8_t byte_of(double v)
{
    return (uint8_t)lround(v < 0.0 ? 0.0 : (v > 255.0 ? 255.0 : v));
}

void dp_skin_sim_step(dp_skin_sim_t *s, double g, int push, double push_angle)
{
    DP_ASSERT(s && s->rng);
    const dp_skin_def_t *d = &s->def;
    const double t = (double)s->k * d->period;
    const double u[2] = {cos(push_angle), sin(push_angle)};
    const double beta = push ? d->push_gain : 0.0;
    const double press = (g > 0.0 ? (g < 1.0 ? g : 1.0) : 0.0) * d->full;
    const double track = -expm1(-d->track_rate * d->period);
    for (unsigned i = 0; i < DP_SKIN_N_POINTS; ++i) {
        const double noise = dp_rng_gauss(s->rng, 0.0, d->noise); /* drawn for every point, pads included */
        if (!dp_skin_is_taxel(i)) {
            s->raw[i] = byte_of(d->rest + noise);
            dp_skin_frame_set(&s->comp, i, 0);
            continue;
        }
        const double share = 1.0 - beta * (s->contact[i][0] * u[0] + s->contact[i][1] * u[1]);
        const double p = press * (share > 0.0 ? share : 0.0);
        const uint8_t raw = s->dead[i] ? 255 : byte_of(d->rest + s->drift[i] * t - p + noise);
        s->raw[i] = raw;
        const double c = s->estimate[i] - (double)raw - d->threshold;
        const uint8_t comp = byte_of(c);
        dp_skin_frame_set(&s->comp, i, comp);
        if (c < d->threshold) /* untouched (below twice the margin): the estimate follows the reading (drift) */
            s->estimate[i] += track * ((double)raw - s->estimate[i]);
    }
    ++s->k;
}

dp_status_t dp_skin_decoder_config(const dp_skin_def_t *d, double conf_min, dp_skin_config_t *out)
{
    DP_ASSERT(d && out);
    if (dp_skin_def_check(d) != DP_OK || !(conf_min >= 0.0 && conf_min < 1.0))
        return DP_E_RANGE;
    const double per_taxel = fmax(d->full - d->threshold, 1.0);
    out->active_min = (uint16_t)fmax(1.0, fmin(2550.0, lround(10.0 * d->threshold)));
    out->us_gain_q30 = (uint32_t)lround(1073741824.0 / (DP_SKIN_N_TAXELS * per_taxel));
    out->conf_min_q15 = (int32_t)lround(conf_min * 32768.0);
    out->modules_min = DP_SKIN_N_MODULES / 2;
    return dp_skin_config_check(out);
}
