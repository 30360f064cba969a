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
#define DP_LIVE_IDLE_TIMEOUT_S 15  /* s: a served connection with no traffic either way is closed */
/*
 * The dead-man grasp: a grasp lasts DP_LIVE_GRASP_HOLD_S after the page last confirmed it; the page
 * confirms every DP_LIVE_GRASP_BEAT_S while the person holds. Silence lets go: the run's US is 0 from
 * the first iteration after the hold, at most DP_LIVE_GRASP_HOLD_S + period / speed after the last
 * confirmation (0.22 s at speed 1; docs/live.md).
 */
#define DP_LIVE_GRASP_HOLD_S 0.2
#define DP_LIVE_GRASP_BEAT_S 0.05
/* Availability under a hostile local client (docs/live.md): */
#define DP_LIVE_REQUEST_DEADLINE_S 2.0 /* s from the connection: its first request (headers, body) must be in */
#define DP_LIVE_MAX_PENDING 256        /* connections still sending their first request, over all clients */
#define DP_LIVE_CLIENT_PENDING 64      /* of those, from one address; beyond, that address's oldest is closed */
#define DP_LIVE_MAX_CONNECTIONS 48     /* connections being served at once */
#define DP_LIVE_SEAT_RESERVE 8         /* of those, kept for the teacher's page (its cookie) */

/* How to serve and how fast; dp_live_def_default fills it. */
typedef struct {
    unsigned port;     /* TCP port; 0: any free port; default 0 */
    char bind[64];     /* numeric IPv4 or IPv6 address to listen on; default "127.0.0.1" */
    int allow_remote;  /* 1: a non-loopback bind is allowed (docs/live.md, threat model); default 0 */
    double speed;      /* pacing, times real time; default 1; (0, DP_LIVE_MAX_SPEED] */
    double grace;      /* s, the seat's reservation after a disconnect; default DP_LIVE_GRACE_S; >= 0 */
    double flush_wait; /* s, at the end: how long the last iteration may wait to reach a connected page; 2 */
    unsigned idle;     /* s without traffic either way before a connection is closed; DP_LIVE_IDLE_TIMEOUT_S; >= 1 */
} dp_live_def_t;

void dp_live_def_default(dp_live_def_t *d);

typedef struct dp_live dp_live_t;

/*
 * Starts listening (the page, its assets, the seat, the event stream, the grasp endpoint) for a run of cfg.
 * A bind address beyond loopback is refused unless d->allow_remote.
 * Blocks SIGINT and SIGTERM in the calling thread (and so in the server's threads): dp_live_execute
 * waits for them; dp_live_destroy restores the mask. NULL with a one-line reason in err.
 */
dp_live_t *dp_live_create(const dp_live_def_t *d, const dp_config_t *cfg, dp_condition_t cond, dp_error_t *err);

/* The port actually listened on (the free one chosen when 0 was asked). */
unsigned dp_live_port(const dp_live_t *l);
/* "http://HOST:PORT/": the bind address, or 127.0.0.1 when it is the IPv4 wildcard ([::1] for ::). */
const char *dp_live_url(const dp_live_t *l);
/* The address and port actually bound, as getsockname says: "127.0.0.1:8080", "[::]:8080". */
const char *dp_live_bound(const dp_live_t *l);

/*
 * Runs r to its end, one iteration every period / speed seconds: before each step the grasp of the
 * connected page (0 without one, or once its confirmations stop: DP_LIVE_GRASP_HOLD_S) becomes the run's US
 * (dp_run_set_external_us), after it the row is published to the page. A machine that falls behind by more than 0.25 s
 * (wall) drops the lag rather than rushing. Returns 0 at the run's end (the page has been told, or flush_wait passed),
 * the signal's number when SIGINT or SIGTERM came first (the run is then incomplete).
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
