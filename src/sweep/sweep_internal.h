/* Private to src/sweep: the loaded spec and its points. */
#ifndef DP_SWEEP_INTERNAL_H
#define DP_SWEEP_INTERNAL_H

#include <stdint.h>

#include "dacpaint/sweep.h"

#define DP_SWEEP_MAX_SET 64
#define DP_SWEEP_KEY_LEN 128
#define DP_SWEEP_PATH_CAP 4096 /* bytes of a path the sweep builds */
#define DP_SWEEP_VALUE_CAP 64  /* bytes of a drawn value's text */

typedef struct {
    dp_config_override_t ov; /* key, value text (into the spec's text), where it stands */
    char *label;             /* for sweep.csv */
    bool is_number;
    double number;
} dp_sweep_value_t;

typedef struct {
    char key[DP_SWEEP_KEY_LEN];
    unsigned long line, column; /* of the key */
    size_t n;
    dp_sweep_value_t *v;
} dp_sweep_axis_t;

/* One sampled key: `key: [lo, hi]` or `key: [lo, hi, log]`; key may name one element, `teacher.delay_on[1]`. */
typedef struct {
    char field[DP_SWEEP_KEY_LEN]; /* the config key without the element */
    long index;                   /* the element, or -1 for the whole (scalar) key */
    size_t count;                 /* elements of the field */
    dp_config_num_kind_t kind;
    double lo, hi;
    bool log;
} dp_sweep_range_t;

struct dp_sweep {
    char spec[4096]; /* the spec's path, as given: errors name it */
    char *text;      /* the spec's bytes; override values point into them */
    size_t len;
    dp_config_t base; /* built-in defaults or the base file */
    size_t n_set;
    dp_sweep_value_t set[DP_SWEEP_MAX_SET];
    char set_keys[DP_SWEEP_MAX_SET][DP_SWEEP_KEY_LEN];
    /*
     * A grid has its axes; a sample has one "axis" per range (key, line, column of the range), with a
     * value per point (label: the drawn text, which is also the override's value).
     */
    size_t n_axes;
    dp_sweep_axis_t axes[DP_SWEEP_MAX_AXES];
    dp_sweep_method_t method; /* DP_SWEEP_GRID when the spec has axes (or nothing) */
    size_t n_sample;
    uint32_t sample_seed;
    unsigned long sample_line, sample_column; /* of the sample: key */
    dp_sweep_range_t ranges[DP_SWEEP_MAX_AXES];
    dp_sweep_keep_t keep;
    bool keep_given;
    size_t n_points;
    dp_config_t *points;
    int id_width; /* digits of a point folder's name */
};

/* n points of dims coordinates in [0, 1), point-major (u[p * dims + d]), from seed. 0, or -1 (bad sizes, memory). */
int dp_sweep_unit_points(dp_sweep_method_t method, size_t n, size_t dims, uint32_t seed, double *u);
/* A range's value at unit coordinate t, as the spec's text would give it (sweep_sample.c). */
void dp_sweep_range_value(const dp_sweep_range_t *rg, double t, char *buf, size_t cap);

#endif
