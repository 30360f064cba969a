/* Perception in the freestanding core: the pen's distance to the border, and the 5 CS, from one 8-bit camera frame. */
#ifndef DACPAINT_VISION_H
#define DACPAINT_VISION_H

#include <stdint.h>

#include "dacpaint/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * The pipeline (docs/vision.md): find the pen's marker (bright pixels) and its centroid; map it to the table
 * through the calibrated homography H (image -> table); sample the image, through G (table -> image), on a
 * window of DP_VISION_ROI x DP_VISION_ROI table cells centred on the pen (G linearised at the pen: the window is
 * small against the camera's distance, docs/vision.md gives the bound), thresholding the bilinear grey level
 * (ink is dark); an exact Euclidean distance transform of that window (Felzenszwalb-Huttenlocher, integer
 * squared distances); the pen's distance to the ink's nearest edge plus the ink's half width is its distance to
 * the border; a sign from the parity of the ink crossings along the pen's image row; the CS from the distance.
 * Integers only, no division instruction or helper (the few quotients per frame are a shift-and-subtract loop);
 * every buffer is the caller's.
 */

#define DP_VISION_MAX_W 160 /* image capacity, pixels */
#define DP_VISION_MAX_H 120
#define DP_VISION_N_CS 5
#define DP_VISION_ROI_HALF 32                      /* cells from the pen to the window's edge */
#define DP_VISION_ROI (2 * DP_VISION_ROI_HALF + 1) /* cells per side, odd: the pen is the centre cell */
#define DP_VISION_ROI_CELLS (DP_VISION_ROI * DP_VISION_ROI)
/* The distance transform's "no feature": 255^2, above any squared distance in a 160 x 120 grid (39442). */
#define DP_VISION_EDT_FAR 65025u

/*
 * Homographies, h22 = 1 (the host normalises them; docs/vision.md, "Calibration"):
 *   image -> table:  X = (h00 u + h01 v + h02) / (h20 u + h21 v + 1), Y likewise with h10 h11 h12;
 *     u, v pixels (pixel (c, r) has its centre at u = c, v = r); h00 h01 h10 h11 m/px, h02 h12 m,
 *     h20 h21 1/px, all Q30 (raw / 2^30). The denominator must stay in (0, 4) over the image.
 *   table -> image:  u = (g00 X + g01 Y + g02) / (g20 X + g21 Y + 1), v likewise;
 *     X, Y m (workspace coordinates); g00 g01 g10 g11 px/m and g02 g12 px in Q16, g20 g21 1/m in Q24.
 */
typedef struct {
    uint16_t width, height; /* pixels, 8..DP_VISION_MAX_W, 8..DP_VISION_MAX_H */
    uint8_t ink_max;        /* grey level: a bilinear sample below it is ink, 1..254 */
    uint8_t marker_min;     /* grey level: a pixel at or above it is the pen's marker, > ink_max */
    uint8_t marker_low; /* grey level: near the marker the centroid weighs p - marker_low, ink_max < it <= marker_min */
    uint16_t marker_min_pixels;            /* fewer marker pixels: the pen is not seen, >= 1 */
    int32_t cell_q24;                      /* the window's cell, m, Q24; 2^14..2^18 (0.06..16 mm) */
    int32_t ink_half_width_q24;            /* half the ink line's width, m, Q24, >= 0 */
    int32_t marker_hide_q24;               /* the LED hides the ink this far from the pen, m, Q24, >= 0 (0: not used) */
    int32_t threshold_q24[DP_VISION_N_CS]; /* θ_i, m, Q24 (the cerebellum's), each >= 0 */
    int32_t h_q30[8];                      /* image -> table: h00 h01 h02 h10 h11 h12 h20 h21 */
    int32_t g_num_q16[6];                  /* table -> image numerators: g00 g01 g02 g10 g11 g12 */
    int32_t g_den_q24[2];                  /* table -> image denominator: g20 g21 */
} dp_vision_config_t;

/* What one frame gave; held (seen = 0) when the pen was not found. */
typedef struct {
    int32_t d_q24;          /* unsigned distance of the pen to the border, m, Q24; DP_VISION_D_FAR_Q24 when none near */
    int32_t sd_q24;         /* signed: > 0 inside the border, < 0 outside (the last known side when unsure) */
    int32_t pen_q24[2];     /* the pen on the table, workspace coordinates, m, Q24 */
    int32_t pen_px_q8[2];   /* the marker's centroid in the image, u and v, pixels, Q8 */
    uint32_t edge_d2;       /* squared distance of the centre cell to the nearest ink cell, cells^2 */
    uint16_t marker_pixels; /* pixels of the marker found */
    uint8_t cs;             /* bit i: d < θ_i */
    uint8_t seen;           /* 1: this frame; 0: the pen was not found and the rest is the last frame's */
    uint8_t side_known;     /* 1: the row parity decided the side on this frame */
} dp_vision_out_t;

/* A window with no ink: the distance reported (ROI half-size + 1 cell beyond any threshold is enough). */
#define DP_VISION_D_FAR_Q24 ((int32_t)1 << 24)

typedef struct {
    dp_vision_config_t cfg;
    dp_vision_out_t last; /* the latest output, returned again while the pen is not seen */
    uint32_t frames, unseen, saturations;
    int8_t side; /* +1 inside, -1 outside: the last decided */
} dp_vision_t;

/* One line's scratch for the distance transform: the line's values and its lower envelope (v, z = zn / zd). */
typedef struct {
    uint16_t f[DP_VISION_MAX_W];
    int16_t v[DP_VISION_MAX_W];
    int32_t zn[DP_VISION_MAX_W];
    int16_t zd[DP_VISION_MAX_W];
} dp_vision_line_t;

/*
 * The caller's work memory for one frame: the window's ink, then its squared distances (cells^2, in place), and
 * one line's scratch. 10.1 KB; may be reused between frames.
 */
typedef struct {
    uint16_t field[DP_VISION_ROI_CELLS]; /* row-major, row a = table X, column b = table Y */
    dp_vision_line_t line;
} dp_vision_work_t;

/* Checks cfg; DP_E_RANGE when a field is outside its range. The state starts with nothing seen (d far). */
dp_status_t dp_vision_init(dp_vision_t *v, const dp_vision_config_t *cfg);

/*
 * One frame: img is cfg.height rows of cfg.width 8-bit pixels, top row first. Never fails: a frame without the
 * pen holds the last output with seen = 0. Cost: one pass over the image, a local pass around the marker, the
 * window's cells (one bilinear sample each) and its distance transform (docs/vision.md, "Cost").
 */
void dp_vision_step(dp_vision_t *v, const uint8_t *img, dp_vision_work_t *work, dp_vision_out_t *out);

/*
 * The exact Euclidean distance transform of a w x h grid (w, h <= DP_VISION_MAX_W): on entry field[r w + c] is 0
 * on a feature and nonzero elsewhere; on return the squared distance to the nearest feature, cells^2, exact up to
 * DP_VISION_EDT_FAR (a grid with no feature reads DP_VISION_EDT_FAR or more, at most 65535). Rows first (two scans),
 * then each column's lower envelope of parabolas (Felzenszwalb-Huttenlocher), its intersections kept as
 * fractions and compared by cross-multiplication: no division, and exact.
 */
void dp_vision_edt_u16(uint16_t *field, int w, int h, dp_vision_line_t *line);

/* The image point (Q8 pixels) on the table (Q24 m) through H; DP_E_RANGE when the denominator is not positive. */
dp_status_t dp_vision_image_to_table(const dp_vision_config_t *cfg, const int32_t px_q8[2], int32_t xy_q24[2]);
/* The table point (Q24 m) in the image (Q8 pixels) through G; DP_E_RANGE when it is behind the camera. */
dp_status_t dp_vision_table_to_image(const dp_vision_config_t *cfg, const int32_t xy_q24[2], int32_t px_q8[2]);

/* The 5 CS of a distance: bit i set when d < θ_i (the cerebellum's rule, dp_cereb_cs_from_distance). */
uint8_t dp_vision_cs(const dp_vision_config_t *cfg, int32_t d_q24);

/* Integer square root: floor(sqrt(x)). */
uint32_t dp_vision_isqrt_u32(uint32_t x);

#ifdef __cplusplus
}
#endif

#endif
