/* The simulated person: grasps when the pen has been outside the shape for a while, lets go once back inside. */
#ifndef DACPAINT_TEACHER_H
#define DACPAINT_TEACHER_H

#include <stdbool.h>

#include "dacpaint/config.h"
#include "dacpaint/rng.h"
#include "dacpaint/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DP_TEACHER_MIN_DELAY_ON 0.10  /* s: a drawn r_on below this is raised to it */
#define DP_TEACHER_MIN_DELAY_OFF 0.05 /* s: a drawn r_off below this is raised to it */

typedef struct {
    double period;       /* s, Ts: one dp_teacher_step per period; > 0 */
    double delay_on[2];  /* mean, std (s) of r_on; finite, std >= 0 */
    double delay_off[2]; /* mean, std (s) of r_off; finite, std >= 0 */
    double intensity[2]; /* mean, std of g (clipped to [0, 1]); finite, std >= 0 */
    double miss_prob;    /* probability that an outward crossing is ignored; [0, 1] */
    bool has_stop;       /* no feedback from iteration stop_at on */
    long stop_at;        /* iteration, counted in dp_teacher_step calls from 0; >= 0 */
} dp_teacher_params_t;

/* Counts since init, for reports and tests. */
typedef struct {
    long crossings; /* outward crossings while not grasping (each starts an excursion) */
    long misses;    /* of those, ignored */
    long grasps;
    long releases;
} dp_teacher_stats_t;

/* State; fields are private (read them through the functions). */
typedef struct {
    dp_teacher_params_t p;
    dp_rng_t *rng; /* caller's, a stream of its own */
    long k;        /* steps taken */
    bool grasping;
    double g;    /* intensity of the grasp in progress */
    bool in_run; /* current sample run of the watched side has started (its delay drawn) */
    bool missed; /* the excursion in progress is ignored */
    long count;  /* samples since the start of the run */
    long wait;   /* samples the run must last: round(r / period), >= 1 */
    bool stopped;
    dp_teacher_stats_t stats;
} dp_teacher_t;

/* Teacher parameters from the config's teacher section and experiment.period. */
void dp_teacher_params_from_config(dp_teacher_params_t *p, const dp_config_t *cfg);

/* DP_OK; DP_E_NOTFINITE or DP_E_RANGE when a parameter is not (t is then unusable). rng must outlive t. */
dp_status_t dp_teacher_init(dp_teacher_t *t, const dp_teacher_params_t *p, dp_rng_t *rng);

/*
 * One iteration: inside_true is whether the TRUE pen position is in the shape at this iteration.
 * Returns US_k: g while grasping, else 0.
 *
 * Timing, in samples k of period Ts. Not grasping: the first outside sample k0 of an excursion is
 * the crossing; there one uniform (miss test) and r_on = max(N(mean, std), 0.1 s) are drawn, and
 * the grasp starts at sample k0 + round(r_on / Ts) if every sample k0 .. k0 + round(r_on / Ts) was
 * outside (so US_k0+n = g, with g = clip(N(mean, std), 0, 1) drawn then). Grasping: the first
 * inside sample k1 draws r_off = max(N(mean, std), 0.05 s); the grasp ends at k1 + round(r_off / Ts)
 * (US = 0 there) if every sample since k1 was inside; going out again cancels that release.
 * Miss: with probability miss_prob the excursion that begins at a crossing gives no grasp however
 * long it lasts; the next excursion (after at least one inside sample) is judged afresh. Releases
 * are never missed. The first sample counts as a crossing when it is outside.
 */
double dp_teacher_step(dp_teacher_t *t, bool inside_true);

/* From the next step on, US = 0 for good (the person stops teaching); a grasp in progress ends. */
void dp_teacher_stop(dp_teacher_t *t);

bool dp_teacher_grasping(const dp_teacher_t *t);
dp_teacher_stats_t dp_teacher_stats(const dp_teacher_t *t);

#ifdef __cplusplus
}
#endif

#endif
