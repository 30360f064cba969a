/* The renderer's one seam to a GL implementation: an off-screen GL 3+ compatibility context of W x H pixels. */
#ifndef DP_RENDER_GL_BACKEND_H
#define DP_RENDER_GL_BACKEND_H

#include <stddef.h>
#include <stdint.h>

/*
 * One implementation is linked (gl_osmesa.c today; an EGL surfaceless one could replace it).
 * The renderer draws into its own multisampled framebuffer object and resolves into the
 * backend's framebuffer, so nothing above this seam knows which library made the context.
 */
typedef struct dp_glb dp_glb_t;

/* Creates a context with a W x H RGBA8 framebuffer and makes it current; NULL with a reason in err. */
dp_glb_t *dp_glb_create(int w, int h, char *err, size_t err_len);
/* Makes the context current on the calling thread; 0 or -1. */
int dp_glb_make_current(dp_glb_t *b);
/* The GL framebuffer name to resolve into (0 when the context's default framebuffer is the target). */
unsigned dp_glb_framebuffer(const dp_glb_t *b);
/* Waits for GL to finish and copies the frame into rgb: h rows of w pixels, top row first, 3 bytes each. */
int dp_glb_read_rgb(dp_glb_t *b, uint8_t *rgb);
void dp_glb_destroy(dp_glb_t *b);

#endif
