/* The forearm skin's decoder (docs/skin.md): taxel readings -> US intensity, a direction in the table plane,
 * confidence. */
#ifndef DACPAINT_SKIN_H
#define DACPAINT_SKIN_H

#include <stdint.h>

#include "dacpaint/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * The skin: the iCub right forearm's two patches (robotology/icub-main, skinGui positions
 * right_forearm_V2.txt), 24 triangular modules of 12 sensing points each: 10 taxels and 2 thermal pads
 * (points 6 and 10 of a module), 288 points in all.
 */
#define DP_SKIN_N_MODULES 24
#define DP_SKIN_MODULE_POINTS 12
#define DP_SKIN_N_POINTS (DP_SKIN_N_MODULES * DP_SKIN_MODULE_POINTS)
#define DP_SKIN_N_TAXELS (DP_SKIN_N_MODULES * 10)
#define DP_SKIN_PAD_A 6
#define DP_SKIN_PAD_B 10
#define DP_SKIN_FRAME_WORDS (DP_SKIN_N_POINTS / 4)

/*
 * Per module, the mean taxel vector (a, l) whitened by the inverse covariance of the 24 module vectors
 * (docs/skin.md): a = axial offset toward the wrist, l = the in-plane lateral component of the outward
 * normal. Q12 (|v| < 8). Generated from the layout by scripts/skin_layout.py.
 */
extern const int16_t dp_skin_module_q12[DP_SKIN_N_MODULES][2];

/*
 * One frame of drift-compensated readings (0 = no contact, 255 = most pressure), as the iCub's skinManager
 * publishes them: point i of the skin is byte i % 4 of word i / 4, least significant byte first, whatever the
 * target's endianness (dp_skin_frame_set writes it). The thermal pads' bytes are ignored.
 */
typedef struct {
    uint32_t w[DP_SKIN_FRAME_WORDS];
} dp_skin_frame_t;

static inline void dp_skin_frame_set(dp_skin_frame_t *f, unsigned point, uint8_t value)
{
    const unsigned shift = 8u * (point & 3u);
    f->w[point >> 2] = (f->w[point >> 2] & ~((uint32_t)0xffu << shift)) | ((uint32_t)value << shift);
}

static inline uint8_t dp_skin_frame_get(const dp_skin_frame_t *f, unsigned point)
{
    return (uint8_t)(f->w[point >> 2] >> (8u * (point & 3u)));
}

/* The decoder's configuration in the core's formats (the host's mapping: coeffs.h). */
typedef struct {
    uint16_t active_min;  /* a module is touched when the sum of its 10 taxels is >= this; 1..2550 */
    uint32_t us_gain_q30; /* US = min(1, T x us_gain) with T the touched modules' sum: 2^30 / T at a full grasp; >= 1 */
    int32_t conf_min_q15; /* confident when the confidence is >= this; 0..32767 */
    uint8_t modules_min;  /* ... and at least this many modules are touched; 1..DP_SKIN_N_MODULES */
} dp_skin_config_t;

typedef struct {
    int32_t us_q30;    /* the grasp's intensity, Q30, [0, 1]; 0 when no module is touched */
    uint32_t dir_turn; /* the push's direction in the table plane, turns x 2^32 from the workspace's +x, counter-
                          clockwise; 0 when there is no moment (n_active 0 or a perfectly even grasp) */
    int32_t conf_q15;  /* the push's strength relative to the grasp (the β of docs/skin.md), Q15, [0, 32767] */
    uint8_t confident; /* 1: conf >= conf_min and modules_min modules touched */
    uint8_t n_active;  /* modules touched */
} dp_skin_out_t;

/* DP_OK, or DP_E_RANGE when a field is outside its range. */
dp_status_t dp_skin_config_check(const dp_skin_config_t *cfg);

/*
 * One frame. forearm_turn: the forearm's axis (elbow to wrist) in the table plane, turns x 2^32 from the
 * workspace's +x (the sum of the shoulder and elbow angles, which the robot knows from its encoders).
 *
 * Scaling and overflow: a module's sum S_m <= 2550 (12 bits), T = Σ S_m <= 61200 (16 bits); the moments
 * Σ S_m v_m (v Q12, |v| < 2^15) stay below 2^31 in 32 bits; n Σ S_m v_m - T Σ v_m needs 37 bits and is kept
 * in 64. The direction: the octant of M, then atan(min / max) from a 1/d chord table and an atan chord table
 * (|error| <= 2.0e-6 turn); the confidence |M| / (n T) from the same tables' sqrt(1 + r^2) and 1/(n T), truncated
 * to Q15 (error < 1 LSB + 3.1e-5 relative), saturated at 32767 (docs/skin.md, "The decoder's arithmetic"). US =
 * T us_gain, truncated, saturated at 1. No division. Never fails.
 */
void dp_skin_decode(const dp_skin_config_t *cfg, const dp_skin_frame_t *frame, uint32_t forearm_turn,
                    dp_skin_out_t *out);

#ifdef __cplusplus
}
#endif

#endif
