/* The renderer's one seam to a GL implementation: an off-screen GL 3+ compatibility context of W x H pixels. */
#ifndef DP_RENDER_GL_BACKEND_H
#define DP_RENDER_GL_BACKEND_H

#include <stddef.h>
#include <stdint.h>

/* The prototypes only give the entry points' types (__typeof__ below); nothing links against them. */
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES
#endif
#include <GL/gl.h>
#include <GL/glext.h>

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
/* Unbinds the context from the calling thread when it is current there (before another thread destroys it). */
void dp_glb_release(dp_glb_t *b);
void dp_glb_destroy(dp_glb_t *b);

/*
 * The GL entry points the renderer calls. The library is loaded at the first dp_glb_create (a
 * program that never draws does not pay for loading it and LLVM: docs/simulation.md, "Startup
 * and pictures"), so nothing links against GL: the backend fills this table once, from the
 * same library, before dp_glb_create first succeeds, and every gl* call below goes through it.
 * A new GL call in the renderer is one line here and one in DP_GL_ENTRY_POINTS.
 */
#define DP_GL_ENTRY_POINTS(X)                                                                                          \
    X(BindFramebuffer)                                                                                                 \
    X(BindRenderbuffer)                                                                                                \
    X(BlendFuncSeparate)                                                                                               \
    X(BlitFramebuffer)                                                                                                 \
    X(CheckFramebufferStatus)                                                                                          \
    X(Clear)                                                                                                           \
    X(ClearColor)                                                                                                      \
    X(ColorPointer)                                                                                                    \
    X(DeleteFramebuffers)                                                                                              \
    X(DeleteRenderbuffers)                                                                                             \
    X(Disable)                                                                                                         \
    X(DrawArrays)                                                                                                      \
    X(Enable)                                                                                                          \
    X(EnableClientState)                                                                                               \
    X(Finish)                                                                                                          \
    X(FramebufferRenderbuffer)                                                                                         \
    X(GenFramebuffers)                                                                                                 \
    X(GenRenderbuffers)                                                                                                \
    X(GetError)                                                                                                        \
    X(GetIntegerv)                                                                                                     \
    X(LoadIdentity)                                                                                                    \
    X(MatrixMode)                                                                                                      \
    X(Ortho)                                                                                                           \
    X(RenderbufferStorageMultisample)                                                                                  \
    X(Scissor)                                                                                                         \
    X(VertexPointer)                                                                                                   \
    X(Viewport)

#define DP_GL_MEMBER(name) __typeof__(gl##name) *name;
struct dp_gl_api {
    DP_GL_ENTRY_POINTS(DP_GL_MEMBER)
};
#undef DP_GL_MEMBER
extern struct dp_gl_api dp_gl;

#ifndef DP_GL_BACKEND_IMPL
#define glBindFramebuffer dp_gl.BindFramebuffer
#define glBindRenderbuffer dp_gl.BindRenderbuffer
#define glBlendFuncSeparate dp_gl.BlendFuncSeparate
#define glBlitFramebuffer dp_gl.BlitFramebuffer
#define glCheckFramebufferStatus dp_gl.CheckFramebufferStatus
#define glClear dp_gl.Clear
#define glClearColor dp_gl.ClearColor
#define glColorPointer dp_gl.ColorPointer
#define glDeleteFramebuffers dp_gl.DeleteFramebuffers
#define glDeleteRenderbuffers dp_gl.DeleteRenderbuffers
#define glDisable dp_gl.Disable
#define glDrawArrays dp_gl.DrawArrays
#define glEnable dp_gl.Enable
#define glEnableClientState dp_gl.EnableClientState
#define glFinish dp_gl.Finish
#define glFramebufferRenderbuffer dp_gl.FramebufferRenderbuffer
#define glGenFramebuffers dp_gl.GenFramebuffers
#define glGenRenderbuffers dp_gl.GenRenderbuffers
#define glGetError dp_gl.GetError
#define glGetIntegerv dp_gl.GetIntegerv
#define glLoadIdentity dp_gl.LoadIdentity
#define glMatrixMode dp_gl.MatrixMode
#define glOrtho dp_gl.Ortho
#define glRenderbufferStorageMultisample dp_gl.RenderbufferStorageMultisample
#define glScissor dp_gl.Scissor
#define glVertexPointer dp_gl.VertexPointer
#define glViewport dp_gl.Viewport
#endif

#endif
