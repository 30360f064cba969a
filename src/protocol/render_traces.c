/* render_trace's work: saved trace CSVs read back, each painting and the figures drawn again as paint_sim drew them. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "dacpaint/config_map.h"
#include "dacpaint/protocol.h"
#include "dacpaint/render.h"

enum { COND_REACTIVE = 0, COND_ADAPTIVE = 1, COND_OTHER = 2 };

typedef struct {
    const char *path;
    char stem[256]; /* the file name without folder, "trace_" and ".csv" */
    int cond;
    long run; /* from the name; -1 when it has none */
    dp_trace_t t;
} input_t;

/* "dir/trace_adaptive_3.csv" -> stem "adaptive_3", condition adaptive, run 3. */
static void name_input(input_t *in)
{
    const char *base = strrchr(in->path, '/');
    base = base ? base + 1 : in->path;
    if (strncmp(base, "trace_", 6) == 0)
        base += 6;
    snprintf(in->stem, sizeof in->stem, "%s", base);
    size_t n = strlen(in->stem);
    if (n > 4 && strcmp(in->stem + n - 4, ".csv") == 0)
        in->stem[n - 4] = '\0';
    in->cond = COND_OTHER;
    in->run = -1;
    static const char *const names[2] = {"reactive_", "adaptive_"};
    for (int c = 0; c < 2; ++c) {
        size_t len = strlen(names[c]);
        if (strncmp(in->stem, names[c], len) != 0)
            continue;
        char *end = NULL;
        long run = strtol(in->stem + len, &end, 10);
        if (end != in->stem + len && *end == '\0' && run >= 0) {
            in->cond = c;
            in->run = run;
        }
    }
}

static int ensure_dir(const char *dir)
{
    struct stat st;
    if (stat(dir, &st) == 0)
        return S_ISDIR(st.st_mode) ? 0 : (errno = ENOTDIR, -1);
    return mkdir(dir, 0777);
}

/* The n inputs of a condition, copied by value, ordered by run; the caller frees the array only. */
static dp_trace_t *condition_traces(const input_t *in, size_t n_in, int cond, size_t *n_out)
{
    size_t n = 0;
    for (size_t i = 0; i < n_in; ++i)
        n += in[i].cond == cond;
    *n_out = n;
    if (n == 0)
        return NULL;
    dp_trace_t *t = malloc(n * sizeof *t);
    const input_t **order = malloc(n * sizeof *order);
    if (!t || !order) {
        free(t);
        free(order);
        *n_out = 0;
        return NULL;
    }
    size_t k = 0;
    for (size_t i = 0; i < n_in; ++i)
        if (in[i].cond == cond)
            order[k++] = &in[i];
    for (size_t i = 1; i < n; ++i)
        for (size_t j = i; j > 0 && order[j - 1]->run > order[j]->run; --j) {
            const input_t *tmp = order[j];
            order[j] = order[j - 1];
            order[j - 1] = tmp;
        }
    for (size_t i = 0; i < n; ++i)
        t[i] = order[i]->t;
    free(order);
    return t;
}

int dp_protocol_render_traces(const dp_config_t *cfg, const char *const *paths, size_t n_in, const char *out_dir,
                              dp_error_t *err)
{
    input_t *in = calloc(n_in, sizeof *in);
    if (!in) {
        dp_error_set(err, "out of memory");
        return DP_PROTOCOL_NOT_WRITTEN;
    }
    int rc = 0;
    for (size_t i = 0; i < n_in && rc == 0; ++i) {
        in[i].path = paths[i];
        name_input(&in[i]);
        if (dp_trace_read_csv(&in[i].t, in[i].path, err) != 0)
            rc = DP_PROTOCOL_BAD_INPUT;
    }

    char dir[4096];
    if (rc == 0) {
        if (out_dir) {
            snprintf(dir, sizeof dir, "%s", out_dir);
        } else {
            const char *slash = strrchr(in[0].path, '/');
            if (slash)
                snprintf(dir, sizeof dir, "%.*s", (int)(slash - in[0].path), in[0].path);
            else
                snprintf(dir, sizeof dir, ".");
        }
        if (ensure_dir(dir) != 0) {
            dp_error_set_at(err, dir, 0, 0, "%s", strerror(errno));
            rc = DP_PROTOCOL_NOT_WRITTEN;
        }
    }

    dp_render_t *r = NULL;
    if (rc == 0) {
        r = dp_render_create(cfg->render_size[0], cfg->render_size[1]);
        if (!r) {
            dp_error_set(err, "the off-screen renderer could not start: %s", strerror(errno));
            rc = DP_PROTOCOL_NOT_WRITTEN;
        }
    }
    dp_render_scene_t scene;
    dp_config_map_scene(cfg, &scene);
    char path[4400];
    int drawn = 0; /* a picture failed when this is 1 and rc is set */
    for (size_t i = 0; i < n_in && rc == 0; ++i) {
        snprintf(path, sizeof path, "%s/paint_%s.png", dir, in[i].stem);
        for (size_t k = 0; k < in[i].t.n && scene.n_shapes < 2; ++k)
            if (in[i].t.rows[k].shape_index == 1) {
                dp_error_set_at(err, in[i].path, 0, 0,
                                "rows of a second shape, but the config has no switch (use --config)");
                rc = DP_PROTOCOL_BAD_INPUT;
                break;
            }
        /* as paint_sim draws it, so that a re-rendered painting is byte for byte the original */
        if (rc == 0 && dp_render_painting(r, &scene, &in[i].t, path) != 0)
            rc = DP_PROTOCOL_NOT_WRITTEN, drawn = 1;
    }

    size_t n_rx = 0, n_ad = 0;
    dp_trace_t *rx = rc == 0 ? condition_traces(in, n_in, COND_REACTIVE, &n_rx) : NULL;
    dp_trace_t *ad = rc == 0 ? condition_traces(in, n_in, COND_ADAPTIVE, &n_ad) : NULL;
    if (rc == 0 && dp_render_figures(r, &scene, cfg->render_size[0], cfg->render_size[1], rx, n_rx, ad, n_ad, dir) != 0)
        rc = DP_PROTOCOL_NOT_WRITTEN, drawn = 1;
    if (drawn)
        dp_error_set(err, "%s", dp_render_error(r));
    free(rx);
    free(ad);
    dp_render_destroy(r);
    for (size_t i = 0; i < n_in; ++i)
        dp_trace_free(&in[i].t);
    free(in);
    return rc;
}
