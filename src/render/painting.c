/* Paintings: the working area to scale, the shape, the pen's stroke by mode, grasps, home and the arm. */
#include "painting.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define PI 3.14159265358979323846
#define CM 0.01                 /* m */
#define MAX_OUTLINE_POINTS 1024 /* a circle's outline; polygons have at most DP_SHAPE_MAX_VERTICES */
#define AREA_BORDER 0x8A8A8Au
#define GRID_INK 0xE2DED3u /* 1 cm grid on the table */
#define ARM_INK 0x4D4D4Du
#define HOME_INK 0x333333u
#define BODY_FILL 0xD5D5D5u
#define INK 0x222222u

void dp_render_painting_opts_default(dp_render_painting_opts_t *o)
{
    o->title = NULL;
    o->shape_index = -1;
    o->show_arm = true;
}

void dp_render_xform_apply(const dp_render_xform_t *xf, double x, double y, double *px, double *py)
{
    *px = xf->ox - y * xf->scale;
    *py = xf->oy - x * xf->scale;
}

void dp_painting_fit(const dp_render_scene_t *s, dp_box_t box, dp_render_xform_t *xf)
{
    xf->scale = fmin(box.w / s->area_size[1], box.h / s->area_size[0]);
    xf->ox = box.x + box.w * 0.5;
    xf->oy = box.y + box.h * 0.5;
}

dp_box_t dp_painting_area_box(const dp_render_scene_t *s, const dp_render_xform_t *xf)
{
    double x0, y0;
    dp_render_xform_apply(xf, s->area_size[0] * 0.5, s->area_size[1] * 0.5, &x0, &y0);
    dp_box_t b = {x0, y0, s->area_size[1] * xf->scale, s->area_size[0] * xf->scale};
    return b;
}

/* The outline of a shape in workspace coordinates, points xy[2i], xy[2i+1]; detail: px per m of the picture. */
static size_t shape_outline(const dp_shape_def_t *sh, double detail, double *xy, size_t max)
{
    size_t n = 0;
    switch (sh->type) {
    case DP_SHAPE_SQUARE: {
        double h = sh->size * 0.5;
        const double corner[4][2] = {{h, h}, {-h, h}, {-h, -h}, {h, -h}};
        for (; n < 4 && n < max; ++n) {
            xy[2 * n] = sh->center[0] + corner[n][0];
            xy[2 * n + 1] = sh->center[1] + corner[n][1];
        }
        break;
    }
    case DP_SHAPE_CIRCLE: {
        double r = sh->size * 0.5;
        size_t k = (size_t)ceil(2.0 * PI * r * detail / 2.0); /* a point every 2 px */
        if (k < 32)
            k = 32;
        if (k > max)
            k = max;
        for (; n < k; ++n) {
            double a = 2.0 * PI * (double)n / (double)k;
            xy[2 * n] = sh->center[0] + r * cos(a);
            xy[2 * n + 1] = sh->center[1] + r * sin(a);
        }
        break;
    }
    case DP_SHAPE_POLYGON:
        for (; n < sh->n_vertices && n < DP_SHAPE_MAX_VERTICES && n < max; ++n) {
            xy[2 * n] = sh->vertices[n][0];
            xy[2 * n + 1] = sh->vertices[n][1];
        }
        break;
    }
    return n;
}

static void draw_shape(dp_canvas_t *cv, const dp_shape_def_t *sh, const dp_render_xform_t *xf, double width,
                       int dashed)
{
    double xy[2 * MAX_OUTLINE_POINTS];
    size_t n = shape_outline(sh, xf->scale, xy, MAX_OUTLINE_POINTS);
    for (size_t i = 0; i < n; ++i)
        dp_render_xform_apply(xf, xy[2 * i], xy[2 * i + 1], &xy[2 * i], &xy[2 * i + 1]);
    if (dashed)
        dp_cv_dashed(cv, xy, n, 1, width, 5.0 * width, 3.0 * width, dp_rgb(DP_RENDER_RGB_SHAPE));
    else
        dp_cv_polyline(cv, xy, n, 1, width, dp_rgb(DP_RENDER_RGB_SHAPE));
}

static int row_drawn(const dp_trace_row_t *r, int shape_index)
{
    return shape_index < 0 || r->shape_index == shape_index;
}

static dp_rgba_t mode_colour(dp_mode_t m)
{
    switch (m) {
    case DP_MODE_HOME_GRASP:
        return dp_rgb(DP_RENDER_RGB_HOME_GRASP);
    case DP_MODE_HOME_ANTICIP:
        return dp_rgb(DP_RENDER_RGB_HOME_ANTICIP);
    default:
        return dp_rgb(DP_RENDER_RGB_EXPLORE);
    }
}

#define STROKE_MIN_STEP_PX 1.0 /* rows closer than this to the last point drawn are merged into the next */
#define STROKE_JOIN_COS 0.99   /* a round join where the path turns by more than ~8 degrees */

/*
 * The stroke in time order, so that later paint covers earlier paint: segments between the rows
 * drawn, each in its later row's colour, with round caps at the ends and round joins where the
 * path turns or changes colour. The pen mostly moves along straight minimum-jerk paths, so
 * merging sub-pixel steps and skipping joins on straight runs draws the same picture with a
 * tenth of the triangles.
 */
static void draw_stroke(dp_canvas_t *cv, const dp_render_scene_t *s, const dp_trace_t *t, int shape_index,
                        const dp_render_xform_t *xf)
{
    double half = s->stroke_width * xf->scale * 0.5;
    int open = 0;                /* a stroke is under way: (px, py) is its last point drawn */
    double px = 0.0, py = 0.0;   /* last point drawn */
    double dx = 0.0, dy = 0.0;   /* unit direction of the last segment drawn; 0 before the first */
    dp_rgba_t pc = {0, 0, 0, 0}; /* colour of the last point drawn */
    int pending = 0;             /* a merged row (of colour pc) waits at (qx, qy) */
    double qx = 0.0, qy = 0.0;
    for (size_t i = 0; i <= t->n; ++i) {
        const dp_trace_row_t *r = i < t->n ? &t->rows[i] : NULL;
        int drawn = r && row_drawn(r, shape_index);
        double x = 0.0, y = 0.0;
        dp_rgba_t c = pc;
        if (drawn) {
            dp_render_xform_apply(xf, r->x, r->y, &x, &y);
            c = mode_colour(r->mode);
        }
        if (drawn && !open) {
            dp_cv_disc(cv, x, y, half, c);
            open = 1;
            px = x;
            py = y;
            pc = c;
            dx = dy = 0.0;
            continue;
        }
        if (!open)
            continue;
        int same = drawn && memcmp(&c, &pc, sizeof c) == 0;
        if (drawn && same && hypot(x - px, y - py) < STROKE_MIN_STEP_PX) {
            pending = 1;
            qx = x;
            qy = y;
            continue;
        }
        if (!drawn) {
            /* the stroke ends (a gap in the rows drawn, or the last row): flush, round cap */
            if (pending && hypot(qx - px, qy - py) > 0.0) {
                dp_cv_line(cv, px, py, qx, qy, 2.0 * half, pc);
                px = qx;
                py = qy;
            }
            dp_cv_disc(cv, px, py, half, pc);
            open = 0;
            pending = 0;
            continue;
        }
        double len = hypot(x - px, y - py);
        if (len <= 0.0) {
            pc = c;
            continue;
        }
        double ux = (x - px) / len, uy = (y - py) / len;
        /* the join belongs to the row at (px, py): its colour, under the new segment; the first has a cap */
        int first = dx == 0.0 && dy == 0.0;
        if (!first && (!same || ux * dx + uy * dy < STROKE_JOIN_COS))
            dp_cv_disc(cv, px, py, half, pc);
        dp_cv_line(cv, px, py, x, y, 2.0 * half, c);
        px = x;
        py = y;
        dx = ux;
        dy = uy;
        pc = c;
        pending = 0;
    }
}

static void draw_grasps(dp_canvas_t *cv, const dp_trace_t *t, int shape_index, const dp_render_xform_t *xf,
                        double radius, double width)
{
    int prev_us = 0;
    for (size_t i = 0; i < t->n; ++i) {
        const dp_trace_row_t *r = &t->rows[i];
        if (!row_drawn(r, shape_index)) {
            prev_us = 0;
            continue;
        }
        int us = r->us > 0.0;
        if (us && !prev_us) {
            double x, y;
            dp_render_xform_apply(xf, r->x, r->y, &x, &y);
            dp_draw_grasp_mark(cv, x, y, radius, width);
        }
        prev_us = us;
    }
}

/* The last row drawn, or NULL. */
static const dp_trace_row_t *last_row(const dp_trace_t *t, int shape_index)
{
    for (size_t i = t->n; i > 0; --i)
        if (row_drawn(&t->rows[i - 1], shape_index))
            return &t->rows[i - 1];
    return NULL;
}

/* Shoulder, elbow, wrist and pen in workspace coordinates: planar forward kinematics, angles summed from x. */
static void arm_points(const dp_render_scene_t *s, const double q[3], double p[4][2])
{
    p[0][0] = -s->area_origin[0];
    p[0][1] = -s->area_origin[1];
    double a = 0.0;
    for (int i = 0; i < 3; ++i) {
        a += q[i];
        p[i + 1][0] = p[i][0] + s->links[i] * cos(a);
        p[i + 1][1] = p[i][1] + s->links[i] * sin(a);
    }
}

static void draw_arm(dp_canvas_t *cv, const dp_render_scene_t *s, const double q[3], const dp_render_xform_t *xf,
                     double width)
{
    double p[4][2], xy[8];
    arm_points(s, q, p);
    for (int i = 0; i < 4; ++i)
        dp_render_xform_apply(xf, p[i][0], p[i][1], &xy[2 * i], &xy[2 * i + 1]);
    dp_rgba_t ink = dp_rgb(ARM_INK);
    dp_cv_polyline(cv, xy, 4, 0, width, ink);
    for (int i = 0; i < 3; ++i) {
        dp_cv_disc(cv, xy[2 * i], xy[2 * i + 1], width * 1.6, ink);
        dp_cv_disc(cv, xy[2 * i], xy[2 * i + 1], width * 0.9, dp_rgb(0xFFFFFF));
    }
    dp_cv_disc(cv, xy[6], xy[7], width * 1.3, dp_rgb(0x000000));
}

void dp_painting_draw(dp_canvas_t *cv, const dp_theme_t *th, const dp_render_scene_t *s, const dp_trace_t *t,
                      const dp_render_painting_opts_t *o, const dp_render_xform_t *xf)
{
    dp_box_t area = dp_painting_area_box(s, xf);
    dp_cv_rect(cv, area.x, area.y, area.w, area.h, dp_rgb(DP_RENDER_RGB_AREA));
    /* graph paper: 1 cm lines, so that sizes read at a glance */
    if (CM * xf->scale >= 6.0) {
        dp_rgba_t grid = dp_rgb(GRID_INK);
        for (double k = ceil(-s->area_size[1] * 0.5 / CM + 1e-9); k * CM < s->area_size[1] * 0.5 - 1e-9; k += 1.0) {
            double x, y;
            dp_render_xform_apply(xf, 0.0, k * CM, &x, &y);
            dp_cv_line(cv, x, area.y, x, area.y + area.h, 1.0, grid);
        }
        for (double k = ceil(-s->area_size[0] * 0.5 / CM + 1e-9); k * CM < s->area_size[0] * 0.5 - 1e-9; k += 1.0) {
            double x, y;
            dp_render_xform_apply(xf, k * CM, 0.0, &x, &y);
            dp_cv_line(cv, area.x, y, area.x + area.w, y, 1.0, grid);
        }
    }
    dp_cv_frame(cv, area.x - th->line, area.y - th->line, area.w + 2 * th->line, area.h + 2 * th->line, th->line,
                dp_rgb(AREA_BORDER));

    const dp_trace_t empty = {0};
    if (!t)
        t = &empty;
    /* the pen stays in the area; a wild row must not paint over the axes or the legend */
    double margin = s->stroke_width * xf->scale + 4.0 * th->u;
    dp_box_t paintable = {area.x - margin, area.y - margin, area.w + 2.0 * margin, area.h + 2.0 * margin};
    dp_cv_clip(cv, paintable);
    draw_stroke(cv, s, t, o->shape_index, xf);

    for (size_t i = 0; i < s->n_shapes && i < 2; ++i) {
        if (o->shape_index >= 0 && (size_t)o->shape_index != i)
            continue;
        double hx, hy;
        dp_render_xform_apply(xf, s->home[i][0], s->home[i][1], &hx, &hy);
        dp_draw_cross(cv, hx, hy, 5.0 * th->u + 2.0, fmax(1.0, 1.5 * th->u), dp_rgb(HOME_INK));
    }

    double outline = fmax(1.5, 2.5 * th->u);
    for (size_t i = 0; i < s->n_shapes && i < 2; ++i)
        if (o->shape_index < 0 || (size_t)o->shape_index == i)
            draw_shape(cv, &s->shapes[i], xf, outline, o->shape_index < 0 && i > 0);

    double half = s->stroke_width * xf->scale * 0.5;
    draw_grasps(cv, t, o->shape_index, xf, fmax(half + 2.0 * th->u, 4.0 * th->u), fmax(1.0, 2.0 * th->u));
    dp_cv_unclip(cv);

    const dp_trace_row_t *last = last_row(t, o->shape_index);
    if (o->show_arm && last) {
        /* only the part over the area: the whole arm is in the inset */
        dp_cv_clip(cv, area);
        draw_arm(cv, s, last->q, xf, fmax(1.5, 2.5 * th->u));
        dp_cv_unclip(cv);
    }
}

void dp_painting_scale_bar(dp_canvas_t *cv, const dp_theme_t *th, const dp_render_xform_t *xf, double x, double y,
                           double max_px)
{
    static const double lengths_cm[] = {10.0, 5.0, 2.0, 1.0, 0.5};
    double cm = lengths_cm[4];
    for (size_t i = 0; i < sizeof lengths_cm / sizeof lengths_cm[0]; ++i) {
        if (lengths_cm[i] * CM * xf->scale <= max_px) {
            cm = lengths_cm[i];
            break;
        }
    }
    double len = cm * CM * xf->scale, lw = fmax(1.5, 2.0 * th->u);
    dp_rgba_t ink = dp_rgb(INK);
    char label[16];
    snprintf(label, sizeof label, cm < 1.0 ? "%.1f cm" : "%.0f cm", cm);
    double by = y + 10.0 * th->fs;
    dp_cv_text(cv, x + len * 0.5, y, label, th->fs, ink, DP_ALIGN_CENTER, DP_ALIGN_TOP, 0);
    dp_cv_rect(cv, x, by, len, lw * 2.0, ink);
    dp_cv_rect(cv, x, by - 2.0 * lw, lw, 6.0 * lw, ink);
    dp_cv_rect(cv, x + len - lw, by - 2.0 * lw, lw, 6.0 * lw, ink);
}

/*
 * The whole setup from above, to scale: robot (schematic body), arm in its last pose, area and
 * shape, at the top of box. Returns the bottom of what it drew.
 */
static double draw_inset(dp_canvas_t *cv, const dp_theme_t *th, const dp_render_scene_t *s,
                         const dp_render_painting_opts_t *o, const dp_trace_row_t *last, dp_box_t box)
{
    const double body_w = 0.21, body_d = 0.07, head_r = 0.045; /* m, a schematic iCub torso and head */
    double sx = -s->area_origin[0], sy = -s->area_origin[1];
    double reach = s->links[0] + 0.01;
    double x_lo = sx - body_d - 0.01, x_hi = s->area_size[0] * 0.5 + 0.01;
    double y_lo = fmin(-s->area_size[1] * 0.5, sy - reach) - 0.01;
    double y_hi = fmax(fmax(s->area_size[1] * 0.5, sy + reach), sy + body_w - 0.02) + 0.01;
    dp_render_xform_t xf;
    xf.scale = fmin(box.w / (y_hi - y_lo), box.h / (x_hi - x_lo));
    /* centred across, at the top of the box */
    xf.ox = box.x + box.w * 0.5 + (y_hi + y_lo) * 0.5 * xf.scale;
    xf.oy = box.y + x_hi * xf.scale;

    double bx0, by0;
    dp_render_xform_apply(&xf, sx, sy + body_w - 0.02, &bx0, &by0);
    dp_rgba_t body = dp_rgb(BODY_FILL);
    dp_cv_rect(cv, bx0, by0, body_w * xf.scale, body_d * xf.scale, body);
    double hx, hy;
    dp_render_xform_apply(&xf, sx - body_d * 0.5, sy + body_w * 0.5 - 0.02, &hx, &hy);
    dp_cv_disc(cv, hx, hy, head_r * xf.scale, dp_rgb(0xC4C4C4));
    dp_cv_text(cv, hx, hy, "iCub", th->fs > 1 ? th->fs - 1 : 1, dp_rgb(INK), DP_ALIGN_CENTER, DP_ALIGN_MIDDLE, 0);

    dp_box_t area = dp_painting_area_box(s, &xf);
    dp_cv_rect(cv, area.x, area.y, area.w, area.h, dp_rgb(DP_RENDER_RGB_AREA));
    dp_cv_frame(cv, area.x, area.y, area.w, area.h, 1.0, dp_rgb(AREA_BORDER));
    for (size_t i = 0; i < s->n_shapes && i < 2; ++i)
        if (o->shape_index < 0 || (size_t)o->shape_index == i)
            draw_shape(cv, &s->shapes[i], &xf, 1.0, o->shape_index < 0 && i > 0);
    if (o->show_arm && last)
        draw_arm(cv, s, last->q, &xf, fmax(1.5, 2.0 * th->u));
    return box.y + (x_hi - x_lo) * xf.scale;
}

static const dp_legend_item_t legend_items[] = {
    {DP_KEY_THICK, DP_RGBA_OF(DP_RENDER_RGB_EXPLORE), "exploring"},
    {DP_KEY_THICK, DP_RGBA_OF(DP_RENDER_RGB_HOME_GRASP), "home: grasp (US)"},
    {DP_KEY_THICK, DP_RGBA_OF(DP_RENDER_RGB_HOME_ANTICIP), "home: anticipated (CR)"},
    {DP_KEY_RING, DP_RGBA_OF(DP_RENDER_RGB_GRASP_MARK), "grasp begins"},
    {DP_KEY_LINE, DP_RGBA_OF(DP_RENDER_RGB_SHAPE), "shape"},
    {DP_KEY_CROSS, DP_RGBA_OF(HOME_INK), "home"},
    {DP_KEY_LINE, DP_RGBA_OF(ARM_INK), "arm, last pose"},
    {DP_KEY_DASHED, DP_RGBA_OF(DP_RENDER_RGB_SHAPE), "shape after the switch"},
};
#define N_LEGEND (sizeof legend_items / sizeof legend_items[0])

/* The legend's items: the dashed second shape only when it is drawn. */
static size_t legend_count(const dp_render_scene_t *s, const dp_render_painting_opts_t *o)
{
    return s->n_shapes == 2 && o->shape_index < 0 ? N_LEGEND : N_LEGEND - 1;
}

/*
 * Where the pieces of a stand-alone painting go at w x h: title on top, the area with its
 * ticks on the left, the legend under it, and a column on the right with the scale bar and
 * the whole setup seen from above.
 */
typedef struct {
    dp_theme_t th;
    double title_y;
    dp_render_xform_t xf;
    double legend_x, legend_y, legend_w;
    dp_box_t side;
} layout_t;

static void painting_layout(const dp_render_scene_t *s, const dp_render_painting_opts_t *o, int w, int h, layout_t *L)
{
    dp_theme_t *th = &L->th;
    dp_theme_for(th, w, h);
    double fs = th->fs;
    double top = th->pad;
    L->title_y = top;
    if (o->title)
        top += 8.0 * th->fs_title + th->pad;
    double side_w = 0.22 * w;
    double left = th->pad + 8.0 * fs + 6.0 * fs + dp_cv_text_width("-10.0", th->fs) + 6.0 * fs;
    double axis_h = 4.0 * fs + 2.0 * fs + 8.0 * fs + 5.0 * fs + 8.0 * fs + th->pad * 0.5;
    double right = w - side_w - th->pad;
    L->legend_x = th->pad;
    L->legend_w = right - th->pad;
    dp_box_t lg = dp_legend_measure(th, legend_items, legend_count(s, o), 1, L->legend_w);
    dp_box_t region = {left, top + th->line, right - left, h - top - th->line - axis_h - lg.h - 2.0 * th->pad};
    dp_painting_fit(s, region, &L->xf);
    /* the area at the top of its region, the ticks and the legend right under it */
    double area_h = s->area_size[0] * L->xf.scale;
    L->xf.oy -= (region.h - area_h) * 0.5;
    L->legend_y = region.y + area_h + axis_h + th->pad;
    dp_box_t side = {w - side_w, top, side_w - th->pad, h - top - th->pad};
    L->side = side;
}

void dp_render_painting_xform(const dp_render_scene_t *scene, const dp_render_painting_opts_t *opts, int w, int h,
                              dp_render_xform_t *xf)
{
    dp_render_painting_opts_t def;
    if (!opts) {
        dp_render_painting_opts_default(&def);
        opts = &def;
    }
    layout_t L;
    painting_layout(scene, opts, w, h, &L);
    *xf = L.xf;
}

int dp_render_painting_ex(dp_render_t *r, const dp_render_scene_t *scene, const dp_trace_t *t,
                          const dp_render_painting_opts_t *opts, const char *png_path)
{
    dp_render_painting_opts_t def;
    if (!opts) {
        dp_render_painting_opts_default(&def);
        opts = &def;
    }
    if (scene->n_shapes < 1 || scene->n_shapes > 2 || opts->shape_index >= (int)scene->n_shapes)
        return dp_render_fail(r, "painting: shape %d of a scene with %zu shapes", opts->shape_index, scene->n_shapes);
    dp_canvas_t *cv = dp_render_begin(r);
    if (!cv)
        return -1;
    layout_t L;
    painting_layout(scene, opts, r->w, r->h, &L);
    const dp_theme_t *th = &L.th;
    dp_rgba_t ink = dp_rgb(INK);
    if (opts->title)
        dp_cv_text(cv, th->pad, L.title_y, opts->title, th->fs_title, ink, DP_ALIGN_LEFT, DP_ALIGN_TOP, 0);

    dp_painting_draw(cv, th, scene, t, opts, &L.xf);
    dp_box_t area = dp_painting_area_box(scene, &L.xf);
    dp_axes_t ax = {area, scene->area_size[1] * 50.0, -scene->area_size[1] * 50.0, -scene->area_size[0] * 50.0,
                    scene->area_size[0] * 50.0};
    dp_axes_draw(cv, th, &ax, 6, 4, "\xe2\x86\x90 y (cm): the robot's left", "x (cm): forward \xe2\x86\x92");
    dp_legend_draw(cv, th, L.legend_x, L.legend_y, legend_items, legend_count(scene, opts), 1, L.legend_w);

    double y = L.side.y;
    dp_painting_scale_bar(cv, th, &L.xf, L.side.x + 4.0 * th->fs, y, L.side.w * 0.8);
    y += 24.0 * th->fs;
    double caption_h = 12.0 * th->fs;
    dp_box_t inset = {L.side.x, y, L.side.w, L.side.y + L.side.h - y - caption_h};
    if (inset.h > 40.0 * th->u) {
        double bottom = draw_inset(cv, th, scene, opts, t ? last_row(t, opts->shape_index) : NULL, inset);
        dp_cv_text(cv, inset.x + inset.w * 0.5, bottom + 3.0 * th->fs, "seen from above", th->fs, dp_rgb(0x555555),
                   DP_ALIGN_CENTER, DP_ALIGN_TOP, 0);
    }
    return dp_render_end(r, png_path);
}

int dp_render_painting(dp_render_t *r, const dp_render_scene_t *scene, const dp_trace_t *t, const char *png_path)
{
    return dp_render_painting_ex(r, scene, t, NULL, png_path);
}
