/* Benchmark of the renderer: context creation, a 3000-iteration painting (with and without PNG), each figure. */
#include "dacpaint/render.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define N_ITER 3000 /* iterations per synthetic run */
#define N_RUNS 10   /* runs per condition, as the paper */
#define REPEATS 15  /* timed repetitions per picture; the median is printed */
#define PI 3.14159265358979323846

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static uint64_t rng;
static double uniform(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/*
 * A run shaped like the simulation's: 25-iteration moves of ~3 cm in random directions inside
 * the area, US while the pen is outside the 10 cm square and a CR near its border (adaptive),
 * going home on either. Only the drawing cost matters here, not the behaviour.
 */
static int synth(dp_trace_t *t, int adaptive, long switch_at, uint64_t seed)
{
    if (dp_trace_init(t, N_ITER) != 0)
        return -1;
    rng = seed;
    double x = 0.0, y = 0.0, sx = 0.0, sy = 0.0, gx = 0.0, gy = 0.0;
    int left = 0;
    for (long k = 0; k < N_ITER; ++k) {
        if (left > 0) {
            double s = 1.0 - left / 25.0, m = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
            x = sx + (gx - sx) * m;
            y = sy + (gy - sy) * m;
            --left;
        }
        double ax = fabs(x), ay = fabs(y);
        int inside = ax < 0.05 && ay < 0.05;
        double d = inside ? fmin(0.05 - ax, 0.05 - ay) : hypot(fmax(ax - 0.05, 0.0), fmax(ay - 0.05, 0.0));
        dp_trace_row_t r;
        memset(&r, 0, sizeof r);
        r.k = k;
        r.x = x;
        r.y = y;
        r.d = d;
        r.inside = inside;
        for (int i = 0; i < 5; ++i)
            if (d < 0.005 * (i + 1))
                r.cs = (uint8_t)(r.cs | (1u << i));
        r.us = inside ? 0.0 : 0.9;
        r.cr = adaptive && d < 0.01 ? 0.5 * (double)k / N_ITER : 0.0;
        r.h = fmin(1.0, r.us + r.cr);
        if (left == 0) {
            sx = x;
            sy = y;
            if (r.h > 0.1) {
                gx = 0.0;
                gy = 0.0;
            } else {
                double phi = 2.0 * PI * uniform();
                gx = fmax(-0.07, fmin(0.07, x + 0.03 * cos(phi)));
                gy = fmax(-0.14, fmin(0.14, y + 0.03 * sin(phi)));
            }
            left = 25;
        }
        r.mode = r.h > 0.1 ? (r.us > 0.0 ? DP_MODE_HOME_GRASP : DP_MODE_HOME_ANTICIP) : DP_MODE_EXPLORE;
        r.tx = gx;
        r.ty = gy;
        r.q[0] = 0.3;
        r.q[1] = 1.2;
        r.q[2] = -1.5;
        r.shape_index = switch_at >= 0 && k >= switch_at;
        dp_trace_push(t, &r);
    }
    return 0;
}

static void scene_default(dp_render_scene_t *s)
{
    memset(s, 0, sizeof *s);
    s->area_origin[0] = 0.235;
    s->area_size[0] = 0.15;
    s->area_size[1] = 0.30;
    s->links[0] = 0.152;
    s->links[1] = 0.141;
    s->links[2] = 0.0625;
    s->stroke_width = 0.005;
    s->n_shapes = 2;
    s->shapes[0].type = DP_SHAPE_SQUARE;
    s->shapes[0].size = 0.10;
    s->shapes[1].type = DP_SHAPE_CIRCLE;
    s->shapes[1].size = 0.09;
    s->shapes[1].center[1] = 0.08;
}

enum { PIC_PAINTING, PIC_PAINTING_DRAW, PIC_TRACE, PIC_FEEDBACK, PIC_SWITCH, PIC_WEIGHTS };

typedef struct {
    dp_render_scene_t scene;
    dp_trace_t rx[N_RUNS], ad[N_RUNS], sw;
    double w[50], thr[5], tau[10];
    char dir[64];
} bench_t;

static int draw(dp_render_t *r, const bench_t *b, int pic)
{
    char path[128];
    switch (pic) {
    case PIC_PAINTING:
        snprintf(path, sizeof path, "%s/paint.png", b->dir);
        return dp_render_painting(r, &b->scene, &b->ad[0], path);
    case PIC_PAINTING_DRAW:
        return dp_render_painting(r, &b->scene, &b->ad[0], NULL);
    case PIC_TRACE:
        snprintf(path, sizeof path, "%s/fig_trace.png", b->dir);
        return dp_render_fig_trace(r, &b->scene, &b->rx[0], &b->ad[0], path);
    case PIC_FEEDBACK:
        snprintf(path, sizeof path, "%s/fig_feedback.png", b->dir);
        return dp_render_fig_feedback(r, b->rx, N_RUNS, b->ad, N_RUNS, 100, path);
    case PIC_SWITCH:
        snprintf(path, sizeof path, "%s/fig_switch.png", b->dir);
        return dp_render_fig_switch(r, &b->scene, &b->sw, path);
    default:
        snprintf(path, sizeof path, "%s/fig_weights.png", b->dir);
        return dp_render_fig_weights(r, b->w, b->thr, 5, b->tau, 10, 1.0, path);
    }
}

/* Median ms of REPEATS pictures at the picture's own size, after one untimed warm-up. */
static double time_picture(dp_render_t *r, const bench_t *b, int pic, dp_render_picture_t kind)
{
    int w, h;
    dp_render_picture_size(kind, 1200, 600, &w, &h);
    if (dp_render_set_size(r, w, h) != 0 || draw(r, b, pic) != 0) {
        fprintf(stderr, "bench_render: %s\n", dp_render_error(r));
        exit(1);
    }
    double t[REPEATS];
    for (int i = 0; i < REPEATS; ++i) {
        double t0 = now_ms();
        if (draw(r, b, pic) != 0) {
            fprintf(stderr, "bench_render: %s\n", dp_render_error(r));
            exit(1);
        }
        t[i] = now_ms() - t0;
    }
    return median(t, REPEATS);
}

int main(void)
{
    static bench_t b;
    scene_default(&b.scene);
    for (int i = 0; i < N_RUNS; ++i)
        if (synth(&b.rx[i], 0, -1, 1000u + (unsigned)i) || synth(&b.ad[i], 1, -1, 2000u + (unsigned)i))
            return 1;
    if (synth(&b.sw, 1, 325, 77))
        return 1;
    for (int i = 0; i < 5; ++i)
        b.thr[i] = 0.005 * (i + 1);
    for (int j = 0; j < 10; ++j)
        b.tau[j] = 0.05 * pow(20.0, j / 9.0);
    for (int i = 0; i < 50; ++i)
        b.w[i] = sin(0.37 * i);
    snprintf(b.dir, sizeof b.dir, "/tmp/dp_bench_render_XXXXXX");
    if (!mkdtemp(b.dir)) {
        perror("bench_render: mkdtemp");
        return 1;
    }

    double t0 = now_ms();
    dp_render_t *r = dp_render_create(1200, 600);
    double t1 = now_ms();
    if (!r) {
        fprintf(stderr, "bench_render: no renderer\n");
        return 1;
    }
    if (draw(r, &b, PIC_PAINTING_DRAW) != 0)
        return 1;
    double t2 = now_ms();
    printf("BENCH render_context_create_ms %.2f ms\n", t1 - t0);
    printf("BENCH render_first_painting_ms %.2f ms\n", t2 - t1);

    printf("BENCH render_painting_ms %.2f ms\n", time_picture(r, &b, PIC_PAINTING, DP_RENDER_PAINTING));
    printf("BENCH render_painting_draw_ms %.2f ms\n", time_picture(r, &b, PIC_PAINTING_DRAW, DP_RENDER_PAINTING));
    {
        double t[REPEATS];
        char path[128];
        snprintf(path, sizeof path, "%s/encode.png", b.dir);
        for (int i = 0; i < REPEATS; ++i) {
            double a = now_ms();
            if (dp_render_write_png(path, dp_render_frame(r), 1200, 600) != 0)
                return 1;
            t[i] = now_ms() - a;
        }
        printf("BENCH render_png_write_ms %.2f ms\n", median(t, REPEATS));
        remove(path);
    }
    printf("BENCH render_fig_trace_ms %.2f ms\n", time_picture(r, &b, PIC_TRACE, DP_RENDER_FIG_TRACE));
    printf("BENCH render_fig_feedback_ms %.2f ms\n", time_picture(r, &b, PIC_FEEDBACK, DP_RENDER_FIG_FEEDBACK));
    printf("BENCH render_fig_switch_ms %.2f ms\n", time_picture(r, &b, PIC_SWITCH, DP_RENDER_FIG_SWITCH));
    printf("BENCH render_fig_weights_ms %.2f ms\n", time_picture(r, &b, PIC_WEIGHTS, DP_RENDER_FIG_WEIGHTS));
    {
        /* a size change recreates the context: what a picture of a new size costs on top */
        double t[5];
        for (int i = 0; i < 5; ++i) {
            double a = now_ms();
            if (dp_render_set_size(r, i % 2 ? 1200 : 1600, i % 2 ? 600 : 1000) != 0 || draw(r, &b, PIC_PAINTING_DRAW))
                return 1;
            t[i] = now_ms() - a;
        }
        printf("BENCH render_resize_and_draw_ms %.2f ms\n", median(t, 5));
    }
    dp_render_destroy(r);
    static const char *const names[] = {"paint.png", "fig_trace.png", "fig_feedback.png", "fig_switch.png",
                                        "fig_weights.png"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        char path[128];
        snprintf(path, sizeof path, "%s/%s", b.dir, names[i]);
        remove(path);
    }
    rmdir(b.dir);
    for (int i = 0; i < N_RUNS; ++i) {
        dp_trace_free(&b.rx[i]);
        dp_trace_free(&b.ad[i]);
    }
    dp_trace_free(&b.sw);
    return 0;
}
