/* Painting pieces the figures reuse: fitting the area into a box, drawing a painting, the scale bar. */
#ifndef DP_RENDER_PAINTING_H
#define DP_RENDER_PAINTING_H

#include "plot.h"
#include "render_internal.h"

/* A colour constant from 0xRRGGBB, usable in static initialisers. */
#define DP_RGBA_OF(hex)                                                                                                \
    {                                                                                                                  \
        (uint8_t)((hex) >> 16), (uint8_t)((hex) >> 8), (uint8_t)(hex), 255                                             \
    }

/* The transform that fits the working area, centred, into box. */
void dp_painting_fit(const dp_render_scene_t *s, dp_box_t box, dp_render_xform_t *xf);
/* The working area's box in pixels under xf. */
dp_box_t dp_painting_area_box(const dp_render_scene_t *s, const dp_render_xform_t *xf);
/* Area, grid, stroke, home, shape(s), grasps and the arm over the area; t may be NULL (nothing painted). */
void dp_painting_draw(dp_canvas_t *cv, const dp_theme_t *th, const dp_render_scene_t *s, const dp_trace_t *t,
                      const dp_render_painting_opts_t *o, const dp_render_xform_t *xf);
/*
 * The two-band figure's layout, shared by fig_feedback and fig_context: the title, the subtitle, a
 * legend of the two bands, the axes box (x from 0 to x_max iterations, y from 0 to y_max) with light
 * guides at its y ticks. The caller draws its series into *ax, then dp_axes_draw.
 */
void dp_two_band_layout(dp_canvas_t *cv, const dp_theme_t *th, int w, int h, const char *title, const char *subtitle,
                        const dp_legend_item_t items[2], double x_max, double y_max, dp_axes_t *ax);

/* A scale bar of the longest of 10, 5, 2, 1, 0.5 cm that fits max_px, its label's top left at (x, y). */
void dp_painting_scale_bar(dp_canvas_t *cv, const dp_theme_t *th, const dp_render_xform_t *xf, double x, double y,
                           double max_px);

#endif
