/* The reactive layer (model.md §2.4) in fixed point: h = US + CR against epsilon, go_home or explore. */
#ifndef DACPAINT_REACTIVE_H
#define DACPAINT_REACTIVE_H

#include <stdint.h>

#include "dacpaint/core_math.h"
#include "dacpaint/fixed.h"
#include "dacpaint/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { DP_RX_IDLE = 0, DP_RX_EXPLORE = 1, DP_RX_HOME = 2, DP_RX_CORRECT = 3 } dp_rx_mode_t;

/* The response to h > ε (docs/model.md, "Corrective primitive"). */
typedef enum {
    DP_RX_RESPONSE_HOME = 0,   /* go_home, the paper's (the default: the controller of model.md, bit for bit) */
    DP_RX_RESPONSE_CORRECT = 1 /* along a confident direction by h x correct_q24; go_home without one */
} dp_rx_response_t;

/*
 * A direction for the corrective primitive: turns x 2^32 from the workspace's +x, whether it is confident, and a
 * length added to the correction's (m, Q24, [0, 1 m]): the distance back inside when the pen is outside.
 */
typedef struct {
    uint32_t turn;
    uint8_t valid;
    int32_t back_q24;
} dp_rx_dir_t;
typedef enum { DP_RX_CAUSE_NONE = 0, DP_RX_CAUSE_GRASP = 1, DP_RX_CAUSE_ANTICIP = 2 } dp_rx_cause_t;

/* Its configuration in the core's formats; positions are workspace coordinates (m, Q24). */
typedef struct {
    int32_t epsilon_q30;     /* ε: go_home when h > ε; [0, 1) */
    int32_t rehome_q30;      /* re-issue a go_home when h rises by more than this (0.1) */
    int32_t home_q24[2];     /* home, inside the area */
    int32_t area_min_q24[2]; /* the working area, [min, max] per axis */
    int32_t area_max_q24[2];
    int32_t explore_mean_q24; /* mean of the exploration distance, m (0.3 * explore_scale) */
    int32_t explore_std_q24;  /* its standard deviation, m (0.1 * explore_scale), >= 0 */
    uint16_t move_iterations; /* move_time / Ts, >= 1 */
    uint32_t seed;            /* of the core's generator */
    uint8_t response;         /* dp_rx_response_t; 0 (home) when the field is left zero */
    int32_t correct_q24;      /* the correction's length at h = 1, m, Q24; [0, 1 m] (used with correct) */
} dp_reactive_config_t;

typedef struct {
    uint32_t explore_clipped; /* exploration targets clipped to the area */
    uint32_t home_clipped;    /* go_home targets clipped (measured x outside the area) */
    uint32_t h_clamp;         /* US + CR outside [0, 1] */
    uint32_t go_home;         /* go_home movements issued, re-issues included */
    uint32_t anticipations;   /* fresh go_home movements with US = 0 (CR alone) */
    uint32_t explorations;    /* exploration movements issued */
    uint32_t corrections;     /* of the go_home-or-correct responses, those issued as corrections */
} dp_reactive_stats_t;

typedef struct {
    dp_reactive_config_t cfg;
    dp_crng_t rng;
    uint16_t move_left; /* iterations the current movement still runs; 0: none runs */
    uint8_t mode;       /* dp_rx_mode_t of the current movement */
    uint8_t cause;      /* dp_rx_cause_t of the current go_home */
    int32_t h_home_q30; /* h of the go_home in progress */
    int32_t target_q24[2];
    dp_reactive_stats_t stats;
} dp_reactive_t;

typedef struct {
    int32_t target_q24[2]; /* the current movement's target */
    int32_t h_q30;         /* h_k */
    uint8_t new_target;    /* 0: none; 1: this step issued a new movement; 2: it re-issued the go_home in progress */
    uint8_t mode;          /* dp_rx_mode_t after this step */
    uint8_t cause;         /* dp_rx_cause_t of the movement in progress */
} dp_reactive_out_t;

dp_status_t dp_reactive_init(dp_reactive_t *r, const dp_reactive_config_t *cfg);
/* Moves home (when the shape moves); DP_E_RANGE, home unchanged, when it lies outside the area. */
dp_status_t dp_reactive_set_home(dp_reactive_t *r, const int32_t home_q24[2]);
/*
 * One iteration (model.md §2.5 step 5): h = clamp(US + CR, 0, 1); go_home
 * when h > ε and none runs (or h rose by more than rehome over the one in
 * progress); otherwise a new exploration when no movement runs. x is the
 * measured pen position. Never fails.
 */
void dp_reactive_step(dp_reactive_t *r, const int32_t x_q24[2], int32_t us_q30, int32_t cr_q30, dp_reactive_out_t *out);
/*
 * The same with a direction (NULL: none). With response correct, each response that dp_reactive_step would
 * issue as a go_home is issued as a correction when dir is valid: target = x + (back + h correct) (cos, sin)(dir),
 * rounded half up, clipped to the area; without a valid dir it stays a go_home. With response home dir is ignored.
 */
void dp_reactive_step_dir(dp_reactive_t *r, const int32_t x_q24[2], int32_t us_q30, int32_t cr_q30,
                          const dp_rx_dir_t *dir, dp_reactive_out_t *out);

#ifdef __cplusplus
}
#endif

#endif
