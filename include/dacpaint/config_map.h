/* The one mapping from the experiment config to every module's def: core, arm, kinematics, teacher, scene, metrics. */
#ifndef DACPAINT_CONFIG_MAP_H
#define DACPAINT_CONFIG_MAP_H

#include <stdint.h>

#include "dacpaint/camera.h"
#include "dacpaint/cereb.h"
#include "dacpaint/config.h"
#include "dacpaint/context.h"
#include "dacpaint/experiment.h"
#include "dacpaint/icub_kin.h"
#include "dacpaint/reactive.h"
#include "dacpaint/render.h"
#include "dacpaint/sim2d.h"
#include "dacpaint/skin_sim.h"
#include "dacpaint/status.h"
#include "dacpaint/teacher.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * The modules below the experiment (core, sim2d, icub_kin, render, trace) never see dp_config_t:
 * each takes a plain def of its own, and these functions are the only place a config becomes one
 * (docs/architecture.md, "Defs below, config above").
 */

/*
 * The cerebellum section of cfg (with experiment.period) in the core's formats, through coeffs.h's
 * conversions. Returns DP_OK, or a status with the one-line reason (naming the key) in err (err may be NULL).
 */
dp_status_t dp_config_map_cereb(const dp_config_t *cfg, dp_cereb_config_t *out, dp_error_t *err);

/*
 * The reactive section of cfg (with the working area, home and the period) in the core's formats;
 * positions in workspace coordinates, the area centred on 0. The re-issue rise is model.md's 0.1.
 */
dp_status_t dp_config_map_reactive(const dp_config_t *cfg, uint32_t seed, dp_reactive_config_t *out, dp_error_t *err);

/* The context section: absence_iterations = round(absence_after / period), 1..2^31. */
dp_status_t dp_config_map_context(const dp_config_t *cfg, dp_context_config_t *out, dp_error_t *err);

/*
 * The arm's def: defaults, then links, masses, kp, period and substeps = dp_arm2d_substeps(physics_rate,
 * period) (0 when the rule is broken). Joint limits and q0 stay at their defaults: the caller sets them
 * from the kinematics. Returns dp_arm2d_def_check's verdict.
 */
dp_arm2d_status_t dp_config_map_arm2d(const dp_config_t *cfg, dp_arm2d_def_t *def);

/* The kinematic arm: the iCub's limits, the config's link lengths. Returns dp_kin_arm_check's verdict. */
dp_status_t dp_config_map_kin(const dp_config_t *cfg, dp_kin_arm_t *kin);

/* The teacher section (and experiment.period) as the teacher's def. */
void dp_config_map_teacher(const dp_config_t *cfg, dp_teacher_params_t *p);

/*
 * The skin section (and experiment.period) to the simulated skin's definition and, through the one conversion
 * dp_skin_decoder_config, to the core decoder's config (confidence threshold DP_SKIN_CONF_MIN_DEFAULT).
 */
dp_status_t dp_config_map_skin(const dp_config_t *cfg, dp_skin_def_t *def, dp_skin_config_t *decoder);

/* The scene of a painting: area, home, links, shape and (with a switch) the second shape. */
void dp_config_map_scene(const dp_config_t *cfg, dp_render_scene_t *s);

/* The head camera's def (cs.source camera, docs/vision.md): the camera section; seed: its noise's stream. */
void dp_config_map_camera(const dp_config_t *cfg, uint32_t seed, dp_camera_def_t *out);

/* What the metrics need: the working area and the shape(s) shown. */
void dp_config_map_metrics(const dp_config_t *cfg, dp_metrics_def_t *m);

#ifdef __cplusplus
}
#endif

#endif
