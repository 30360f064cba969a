/* The simulated forearm skin (docs/skin.md): a hand's squeeze and push as raw and drift-compensated taxel readings. */
#ifndef DACPAINT_SKIN_SIM_H
#define DACPAINT_SKIN_SIM_H

#include <stdint.h>

#include "dacpaint/rng.h"
#include "dacpaint/skin.h"
#include "dacpaint/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One sensing point of the iCub layout: distance from the wrist along the axis (m), its normal's angle (rad). */
typedef struct {
    double axial_m;
    double normal_angle;
} dp_skin_point_t;

/* The iCub right forearm's 288 points (src/sim2d/skin_layout.c, from robotology/icub-main); pads are {0, 0}. */
extern const dp_skin_point_t dp_skin_layout[DP_SKIN_N_POINTS];
extern const double dp_skin_axial_centre_m; /* the taxels' axial extent: centre and half-length, m */
extern const double dp_skin_axial_half_m;

/* 1 for the 10 taxels of a module, 0 for its 2 thermal pads. */
static inline int dp_skin_is_taxel(unsigned point)
{
    const unsigned j = point % DP_SKIN_MODULE_POINTS;
    return j != DP_SKIN_PAD_A && j != DP_SKIN_PAD_B;
}

/*
 * A taxel's contact vector (a, l): a = axial offset toward the wrist, normalised to [-1, 1] over the skin's
 * extent; l = the in-plane lateral component of its outward normal (+: the left of the axis elbow -> wrist).
 */
void dp_skin_contact_vector(unsigned point, double v[2]);

/* The skin's definition (raw units: the iCub's 8-bit capacitive readings, lower = more pressure). */
typedef struct {
    double period;     /* s, one step per period; > 0 */
    double rest;       /* raw reading at rest; [0, 255] (iCub: about 235) */
    double full;       /* raw units a full grasp (g = 1) presses each taxel; [0, 255] */
    double push_gain;  /* β: the share by which a push shifts the grasp's pressure to its trailing side; [0, 1] */
    double noise;      /* std of the raw readings' noise, raw units; [0, 50] */
    double dead;       /* share of taxels that are dead (read 255 whatever the pressure); [0, 1] */
    double drift;      /* baseline drift, raw units per s (each taxel 0.5..1.5 times it); [-10, 10] */
    double threshold;  /* the compensation's margin above the baseline, raw units; [0, 255] */
    double track_rate; /* 1/s: how fast the baseline estimate follows an untouched taxel; [0, 100] */
} dp_skin_def_t;

void dp_skin_def_default(dp_skin_def_t *d); /* 0.02 s, 235, 100, 0.5, noise 1, dead 0, drift 0, threshold 4, 1/s */
dp_status_t dp_skin_def_check(const dp_skin_def_t *d); /* DP_OK, DP_E_NOTFINITE or DP_E_RANGE */

typedef struct {
    dp_skin_def_t def;
    dp_rng_t *rng;
    long k;
    uint8_t dead[DP_SKIN_N_POINTS];
    double drift[DP_SKIN_N_POINTS];    /* raw units per s */
    double estimate[DP_SKIN_N_POINTS]; /* the skinManager's baseline estimate */
    double contact[DP_SKIN_N_POINTS][2];
    uint8_t raw[DP_SKIN_N_POINTS]; /* the last step's raw readings (pads: rest) */
    dp_skin_frame_t comp;          /* the last step's compensated readings (pads: 0) */
} dp_skin_sim_t;

/* Draws the dead taxels and drifts from rng (which must outlive s). */
dp_status_t dp_skin_sim_init(dp_skin_sim_t *s, const dp_skin_def_t *d, dp_rng_t *rng);

/*
 * One step. g: the squeeze in [0, 1] (0: no hand); push: the hand pushes toward push_angle, in the forearm's
 * frame (rad: 0 toward the wrist, π/2 its left), shifting pressure onto the trailing side: taxel i is pressed
 * by g full max(0, 1 - β v_i . u). Raw = round(rest + drift t - pressure + noise) in [0, 255]; compensated =
 * round(estimate - raw - threshold) in [0, 255], the estimate tracking taxels less than 2 threshold
 * below it (docs/skin.md).
 */
void dp_skin_sim_step(dp_skin_sim_t *s, double g, int push, double push_angle);

/*
 * The decoder's config for this skin (the one host boundary to the core's formats): a module is touched when its
 * 10 taxels sum to 10 threshold (at least 1); US = 1 at a full grasp, T = 240 (full - threshold); confident from
 * conf_min (the push's share β, [0, 1)) with half the modules touched. DP_E_RANGE when conf_min or d is out of range.
 */
dp_status_t dp_skin_decoder_config(const dp_skin_def_t *d, double conf_min, dp_skin_config_t *out);
/* The confidence threshold the experiment uses: a push whose share of the grasp (β) is at least this. */
#define DP_SKIN_CONF_MIN_DEFAULT 0.15

#ifdef __cplusplus
}
#endif

#endif
