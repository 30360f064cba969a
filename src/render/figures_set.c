/* The figures paint_sim and render_trace both leave: one function, so the two programs draw the same. */
#include <stdio.h>

#include "dacpaint/render.h"

static int sized(dp_render_t *r, dp_render_picture_t p, int w, int h)
{
    int pw, ph;
    dp_render_picture_size(p, w, h, &pw, &ph);
    return dp_render_set_size(r, pw, ph);
}

int dp_render_figures(dp_render_t *r, const dp_render_scene_t *scene, int w, int h, const dp_trace_t *reactive,
                      size_t n_reactive, const dp_trace_t *adaptive, size_t n_adaptive, const char *dir)
{
    char path[4200];
    const dp_trace_t *rx = n_reactive > 0 ? reactive : NULL, *ad = n_adaptive > 0 ? adaptive : NULL;
    if (!rx && !ad)
        return 0;
    snprintf(path, sizeof path, "%s/fig_trace.png", dir);
    if (sized(r, DP_RENDER_FIG_TRACE, w, h) != 0 || dp_render_fig_trace(r, scene, rx, ad, path) != 0)
        return -1;
    snprintf(path, sizeof path, "%s/fig_feedback.png", dir);
    if (sized(r, DP_RENDER_FIG_FEEDBACK, w, h) != 0 ||
        dp_render_fig_feedback(r, rx, n_reactive, ad, n_adaptive, DP_RENDER_FEEDBACK_WINDOW, path) != 0)
        return -1;
    if (scene->n_shapes == 2) {
        snprintf(path, sizeof path, "%s/fig_switch.png", dir);
        if (sized(r, DP_RENDER_FIG_SWITCH, w, h) != 0 || dp_render_fig_switch(r, scene, ad ? ad : rx, path) != 0)
            return -1;
    }
    return 0;
}
