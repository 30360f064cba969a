/* Benchmark of the renderer on simulated runs: context creation, a 3000-iteration painting (with and without PNG), each
 * figure. */
#include "dacpaint/config_map.h"
#include "dacpaint/experiment.h"
#include "dacpaint/render.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define N_RUNS 10  /* runs per condition, as the paper; 3000 iterations each (the default) */
#define REPEATS 15 /* timed repetitions per picture; the median is printed */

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

/* One simulated run of the default experiment; its trace lives as long as the run. */
static dp_run_t *simulate(const dp_config_t *cfg, dp_condition_t cond, uint32_t seed)
{
    dp_error_t err;
    dp_run_t *run = dp_run_create(cfg, cond, seed, &err);
    if (!run) {
        fprintf(stderr, "bench_render: %s\n", err.message);
        exit(1);
    }
    dp_run_execute(run, NULL, NULL);
    return run;
}

enum { PIC_PAINTING, PIC_PAINTING_DRAW, PIC_TRACE, PIC_FEEDBACK, PIC_SWITCH, PIC_WEIGHTS };

typedef struct {
    dp_render_scene_t scene, switch_scene;
    dp_run_t *runs[2][N_RUNS], *switch_run;
    dp_trace_t rx[N_RUNS], ad[N_RUNS]; /* copies of the runs' trace headers; the rows stay the runs' */
    double w[5 * DP_CONFIG_MAX_REPLICAS];
    size_t n_w;
    double thr[5], tau[DP_CONFIG_MAX_REPLICAS];
    int n_tau;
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
        return dp_render_fig_switch(r, &b->switch_scene, dp_run_trace(b->switch_run), path);
    default:
        snprintf(path, sizeof path, "%s/fig_weights.png", b->dir);
        return dp_render_fig_weights(r, b->w, b->thr, 5, b->tau, (size_t)b->n_tau, 1.0, path);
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
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_config_map_scene(&cfg, &b.scene);
    for (int c = 0; c < 2; ++c)
        for (int i = 0; i < N_RUNS; ++i)
            b.runs[c][i] = simulate(&cfg, c ? DP_COND_ADAPTIVE : DP_COND_REACTIVE, (uint32_t)(cfg.seed + (unsigned)i));
    for (int i = 0; i < N_RUNS; ++i) {
        b.rx[i] = *dp_run_trace(b.runs[0][i]);
        b.ad[i] = *dp_run_trace(b.runs[1][i]);
    }
    b.n_w = dp_run_weights(b.runs[1][0], b.w, sizeof b.w / sizeof b.w[0]);
    memcpy(b.thr, cfg.thresholds, sizeof b.thr);
    memcpy(b.tau, cfg.tau_decay, sizeof b.tau);
    b.n_tau = cfg.replicas;
    /* the paper's Fig. 5: a circle, then from iteration 325 a square at another place */
    dp_config_t sw = cfg;
    sw.shape.type = DP_SHAPE_CIRCLE;
    sw.has_switch = true;
    sw.switch_at = 325;
    sw.switch_shape.type = DP_SHAPE_SQUARE;
    sw.switch_shape.center[0] = 0.02;
    sw.switch_shape.center[1] = 0.10;
    sw.switch_shape.size = 0.09;
    sw.has_switch_home = true;
    sw.switch_home[0] = 0.02;
    sw.switch_home[1] = 0.10;
    dp_config_map_scene(&sw, &b.switch_scene);
    b.switch_run = simulate(&sw, DP_COND_ADAPTIVE, 1);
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
    for (int c = 0; c < 2; ++c)
        for (int i = 0; i < N_RUNS; ++i)
            dp_run_destroy(b.runs[c][i]);
    dp_run_destroy(b.switch_run);
    return 0;
}
