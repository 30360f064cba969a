/* The experiment configuration (host side, SI units): one struct, its defaults, its ranges, its YAML loader. */
#ifndef DACPAINT_CONFIG_H
#define DACPAINT_CONFIG_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "dacpaint/error.h"
#include "dacpaint/shape.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Capacities of the host config (the core has its own, in cereb.h). */
#define DP_CONFIG_MAX_REPLICAS 32 /* equals DP_CEREB_MAX_REPLICAS */
#define DP_CONFIG_N_THRESHOLDS 5  /* the five CS thresholds */

/* teacher.model: which simulated person (docs/teacher.md). */
typedef enum { DP_CONFIG_TEACHER_STEP = 0, DP_CONFIG_TEACHER_PERSON = 1 } dp_config_teacher_model_t;
/* Where the CS come from: the table's geometry (the paper's Reactable) or the head camera (docs/vision.md). */
typedef enum { DP_CONFIG_CS_GEOMETRY = 0, DP_CONFIG_CS_CAMERA = 1 } dp_config_cs_source_t;

typedef struct {
    /* experiment */
    long iterations;    /* per run; default 3000; 1..10^8 */
    long runs;          /* per condition; default 10; 1..10^4 */
    unsigned long seed; /* default 1; 0..2^32-1 */
    bool run_reactive;  /* conditions: default both */
    bool run_adaptive;
    double period;   /* s, Ts; default 0.02; [0.001, 0.1] */
    bool has_switch; /* experiment.switch present */
    long switch_at;  /* iteration from which switch_shape is shown; 0..iterations */
    dp_shape_def_t switch_shape;
    bool has_switch_home;  /* experiment.switch.home present */
    double switch_home[2]; /* workspace coordinates; home from switch_at on; default workspace.home */

    /* workspace (shoulder frame, m) */
    double ws_origin[2]; /* centre of the working area; default [0.235, 0] */
    double ws_size[2];   /* depth, width; default [0.15, 0.30]; each (0, 0.5] */
    double home[2];      /* workspace coordinates; default [0, 0]; inside the area and inside the shape */

    dp_shape_def_t shape;

    /* cerebellum */
    double thresholds[DP_CONFIG_N_THRESHOLDS]; /* m; default 0.005..0.025; each [0, 0.5] */
    int replicas;                              /* n; default 10; 1..DP_CONFIG_MAX_REPLICAS */
    double tau_decay[DP_CONFIG_MAX_REPLICAS];  /* s; default log-spaced 0.05..1.0; each > 0 */
    double tau_rise[DP_CONFIG_MAX_REPLICAS];   /* s; default 0.2 * tau_decay; each > 0 */
    double eta;                                /* learning rate; default 0.002; [0, 0.5] */
    double k_noi;                              /* default 0.3; [0, 1] */
    double delta;                              /* s; default 0.3; [0, DP_CEREB_MAX_DELAY * period] */
    double weight_limit;                       /* w_max; default 1.0; (0, 7.99] */
    bool directional;                          /* direction-tuned microzones (dirzones.h); default false */

    /* reactive layer */
    double epsilon;             /* default 0.1; [0, 1) */
    double explore_distance[2]; /* mean, std in units of explore_scale; default [0.3, 0.1]; mean >= 0, std >= 0 */
    double explore_scale;       /* m; default 0.1; (0, 1] */
    double move_time;           /* s; default 0.5; [period, 10] */
    bool response_correct;      /* reactive.response: false home (default), true correct (docs/model.md) */
    double correct_distance;    /* m, a correction's length at h = 1; default 0.03; (0, 0.3] */

    /* teacher */
    /* default step */
    dp_config_teacher_model_t teacher_model;
    double delay_on[2];  /* mean, std, s; default [0.30, 0.08] */
    double delay_off[2]; /* mean, std, s; default [0.20, 0.05] */
    double intensity[2]; /* mean, std; default [0.9, 0.05] */
    double miss_prob;    /* default 0; [0, 1] */
    bool has_stop;       /* teacher.stop_at present: no feedback from that iteration on */
    long stop_at;        /* iteration; 0..iterations */
    double teacher_rise; /* s, person: time constant of the squeeze; default 0; [0, 10] */
    double comply_speed; /* m/s, person: pen speed toward home that counts as complying; default 0; [0, 10] */
    bool teacher_commit; /* person: a seen crossing is grasped even if the pen came back; default false */
    double insist;       /* s, person: an ignored grasp grows toward 1 with this time constant; default 0; [0, 10] */
    bool push;           /* the hand also pushes toward the shape, felt through the forearm skin; default false */
    double push_error;   /* degrees, std of the push's angular error; default 15; [0, 180] */

    /* the forearm skin (docs/skin.md), simulated with teacher.push */
    double skin_noise; /* raw units, std of the readings' noise; default 1; [0, 50] */
    double skin_dead;  /* share of dead taxels; default 0; [0, 1] */
    double skin_drift; /* raw units per s, baseline drift; default 0; [-10, 10] */

    /* arm */
    double links[3];     /* m; default [0.152, 0.141, 0.0625]; each (0, 1] */
    double masses[3];    /* kg; default [1.10, 0.90, 0.29]; each (0, 100] */
    double physics_rate; /* Hz; default 500; an integer multiple of 1/period, <= 20000 */
    double kp;           /* 1/s; default 20; (0, 1000] */
    /* a new target keeps the hand's velocity (dp_mjc_set_smooth); default false */
    bool smooth_retarget;

    /* sensing */
    double position_noise; /* m; default 0.0005; [0, 0.05] */

    /* contextual layer (docs/model.md, "Contextual layer") */
    bool context_enabled;         /* default false */
    double context_absence_after; /* s, no feedback for this long: the teacher is gone; default 30; [period, 3600] */
    /* also gone when the pen is seen outside for this long with no grasp (0: off, the default); [0, 10] */
    double context_absence_seen;

    /* cs and camera (docs/vision.md); the camera section is written out only when cs.source is camera or a key of
       it was given, so that a config without them writes what it wrote before */
    dp_config_cs_source_t cs_source; /* default geometry */
    bool camera_given;               /* a camera key was given */
    int camera_size[2];              /* px; default [160, 120]; 64..160 x 64..120 */
    double camera_focal;             /* px at that size; default 128.67 (the iCub's 257.34 at 320 x 240); (1, 10000) */
    double camera_position[3];       /* m, shoulder frame, z over the table; default [-0.05, 0.11, 0.35] */
    double camera_look_at[3];        /* m, shoulder frame; default [0.235, 0, 0] */
    double camera_rate;              /* Hz; default 30; (0, 1000] */
    double camera_ink_width;         /* m; default 0.003; [0.0005, 0.02] */
    double camera_marker_radius;     /* m; default 0.003; [0.001, 0.02] */
    double camera_marker_radiance;   /* of a white surface; default 3; [0.5, 20] */
    double camera_light;             /* default 1; (0, 2] */
    double camera_gain;              /* default 1; (0, 4] */
    double camera_noise;             /* grey levels; default 2; [0, 50] */
    double camera_arm_height;        /* m; default 0.02; [0, 0.5] */

    /* render */
    int render_size[2]; /* px; default [1200, 600]; each 64..4096 */
} dp_config_t;

/* The built-in default (the same values as configs/default.yaml). */
void dp_config_default(dp_config_t *cfg);

/*
 * Loads YAML text on top of the values already in *cfg (start from dp_config_default).
 * name is used in error messages. Returns 0, or -1 with *err filled.
 */
int dp_config_load_string(dp_config_t *cfg, const char *text, size_t len, const char *name, dp_error_t *err);
int dp_config_load_file(dp_config_t *cfg, const char *path, dp_error_t *err);

/* Cross-field checks (switch_at <= iterations, home inside the area, ...). Returns 0 or -1 with *err. */
int dp_config_check(const dp_config_t *cfg, dp_error_t *err);

/*
 * One override: a value for a dotted key, as YAML text, and where that text came from. Any key of the
 * file may be given ("cerebellum.k_noi", "experiment.switch.shape", "shape.size") or a whole section
 * ("teacher"); the value is what the file would hold there: "0.5", "[0.2, 0.05]", "{type: circle}".
 */
typedef struct {
    const char *key;
    const char *value; /* YAML text of the value, len bytes */
    size_t len;
    unsigned long line, column;         /* 1-based, where value starts in the file; 0: it stands alone (1, 1) */
    unsigned long key_line, key_column; /* where key is written; 0: errors on the key point at the value */
} dp_config_override_t;

/*
 * Applies n overrides in order on top of *cfg (each as the file would give it there: a map on top of
 * what is set, so `experiment.switch.at` keeps the switch's shape), then checks the whole result
 * once, as dp_config_load_* does. Errors name file (the one the texts come from; NULL: "override")
 * with the line and column in it. Returns 0, or -1 with *err filled and *cfg unchanged.
 */
int dp_config_override(dp_config_t *cfg, const dp_config_override_t *ov, size_t n, const char *file, dp_error_t *err);

/* What a plain numeric key holds, for tools that generate values (paint_sweep's sampled ranges). */
typedef enum { DP_CONFIG_NUM_INTEGER, DP_CONFIG_NUM_REAL, DP_CONFIG_NUM_BOOL } dp_config_num_kind_t;

/*
 * The kind and element count (1: a scalar) of the dotted key "section.name" when it is a plain number,
 * list of numbers or boolean of the file; -1 for any other key (shapes, lists of names, tau_decay ...).
 */
int dp_config_numeric_key(const char *key, dp_config_num_kind_t *kind, size_t *count);
/* Element index of that key in *cfg (a boolean as 0 or 1). 0, or -1 when not such a key or index. */
int dp_config_number(const dp_config_t *cfg, const char *key, size_t index, double *value);

/* Writes the effective configuration as YAML that dp_config_load_* reads back to the same values. */
int dp_config_write(const dp_config_t *cfg, FILE *f);

#ifdef __cplusplus
}
#endif

#endif
