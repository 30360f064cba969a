/* The live run's server: the embedded page, one teacher's event stream and grasps, on libmicrohttpd. */
#include "dacpaint/live.h"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netinet/in.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <microhttpd.h>

#include "dacpaint/num.h"
#include "dacpaint/render.h"
#include "dacpaint/shape.h"
#include "dacpaint/trace.h"

#include "assets.h"

#define TOKEN_HEX 32 /* a seat's cookie: 128 random bits */
#define COOKIE_NAME "dp_teacher"
#define STREAM_BLOCK 32768 /* bytes: the event stream's write buffer */
#define ROW_MAX 200        /* bytes: the longest row of the stream, formatted */
#define PING_S 1.0         /* s: an idle stream sends a comment this often (a dead peer shows up) */
#define MAX_LAG_S 0.25     /* s (wall): beyond this the pacing drops its lag */
#define SCENE_MAX 16384    /* bytes: /scene.json */

struct dp_live {
    dp_live_def_t def;
    dp_config_t cfg;
    dp_condition_t cond;
    struct MHD_Daemon *mhd;
    unsigned port;
    char url[96];
    char host_ok[4][96]; /* Host header values accepted on a loopback bind; [0][0] == 0: any */
    char *scene;         /* /scene.json, built at creation */
    size_t scene_len;
    sigset_t old_mask;

    pthread_mutex_t mu;
    pthread_cond_t cv; /* a row was published, the run ended, the seat changed, or the server stops */
    /* under mu */
    dp_trace_row_t *rows; /* published rows: capacity cfg.iterations; rows[i] never changes once published */
    size_t n_rows;
    int done, stopping;
    long next_k; /* the first iteration a grasp posted now applies to */
    char token[TOKEN_HEX + 1];
    int seat;            /* a token has been handed out */
    unsigned gen;        /* increments per accepted stream */
    unsigned stream_gen; /* the open stream of the seat, 0: none */
    int done_sent;       /* the open stream has sent the end of the run */
    double seat_until;   /* monotonic s: without a stream the seat stays taken until then */
    double grasp;        /* the person's grasp, [0, 1]; 0 while no stream is open */
};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void dp_live_def_default(dp_live_def_t *d)
{
    memset(d, 0, sizeof *d);
    snprintf(d->bind, sizeof d->bind, "127.0.0.1");
    d->speed = 1.0;
    d->grace = DP_LIVE_GRACE_S;
    d->flush_wait = 2.0;
    d->idle = DP_LIVE_IDLE_TIMEOUT_S;
}

int dp_live_parse_arg(dp_live_def_t *d, const char *name, const char *value, char *err, size_t err_len)
{
    int which = !strcmp(name, "--serve") ? 1 : !strcmp(name, "--speed") ? 2 : !strcmp(name, "--bind") ? 3 : 0;
    if (!which)
        return 0;
    if (!value) {
        snprintf(err, err_len, "%s: needs a value", name);
        return -1;
    }
    if (which == 1) {
        long long p;
        if (dp_num_parse_integer(value, strlen(value), &p) != DP_NUM_OK || p < 0 || p > 65535) {
            snprintf(err, err_len, "--serve: '%s' is not a port in 0..65535", value);
            return -1;
        }
        d->serve = 1;
        d->port = (unsigned)p;
    } else if (which == 2) {
        double s;
        if (dp_num_parse_double(value, strlen(value), &s) != DP_NUM_OK || !(s > 0.0) || s > DP_LIVE_MAX_SPEED) {
            snprintf(err, err_len, "--speed: '%s' is not a number in (0, %g]", value, DP_LIVE_MAX_SPEED);
            return -1;
        }
        d->speed = s;
    } else {
        unsigned char a[16];
        if (strlen(value) >= sizeof d->bind ||
            (inet_pton(AF_INET, value, a) != 1 && inet_pton(AF_INET6, value, a) != 1)) {
            snprintf(err, err_len, "--bind: '%s' is not a numeric IPv4 or IPv6 address", value);
            return -1;
        }
        snprintf(d->bind, sizeof d->bind, "%s", value);
    }
    return 1;
}

/* ---- responses ---------------------------------------------------------------------------------------- */

static void common_headers(struct MHD_Response *resp)
{
    MHD_add_response_header(resp, "Cache-Control", "no-store");
    MHD_add_response_header(resp, "X-Content-Type-Options", "nosniff");
    MHD_add_response_header(resp, "Referrer-Policy", "no-referrer");
    MHD_add_response_header(resp, "Content-Security-Policy",
                            "default-src 'none'; script-src 'self'; style-src 'self'; connect-src 'self'; "
                            "img-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'");
}

static enum MHD_Result send_bytes(struct MHD_Connection *c, unsigned status, const char *type, const void *data,
                                  size_t len, enum MHD_ResponseMemoryMode mode, const char *cookie)
{
    struct MHD_Response *resp = MHD_create_response_from_buffer(len, (void *)data, mode);
    if (!resp)
        return MHD_NO;
    common_headers(resp);
    MHD_add_response_header(resp, "Content-Type", type);
    if (cookie)
        MHD_add_response_header(resp, "Set-Cookie", cookie);
    enum MHD_Result ret = MHD_queue_response(c, status, resp);
    MHD_destroy_response(resp);
    return ret;
}

static enum MHD_Result send_text(struct MHD_Connection *c, unsigned status, const char *text)
{
    return send_bytes(c, status, "text/plain; charset=utf-8", text, strlen(text), MHD_RESPMEM_PERSISTENT, NULL);
}

static enum MHD_Result send_asset(struct MHD_Connection *c, unsigned status, const char *path, const char *cookie)
{
    const dp_live_asset_t *a = dp_live_asset(path);
    if (!a)
        return send_text(c, MHD_HTTP_INTERNAL_SERVER_ERROR, "asset missing from the build\n");
    return send_bytes(c, status, a->content_type, a->data, a->size, MHD_RESPMEM_PERSISTENT, cookie);
}

const dp_live_asset_t *dp_live_asset(const char *path)
{
    if (!path)
        return NULL;
    if (!strcmp(path, "/"))
        path = "/index.html";
    for (size_t i = 0; i < dp_live_n_assets; ++i)
        if (!strcmp(dp_live_assets[i].path, path))
            return &dp_live_assets[i];
    return NULL;
}

/* ---- the seat: one teacher at a time ----------------------------------------------------------------- */

/* Compares in time independent of where the strings differ. */
static int token_equal(const char *a, const char *b)
{
    if (!a || !b || strlen(a) != TOKEN_HEX || strlen(b) != TOKEN_HEX)
        return 0;
    unsigned diff = 0;
    for (int i = 0; i < TOKEN_HEX; ++i)
        diff |= (unsigned)(a[i] ^ b[i]);
    return diff == 0;
}

static int new_token(char out[TOKEN_HEX + 1])
{
    unsigned char raw[TOKEN_HEX / 2];
    int fd = open("/dev/urandom", O_RDONLY);
    if (fd < 0)
        return -1;
    ssize_t got = read(fd, raw, sizeof raw);
    close(fd);
    if (got != (ssize_t)sizeof raw)
        return -1;
    for (size_t i = 0; i < sizeof raw; ++i)
        snprintf(out + 2 * i, 3, "%02x", raw[i]);
    return 0;
}

/* Under mu: whether the seat belongs to someone now. */
static int seat_taken(const dp_live_t *l, double now)
{
    return l->seat && (l->stream_gen != 0 || now < l->seat_until);
}

static int has_seat(dp_live_t *l, struct MHD_Connection *c)
{
    const char *cookie = MHD_lookup_connection_value(c, MHD_COOKIE_KIND, COOKIE_NAME);
    return l->seat && token_equal(cookie, l->token);
}

/* ---- the event stream --------------------------------------------------------------------------------- */

typedef struct {
    dp_live_t *l;
    unsigned gen;
    size_t cursor; /* the next row to send */
    int hello_sent;
} stream_t;

/* One row as the page reads it: [k, x, y, inside, cs, us, cr, h, mode, q0, q1, q2, shape]; at most ROW_MAX bytes. */
static int format_row(char *buf, size_t cap, const dp_trace_row_t *r)
{
    return snprintf(buf, cap, "[%ld,%.5f,%.5f,%d,%u,%.4f,%.4f,%.4f,%d,%.4f,%.4f,%.4f,%d]", r->k, r->x, r->y,
                    r->inside ? 1 : 0, (unsigned)r->cs, r->us, r->cr, r->h, (int)r->mode, r->q[0], r->q[1], r->q[2],
                    r->shape_index);
}

static ssize_t stream_read(void *cls, uint64_t pos, char *buf, size_t max)
{
    (void)pos;
    stream_t *s = cls;
    dp_live_t *l = s->l;
    if (!s->hello_sent) {
        s->hello_sent = 1;
        int n = snprintf(buf, max, "retry: 1000\nevent: hello\ndata: {\"iterations\":%ld}\n\n", l->cfg.iterations);
        return n > 0 && (size_t)n < max ? n : MHD_CONTENT_READER_END_WITH_ERROR;
    }
    pthread_mutex_lock(&l->mu);
    double deadline = now_s() + PING_S;
    while (!l->stopping && l->stream_gen == s->gen && s->cursor == l->n_rows && !(l->done && !l->done_sent)) {
        double left = deadline - now_s();
        if (left <= 0.0)
            break;
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        double t = (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec + left;
        ts.tv_sec = (time_t)t;
        ts.tv_nsec = (long)((t - (double)ts.tv_sec) * 1e9);
        pthread_cond_timedwait(&l->cv, &l->mu, &ts);
    }
    if (l->stopping || l->stream_gen != s->gen) {
        pthread_mutex_unlock(&l->mu);
        return MHD_CONTENT_READER_END_OF_STREAM;
    }
    size_t n_rows = l->n_rows;
    int done = l->done;
    pthread_mutex_unlock(&l->mu);

    /* Published rows never change: they are formatted outside the lock. */
    size_t len = 0;
    if (s->cursor < n_rows && max > 64 + ROW_MAX) {
        len = (size_t)snprintf(buf, max, "data: [");
        while (s->cursor < n_rows && len + ROW_MAX + 8 < max) {
            if (buf[len - 1] == ']')
                buf[len++] = ',';
            len += (size_t)format_row(buf + len, max - len, &l->rows[s->cursor]);
            ++s->cursor;
        }
        len += (size_t)snprintf(buf + len, max - len, "]\n\n");
        return (ssize_t)len;
    }
    if (done && s->cursor == n_rows) {
        pthread_mutex_lock(&l->mu);
        if (l->stream_gen == s->gen && !l->done_sent) {
            l->done_sent = 1;
            pthread_cond_broadcast(&l->cv);
            pthread_mutex_unlock(&l->mu);
            return snprintf(buf, max, "event: done\ndata: {\"k\":%zu}\n\n", n_rows);
        }
        pthread_mutex_unlock(&l->mu);
    }
    return snprintf(buf, max, ": ping\n\n");
}

/* The stream ended (page closed, network gone, replaced, server stopping): the person lets go. */
static void stream_free(void *cls)
{
    stream_t *s = cls;
    dp_live_t *l = s->l;
    pthread_mutex_lock(&l->mu);
    if (l->stream_gen == s->gen) {
        l->stream_gen = 0;
        l->grasp = 0.0;
        l->seat_until = now_s() + l->def.grace;
        pthread_cond_broadcast(&l->cv);
    }
    pthread_mutex_unlock(&l->mu);
    free(s);
}

static enum MHD_Result open_stream(dp_live_t *l, struct MHD_Connection *c)
{
    stream_t *s = calloc(1, sizeof *s);
    if (!s)
        return send_text(c, MHD_HTTP_SERVICE_UNAVAILABLE, "out of memory\n");
    s->l = l;
    pthread_mutex_lock(&l->mu);
    s->gen = ++l->gen;
    if (s->gen == 0)
        s->gen = ++l->gen;
    l->stream_gen = s->gen; /* a newer stream of the same seat replaces the old one (a reload, a reconnect) */
    l->grasp = 0.0;
    l->done_sent = 0;
    pthread_cond_broadcast(&l->cv);
    pthread_mutex_unlock(&l->mu);
    struct MHD_Response *resp =
        MHD_create_response_from_callback(MHD_SIZE_UNKNOWN, STREAM_BLOCK, stream_read, s, stream_free);
    if (!resp) {
        stream_free(s);
        return MHD_NO;
    }
    common_headers(resp);
    MHD_add_response_header(resp, "Content-Type", "text/event-stream");
    enum MHD_Result ret = MHD_queue_response(c, MHD_HTTP_OK, resp);
    MHD_destroy_response(resp);
    return ret;
}

/* ---- requests ----------------------------------------------------------------------------------------- */

typedef struct {
    char body[DP_LIVE_MAX_BODY + 1];
    size_t len;
    int too_big;
} upload_t;

/* A loopback server answers only to its own names: a page of another site cannot reach it by DNS rebinding. */
static int host_allowed(const dp_live_t *l, struct MHD_Connection *c)
{
    if (!l->host_ok[0][0])
        return 1;
    const char *h = MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_HOST);
    if (!h)
        return 0;
    for (int i = 0; i < 4; ++i)
        if (l->host_ok[i][0] && !strcmp(h, l->host_ok[i]))
            return 1;
    return 0;
}

/* A grasp comes from the page itself: no Origin (not a browser) or this server's own. */
static int origin_allowed(struct MHD_Connection *c)
{
    const char *o = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Origin");
    const char *h = MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_HOST);
    if (!o)
        return 1;
    return h && !strncmp(o, "http://", 7) && !strcmp(o + 7, h);
}

/* "0", "1", "0.9", ...: a plain decimal in [0, 1]. */
static int parse_grasp(const char *s, size_t n, double *g)
{
    while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r'))
        --n;
    return n > 0 && dp_num_parse_double(s, n, g) == DP_NUM_OK && *g >= 0.0 && *g <= 1.0 ? 0 : -1;
}

static enum MHD_Result post_grasp(dp_live_t *l, struct MHD_Connection *c, const upload_t *u)
{
    if (u->too_big)
        return send_text(c, MHD_HTTP_CONTENT_TOO_LARGE, "body too large\n");
    double g;
    if (parse_grasp(u->body, u->len, &g) != 0)
        return send_text(c, MHD_HTTP_BAD_REQUEST, "a grasp is a number in [0, 1]\n");
    pthread_mutex_lock(&l->mu);
    int ok = has_seat(l, c) && l->stream_gen != 0;
    long k = l->next_k;
    if (ok)
        l->grasp = g;
    pthread_mutex_unlock(&l->mu);
    if (!ok)
        return send_text(c, MHD_HTTP_FORBIDDEN, "not the teacher (open the page first)\n");
    char reply[64];
    int n = snprintf(reply, sizeof reply, "{\"k\":%ld}", k);
    return send_bytes(c, MHD_HTTP_OK, "application/json", reply, (size_t)n, MHD_RESPMEM_MUST_COPY, NULL);
}

static enum MHD_Result get_page(dp_live_t *l, struct MHD_Connection *c)
{
    char cookie[128];
    pthread_mutex_lock(&l->mu);
    double now = now_s();
    int mine = has_seat(l, c);
    int taken = !mine && seat_taken(l, now);
    int fresh = !mine && !taken;
    if (fresh) {
        if (new_token(l->token) != 0) {
            pthread_mutex_unlock(&l->mu);
            return send_text(c, MHD_HTTP_INTERNAL_SERVER_ERROR, "no random token\n");
        }
        l->seat = 1;
        l->stream_gen = 0; /* an older seat's stream, if any, ends */
        l->grasp = 0.0;
        l->seat_until = now + l->def.grace;
        pthread_cond_broadcast(&l->cv);
        snprintf(cookie, sizeof cookie, COOKIE_NAME "=%s; Path=/; HttpOnly; SameSite=Strict", l->token);
    } else if (mine) {
        l->seat_until = now + l->def.grace;
    }
    pthread_mutex_unlock(&l->mu);
    if (taken)
        return send_asset(c, MHD_HTTP_CONFLICT, "/busy.html", NULL);
    return send_asset(c, MHD_HTTP_OK, "/index.html", fresh ? cookie : NULL);
}

static enum MHD_Result on_request(void *cls, struct MHD_Connection *c, const char *url, const char *method,
                                  const char *version, const char *upload_data, size_t *upload_data_size,
                                  void **con_cls)
{
    (void)version;
    dp_live_t *l = cls;
    int is_get = !strcmp(method, "GET") || !strcmp(method, "HEAD");
    int is_post = !strcmp(method, "POST");
    if (is_post && !strcmp(url, "/grasp")) {
        upload_t *u = *con_cls;
        if (!u) {
            if (!host_allowed(l, c) || !origin_allowed(c))
                return send_text(c, MHD_HTTP_FORBIDDEN, "wrong Host or Origin\n");
            const char *cl = MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_CONTENT_LENGTH);
            if (cl && (strlen(cl) > 6 || atol(cl) > DP_LIVE_MAX_BODY))
                return send_text(c, MHD_HTTP_CONTENT_TOO_LARGE, "body too large\n");
            if (!(u = calloc(1, sizeof *u)))
                return MHD_NO;
            *con_cls = u;
            return MHD_YES;
        }
        if (*upload_data_size) {
            if (u->len + *upload_data_size > DP_LIVE_MAX_BODY) {
                u->too_big = 1;
            } else {
                memcpy(u->body + u->len, upload_data, *upload_data_size);
                u->len += *upload_data_size;
            }
            *upload_data_size = 0;
            return MHD_YES;
        }
        return post_grasp(l, c, u);
    }
    if (!host_allowed(l, c))
        return send_text(c, MHD_HTTP_FORBIDDEN, "wrong Host\n");
    if (!is_get)
        return send_text(c, is_post ? MHD_HTTP_NOT_FOUND : MHD_HTTP_METHOD_NOT_ALLOWED, "not here\n");
    if (!strcmp(url, "/") || !strcmp(url, "/index.html"))
        return get_page(l, c);
    if (!strcmp(url, "/events")) {
        pthread_mutex_lock(&l->mu);
        int mine = has_seat(l, c);
        pthread_mutex_unlock(&l->mu);
        return mine ? open_stream(l, c) : send_text(c, MHD_HTTP_FORBIDDEN, "not the teacher (open the page first)\n");
    }
    if (!strcmp(url, "/scene.json"))
        return send_bytes(c, MHD_HTTP_OK, "application/json", l->scene, l->scene_len, MHD_RESPMEM_PERSISTENT, NULL);
    if (strcmp(url, "/busy.html") && dp_live_asset(url))
        return send_asset(c, MHD_HTTP_OK, url, NULL);
    return send_text(c, MHD_HTTP_NOT_FOUND, "not found\n");
}

/*
 * URLs are taken as sent, never %-decoded: the page's paths need no escapes, and an encoded one
 * ("/%2e%2e/", "/app.js%00") then simply matches nothing.
 */
static size_t keep_escapes(void *cls, struct MHD_Connection *c, char *s)
{
    (void)cls;
    (void)c;
    return strlen(s);
}

static void on_completed(void *cls, struct MHD_Connection *c, void **con_cls, enum MHD_RequestTerminationCode toe)
{
    (void)cls;
    (void)c;
    (void)toe;
    free(*con_cls);
    *con_cls = NULL;
}

/* ---- the scene ---------------------------------------------------------------------------------------- */

/* Appends to a bounded buffer; the length reaches cap once it no longer fits. */
static size_t put(char *buf, size_t len, size_t cap, const char *fmt, ...) __attribute__((format(printf, 4, 5)));
static size_t put(char *buf, size_t len, size_t cap, const char *fmt, ...)
{
    if (len >= cap)
        return len;
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(buf + len, cap - len, fmt, ap);
    va_end(ap);
    return n < 0 ? cap : len + (size_t)n;
}

static size_t put_shape(char *b, size_t n, size_t cap, const dp_shape_config_t *sc)
{
    dp_shape_t s;
    if (dp_shape_init(&s, sc) != DP_SHAPE_OK)
        return cap; /* checked by the run's creation before */
    if (s.type == DP_SHAPE_CIRCLE)
        return put(b, n, cap, "{\"type\":\"circle\",\"c\":[%.6f,%.6f],\"r\":%.6f}", s.center[0], s.center[1], s.radius);
    n = put(b, n, cap, "{\"type\":\"polygon\",\"v\":[");
    for (size_t i = 0; i < s.n; ++i)
        n = put(b, n, cap, "%s[%.6f,%.6f]", i ? "," : "", s.v[i][0], s.v[i][1]);
    return put(b, n, cap, "]}");
}

/* What the page draws besides the rows: area, shapes, home, links, colours, pacing. */
static int build_scene(dp_live_t *l)
{
    dp_render_scene_t sc;
    dp_render_scene_from_config(&sc, &l->cfg);
    char *b = malloc(SCENE_MAX);
    if (!b)
        return -1;
    size_t n = 0, cap = SCENE_MAX;
    n = put(b, n, cap, "{\"condition\":\"%s\",\"iterations\":%ld,\"period\":%.6g,\"speed\":%.6g,",
            dp_condition_name(l->cond), l->cfg.iterations, l->cfg.period, l->def.speed);
    n = put(b, n, cap, "\"area_origin\":[%.6f,%.6f],\"area_size\":[%.6f,%.6f],", sc.area_origin[0], sc.area_origin[1],
            sc.area_size[0], sc.area_size[1]);
    n = put(b, n, cap, "\"home\":[[%.6f,%.6f],[%.6f,%.6f]],\"links\":[%.6f,%.6f,%.6f],\"stroke\":%.6f,", sc.home[0][0],
            sc.home[0][1], sc.home[1][0], sc.home[1][1], sc.links[0], sc.links[1], sc.links[2], sc.stroke_width);
    n = put(b, n, cap, "\"switch_at\":%ld,\"shapes\":[", l->cfg.has_switch ? l->cfg.switch_at : -1L);
    for (size_t i = 0; i < sc.n_shapes; ++i) {
        n = put(b, n, cap, "%s", i ? "," : "");
        n = put_shape(b, n, cap, &sc.shapes[i]);
    }
    n = put(
        b, n, cap,
        "],\"colours\":{\"area\":\"#%06x\",\"shape\":\"#%06x\",\"explore\":\"#%06x\",\"home_grasp\":\"#%06x\","
        "\"home_anticipation\":\"#%06x\",\"grasp_mark\":\"#%06x\",\"cs\":\"#%06x\",\"us\":\"#%06x\",\"cr\":\"#%06x\"}}",
        DP_RENDER_RGB_AREA, DP_RENDER_RGB_SHAPE, DP_RENDER_RGB_EXPLORE, DP_RENDER_RGB_HOME_GRASP,
        DP_RENDER_RGB_HOME_ANTICIP, DP_RENDER_RGB_GRASP_MARK, DP_RENDER_RGB_CS, DP_RENDER_RGB_US, DP_RENDER_RGB_CR);
    if (n >= cap) {
        free(b);
        return -1;
    }
    l->scene = b;
    l->scene_len = n;
    return 0;
}

/* ---- life cycle --------------------------------------------------------------------------------------- */

static dp_live_t *fail(dp_live_t *l, char *err, size_t err_len, const char *what)
{
    snprintf(err, err_len, "%s", what);
    dp_live_destroy(l);
    return NULL;
}

dp_live_t *dp_live_create(const dp_live_def_t *d, const dp_config_t *cfg, dp_condition_t cond, char *err,
                          size_t err_len)
{
    dp_live_t *l = calloc(1, sizeof *l);
    if (!l) {
        snprintf(err, err_len, "out of memory");
        return NULL;
    }
    l->def = *d;
    l->cfg = *cfg;
    l->cond = cond;
    pthread_mutex_init(&l->mu, NULL);
    pthread_cond_init(&l->cv, NULL);
    /* The signals the run waits for: blocked here, before the server's threads inherit the mask. */
    sigset_t block;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &block, &l->old_mask);
    if (!(d->speed > 0.0) || d->speed > DP_LIVE_MAX_SPEED || !(d->grace >= 0.0) || !(d->flush_wait >= 0.0) ||
        d->idle < 1) /* libmicrohttpd takes 0 as "never": an idle connection would hold a slot for good */
        return fail(l, err, err_len, "live: speed, grace, flush_wait or idle out of range");
    if (!(l->rows = calloc((size_t)cfg->iterations, sizeof *l->rows)) || build_scene(l) != 0)
        return fail(l, err, err_len, "out of memory");

    struct sockaddr_storage ss;
    memset(&ss, 0, sizeof ss);
    struct sockaddr_in *a4 = (struct sockaddr_in *)&ss;
    struct sockaddr_in6 *a6 = (struct sockaddr_in6 *)&ss;
    unsigned flags = MHD_USE_THREAD_PER_CONNECTION | MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_POLL;
    int loopback, wildcard;
    if (inet_pton(AF_INET, d->bind, &a4->sin_addr) == 1) {
        a4->sin_family = AF_INET;
        a4->sin_port = htons((uint16_t)d->port);
        loopback = (ntohl(a4->sin_addr.s_addr) >> 24) == 127;
        wildcard = a4->sin_addr.s_addr == htonl(INADDR_ANY);
    } else if (inet_pton(AF_INET6, d->bind, &a6->sin6_addr) == 1) {
        a6->sin6_family = AF_INET6;
        a6->sin6_port = htons((uint16_t)d->port);
        loopback = IN6_IS_ADDR_LOOPBACK(&a6->sin6_addr);
        wildcard = IN6_IS_ADDR_UNSPECIFIED(&a6->sin6_addr);
        flags |= MHD_USE_IPv6;
    } else {
        return fail(l, err, err_len, "--bind: not a numeric IPv4 or IPv6 address");
    }
    l->mhd = MHD_start_daemon(
        flags, (uint16_t)d->port, NULL, NULL, on_request, l, MHD_OPTION_SOCK_ADDR, (struct sockaddr *)&ss,
        MHD_OPTION_CONNECTION_LIMIT, (unsigned)DP_LIVE_MAX_CONNECTIONS, MHD_OPTION_CONNECTION_TIMEOUT, d->idle,
        MHD_OPTION_CONNECTION_MEMORY_LIMIT, (size_t)DP_LIVE_MEMORY_LIMIT, MHD_OPTION_STRICT_FOR_CLIENT, (int)1,
        MHD_OPTION_NOTIFY_COMPLETED, on_completed, l, MHD_OPTION_UNESCAPE_CALLBACK, keep_escapes, l, MHD_OPTION_END);
    if (!l->mhd) {
        char why[160];
        snprintf(why, sizeof why, "cannot listen on %s port %u (in use, or not an address of this machine)", d->bind,
                 d->port);
        return fail(l, err, err_len, why);
    }
    const union MHD_DaemonInfo *info = MHD_get_daemon_info(l->mhd, MHD_DAEMON_INFO_BIND_PORT);
    l->port = info ? info->port : d->port;
    const char *host = wildcard ? (a4->sin_family == AF_INET ? "127.0.0.1" : "[::1]") : d->bind;
    int v6 = !wildcard && a4->sin_family != AF_INET;
    snprintf(l->url, sizeof l->url, "http://%s%s%s:%u/", v6 ? "[" : "", host, v6 ? "]" : "", l->port);
    if (loopback) {
        snprintf(l->host_ok[0], sizeof l->host_ok[0], "%s%s%s:%u", v6 ? "[" : "", d->bind, v6 ? "]" : "", l->port);
        snprintf(l->host_ok[1], sizeof l->host_ok[1], "localhost:%u", l->port);
        snprintf(l->host_ok[2], sizeof l->host_ok[2], "127.0.0.1:%u", l->port);
        snprintf(l->host_ok[3], sizeof l->host_ok[3], "[::1]:%u", l->port);
    }
    return l;
}

unsigned dp_live_port(const dp_live_t *l)
{
    return l->port;
}

const char *dp_live_url(const dp_live_t *l)
{
    return l->url;
}

/* Sleeps until the monotonic time t; 1 when SIGINT or SIGTERM arrived first (they are blocked: taken here). */
static int wait_until(double t)
{
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    for (;;) {
        double left = t - now_s();
        if (left <= 0.0) {
            struct timespec zero = {0, 0};
            int sig = sigtimedwait(&set, NULL, &zero);
            return sig == SIGINT || sig == SIGTERM;
        }
        struct timespec ts;
        ts.tv_sec = (time_t)left;
        ts.tv_nsec = (long)((left - (double)ts.tv_sec) * 1e9);
        int sig = sigtimedwait(&set, NULL, &ts);
        if (sig == SIGINT || sig == SIGTERM)
            return 1;
    }
}

int dp_live_execute(dp_live_t *l, dp_run_t *r)
{
    const dp_trace_t *t = dp_run_trace(r);
    const double step = l->cfg.period / l->def.speed;
    double next = now_s();
    while (t->n < (size_t)l->cfg.iterations) {
        if (wait_until(next))
            return 1;
        pthread_mutex_lock(&l->mu);
        double g = l->stream_gen ? l->grasp : 0.0;
        l->next_k = (long)t->n + 1;
        pthread_mutex_unlock(&l->mu);
        dp_run_set_external_us(r, g);
        if (dp_run_step(r) != 0 || t->n == 0)
            break;
        pthread_mutex_lock(&l->mu);
        l->rows[l->n_rows++] = t->rows[t->n - 1];
        pthread_cond_broadcast(&l->cv);
        pthread_mutex_unlock(&l->mu);
        next += step;
        if (now_s() - next > MAX_LAG_S)
            next = now_s();
    }
    /* The end: a connected page is told, then the caller writes the files. */
    double until = now_s() + l->def.flush_wait;
    pthread_mutex_lock(&l->mu);
    l->done = 1;
    pthread_cond_broadcast(&l->cv);
    while (l->stream_gen != 0 && !l->done_sent && now_s() < until) {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        ts.tv_nsec += 50000000L;
        if (ts.tv_nsec >= 1000000000L) {
            ts.tv_nsec -= 1000000000L;
            ts.tv_sec += 1;
        }
        pthread_cond_timedwait(&l->cv, &l->mu, &ts);
    }
    pthread_mutex_unlock(&l->mu);
    return 0;
}

void dp_live_destroy(dp_live_t *l)
{
    if (!l)
        return;
    pthread_mutex_lock(&l->mu);
    l->stopping = 1;
    pthread_cond_broadcast(&l->cv);
    pthread_mutex_unlock(&l->mu);
    if (l->mhd)
        MHD_stop_daemon(l->mhd);
    pthread_sigmask(SIG_SETMASK, &l->old_mask, NULL);
    pthread_cond_destroy(&l->cv);
    pthread_mutex_destroy(&l->mu);
    free(l->rows);
    free(l->scene);
    free(l);
}
