/* The GL backend on OSMesa (Mesa's off-screen library, llvmpipe): context, framebuffer and read-back. */
#include "gl_backend.h"

#include <GL/gl.h>
#include <GL/osmesa.h>
#include <stdio.h>
#include <stdlib.h>

struct dp_glb {
    OSMesaContext ctx;
    uint8_t *rgba; /* the default framebuffer, w * h * 4 bytes, top row first (OSMESA_Y_UP = 0) */
    int w, h;
};

dp_glb_t *dp_glb_create(int w, int h, char *err, size_t err_len)
{
    /* llvmpipe draws the same bytes on every machine with this Mesa; softpipe draws differently. */
    setenv("GALLIUM_DRIVER", "llvmpipe", 0);
    dp_glb_t *b = calloc(1, sizeof *b);
    if (!b) {
        snprintf(err, err_len, "out of memory");
        return NULL;
    }
    b->w = w;
    b->h = h;
    b->rgba = malloc((size_t)w * (size_t)h * 4);
    if (!b->rgba) {
        snprintf(err, err_len, "out of memory for a %d x %d frame", w, h);
        free(b);
        return NULL;
    }
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           0,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_ACCUM_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_COMPAT_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           0};
    b->ctx = OSMesaCreateContextAttribs(attribs, NULL);
    if (!b->ctx) {
        snprintf(err, err_len, "OSMesa: no GL 3 compatibility context");
        free(b->rgba);
        free(b);
        return NULL;
    }
    if (dp_glb_make_current(b) != 0) {
        snprintf(err, err_len, "OSMesa: cannot make a %d x %d buffer current", w, h);
        dp_glb_destroy(b);
        return NULL;
    }
    return b;
}

int dp_glb_make_current(dp_glb_t *b)
{
    if (!OSMesaMakeCurrent(b->ctx, b->rgba, GL_UNSIGNED_BYTE, b->w, b->h))
        return -1;
    OSMesaPixelStore(OSMESA_Y_UP, 0);
    return 0;
}

unsigned dp_glb_framebuffer(const dp_glb_t *b)
{
    (void)b;
    return 0;
}

int dp_glb_read_rgb(dp_glb_t *b, uint8_t *rgb)
{
    glFinish();
    const uint8_t *s = b->rgba;
    size_t n = (size_t)b->w * (size_t)b->h;
    for (size_t i = 0; i < n; ++i, s += 4, rgb += 3) {
        rgb[0] = s[0];
        rgb[1] = s[1];
        rgb[2] = s[2];
    }
    return glGetError() == GL_NO_ERROR ? 0 : -1;
}

void dp_glb_destroy(dp_glb_t *b)
{
    if (!b)
        return;
    if (b->ctx) {
        if (OSMesaGetCurrentContext() == b->ctx)
            OSMesaMakeCurrent(NULL, NULL, GL_UNSIGNED_BYTE, 0, 0);
        OSMesaDestroyContext(b->ctx);
    }
    free(b->rgba);
    free(b);
}
