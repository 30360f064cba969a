/* The renderer object: one GL context per size, a 4x multisampled framebuffer, the frame read back as RGB. */
#include "render_internal.h" /* and gl_backend.h: the gl* entry points, loaded with the library */

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define RENDER_MIN_PX 64
#define RENDER_MAX_PX 8192
#define RENDER_SAMPLES 4            /* llvmpipe's largest multisample count */
#define RENDER_BATCH_VERTICES 98304 /* vertices drawn per GL call; 1.2 MB */

int dp_render_fail(dp_render_t *r, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->err, sizeof r->err, fmt, ap);
    va_end(ap);
    return -1;
}

static void drop_target(dp_render_t *r)
{
    if (r->glb && dp_glb_make_current(r->glb) == 0) {
        if (r->fbo)
            glDeleteFramebuffers(1, &r->fbo);
        if (r->rbo)
            glDeleteRenderbuffers(1, &r->rbo);
    }
    r->fbo = r->rbo = 0;
    dp_glb_destroy(r->glb);
    r->glb = NULL;
    free(r->rgb);
    r->rgb = NULL;
    r->have_frame = 0;
}

/* A context, a multisampled target and a frame buffer of w x h; on failure r has none of them. */
static int make_target(dp_render_t *r, int w, int h)
{
    r->w = w;
    r->h = h;
    r->rgb = malloc((size_t)w * (size_t)h * 3);
    if (!r->rgb) {
        errno = ENOMEM;
        return dp_render_fail(r, "out of memory for a %d x %d frame", w, h);
    }
    char why[200];
    r->glb = dp_glb_create(w, h, why, sizeof why);
    if (!r->glb) {
        errno = ENODEV;
        drop_target(r);
        return dp_render_fail(r, "%s", why);
    }
    GLint max_samples = 0, max_size = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
    if (w > max_size || h > max_size) {
        errno = EINVAL;
        drop_target(r);
        return dp_render_fail(r, "%d x %d is larger than GL's %d px", w, h, max_size);
    }
    r->samples = max_samples < RENDER_SAMPLES ? max_samples : RENDER_SAMPLES;
    glGenRenderbuffers(1, &r->rbo);
    glBindRenderbuffer(GL_RENDERBUFFER, r->rbo);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, r->samples, GL_RGBA8, w, h);
    glGenFramebuffers(1, &r->fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, r->rbo);
    GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE || glGetError() != GL_NO_ERROR) {
        errno = ENODEV;
        drop_target(r);
        return dp_render_fail(r, "GL: no %d x %d multisampled framebuffer (status 0x%x)", w, h, (unsigned)status);
    }
    return 0;
}

dp_render_t *dp_render_create(int w, int h)
{
    if (w < RENDER_MIN_PX || h < RENDER_MIN_PX || w > RENDER_MAX_PX || h > RENDER_MAX_PX) {
        errno = EINVAL;
        return NULL;
    }
    dp_render_t *r = calloc(1, sizeof *r);
    if (!r) {
        errno = ENOMEM;
        return NULL;
    }
    if (dp_cv_init(&r->cv, RENDER_BATCH_VERTICES) != 0) {
        free(r);
        errno = ENOMEM;
        return NULL;
    }
    if (make_target(r, w, h) != 0) {
        int saved = errno;
        dp_cv_free(&r->cv);
        free(r);
        errno = saved;
        return NULL;
    }
    return r;
}

void dp_render_destroy(dp_render_t *r)
{
    if (!r)
        return;
    drop_target(r);
    dp_cv_free(&r->cv);
    free(r);
}

void dp_render_release(dp_render_t *r)
{
    if (r->glb)
        dp_glb_release(r->glb);
}

int dp_render_set_size(dp_render_t *r, int w, int h)
{
    if (w < RENDER_MIN_PX || h < RENDER_MIN_PX || w > RENDER_MAX_PX || h > RENDER_MAX_PX)
        return dp_render_fail(r, "picture size %d x %d is outside %d..%d px", w, h, RENDER_MIN_PX, RENDER_MAX_PX);
    if (r->glb && w == r->w && h == r->h)
        return 0;
    drop_target(r);
    return make_target(r, w, h);
}

static int clamp_px(double v)
{
    return v < RENDER_MIN_PX ? RENDER_MIN_PX : v > RENDER_MAX_PX ? RENDER_MAX_PX : (int)(v + 0.5);
}

void dp_render_picture_size(dp_render_picture_t p, int w, int h, int *out_w, int *out_h)
{
    double fw = 1.0, fh = 1.0;
    if (p == DP_RENDER_FIG_TRACE) {
        fw = 4.0 / 3.0;
        fh = 5.0 / 3.0;
    } else if (p == DP_RENDER_FIG_SWITCH) {
        fw = 4.0 / 3.0;
        fh = 0.9;
    }
    *out_w = clamp_px(w * fw);
    *out_h = clamp_px(h * fh);
}

void dp_render_size(const dp_render_t *r, int *w, int *h)
{
    *w = r->w;
    *h = r->h;
}

const uint8_t *dp_render_frame(const dp_render_t *r)
{
    return r->have_frame ? r->rgb : NULL;
}

const char *dp_render_error(const dp_render_t *r)
{
    return r->err;
}

dp_canvas_t *dp_render_begin(dp_render_t *r)
{
    if (!r->glb) {
        dp_render_fail(r, "no GL context (an earlier resize failed)");
        return NULL;
    }
    if (dp_glb_make_current(r->glb) != 0) {
        dp_render_fail(r, "GL: cannot make the context current");
        return NULL;
    }
    r->have_frame = 0;
    r->err[0] = '\0';
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo);
    dp_cv_begin(&r->cv, r->w, r->h, dp_rgb(DP_RENDER_RGB_BACKGROUND));
    return &r->cv;
}

int dp_render_end(dp_render_t *r, const char *png_path)
{
    dp_cv_flush(&r->cv);
    glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, r->fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, dp_glb_framebuffer(r->glb));
    glBlitFramebuffer(0, 0, r->w, r->h, 0, 0, r->w, r->h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    GLenum e = glGetError();
    if (e != GL_NO_ERROR)
        return dp_render_fail(r, "GL error 0x%x while drawing", (unsigned)e);
    if (dp_glb_read_rgb(r->glb, r->rgb) != 0)
        return dp_render_fail(r, "GL: cannot read the frame back");
    r->have_frame = 1;
    if (png_path && dp_render_write_png(png_path, r->rgb, r->w, r->h) != 0)
        return dp_render_fail(r, "%s: %s", png_path, strerror(errno));
    return 0;
}
