/* The GL backend on OSMesa (Mesa's off-screen library, llvmpipe): context, framebuffer and read-back. */
#define DP_GL_BACKEND_IMPL /* this file fills dp_gl: it names the members, not the gl* macros */
#include "gl_backend.h"

#include <GL/osmesa.h>
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/*
 * libOSMesa is opened at the first context, not linked: it pulls in LLVM, whose loading and
 * relocation cost every program 0.15 s and 50 MiB before main even when it never draws
 * (docs/simulation.md, "Startup and pictures"). Debian 12's libosmesa6 ships the soname
 * libOSMesa.so.8 (with a .so.6 link for old binaries). It stays open for the process's life:
 * Mesa is not made to be unloaded. The gl* entry points come from the same handle, so they are
 * the very functions a link against the library used to bind.
 */
static const char *const osmesa_sonames[] = {"libOSMesa.so.8", "libOSMesa.so.6"};

struct dp_gl_api dp_gl;

static struct {
    __typeof__(OSMesaCreateContextAttribs) *CreateContextAttribs;
    __typeof__(OSMesaMakeCurrent) *MakeCurrent;
    __typeof__(OSMesaPixelStore) *PixelStore;
    __typeof__(OSMesaGetCurrentContext) *GetCurrentContext;
    __typeof__(OSMesaDestroyContext) *DestroyContext;
} osm;

struct dp_glb {
    OSMesaContext ctx;
    uint8_t *rgba; /* the default framebuffer, w * h * 4 bytes, top row first (OSMESA_Y_UP = 0) */
    int w, h;
};

static pthread_once_t load_once = PTHREAD_ONCE_INIT;
static int loaded;         /* written once, inside pthread_once, before any reader sees it */
static char load_err[200]; /* why not, when loaded is 0 */

/* dlsym returns void *; a function pointer is copied from it bit for bit (POSIX guarantees they convert). */
static int sym(void *lib, const char *name, void *fn_ptr, size_t fn_size)
{
    void *p = dlsym(lib, name);
    if (!p) {
        snprintf(load_err, sizeof load_err, "OSMesa: %s has no %s", osmesa_sonames[0], name);
        return -1;
    }
    memcpy(fn_ptr, &p, fn_size < sizeof p ? fn_size : sizeof p);
    return 0;
}

static void load(void)
{
    void *lib = NULL;
    for (size_t i = 0; i < sizeof osmesa_sonames / sizeof osmesa_sonames[0] && !lib; ++i)
        lib = dlopen(osmesa_sonames[i], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        const char *why = dlerror();
        snprintf(load_err, sizeof load_err, "OSMesa: cannot load %s (%s)", osmesa_sonames[0], why ? why : "not found");
        return;
    }
    int bad = 0;
#define OSM_SYM(member, name) bad |= sym(lib, name, &osm.member, sizeof osm.member);
    OSM_SYM(CreateContextAttribs, "OSMesaCreateContextAttribs")
    OSM_SYM(MakeCurrent, "OSMesaMakeCurrent")
    OSM_SYM(PixelStore, "OSMesaPixelStore")
    OSM_SYM(GetCurrentContext, "OSMesaGetCurrentContext")
    OSM_SYM(DestroyContext, "OSMesaDestroyContext")
#undef OSM_SYM
#define GL_SYM(name) bad |= sym(lib, "gl" #name, &dp_gl.name, sizeof dp_gl.name);
    DP_GL_ENTRY_POINTS(GL_SYM)
#undef GL_SYM
    loaded = !bad;
}

dp_glb_t *dp_glb_create(int w, int h, char *err, size_t err_len)
{
    /* llvmpipe draws the same bytes on every machine with this Mesa; softpipe draws differently. */
    setenv("GALLIUM_DRIVER", "llvmpipe", 0);
    pthread_once(&load_once, load);
    if (!loaded) {
        snprintf(err, err_len, "%s", load_err);
        return NULL;
    }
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
    b->ctx = osm.CreateContextAttribs(attribs, NULL);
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
    if (!osm.MakeCurrent(b->ctx, b->rgba, GL_UNSIGNED_BYTE, b->w, b->h))
        return -1;
    osm.PixelStore(OSMESA_Y_UP, 0);
    return 0;
}

unsigned dp_glb_framebuffer(const dp_glb_t *b)
{
    (void)b;
    return 0;
}

int dp_glb_read_rgb(dp_glb_t *b, uint8_t *rgb)
{
    dp_gl.Finish();
    const uint8_t *s = b->rgba;
    size_t n = (size_t)b->w * (size_t)b->h;
    for (size_t i = 0; i < n; ++i, s += 4, rgb += 3) {
        rgb[0] = s[0];
        rgb[1] = s[1];
        rgb[2] = s[2];
    }
    return dp_gl.GetError() == GL_NO_ERROR ? 0 : -1;
}

void dp_glb_release(dp_glb_t *b)
{
    if (b && b->ctx && osm.GetCurrentContext() == b->ctx)
        osm.MakeCurrent(NULL, NULL, GL_UNSIGNED_BYTE, 0, 0);
}

void dp_glb_destroy(dp_glb_t *b)
{
    if (!b)
        return;
    if (b->ctx) {
        if (osm.GetCurrentContext() == b->ctx)
            osm.MakeCurrent(NULL, NULL, GL_UNSIGNED_BYTE, 0, 0);
        osm.DestroyContext(b->ctx);
    }
    free(b->rgba);
    free(b);
}
