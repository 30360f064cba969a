/* The live run's server: the embedded page, one teacher's seat, event stream and dead-man grasp, on libmicrohttpd. */
#define _GNU_SOURCE /* accept4, pipe2, POLLRDHUP: the gate is Linux's, as is the rest of the host code */
#include "dacpaint/live.h"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <ifaddrs.h>
#include <math.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <microhttpd.h>

#include "dacpaint/config_map.h"
#include "dacpaint/num.h"
#include "dacpaint/render.h"
#include "dacpaint/shape.h"
#include "dacpaint/trace.h"

#include "assets.h"
#include "live_format.h"

#define TOKEN_HEX 32 /* a seat's cookie: 128 random bits */
#define TAB_MAX 32   /* a page's tab id: up to 32 of [0-9A-Za-z_-] (the page makes 16 hex digits) */
#define COOKIE_NAME "dp_teacher"
#define STREAM_BLOCK 32768 /* bytes: the event stream's write buffer */
#define ROW_MAX 4096       /* bytes: a formatted row; 10 doubles of at most 317 characters (%.5f of 1e308) fit */
#define PING_S 1.0         /* s: an idle stream sends a comment this often (a dead peer shows up) */
#define MAX_LAG_S 0.25     /* s (wall): beyond this the pacing drops its lag */
#define SCENE_MAX 16384    /* bytes: /scene.json */
#define MAX_HOSTS 40       /* Host header values accepted */
#define GATE_POLL_S 0.1    /* s: the gate looks at its deadlines at least this often */
#define GATE_BACKLOG 1024  /* connections the kernel queues for the gate (Linux caps it at somaxconn, 4096) */

/* A connection at the gate: accepted, its first request not complete yet. */
typedef struct {
    int fd;
    double t0; /* monotonic s: accepted */
    struct sockaddr_storage addr;
    socklen_t addr_len;
} pending_t;

struct dp_live {
    dp_live_def_t def;
    dp_config_t cfg;
    dp_condition_t cond;
    struct MHD_Daemon *mhd;
    int listen_fd;
    int wake[2]; /* a byte on wake[1] stops the gate */
    pthread_t gate;
    int gate_started;
    pending_t pending[DP_LIVE_MAX_PENDING]; /* the gate thread's own */
    size_t n_pending;
    struct pollfd pf[2 + DP_LIVE_MAX_PENDING]; /* the gate's poll set */
    unsigned port;
    int loopback;
    char url[96];
    char bound[96];
    char host_ok[MAX_HOSTS][96]; /* Host header values accepted */
    size_t n_hosts;
    char *scene; /* /scene.json, built at creation */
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
    int seat;              /* a token has been handed out */
    char tab[TAB_MAX + 1]; /* the seat's tab: its streams and grasps come from this page only */
    unsigned gen;          /* increments per accepted stream */
    unsigned stream_gen;   /* the open stream of the seat, 0: none */
    int done_sent;         /* the open stream has sent the end of the run */
    double seat_until;     /* monotonic s: without a stream the seat stays taken until then */
    double grasp;          /* the person's grasp, [0, 1] */
    int pushing;           /* the grasp comes with a push (teacher.push runs feel it through the skin) */
    double push_deg;       /* its direction, degrees from the workspace's +x */
    double grasp_t;        /* monotonic s: when the page last confirmed it */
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

/* ---- responses ---------------------------------------------------------------------------------------- */

static void common_headers(struct MHD_Response *resp, int keep)
{
    MHD_add_response_header(resp, "Cache-Control", "no-store");
    MHD_add_response_header(resp, "X-Content-Type-Options", "nosniff");
    MHD_add_response_header(resp, "Referrer-Policy", "no-referrer");
    MHD_add_response_header(resp, "Content-Security-Policy",
                            "default-src 'none'; script-src 'self'; style-src 'self'; connect-src 'self'; "
                            "img-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'");
    /* Only the teacher's connections are kept open: any other must pass the gate's deadline again. */
    if (!keep)
        MHD_add_response_header(resp, MHD_HTTP_HEADER_CONNECTION, "close");
}

/* What one request may get: its connection kept (the teacher's) or not. */
typedef struct {
    char body[DP_LIVE_MAX_BODY + 1];
    size_t len;
    int too_big;
    int keep; /* the request carried the seat's cookie */
} upload_t;

static enum MHD_Result send_bytes(struct MHD_Connection *c, int keep, unsigned status, const char *type,
                                  const void *data, size_t len, enum MHD_ResponseMemoryMode mode, const char *cookie)
{
    struct MHD_Response *resp = MHD_create_response_from_buffer(len, (void *)data, mode);
    if (!resp)
        return MHD_NO;
    common_headers(resp, keep);
    MHD_add_response_header(resp, "Content-Type", type);
    if (cookie)
        MHD_add_response_header(resp, "Set-Cookie", cookie);
    enum MHD_Result ret = MHD_queue_response(c, status, resp);
    MHD_destroy_response(resp);
    return ret;
}

static enum MHD_Result send_text(struct MHD_Connection *c, int keep, unsigned status, const char *text)
{
    return send_bytes(c, keep, status, "text/plain; charset=utf-8", text, strlen(text), MHD_RESPMEM_PERSISTENT, NULL);
}

static enum MHD_Result send_json(struct MHD_Connection *c, int keep, unsigned status, const char *json,
                                 const char *cookie)
{
    return send_bytes(c, keep, status, "application/json", json, strlen(json), MHD_RESPMEM_MUST_COPY, cookie);
}

static enum MHD_Result send_asset(struct MHD_Connection *c, int keep, unsigned status, const char *path)
{
    const dp_live_asset_t *a = dp_live_asset(path);
    if (!a)
        return send_text(c, keep, MHD_HTTP_INTERNAL_SERVER_ERROR, "asset missing from the build\n");
    return send_bytes(c, keep, status, a->content_type, a->data, a->size, MHD_RESPMEM_PERSISTENT, NULL);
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

/* ---- the seat: one teacher, one tab, at a time ------------------------------------------------------- */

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
    int fd = open("/dev/urandom", O_RDONLY | O_CLOEXEC);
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

/* Under mu: the request carries the seat's cookie. */
static int has_seat(dp_live_t *l, struct MHD_Connection *c)
{
    const char *cookie = MHD_lookup_connection_value(c, MHD_COOKIE_KIND, COOKIE_NAME);
    return l->seat && token_equal(cookie, l->token);
}

/* The page's tab id from "?tab=", NULL when missing or not of [0-9A-Za-z_-]{1,TAB_MAX}. */
static const char *tab_of(struct MHD_Connection *c)
{
    const char *t = MHD_lookup_connection_value(c, MHD_GET_ARGUMENT_KIND, "tab");
    size_t n = t ? strlen(t) : 0;
    if (n == 0 || n > TAB_MAX)
        return NULL;
    for (size_t i = 0; i < n; ++i) {
        char ch = t[i];
        if (!((ch >= '0' && ch <= '9') || (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || ch == '_' ||
              ch == '-'))
            return NULL;
    }
    return t;
}

/* ---- the event stream --------------------------------------------------------------------------------- */

typedef struct {
    dp_live_t *l;
    unsigned gen;
    size_t cursor; /* the next row to send */
    int hello_sent;
} stream_t;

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
    return n < 0 || (size_t)n >= cap - len ? cap : len + (size_t)n;
}

/* A number as JSON reads it: NaN and infinities have no JSON form, they go as null. */
static size_t put_num(char *buf, size_t len, size_t cap, const char *sep, int digits, double v)
{
    return isfinite(v) ? put(buf, len, cap, "%s%.*f", sep, digits, v) : put(buf, len, cap, "%snull", sep);
}

size_t dp_live_format_row(char *buf, size_t cap, const dp_trace_row_t *r)
{
    size_t n = put(buf, 0, cap, "[%ld", r->k);
    n = put_num(buf, n, cap, ",", 5, r->x);
    n = put_num(buf, n, cap, ",", 5, r->y);
    n = put(buf, n, cap, ",%d,%u", r->inside ? 1 : 0, (unsigned)r->cs);
    n = put_num(buf, n, cap, ",", 4, r->us);
    n = put_num(buf, n, cap, ",", 4, r->cr);
    n = put_num(buf, n, cap, ",", 4, r->h);
    n = put(buf, n, cap, ",%d", (int)r->mode);
    for (int i = 0; i < 3; ++i)
        n = put_num(buf, n, cap, ",", 4, r->q[i]);
    n = put(buf, n, cap, ",%d", r->shape_index);
    if (r->dir_valid) /* the direction the robot decoded or learned (issue #23), rad: only when there is one */
        n = put_num(buf, n, cap, ",", 4, r->dir);
    n = put(buf, n, cap, "]");
    return n < cap ? n : 0;
}

size_t dp_live_format_batch(char *buf, size_t cap, const dp_trace_row_t *rows, size_t *cursor, size_t n_rows)
{
    const char tail[] = "]\n\n";
    char head[48];
    size_t c = *cursor, len = 0;
    char row[ROW_MAX];
    /* The head names the cursor after the batch: written last, into room kept for it. */
    size_t head_room = sizeof head;
    if (cap < head_room + sizeof tail)
        return 0;
    size_t body = head_room;
    while (c < n_rows) {
        size_t n = dp_live_format_row(row, sizeof row, &rows[c]);
        if (n == 0 || body + len + (len ? 1 : 0) + n + sizeof tail > cap) /* the rest goes in the next batch */
            break;
        if (len)
            buf[body + len++] = ',';
        memcpy(buf + body + len, row, n);
        len += n;
        ++c;
    }
    if (len == 0)
        return 0;
    int h = snprintf(head, sizeof head, "id: %zu\ndata: [", c);
    if (h <= 0 || (size_t)h >= sizeof head)
        return 0;
    memmove(buf + (size_t)h, buf + body, len);
    memcpy(buf, head, (size_t)h);
    memcpy(buf + (size_t)h + len, tail, sizeof tail - 1);
    *cursor = c;
    return (size_t)h + len + sizeof tail - 1;
}

static ssize_t stream_read(void *cls, uint64_t pos, char *buf, size_t max)
{
    (void)pos;
    stream_t *s = cls;
    dp_live_t *l = s->l;
    if (!s->hello_sent) {
        s->hello_sent = 1;
        int n = snprintf(buf, max,
                         "retry: 1000\nevent: hello\ndata: {\"iterations\":%ld,\"from\":%zu,\"hold_ms\":%d,"
                         "\"beat_ms\":%d}\n\n",
                         l->cfg.iterations, s->cursor, (int)(1000.0 * DP_LIVE_GRASP_HOLD_S),
                         (int)(1000.0 * DP_LIVE_GRASP_BEAT_S));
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
    if (s->cursor < n_rows) {
        size_t len = dp_live_format_batch(buf, max, l->rows, &s->cursor, n_rows);
        return len > 0 ? (ssize_t)len : MHD_CONTENT_READER_END_WITH_ERROR;
    }
    if (done && s->cursor == n_rows) {
        pthread_mutex_lock(&l->mu);
        if (l->stream_gen == s->gen && !l->done_sent) {
            l->done_sent = 1;
            pthread_cond_broadcast(&l->cv);
            pthread_mutex_unlock(&l->mu);
            int n = snprintf(buf, max, "event: done\ndata: {}\n\n");
            return n > 0 && (size_t)n < max ? n : MHD_CONTENT_READER_END_WITH_ERROR;
        }
        pthread_mutex_unlock(&l->mu);
    }
    int n = snprintf(buf, max, ": ping\n\n");
    return n > 0 && (size_t)n < max ? n : MHD_CONTENT_READER_END_WITH_ERROR;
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

/* The row a reconnection resumes from: Last-Event-ID (the browser's own reconnect), else "?from=", else 0. */
static size_t resume_from(struct MHD_Connection *c)
{
    const char *v = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Last-Event-ID");
    if (!v)
        v = MHD_lookup_connection_value(c, MHD_GET_ARGUMENT_KIND, "from");
    long long n;
    if (!v || dp_num_parse_integer(v, strlen(v), &n) != DP_NUM_OK || n < 0)
        return 0;
    return (size_t)n;
}

/* Under mu with the seat and tab checked: the stream of the seat from row `from` (clamped to what exists). */
static enum MHD_Result open_stream(dp_live_t *l, struct MHD_Connection *c, size_t from)
{
    stream_t *s = calloc(1, sizeof *s);
    if (!s) {
        pthread_mutex_unlock(&l->mu);
        return send_text(c, 1, MHD_HTTP_SERVICE_UNAVAILABLE, "out of memory\n");
    }
    s->l = l;
    s->gen = ++l->gen;
    if (s->gen == 0)
        s->gen = ++l->gen;
    s->cursor = from < l->n_rows ? from : l->n_rows;
    l->stream_gen = s->gen; /* a newer stream of the same tab replaces the old one (a reload, a reconnect) */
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
    common_headers(resp, 1);
    MHD_add_response_header(resp, "Content-Type", "text/event-stream");
    enum MHD_Result ret = MHD_queue_response(c, MHD_HTTP_OK, resp);
    MHD_destroy_response(resp);
    return ret;
}

/* ---- requests ----------------------------------------------------------------------------------------- */

static enum MHD_Result count_host(void *cls, enum MHD_ValueKind kind, const char *key, const char *value)
{
    (void)kind;
    (void)value;
    if (!strcasecmp(key, MHD_HTTP_HEADER_HOST))
        ++*(int *)cls;
    return MHD_YES;
}

/*
 * The server answers only to its own names (the bound address, this machine's names: a page of
 * another site cannot reach it by DNS rebinding), given once: two Host headers are refused, as a
 * proxy in front might have read the other one.
 */
static int host_check(const dp_live_t *l, struct MHD_Connection *c)
{
    int n = 0;
    MHD_get_connection_values(c, MHD_HEADER_KIND, count_host, &n);
    if (n != 1)
        return n == 0 ? MHD_HTTP_FORBIDDEN : MHD_HTTP_BAD_REQUEST;
    const char *h = MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_HOST);
    for (size_t i = 0; h && i < l->n_hosts; ++i)
        if (!strcasecmp(h, l->host_ok[i]))
            return 0;
    return MHD_HTTP_FORBIDDEN;
}

/*
 * A request of the page itself: Origin, when sent, is this server's own; Sec-Fetch-Site, when sent, is
 * "same-origin". Strict: one of the two must be there. Browsers send Origin with every POST and
 * Sec-Fetch-Site with every request to a loopback address, so a cross-origin page (another port of
 * 127.0.0.1 included, which SameSite counts as the same site) is refused whatever it tries.
 */
static int same_origin(struct MHD_Connection *c, int strict)
{
    const char *o = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Origin");
    const char *sfs = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Sec-Fetch-Site");
    const char *h = MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_HOST);
    if (sfs && strcmp(sfs, "same-origin") != 0)
        return 0;
    if (o)
        return h && !strncmp(o, "http://", 7) && !strcasecmp(o + 7, h);
    return sfs != NULL || !strict;
}

/*
 * "0", "1", "0.9", ...: a plain decimal in [0, 1]; optionally a space and the person's push, degrees in
 * (-360, 360), counter-clockwise from the workspace's +x (issue #23: felt through the skin with teacher.push).
 */
static int parse_grasp(const char *s, size_t n, double *g, int *pushing, double *push_deg)
{
    while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r'))
        --n;
    const char *sp = memchr(s, ' ', n);
    const size_t gn = sp ? (size_t)(sp - s) : n;
    *pushing = 0;
    *push_deg = 0.0;
    if (sp) {
        const size_t pn = n - gn - 1;
        if (pn == 0 || dp_num_parse_double(sp + 1, pn, push_deg) != DP_NUM_OK || !(*push_deg > -360.0) ||
            !(*push_deg < 360.0))
            return -1;
        *pushing = 1;
    }
    return gn > 0 && dp_num_parse_double(s, gn, g) == DP_NUM_OK && *g >= 0.0 && *g <= 1.0 ? 0 : -1;
}

/* POST /grasp: the person's grasp, confirmed; it lasts DP_LIVE_GRASP_HOLD_S unless confirmed again. */
static enum MHD_Result post_grasp(dp_live_t *l, struct MHD_Connection *c, const upload_t *u)
{
    if (u->too_big)
        return send_text(c, u->keep, MHD_HTTP_CONTENT_TOO_LARGE, "body too large\n");
    double g, push_deg;
    int pushing;
    if (parse_grasp(u->body, u->len, &g, &pushing, &push_deg) != 0)
        return send_text(c, u->keep, MHD_HTTP_BAD_REQUEST,
                         "a grasp is a number in [0, 1], optionally a space and a push direction in degrees\n");
    const char *tab = tab_of(c);
    pthread_mutex_lock(&l->mu);
    int ok = has_seat(l, c) && l->stream_gen != 0 && tab && !strcmp(tab, l->tab);
    long k = l->next_k;
    int changed = ok && l->grasp != g; /* a new value, or a grasp the run had let go (the hold passed) */
    if (ok) {
        l->grasp = g;
        l->grasp_t = now_s();
        l->pushing = pushing;
        l->push_deg = push_deg;
    }
    pthread_mutex_unlock(&l->mu);
    if (!ok)
        return send_text(c, u->keep, MHD_HTTP_FORBIDDEN, "not the teacher's page (take the seat first)\n");
    char reply[64];
    snprintf(reply, sizeof reply, "{\"k\":%ld,\"changed\":%d}", k, changed);
    return send_json(c, u->keep, MHD_HTTP_OK, reply, NULL);
}

/*
 * POST /seat?tab=T: the person asks to teach (a button, or their first key press on the page). Free
 * seat: theirs, with a new cookie. Their own seat: this tab's, unless another tab of theirs streams
 * ("tab"). Someone else's: "taken". With &resume=1 (a reloaded page) a free seat is not taken: only
 * an act of the person takes one.
 */
static enum MHD_Result post_seat(dp_live_t *l, struct MHD_Connection *c, const upload_t *u)
{
    const char *tab = tab_of(c);
    if (!tab)
        return send_text(c, u->keep, MHD_HTTP_BAD_REQUEST, "a seat is asked with ?tab=ID\n");
    int resume = MHD_lookup_connection_value(c, MHD_GET_ARGUMENT_KIND, "resume") != NULL;
    char cookie[128];
    pthread_mutex_lock(&l->mu);
    double now = now_s();
    if (has_seat(l, c)) {
        if (l->stream_gen != 0 && strcmp(l->tab, tab) != 0) {
            pthread_mutex_unlock(&l->mu);
            return send_json(c, 1, MHD_HTTP_CONFLICT, "{\"seat\":\"tab\"}", NULL);
        }
        snprintf(l->tab, sizeof l->tab, "%s", tab);
        l->seat_until = now + l->def.grace;
        pthread_mutex_unlock(&l->mu);
        return send_json(c, 1, MHD_HTTP_OK, "{\"seat\":\"yours\"}", NULL);
    }
    int taken = seat_taken(l, now);
    if (resume || taken) {
        pthread_mutex_unlock(&l->mu);
        return send_json(c, 0, MHD_HTTP_CONFLICT, taken ? "{\"seat\":\"taken\"}" : "{\"seat\":\"free\"}", NULL);
    }
    if (new_token(l->token) != 0) {
        pthread_mutex_unlock(&l->mu);
        return send_text(c, 0, MHD_HTTP_INTERNAL_SERVER_ERROR, "no random token\n");
    }
    l->seat = 1;
    snprintf(l->tab, sizeof l->tab, "%s", tab);
    l->stream_gen = 0; /* an older seat's stream, if any, ends */
    l->grasp = 0.0;
    l->seat_until = now + l->def.grace;
    pthread_cond_broadcast(&l->cv);
    snprintf(cookie, sizeof cookie, COOKIE_NAME "=%s; Path=/; HttpOnly; SameSite=Strict", l->token);
    pthread_mutex_unlock(&l->mu);
    return send_json(c, 1, MHD_HTTP_OK, "{\"seat\":\"yours\"}", cookie);
}

/* GET /events?tab=T: the seat's stream, for the seat's tab only (another tab of the same browser: 409). */
static enum MHD_Result get_events(dp_live_t *l, struct MHD_Connection *c, const upload_t *u)
{
    const char *tab = tab_of(c);
    pthread_mutex_lock(&l->mu);
    if (!has_seat(l, c)) {
        pthread_mutex_unlock(&l->mu);
        return send_text(c, u->keep, MHD_HTTP_FORBIDDEN, "not the teacher (take the seat first)\n");
    }
    if (!tab || strcmp(tab, l->tab) != 0) {
        pthread_mutex_unlock(&l->mu);
        return send_text(c, 1, MHD_HTTP_CONFLICT, "the run is taught from another tab\n");
    }
    return open_stream(l, c, resume_from(c)); /* unlocks */
}

static enum MHD_Result on_request(void *cls, struct MHD_Connection *c, const char *url, const char *method,
                                  const char *version, const char *upload_data, size_t *upload_data_size,
                                  void **con_cls)
{
    (void)version;
    dp_live_t *l = cls;
    int is_get = !strcmp(method, "GET") || !strcmp(method, "HEAD");
    int is_post = !strcmp(method, "POST");
    int is_action = is_post && (!strcmp(url, "/grasp") || !strcmp(url, "/seat"));
    upload_t *u = *con_cls;
    if (!u) { /* the headers are in: everything but the body is checked here, before any of it is read */
        if (!(u = calloc(1, sizeof *u)))
            return MHD_NO;
        *con_cls = u;
        /* The teacher's page keeps its connections; another origin of theirs (it has their cookie) does not. */
        pthread_mutex_lock(&l->mu);
        u->keep = has_seat(l, c) && same_origin(c, 0);
        pthread_mutex_unlock(&l->mu);
        int bad = host_check(l, c);
        if (bad)
            return send_text(c, 0, (unsigned)bad, bad == MHD_HTTP_BAD_REQUEST ? "one Host header\n" : "wrong Host\n");
        /* Bodies are a few bytes with a Content-Length: no chunk sizes or codings to decode (and wait on). */
        if (MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_TRANSFER_ENCODING))
            return send_text(c, 0, MHD_HTTP_LENGTH_REQUIRED, "send a Content-Length, no Transfer-Encoding\n");
        if (!is_get && !is_action)
            return send_text(c, 0, is_post ? MHD_HTTP_NOT_FOUND : MHD_HTTP_METHOD_NOT_ALLOWED, "not here\n");
        if (is_action) {
            if (!same_origin(c, 1))
                return send_text(c, 0, MHD_HTTP_FORBIDDEN, "not from this server's page (Origin)\n");
            const char *cl = MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_CONTENT_LENGTH);
            if (cl && (strlen(cl) > 6 || atol(cl) > DP_LIVE_MAX_BODY))
                return send_text(c, 0, MHD_HTTP_CONTENT_TOO_LARGE, "body too large\n");
            return MHD_YES;
        }
        if (!strcmp(url, "/") || !strcmp(url, "/index.html"))
            return send_asset(c, u->keep, MHD_HTTP_OK, "/index.html"); /* never a seat: only POST /seat */
        if (!strcmp(url, "/events")) {
            if (!same_origin(c, l->loopback))
                return send_text(c, 0, MHD_HTTP_FORBIDDEN, "not from this server's page (Origin)\n");
            return get_events(l, c, u);
        }
        if (!strcmp(url, "/scene.json"))
            return send_bytes(c, u->keep, MHD_HTTP_OK, "application/json", l->scene, l->scene_len,
                              MHD_RESPMEM_PERSISTENT, NULL);
        if (dp_live_asset(url))
            return send_asset(c, u->keep, MHD_HTTP_OK, url);
        return send_text(c, u->keep, MHD_HTTP_NOT_FOUND, "not found\n");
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
    return !strcmp(url, "/grasp") ? post_grasp(l, c, u) : post_seat(l, c, u);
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

static size_t put_shape(char *b, size_t n, size_t cap, const dp_shape_def_t *sc)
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
    dp_config_map_scene(&l->cfg, &sc);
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

/* ---- the gate: every connection waits here, one thread for all, until its first request is in -------- */

static const char answer_408[] = "HTTP/1.1 408 Request Timeout\r\nConnection: close\r\nContent-Type: text/plain\r\n"
                                 "Content-Length: 28\r\n\r\nthe request came too slowly\n";
static const char answer_400[] = "HTTP/1.1 400 Bad Request\r\nConnection: close\r\nContent-Type: text/plain\r\n"
                                 "Content-Length: 24\r\n\r\nnot an HTTP/1.x request\n";
static const char answer_503[] = "HTTP/1.1 503 Service Unavailable\r\nConnection: close\r\nContent-Type: text/plain\r\n"
                                 "Content-Length: 25\r\n\r\ntoo many connections now\n";

static int same_addr(const struct sockaddr_storage *a, const struct sockaddr_storage *b)
{
    if (a->ss_family != b->ss_family)
        return 0;
    if (a->ss_family == AF_INET)
        return ((const struct sockaddr_in *)a)->sin_addr.s_addr == ((const struct sockaddr_in *)b)->sin_addr.s_addr;
    return a->ss_family == AF_INET6 &&
           !memcmp(&((const struct sockaddr_in6 *)a)->sin6_addr, &((const struct sockaddr_in6 *)b)->sin6_addr, 16);
}

/* Takes pending[i] out, oldest first order kept; closes it after the answer when close_it. */
static void gate_remove(dp_live_t *l, size_t i, const char *answer, int close_it)
{
    if (answer)
        (void)send(l->pending[i].fd, answer, strlen(answer), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (close_it)
        close(l->pending[i].fd);
    memmove(&l->pending[i], &l->pending[i + 1], (l->n_pending - i - 1) * sizeof l->pending[0]);
    --l->n_pending;
}

/* Where needle starts in b[0, n), or NULL. */
static const char *find(const char *b, size_t n, const char *needle)
{
    size_t m = strlen(needle);
    for (size_t i = 0; i + m <= n; ++i)
        if (!memcmp(b + i, needle, m))
            return b + i;
    return NULL;
}

/* The value of header `name` in the header block b[0, n) (case-insensitive name), its length in *len; NULL if absent.
 */
static const char *header_value(const char *b, size_t n, const char *name, size_t *len)
{
    size_t m = strlen(name);
    for (const char *p = b; p && p < b + n;) {
        const char *eol = find(p, (size_t)(b + n - p), "\r\n");
        if (!eol)
            return NULL;
        if ((size_t)(eol - p) > m && p[m] == ':' && !strncasecmp(p, name, m)) {
            const char *v = p + m + 1;
            while (v < eol && *v == ' ')
                ++v;
            *len = (size_t)(eol - v);
            return v;
        }
        p = eol + 2;
    }
    return NULL;
}

/*
 * What the bytes so far (n, at most cap) say: 0 wait for more; 1 hand over (the request line, headers
 * and a small declared body are in, or the request is too large or not HTTP/1.x: the HTTP library
 * answers those at once); -1 no request line at all (a TLS hello, blank lines): the gate answers 400.
 */
static int request_ready(const char *b, size_t n, size_t cap)
{
    if (n >= cap)
        return 1;
    size_t i = 0;
    while (i < n && b[i] >= 'A' && b[i] <= 'Z')
        ++i;
    if (i < n && (i == 0 || b[i] != ' '))
        return -1;
    const char *eol = find(b, n, "\r\n");
    if (eol && !find(b, (size_t)(eol - b), " HTTP/1."))
        return 1;
    const char *end = find(b, n, "\r\n\r\n");
    if (!end)
        return 0;
    size_t head = (size_t)(end - b) + 4, len;
    const char *cl = header_value(b, head, "Content-Length", &len);
    long long body;
    if (cl && dp_num_parse_integer(cl, len, &body) == DP_NUM_OK && body > 0 && body <= DP_LIVE_MAX_BODY &&
        n < head + (size_t)body)
        return 0;
    return 1;
}

/* Whether a request's header block carries the seat's cookie (for the reserve; the request itself checks again). */
static int gate_is_teacher(dp_live_t *l, const char *b, size_t n)
{
    const char *end = find(b, n, "\r\n\r\n");
    size_t len;
    const char *sfs = end ? header_value(b, (size_t)(end - b) + 4, "Sec-Fetch-Site", &len) : NULL;
    if (sfs && (len != 11 || strncmp(sfs, "same-origin", 11) != 0)) /* another page of the teacher's browser */
        return 0;
    const char *v = end ? header_value(b, (size_t)(end - b) + 4, "Cookie", &len) : NULL;
    const char *t = v ? find(v, len, COOKIE_NAME "=") : NULL;
    if (!t || (size_t)(v + len - t) < sizeof COOKIE_NAME + TOKEN_HEX)
        return 0;
    char tok[TOKEN_HEX + 1];
    memcpy(tok, t + sizeof COOKIE_NAME, TOKEN_HEX);
    tok[TOKEN_HEX] = '\0';
    pthread_mutex_lock(&l->mu);
    int yes = l->seat && token_equal(tok, l->token);
    pthread_mutex_unlock(&l->mu);
    return yes;
}

/* pending[i]'s request is in: to the HTTP library, unless the served connections are full for it. */
static void gate_pass(dp_live_t *l, size_t i, const char *b, size_t n)
{
    const union MHD_DaemonInfo *info = MHD_get_daemon_info(l->mhd, MHD_DAEMON_INFO_CURRENT_CONNECTIONS);
    unsigned now_served = info ? info->num_connections : 0;
    unsigned limit =
        gate_is_teacher(l, b, n) ? DP_LIVE_MAX_CONNECTIONS : DP_LIVE_MAX_CONNECTIONS - DP_LIVE_SEAT_RESERVE;
    if (now_served >= limit) {
        gate_remove(l, i, answer_503, 1);
        return;
    }
    pending_t p = l->pending[i];
    gate_remove(l, i, NULL, 0);
    (void)MHD_add_connection(l->mhd, p.fd, (const struct sockaddr *)&p.addr, p.addr_len); /* closes it on failure */
}

/*
 * Looks at pending[i]'s bytes so far (hup: the peer has closed its side): hands it over once its request
 * is in, answers what is no request, drops what ended half-sent; leaves it waiting otherwise.
 */
static void gate_look(dp_live_t *l, size_t i, char *peek, int hup)
{
    ssize_t r = recv(l->pending[i].fd, peek, DP_LIVE_MEMORY_LIMIT, MSG_PEEK | MSG_DONTWAIT);
    if (r < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR))
        return;
    if (r <= 0) {
        gate_remove(l, i, NULL, 1);
        return;
    }
    int ready = request_ready(peek, (size_t)r, DP_LIVE_MEMORY_LIMIT);
    if (ready < 0)
        gate_remove(l, i, answer_400, 1);
    else if (ready > 0)
        gate_pass(l, i, peek, (size_t)r);
    else if (hup) /* half a request, then the end */
        gate_remove(l, i, NULL, 1);
}

/*
 * Takes every connection waiting in the kernel's queue (a queue left full would drop the teacher's
 * connection attempt for a second), each looked at right away: a request sent with the connection
 * goes on before later arrivals can push it out.
 */
static void gate_accept(dp_live_t *l, char *peek)
{
    for (int round = 0; round < DP_LIVE_MAX_PENDING; ++round) {
        pending_t p;
        p.addr_len = sizeof p.addr;
        p.fd = accept4(l->listen_fd, (struct sockaddr *)&p.addr, &p.addr_len, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (p.fd < 0)
            return;
        p.t0 = now_s();
        /* Full: the oldest waiting connection goes, never the new one (which may be the teacher's). */
        size_t same = 0, oldest_same = l->n_pending;
        for (size_t i = 0; i < l->n_pending; ++i)
            if (same_addr(&l->pending[i].addr, &p.addr) && same++ == 0)
                oldest_same = i;
        if (same >= DP_LIVE_CLIENT_PENDING)
            gate_remove(l, oldest_same, answer_503, 1);
        else if (l->n_pending == DP_LIVE_MAX_PENDING)
            gate_remove(l, 0, answer_503, 1);
        l->pending[l->n_pending++] = p;
        gate_look(l, l->n_pending - 1, peek, 0);
    }
}

static void *gate_main(void *arg)
{
    dp_live_t *l = arg;
    struct pollfd *pf = l->pf;
    char *peek = malloc(DP_LIVE_MEMORY_LIMIT);
    while (peek) {
        pf[0] = (struct pollfd){l->wake[0], POLLIN, 0};
        pf[1] = (struct pollfd){l->listen_fd, POLLIN, 0};
        size_t np = l->n_pending;
        for (size_t i = 0; i < np; ++i)
            pf[2 + i] = (struct pollfd){l->pending[i].fd, POLLIN | POLLRDHUP, 0};
        double now = now_s(), next = now + GATE_POLL_S;
        if (np > 0 && l->pending[0].t0 + DP_LIVE_REQUEST_DEADLINE_S < next)
            next = l->pending[0].t0 + DP_LIVE_REQUEST_DEADLINE_S;
        int ms = next > now ? (int)ceil(1000.0 * (next - now)) : 0;
        if (poll(pf, 2 + np, ms) < 0 && errno != EINTR)
            break;
        if (pf[0].revents)
            break;
        for (size_t i = np; i-- > 0;) /* from the last: a removal moves only those already seen */
            if (pf[2 + i].revents)
                gate_look(l, i, peek, (pf[2 + i].revents & (POLLRDHUP | POLLHUP | POLLERR)) != 0);
        now = now_s();
        while (l->n_pending > 0 && now - l->pending[0].t0 > DP_LIVE_REQUEST_DEADLINE_S)
            gate_remove(l, 0, answer_408, 1);
        if (pf[1].revents & POLLIN)
            gate_accept(l, peek);
    }
    free(peek);
    return NULL;
}

/* ---- life cycle --------------------------------------------------------------------------------------- */

static dp_live_t *fail(dp_live_t *l, dp_error_t *err, const char *what)
{
    dp_error_set(err, "%s", what);
    dp_live_destroy(l);
    return NULL;
}

/* One accepted Host value: name:port, and name alone on port 80 (browsers leave the default port out). */
static void add_host(dp_live_t *l, const char *name, int v6)
{
    const char *o = v6 ? "[" : "", *e = v6 ? "]" : "";
    if (l->n_hosts < MAX_HOSTS)
        snprintf(l->host_ok[l->n_hosts++], sizeof l->host_ok[0], "%s%s%s:%u", o, name, e, l->port);
    if (l->port == 80 && l->n_hosts < MAX_HOSTS)
        snprintf(l->host_ok[l->n_hosts++], sizeof l->host_ok[0], "%s%s%s", o, name, e);
}

/* The names this server answers to: loopback's, the bound address, and beyond loopback this machine's. */
static void add_hosts(dp_live_t *l, int wildcard)
{
    add_host(l, "127.0.0.1", 0);
    add_host(l, "localhost", 0);
    add_host(l, "::1", 1);
    if (!wildcard && strcmp(l->def.bind, "127.0.0.1") && strcmp(l->def.bind, "::1"))
        add_host(l, l->def.bind, strchr(l->def.bind, ':') != NULL);
    if (l->loopback)
        return;
    char name[256];
    if (gethostname(name, sizeof name) == 0) {
        name[sizeof name - 1] = '\0';
        add_host(l, name, 0);
    }
    struct ifaddrs *ifs = NULL;
    if (!wildcard || getifaddrs(&ifs) != 0)
        return;
    for (struct ifaddrs *i = ifs; i; i = i->ifa_next) {
        char a[INET6_ADDRSTRLEN];
        if (!i->ifa_addr)
            continue;
        if (i->ifa_addr->sa_family == AF_INET &&
            inet_ntop(AF_INET, &((struct sockaddr_in *)i->ifa_addr)->sin_addr, a, sizeof a))
            add_host(l, a, 0);
        else if (i->ifa_addr->sa_family == AF_INET6 &&
                 inet_ntop(AF_INET6, &((struct sockaddr_in6 *)i->ifa_addr)->sin6_addr, a, sizeof a))
            add_host(l, a, 1);
    }
    freeifaddrs(ifs);
}

/* The listening socket on d->bind: 0, or -1 with the reason in why. */
static int listen_on(dp_live_t *l, int *wildcard, char *why, size_t why_len)
{
    const dp_live_def_t *d = &l->def;
    struct sockaddr_storage ss;
    memset(&ss, 0, sizeof ss);
    struct sockaddr_in *a4 = (struct sockaddr_in *)&ss;
    struct sockaddr_in6 *a6 = (struct sockaddr_in6 *)&ss;
    socklen_t len;
    if (inet_pton(AF_INET, d->bind, &a4->sin_addr) == 1) {
        a4->sin_family = AF_INET;
        a4->sin_port = htons((uint16_t)d->port);
        l->loopback = (ntohl(a4->sin_addr.s_addr) >> 24) == 127;
        *wildcard = a4->sin_addr.s_addr == htonl(INADDR_ANY);
        len = sizeof *a4;
    } else if (inet_pton(AF_INET6, d->bind, &a6->sin6_addr) == 1) {
        a6->sin6_family = AF_INET6;
        a6->sin6_port = htons((uint16_t)d->port);
        l->loopback = IN6_IS_ADDR_LOOPBACK(&a6->sin6_addr);
        *wildcard = IN6_IS_ADDR_UNSPECIFIED(&a6->sin6_addr);
        len = sizeof *a6;
    } else {
        snprintf(why, why_len, "--bind: '%s' is not a numeric IPv4 or IPv6 address", d->bind);
        return -1;
    }
    if (!l->loopback && !d->allow_remote) {
        snprintf(why, why_len,
                 "--bind %s reaches beyond this machine: refused without --allow-remote (anyone who reaches it "
                 "can take the seat; docs/live.md)",
                 d->bind);
        return -1;
    }
    int one = 1;
    l->listen_fd = socket(ss.ss_family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (l->listen_fd < 0 || setsockopt(l->listen_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0 ||
        bind(l->listen_fd, (struct sockaddr *)&ss, len) != 0 || listen(l->listen_fd, GATE_BACKLOG) != 0) {
        snprintf(why, why_len, "cannot listen on %s port %u (%s)", d->bind, d->port, strerror(errno));
        return -1;
    }
    len = sizeof ss;
    char a[INET6_ADDRSTRLEN] = "?";
    if (getsockname(l->listen_fd, (struct sockaddr *)&ss, &len) != 0) {
        snprintf(why, why_len, "cannot listen on %s: %s", d->bind, strerror(errno));
        return -1;
    }
    int v6 = ss.ss_family == AF_INET6;
    inet_ntop(ss.ss_family, v6 ? (void *)&a6->sin6_addr : (void *)&a4->sin_addr, a, sizeof a);
    l->port = ntohs(v6 ? a6->sin6_port : a4->sin_port);
    snprintf(l->bound, sizeof l->bound, "%s%s%s:%u", v6 ? "[" : "", a, v6 ? "]" : "", l->port);
    const char *host = *wildcard ? (v6 ? "::1" : "127.0.0.1") : d->bind;
    snprintf(l->url, sizeof l->url, "http://%s%s%s:%u/", v6 ? "[" : "", host, v6 ? "]" : "", l->port);
    return 0;
}

dp_live_t *dp_live_create(const dp_live_def_t *d, const dp_config_t *cfg, dp_condition_t cond, dp_error_t *err)
{
    dp_live_t *l = calloc(1, sizeof *l);
    if (!l) {
        dp_error_set(err, "out of memory");
        return NULL;
    }
    l->def = *d;
    l->def.bind[sizeof l->def.bind - 1] = '\0';
    l->cfg = *cfg;
    l->cond = cond;
    l->listen_fd = l->wake[0] = l->wake[1] = -1;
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
        return fail(l, err, "live: speed, grace, flush_wait or idle out of range");
    if (!(l->rows = calloc((size_t)cfg->iterations, sizeof *l->rows)) || build_scene(l) != 0)
        return fail(l, err, "out of memory");
    char why[256];
    int wildcard = 0;
    if (listen_on(l, &wildcard, why, sizeof why) != 0)
        return fail(l, err, why);
    add_hosts(l, wildcard);
    if (pipe2(l->wake, O_CLOEXEC | O_NONBLOCK) != 0)
        return fail(l, err, "no pipe for the server's gate");
    unsigned flags = MHD_USE_THREAD_PER_CONNECTION | MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_POLL |
                     MHD_USE_NO_LISTEN_SOCKET | MHD_USE_ITC;
    l->mhd = MHD_start_daemon(flags, 0, NULL, NULL, on_request, l, MHD_OPTION_CONNECTION_LIMIT,
                              (unsigned)DP_LIVE_MAX_CONNECTIONS, MHD_OPTION_CONNECTION_TIMEOUT, d->idle,
                              MHD_OPTION_CONNECTION_MEMORY_LIMIT, (size_t)DP_LIVE_MEMORY_LIMIT,
                              MHD_OPTION_STRICT_FOR_CLIENT, (int)1, MHD_OPTION_NOTIFY_COMPLETED, on_completed, l,
                              MHD_OPTION_UNESCAPE_CALLBACK, keep_escapes, l, MHD_OPTION_END);
    if (!l->mhd)
        return fail(l, err, "the HTTP library (libmicrohttpd) did not start");
    if (pthread_create(&l->gate, NULL, gate_main, l) != 0)
        return fail(l, err, "no thread for the server's gate");
    l->gate_started = 1;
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

const char *dp_live_bound(const dp_live_t *l)
{
    return l->bound;
}

/* Sleeps until the monotonic time t; SIGINT or SIGTERM when one arrived first (they are blocked: taken here), else 0.
 */
static int wait_until(double t)
{
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    for (;;) {
        double left = t - now_s();
        struct timespec ts = {0, 0};
        if (left > 0.0) {
            ts.tv_sec = (time_t)left;
            ts.tv_nsec = (long)((left - (double)ts.tv_sec) * 1e9);
        }
        int sig = sigtimedwait(&set, NULL, &ts);
        if (sig == SIGINT || sig == SIGTERM)
            return sig;
        if (left <= 0.0)
            return 0;
    }
}

int dp_live_execute(dp_live_t *l, dp_run_t *r)
{
    const double step = l->cfg.period / l->def.speed;
    double next = now_s();
    for (long k = 0; k < l->cfg.iterations; ++k) {
        int sig = wait_until(next);
        if (sig)
            return sig;
        pthread_mutex_lock(&l->mu);
        /* The dead-man rule: a grasp the page stopped confirming, or whose stream is gone, is let go. */
        if (l->stream_gen == 0 || now_s() - l->grasp_t > DP_LIVE_GRASP_HOLD_S) {
            l->grasp = 0.0;
            l->pushing = 0; /* the push stops with the grasp */
        }
        double g = l->grasp;
        const int pushing = l->pushing;
        const double push_rad = l->push_deg * (3.14159265358979323846 / 180.0);
        l->next_k = k + 1;
        pthread_mutex_unlock(&l->mu);
        dp_run_set_external_us(r, g);
        dp_run_set_external_push(r, pushing, push_rad);
        const dp_trace_row_t *row = dp_run_step(r) == 0 ? dp_run_last_row(r) : NULL;
        if (!row)
            break;
        pthread_mutex_lock(&l->mu);
        l->rows[l->n_rows++] = *row;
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
    if (l->gate_started) {
        (void)!write(l->wake[1], "x", 1);
        pthread_join(l->gate, NULL);
    }
    for (size_t i = 0; i < l->n_pending; ++i)
        close(l->pending[i].fd);
    if (l->mhd)
        MHD_stop_daemon(l->mhd);
    if (l->listen_fd >= 0)
        close(l->listen_fd);
    for (int i = 0; i < 2; ++i)
        if (l->wake[i] >= 0)
            close(l->wake[i]);
    pthread_sigmask(SIG_SETMASK, &l->old_mask, NULL);
    pthread_cond_destroy(&l->cv);
    pthread_mutex_destroy(&l->mu);
    free(l->rows);
    free(l->scene);
    free(l);
}
