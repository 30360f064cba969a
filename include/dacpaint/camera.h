/* The robot's eye: an iCub-like head camera over the table, drawn off-screen (OSMesa), and its calibration. */
#ifndef DACPAINT_CAMERA_H
#define DACPAINT_CAMERA_H

#include "dacpaint/error.h"
#include <stddef.h>
#include <stdint.h>

#include "dacpaint/vision.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * The camera's definition (docs/vision.md gives the sources of the defaults). Positions are in the shoulder
 * frame (x forward, y left, m) with z up from the table's surface. dp_camera_def_default fills it.
 */
typedef struct {
    int width, height;      /* px; 160 x 120 by default, the iCub's 320 x 240 halved */
    double fx, fy, cx, cy;  /* intrinsics at this resolution, px */
    double position[3];     /* the eye, m */
    double look_at[3];      /* the point on the optical axis, m */
    double rate;            /* frames per second, > 0 */
    double ink_width;       /* the border's ink line, m */
    double marker_radius;   /* the pen tip's marker disc, m */
    double marker_radiance; /* its brightness in units of a white surface's (> 1: it saturates its pixels) */
    double light;           /* the table's grey level under the light, 0..1 of full scale */
    double gain;            /* sensor gain, > 0 (the image is light * reflectance * gain, clipped) */
    double noise;           /* pixel noise, standard deviation in grey levels (0..255 scale) */
    double arm_height;      /* height of the arm's links over the table, m (they occlude from there) */
    double arm_width[3];    /* upper arm, forearm, hand, m */
    double pen_reach;       /* the pen sticks out of the hand by this much, m (the hand ends short of the tip) */
    uint32_t seed;          /* the noise's stream */
} dp_camera_def_t;

void dp_camera_def_default(dp_camera_def_t *d);
/* 0, or -1 with the offending field's name and range in *err (when not NULL). */
int dp_camera_def_check(const dp_camera_def_t *def, dp_error_t *err);

/*
 * What one frame shows, in workspace coordinates (m) with ws_origin the workspace's origin in the shoulder frame:
 * the border (closed polyline), the paint (a polyline; NaN x starts a new stroke), the pen tip, and the arm's
 * joints (shoulder, elbow, wrist, tip) in the shoulder frame.
 */
typedef struct {
    double ws_origin[2];
    const double (*border)[2];
    size_t n_border;
    const double (*paint)[2];
    size_t n_paint;
    double paint_width; /* m */
    double pen[2];
    double joints[4][2]; /* shoulder frame */
    int show_arm;        /* 0: the arm is not drawn (the calibration frame) */
} dp_camera_scene_t;

typedef struct dp_camera dp_camera_t;

/* NULL with a reason in *err (no OSMesa, bad definition). The GL context is the camera's own. */
dp_camera_t *dp_camera_create(const dp_camera_def_t *def, dp_error_t *err);
void dp_camera_destroy(dp_camera_t *c);
/* Lets go of the GL context on the calling thread: call it before another thread destroys the camera. */
void dp_camera_release(dp_camera_t *c);
/* One frame into gray (width * height bytes, top row first): the scene, the light and gain, the noise. 0 or -1. */
int dp_camera_render(dp_camera_t *c, const dp_camera_scene_t *s, uint8_t *gray);
/* The last frame in colour (width * height * 3 bytes), as drawn before the grey conversion and noise. */
const uint8_t *dp_camera_rgb(const dp_camera_t *c);

/* Where a point of the shoulder frame (m, z up) lands in the image (px, pixel centres at integers); 0, or -1 behind. */
int dp_camera_project(const dp_camera_def_t *def, const double p[3], double uv[2]);

/*
 * The calibration: a pattern of dark dots on the table at known workspace points, and one white disc (the
 * marker's level), shown once with the arm away. dp_camera_calibration_points gives the dots (at most cap; the
 * count); dp_camera_render_calibration draws the frame. dp_camera_calibrate finds the dots in the frame (dark
 * blobs, centroids), tells them apart by where the camera's nominal pose (def) puts them, fits the image -> table
 * homography by least squares (double precision, host side: docs/vision.md) and fills the core's config: both
 * homographies, the grey thresholds half way between the table's and the ink's and the table's and the marker's levels,
 * the ink's half width and the CS thresholds. 0, or -1 with a reason (dots missing or merged). rms_px: the fit's
 * residual.
 */
size_t dp_camera_calibration_points(const double area_lo[2], const double area_hi[2], double (*pts)[2], size_t cap);
int dp_camera_render_calibration(dp_camera_t *c, const double ws_origin[2], const double area_lo[2],
                                 const double area_hi[2], uint8_t *gray);
int dp_camera_calibrate(const dp_camera_def_t *def, const double ws_origin[2], const uint8_t *gray,
                        const double area_lo[2], const double area_hi[2], const int32_t threshold_q24[DP_VISION_N_CS],
                        dp_vision_config_t *out, double *rms_px, dp_error_t *err);

/* The true table -> image homography of a camera (workspace coordinates, g22 = 1): what calibration estimates. */
void dp_camera_homography(const dp_camera_def_t *def, const double ws_origin[2], double g[9]);
/* The core's two homographies from G (table -> image, g22 = 1); 0, or -1 when a coefficient leaves its format. */
int dp_camera_fill_homographies(const double g[9], dp_vision_config_t *out);
/* The homography image -> table (workspace coordinates) of a config, as doubles (h22 = 1). */
void dp_camera_config_h(const dp_vision_config_t *cfg, double h[9]);

#ifdef __cplusplus
}
#endif

#endif
