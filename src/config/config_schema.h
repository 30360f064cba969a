/* Private to src/config: the key table, ranges, source marks and helpers shared by loader, checker and writer. */
#ifndef DP_CONFIG_SCHEMA_H
#define DP_CONFIG_SCHEMA_H

#include <locale.h>
#include <stdbool.h>
#include <stddef.h>
#include <yaml.h>

#include "dacpaint/config.h"
#include "dacpaint/num.h"

/* Every key of the schema; the loader keeps where each was given so that later checks can point at it. */
typedef enum {
    DP_CFG_KEY_ITERATIONS,
    DP_CFG_KEY_RUNS,
    DP_CFG_KEY_SEED,
    DP_CFG_KEY_CONDITIONS,
    DP_CFG_KEY_PERIOD,
    DP_CFG_KEY_SWITCH,
    DP_CFG_KEY_SWITCH_AT,
    DP_CFG_KEY_SWITCH_SHAPE,
    DP_CFG_KEY_SWITCH_HOME,
    DP_CFG_KEY_WS_ORIGIN,
    DP_CFG_KEY_WS_SIZE,
    DP_CFG_KEY_HOME,
    DP_CFG_KEY_SHAPE,
    DP_CFG_KEY_THRESHOLDS,
    DP_CFG_KEY_REPLICAS,
    DP_CFG_KEY_TAU_DECAY,
    DP_CFG_KEY_TAU_RISE_RATIO,
    DP_CFG_KEY_TAU_RISE,
    DP_CFG_KEY_ETA,
    DP_CFG_KEY_K_NOI,
    DP_CFG_KEY_DELTA,
    DP_CFG_KEY_WEIGHT_LIMIT,
    DP_CFG_KEY_DIRECTIONAL,
    DP_CFG_KEY_EPSILON,
    DP_CFG_KEY_EXPLORE_DISTANCE,
    DP_CFG_KEY_EXPLORE_SCALE,
    DP_CFG_KEY_MOVE_TIME,
    DP_CFG_KEY_RESPONSE,
    DP_CFG_KEY_CORRECT_DISTANCE,
    DP_CFG_KEY_TEACHER_MODEL,
    DP_CFG_KEY_DELAY_ON,
    DP_CFG_KEY_DELAY_OFF,
    DP_CFG_KEY_INTENSITY,
    DP_CFG_KEY_MISS_PROB,
    DP_CFG_KEY_STOP_AT,
    DP_CFG_KEY_TEACHER_RISE,
    DP_CFG_KEY_COMPLY_SPEED,
    DP_CFG_KEY_TEACHER_COMMIT,
    DP_CFG_KEY_INSIST,
    DP_CFG_KEY_PUSH,
    DP_CFG_KEY_PUSH_ERROR,
    DP_CFG_KEY_SKIN_NOISE,
    DP_CFG_KEY_SKIN_DEAD,
    DP_CFG_KEY_SKIN_DRIFT,
    DP_CFG_KEY_LINKS,
    DP_CFG_KEY_MASSES,
    DP_CFG_KEY_PHYSICS_RATE,
    DP_CFG_KEY_KP,
    DP_CFG_KEY_SMOOTH_RETARGET,
    DP_CFG_KEY_POSITION_NOISE,
    DP_CFG_KEY_CONTEXT_ENABLED,
    DP_CFG_KEY_CONTEXT_ABSENCE,
    DP_CFG_KEY_CONTEXT_ABSENCE_SEEN,
    DP_CFG_KEY_CS_SOURCE,
    DP_CFG_KEY_CAMERA_SIZE,
    DP_CFG_KEY_CAMERA_FOCAL,
    DP_CFG_KEY_CAMERA_POSITION,
    DP_CFG_KEY_CAMERA_LOOK_AT,
    DP_CFG_KEY_CAMERA_RATE,
    DP_CFG_KEY_CAMERA_INK_WIDTH,
    DP_CFG_KEY_CAMERA_MARKER_RADIUS,
    DP_CFG_KEY_CAMERA_MARKER_RADIANCE,
    DP_CFG_KEY_CAMERA_LIGHT,
    DP_CFG_KEY_CAMERA_GAIN,
    DP_CFG_KEY_CAMERA_NOISE,
    DP_CFG_KEY_CAMERA_ARM_HEIGHT,
    DP_CFG_KEY_RENDER_SIZE,
    DP_CFG_N_KEYS
} dp_cfg_key_t;

/* How a key's value is read, checked and written. */
typedef enum {
    DP_CFG_LONG,       /* long, integer syntax */
    DP_CFG_ULONG,      /* unsigned long, integer syntax */
    DP_CFG_INT,        /* int, integer syntax */
    DP_CFG_DOUBLE,     /* double */
    DP_CFG_BOOL,       /* bool, true or false */
    DP_CFG_CONDITIONS, /* list of reactive/adaptive -> run_reactive, run_adaptive */
    DP_CFG_SWITCH,     /* {at, shape} -> has_switch, switch_at, switch_shape */
    DP_CFG_SHAPE,      /* a whole section that is a shape map */
    DP_CFG_TAU_DECAY,  /* [lo, hi] or `replicas` values, resolved after the document */
    DP_CFG_TAU_RATIO,  /* scalar, resolved after the document */
    DP_CFG_TAU_RISE,   /* `replicas` values, resolved after the document */
    /* step | person -> teacher_model */
    DP_CFG_TEACHER_MODEL,
    /* home | correct -> response_correct */
    DP_CFG_RESPONSE,
    /* geometry | camera -> cs_source */
    DP_CFG_CS_SOURCE
} dp_cfg_kind_t;

/* A closed or half-open interval of allowed values. */
typedef struct {
    double lo, hi;
    bool lo_open, hi_open;
} dp_cfg_range_t;

#define DP_CFG_NO_FLAG ((size_t)-1)

/* One key of the file: where it lives in the struct and what it may hold. */
typedef struct {
    dp_cfg_key_t key;
    const char *section; /* top-level map */
    const char *name;    /* key inside the section; NULL when the section itself is the value */
    dp_cfg_kind_t kind;
    size_t offset; /* of the field in dp_config_t (numeric kinds) */
    size_t count;  /* 1: a scalar; > 1: a list of exactly that many */
    dp_cfg_range_t range;
    size_t flag_offset;  /* bool set when the key is given, DP_CFG_NO_FLAG if none */
    const char *comment; /* unit and meaning, written after the value by dp_config_write */
} dp_cfg_field_t;

extern const dp_cfg_field_t dp_cfg_fields[];
extern const size_t dp_cfg_n_fields;

/* Ranges of values that are not plain table fields (see config.h for the fields). */
extern const dp_cfg_range_t dp_cfg_range_iteration; /* switch.at, stop_at: 0..10^8 before the cross check */
extern const dp_cfg_range_t dp_cfg_range_tau;       /* s, (0, 1000] before the cross check with period */
extern const dp_cfg_range_t dp_cfg_range_ratio;     /* tau_rise_ratio, (0, 1]: rise no slower than decay */
extern const dp_cfg_range_t dp_cfg_range_coord;     /* m, centres and vertices, [-1, 1] */
extern const dp_cfg_range_t dp_cfg_range_size;      /* m, square side or circle diameter, (0, 1] */

/* The model's default time constants (model.md §2.2): log-spaced tau_decay, tau_rise = ratio * tau_decay. */
#define DP_CFG_TAU_DECAY_LO 0.05 /* s */
#define DP_CFG_TAU_DECAY_HI 1.0  /* s */
#define DP_CFG_TAU_RISE_RATIO 0.2

/* Slack when comparing positions with the working area's edges: decimal input rounds in the last bit. */
#define DP_CFG_AREA_TOL 1e-9 /* m */

/* Where something was given in the file; line 0: not given (or unknown). 1-based. */
typedef struct {
    unsigned long line, column;
} dp_cfg_mark_t;

typedef struct {
    dp_cfg_mark_t map, type, center, size, vertices;
    dp_cfg_mark_t vertex[DP_SHAPE_MAX_VERTICES];
} dp_cfg_shape_marks_t;

typedef struct {
    dp_cfg_mark_t key[DP_CFG_N_KEYS];
    dp_cfg_shape_marks_t shape[2]; /* [0]: shape, [1]: experiment.switch.shape */
    dp_cfg_mark_t tau_decay[DP_CONFIG_MAX_REPLICAS];
    dp_cfg_mark_t tau_rise[DP_CONFIG_MAX_REPLICAS];
} dp_cfg_marks_t;

/* Where errors go: the file name to report and the caller's error record (never NULL). */
typedef struct {
    const char *file;
    dp_error_t *err;
} dp_cfg_errctx_t;

/* Fills the error at `where` (printf-style message) and returns -1. */
int dp_cfg_fail(dp_cfg_errctx_t *e, dp_cfg_mark_t where, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
/* "[lo, hi]", "(0, 0.5]": the range as written in messages and docs. */
void dp_cfg_range_text(const dp_cfg_range_t *r, char *buf, size_t n);
bool dp_cfg_in_range(const dp_cfg_range_t *r, double v);

/* tau_j = lo * (hi/lo)^(j/(n-1)), with both ends exact; n = 1 gives lo. Entries n.. are zeroed. */
void dp_cfg_logspace(double lo, double hi, int n, double out[DP_CONFIG_MAX_REPLICAS]);
/* rise_j = ratio * decay_j for j < n; entries n.. are zeroed. */
void dp_cfg_rise_from_ratio(double ratio, const double decay[DP_CONFIG_MAX_REPLICAS], int n,
                            double rise[DP_CONFIG_MAX_REPLICAS]);

/* A shape on its own: type, ranges, vertex count, simple polygon. marks may be NULL. */
int dp_cfg_check_shape(const dp_shape_def_t *s, const char *path, const dp_cfg_shape_marks_t *m, dp_cfg_errctx_t *e);
/* dp_config_check with the marks of a loaded file (marks may be NULL). Needs the C locale (guard). */
int dp_cfg_check(const dp_config_t *cfg, const dp_cfg_marks_t *marks, dp_cfg_errctx_t *e);

/* A libyaml parser's failure as the loader reports it (text, len: what it parsed, for reader offsets). */
int dp_cfg_syntax_error(dp_cfg_errctx_t *e, const yaml_parser_t *p, const char *text, size_t len);
/*
 * The loader on a prepared event stream (STREAM_START .. STREAM_END, the caller keeps ownership) on
 * top of *cfg, without the final dp_cfg_check: *cfg and *marks (the keys this stream gave) are set
 * only on success. Needs the C locale (guard). 0, or -1 with the error.
 */
int dp_cfg_load_events(dp_config_t *cfg, dp_cfg_marks_t *marks, const yaml_event_t *events, size_t n,
                       dp_cfg_errctx_t *e);


#endif
