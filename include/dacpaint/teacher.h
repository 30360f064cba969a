/* The simulated person: grasps when the pen has been outside the shape for a while, lets go once satisfied. */
#ifndef DACPAINT_TEACHER_H
#define DACPAINT_TEACHER_H

#include <stdbool.h>

#include "dacpaint/rng.h"
#include "dacpaint/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DP_TEACHER_MIN_DELAY_ON 0.10  /* s: a drawn r_on below this is raised to it */
#define DP_TEACHER_MIN_DELAY_OFF 0.05 /* s: a drawn r_off below this is raised to it */

/* How the person grasps and lets go (docs/teacher.md). */
typedef enum {
    DP_TEACHER_STEP = 0,  /* model.md §1: US a step of height g; let go r_off after the pen is back inside */
    DP_TEACHER_PERSON = 1 /* the skin's pressure builds up (rise); commits to a seen crossing; lets go r_off
                             after the arm complies (pen inside, or moving home faster than comply_speed);
                             squeezes harder while it does not (insist) */
} dp_teacher_model_t;

/* The teacher's definition (SI units); dp_teacher_params_default gives model.md §1's values. */
typedef struct {
    dp_teacher_model_t model;
    double period;       /* s, Ts: one dp_teacher_step per period; > 0 */
    double delay_on[2];  /* mean, std (s) of r_on; finite, std >= 0 */
    double delay_off[2]; /* mean, std (s) of r_off; finite, std >= 0 */
    double intensity[2]; /* mean, std of g (clipped to [0, 1]); finite, std >= 0 */
    double miss_prob;    /* probability that an outward crossing is ignored; [0, 1] */
    bool has_stop;       /* no feedback from iteration stop_at on */
    long stop_at;        /* iteration, counted in dp_teacher_step calls from 0; >= 0 */
    /* DP_TEACHER_PERSON only */
    double rise;         /* s, time constant of the squeeze: US = g (1 - exp(-t / rise)); >= 0 (0: a step) */
    double comply_speed; /* m/s, pen speed toward home that counts as complying; >= 0 (0: inside only) */
    bool commit;         /* a seen crossing is grasped r_on later even if the pen has come back */
    double insist;       /* s, while the arm does not comply the squeeze grows from g toward 1 with this
                            time constant; >= 0 (0: it stays g) */
} dp_teacher_params_t;

/* What the person sees at one iteration: the TRUE pen, and where the arm's go_home leads. */
typedef struct {
    bool inside;    /* the pen is in the shape */
    double pen[2];  /* m, pen position (any fixed frame; home in the same) */
    double home[2]; /* m, home */
} dp_teacher_obs_t;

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
    long held;   /* samples since the grasp began */
    /* pressure added by insisting, [0, 1 - g] */
    double boost;
    bool have_prev;
    double prev_pen[2]; /* the pen one step before (for its velocity) */
    bool stopped;
    dp_teacher_stats_t stats;
} dp_teacher_t;

/* model.md §1: the step model, r_on ~ N(0.30, 0.08) s, r_off ~ N(0.20, 0.05) s, g ~ N(0.9, 0.05), Ts 0.02 s. */
void dp_teacher_params_default(dp_teacher_params_t *p);

/* DP_OK; DP_E_NOTFINITE or DP_E_RANGE when a parameter is not (t is then unusable). rng must outlive t. */
dp_status_t dp_teacher_init(dp_teacher_t *t, const dp_teacher_params_t *p, dp_rng_t *rng);

/*
 * One iteration: obs is what the person sees at this iteration. Returns US_k: the grasp's pressure, else 0.
 *
 * DP_TEACHER_STEP. Timing, in samples k of period Ts. Not grasping: the first outside sample k0 of an
 * excursion is the crossing; there one uniform (miss test) and r_on = max(N(mean, std), 0.1 s) are drawn,
 * and the grasp starts at sample k0 + round(r_on / Ts) if every sample k0 .. k0 + round(r_on / Ts) was
 * outside (so US_k0+n = g, with g = clip(N(mean, std), 0, 1) drawn then). Grasping: the first
 * inside sample k1 draws r_off = max(N(mean, std), 0.05 s); the grasp ends at k1 + round(r_off / Ts)
 * (US = 0 there) if every sample since k1 was inside; going out again cancels that release.
 * Miss: with probability miss_prob the excursion that begins at a crossing gives no grasp however
 * long it lasts; the next excursion (after at least one inside sample) is judged afresh. Releases
 * are never missed. The first sample counts as a crossing when it is outside. Only obs->inside is read.
 *
 * DP_TEACHER_PERSON. The same draws in the same order, with four differences. (1) With commit, the
 * grasp comes round(r_on / Ts) samples after the crossing whether or not the pen has come back in the
 * meantime (a person who has seen the pen go out acts on it). (2) The n-th sample of a grasp (n = 0 at
 * the grasp) gives US = g (1 - exp(-(n + 1) Ts / rise)): the squeeze builds up (rise = 0: a step).
 * (3) The release clock runs while the arm complies: the pen is inside, or (comply_speed > 0) it moves
 * toward home at more than comply_speed (from the last two positions); it ends the grasp after r_off of
 * continuous compliance, and restarts when compliance stops. (4) With insist > 0, every grasping sample
 * on which the arm does not comply raises g's share by boost += (1 - g - boost)(1 - exp(-Ts / insist)):
 * a person whose grasp is ignored squeezes harder; US = (g + boost) times the rise factor of (2).
 */
double dp_teacher_step(dp_teacher_t *t, const dp_teacher_obs_t *obs);

/*
 * The push (docs/teacher.md): while grasping, the person's hand pushes toward where the pen should go, the inward
 * normal at the border point nearest the true pen, turned by an angular error drawn once per grasp from
 * N(0, error_std) (rad) on the caller's stream. A person corrects with one consistent push at a time.
 */
typedef struct {
    double error_std; /* rad, >= 0 */
    dp_rng_t *rng;
    double error; /* rad, the grasp in progress's */
    bool grasping;
} dp_push_t;

void dp_push_init(dp_push_t *p, double error_std, dp_rng_t *rng);
/* One iteration: inward is the unit inward normal; returns the push's angle (rad, the same frame), 0 when not grasping.
 */
double dp_push_step(dp_push_t *p, bool grasping, const double inward[2]);

/* From the next step on, US = 0 for good (the person stops teaching); a grasp in progress ends. */
void dp_teacher_stop(dp_teacher_t *t);

bool dp_teacher_grasping(const dp_teacher_t *t);
dp_teacher_stats_t dp_teacher_stats(const dp_teacher_t *t);

#ifdef __cplusplus
}
#endif

#endif
