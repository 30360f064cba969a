/* A live run: one run paced in real time, served to a browser page whose person is the teacher (docs/live.md). */
#ifndef DACPAINT_LIVE_H
#define DACPAINT_LIVE_H

#include <stddef.h>

#include "dacpaint/config.h"
#include "dacpaint/experiment.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DP_LIVE_MAX_SPEED 100.0    /* the fastest pacing, times real time */
#define DP_LIVE_GRACE_S 5.0        /* s: a teacher's seat stays theirs this long after their page went away */
#define DP_LIVE_MAX_BODY 64        /* bytes: the largest request body (a grasp) accepted */
#define DP_LIVE_MEMORY_LIMIT 16384 /* bytes per connection: request line + headers must fit */
#define DP_LIVE_MAX_CONNECTIONS 32 /* at once, over all clients */
#define DP_LIVE_IDLE_TIMEOUT_S 15  /* s: a connection with no traffic either way is closed */

/* What to serve and how fast; dp_live_def_default fills it, options (dp_live_parse_arg) change it. */
typedef struct {
    int serve;         /* 0: no live run (the batch program); 1: --serve given */
    unsigned port;     /* TCP port; 0: any free port; default 0 */
    char bind[64];     /* numeric IPv4 or IPv6 address to listen on; default "127.0.0.1" */
    double speed;      /* pacing, times real time; default 1; (0, DP_LIVE_MAX_SPEED] */
    double grace;      /* s, the seat's reservation after a disconnect; default DP_LIVE_GRACE_S; >= 0 */
    double flush_wait; /* s, at the end: how long the last iteration may wait to reach a connected page; 2 */
    unsigned idle;     /* s without traffic either way before a connection is closed; DP_LIVE_IDLE_TIMEOUT_S; >= 1 */
} dp_live_def_t;

void dp_live_def_default(dp_live_def_t *d);

/*
 * Command-line options of a live run: "--serve PORT", "--speed X", "--bind ADDR". Returns 1 when
 * name is one of them and value was taken (the caller skips it), 0 when name is not one of them,
 * -1 with a one-line reason in err when the value is missing or bad.
 */
int dp_live_parse_arg(dp_live_def_t *d, const char *name, const char *value, char *err, size_t err_len);

typedef struct dp_live dp_live_t;

/*
 * Starts listening (the page, its assets, the event stream, the grasp endpoint) for a run of cfg.
 * Blocks SIGINT and SIGTERM in the calling thread (and so in the server's threads): dp_live_execute
 * waits for them; dp_live_destroy restores the mask. NULL with a one-line reason in err.
 */
dp_live_t *dp_live_create(const dp_live_def_t *d, const dp_config_t *cfg, dp_condition_t cond, char *err,
                          size_t err_len);

/* The port actually listened on (the free one chosen when 0 was asked). */
unsigned dp_live_port(const dp_live_t *l);
/* "http://HOST:PORT/": the bind address, or 127.0.0.1 when it is the IPv4 wildcard ([::1] for ::). */
const char *dp_live_url(const dp_live_t *l);

/*
 * Runs r to its end, one iteration every period / speed seconds: before each step the grasp of the
 * connected page (0 without one) becomes the run's US (dp_run_set_external_us), after it the row is
 * published to the page. A machine that falls behind by more than 0.25 s (wall) drops the lag
 * rather than rushing. Returns 0 at the run's end (the page has been told, or flush_wait passed),
 * 1 when SIGINT or SIGTERM came first (the run is then incomplete).
 */
int dp_live_execute(dp_live_t *l, dp_run_t *r);

/* Stops the server (every connection closed) and restores the signal mask. NULL is fine. */
void dp_live_destroy(dp_live_t *l);

/* The embedded page: the asset at an URL path, NULL when there is none (the generated table, live_assets.c). */
typedef struct {
    const char *path;         /* "/", "/app.js", ... */
    const char *content_type; /* with charset for text */
    const unsigned char *data;
    size_t size;
} dp_live_asset_t;

const dp_live_asset_t *dp_live_asset(const char *path);

#ifdef __cplusplus
}
#endif

#endif
