/* The live server at the protocol level: what it serves and refuses, the seat, the dead-man grasp, hostile clients. */
#include "dacpaint/live.h"

#include <CUnit/CUnit.h>
#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "../src/live/live_format.h"
#include "dacpaint/config.h"
#include "dacpaint/experiment.h"
#include "support/cu_run.h"
#include "support/run_cmd.h"
#include "support/tmpdir.h"

#define IO_TIMEOUT_S 5.0 /* every read and connect of a test client gives up after this */

static char tmpdir[256];

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void sleep_s(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR)
        ;
}

/* ---- a live run in a thread of its own --------------------------------------------------------------- */

typedef struct {
    dp_config_t cfg;
    dp_live_t *live;
    dp_run_t *run;
    pthread_t thread;
    int rc;      /* dp_live_execute's result */
    double took; /* s, wall */
    unsigned port;
} fixture_t;

static void *run_thread(void *arg)
{
    fixture_t *f = arg;
    double t0 = now_s();
    f->rc = dp_live_execute(f->live, f->run);
    f->took = now_s() - t0;
    return NULL;
}

/*
 * A run of n iterations at speed, its seat kept grace s after a disconnect, on bind:port; started. 0 or -1.
 * push: the run of a pushing teacher (teacher.push, reactive.response: correct), which feels the grasp and its
 * push through the forearm skin.
 */
static int start_on(fixture_t *f, long n, double speed, double grace, const char *bind, unsigned port, int push)
{
    memset(f, 0, sizeof *f);
    dp_config_default(&f->cfg);
    f->cfg.iterations = n;
    f->cfg.runs = 1;
    f->cfg.push = push != 0;
    f->cfg.response_correct = push != 0;
    dp_live_def_t d;
    dp_live_def_default(&d);
    d.speed = speed;
    d.grace = grace;
    d.flush_wait = 0.5;
    snprintf(d.bind, sizeof d.bind, "%s", bind);
    d.port = port;
    dp_error_t err;
    f->run = dp_run_create(&f->cfg, DP_COND_ADAPTIVE, 1, &err);
    f->live = f->run ? dp_live_create(&d, &f->cfg, DP_COND_ADAPTIVE, &err) : NULL;
    if (!f->live) {
        fprintf(stderr, "test_live: %s\n", err.message);
        dp_run_destroy(f->run);
        return -1;
    }
    f->port = dp_live_port(f->live);
    return pthread_create(&f->thread, NULL, run_thread, f) == 0 ? 0 : -1;
}

static int start(fixture_t *f, long n, double speed, double grace)
{
    return start_on(f, n, speed, grace, "127.0.0.1", 0, 0);
}

static void finish(fixture_t *f)
{
    pthread_join(f->thread, NULL);
    dp_live_destroy(f->live);
    dp_run_destroy(f->run);
}

/* Ends the run now, as Ctrl-C would (SIGTERM to its thread, which waits for it), for a test done with it. */
static void stop_early(fixture_t *f)
{
    pthread_kill(f->thread, SIGTERM);
    pthread_join(f->thread, NULL);
    dp_live_destroy(f->live);
    dp_run_destroy(f->run);
}

/* ---- a small HTTP client: raw bytes, so that the tests can send what a browser would not -------------- */

/* A connection to ip:port (numeric IPv4), its reads and writes bounded by IO_TIMEOUT_S; -1 when refused. */
static int connect_at(const char *ip, unsigned port)
{
    int s = socket(AF_INET, SOCK_STREAM, 0);
    if (s < 0)
        return -1;
    struct timeval tv = {(time_t)IO_TIMEOUT_S, 0};
    setsockopt(s, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    setsockopt(s, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons((uint16_t)port);
    if (inet_pton(AF_INET, ip, &a.sin_addr) != 1 || connect(s, (struct sockaddr *)&a, sizeof a) != 0) {
        close(s);
        return -1;
    }
    return s;
}

static int connect_to(unsigned port)
{
    return connect_at("127.0.0.1", port);
}

static int send_all(int s, const char *buf, size_t n)
{
    while (n > 0) {
        ssize_t w = send(s, buf, n, MSG_NOSIGNAL);
        if (w <= 0)
            return -1;
        buf += w;
        n -= (size_t)w;
    }
    return 0;
}

/* Reads until the peer closes, cap - 1 bytes, or the timeout; NUL-terminated; the length. */
static size_t read_all(int s, char *buf, size_t cap)
{
    size_t n = 0;
    double end = now_s() + IO_TIMEOUT_S;
    while (n + 1 < cap && now_s() < end) {
        ssize_t r = recv(s, buf + n, cap - 1 - n, 0);
        if (r <= 0)
            break;
        n += (size_t)r;
    }
    buf[n] = '\0';
    return n;
}

/* Reads until needle appears (or the timeout, or cap); 1 when it did. */
static int read_until(int s, char *buf, size_t cap, const char *needle)
{
    size_t n = 0;
    double end = now_s() + IO_TIMEOUT_S;
    buf[0] = '\0';
    while (n + 1 < cap && now_s() < end) {
        ssize_t r = recv(s, buf + n, cap - 1 - n, 0);
        if (r <= 0)
            break;
        n += (size_t)r;
        buf[n] = '\0';
        if (strstr(buf, needle))
            return 1;
    }
    return strstr(buf, needle) != NULL;
}

/* One request, the whole response; the status code (0 when none came). */
static int request(unsigned port, const char *req, size_t len, char *resp, size_t cap)
{
    int s = connect_to(port);
    if (s < 0)
        return 0;
    resp[0] = '\0';
    if (send_all(s, req, len) == 0)
        read_all(s, resp, cap);
    else /* the server may answer and close before a too large request is all sent */
        read_all(s, resp, cap);
    close(s);
    int code = 0;
    return sscanf(resp, "HTTP/1.%*d %d", &code) == 1 ? code : 0;
}

static int get(unsigned port, const char *path, const char *cookie, char *resp, size_t cap)
{
    char req[1024];
    int n = snprintf(req, sizeof req, "GET %s HTTP/1.1\r\nHost: 127.0.0.1:%u\r\n%s%s%sConnection: close\r\n\r\n", path,
                     port, cookie ? "Cookie: " : "", cookie ? cookie : "", cookie ? "\r\n" : "");
    return request(port, req, (size_t)n, resp, cap);
}

/*
 * POST target with body; origin: NULL for this server's own Origin header, "" for none, else the
 * whole header line(s) to send instead ("Origin: http://evil.example\r\n"). The status.
 */
static int post(unsigned port, const char *target, const char *cookie, const char *origin, const char *body, char *resp,
                size_t cap)
{
    char req[1400], org[256];
    if (!origin)
        snprintf(org, sizeof org, "Origin: http://127.0.0.1:%u\r\n", port);
    else
        snprintf(org, sizeof org, "%s", origin);
    int n = snprintf(req, sizeof req,
                     "POST %s HTTP/1.1\r\nHost: 127.0.0.1:%u\r\n%s%s%s%sContent-Type: text/plain\r\n"
                     "Content-Length: %zu\r\nConnection: close\r\n\r\n%s",
                     target, port, org, cookie ? "Cookie: " : "", cookie ? cookie : "", cookie ? "\r\n" : "",
                     strlen(body), body);
    return request(port, req, (size_t)n, resp, cap);
}

static int post_grasp(unsigned port, const char *cookie, const char *tab, const char *body, char *resp, size_t cap)
{
    char target[96];
    snprintf(target, sizeof target, "/grasp?tab=%s", tab);
    return post(port, target, cookie, NULL, body, resp, cap);
}

/* "dp_teacher=..." from a response's Set-Cookie, into out; 0 or -1. */
static int cookie_of(const char *resp, char *out, size_t cap)
{
    const char *c = strstr(resp, "Set-Cookie: ");
    if (!c)
        return -1;
    c += 12;
    size_t n = strcspn(c, ";\r\n");
    if (n + 1 > cap)
        return -1;
    memcpy(out, c, n);
    out[n] = '\0';
    return 0;
}

/* The person's act: POST /seat from the page's origin; the status, the new cookie into cookie on 200. */
static int take_seat(unsigned port, const char *tab, const char *cookie_in, char *cookie, size_t cap)
{
    char target[96], r[4096];
    snprintf(target, sizeof target, "/seat?tab=%s", tab);
    int code = post(port, target, cookie_in, NULL, "", r, sizeof r);
    if (code == 200 && cookie && cookie_of(r, cookie, cap) != 0 && cookie_in)
        snprintf(cookie, cap, "%s", cookie_in);
    return code;
}

/* Opens GET target (the event stream) with the cookie and extra header lines; the socket, -1 when refused. */
static int open_stream_ex(unsigned port, const char *target, const char *cookie, const char *extra, char *buf,
                          size_t cap)
{
    int s = connect_to(port);
    if (s < 0)
        return -1;
    char req[768];
    int n = snprintf(req, sizeof req, "GET %s HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nCookie: %s\r\n%s\r\n", target, port,
                     cookie, extra);
    if (send_all(s, req, (size_t)n) != 0 || !read_until(s, buf, cap, "event: hello") ||
        strncmp(buf, "HTTP/1.1 200", 12) != 0) {
        close(s);
        return -1;
    }
    return s;
}

/* The seat's stream as the page opens it (same origin: Sec-Fetch-Site as a browser sends it to loopback). */
static int open_stream(unsigned port, const char *cookie, const char *tab, char *buf, size_t cap)
{
    char target[96];
    snprintf(target, sizeof target, "/events?tab=%s", tab);
    return open_stream_ex(port, target, cookie, "Sec-Fetch-Site: same-origin\r\n", buf, cap);
}

/* A fresh seat and its stream on tab "A": the cookie into cookie, the stream's socket (CU fatal on failure). */
static int teacher(unsigned port, char *cookie, size_t cap, char *ev, size_t ev_cap)
{
    CU_ASSERT_FATAL(take_seat(port, "A", NULL, cookie, cap) == 200);
    int s = open_stream(port, cookie, "A", ev, ev_cap);
    CU_ASSERT_FATAL(s >= 0);
    return s;
}

/* ---- a page's event stream read in a thread: every row's US and when it arrived ------------------------ */

#define READER_MAX 4000 /* rows: every stream read in this suite ends before */

typedef struct {
    int s;
    pthread_t thread;
    char *buf; /* everything received */
    size_t n, parsed;
    pthread_mutex_t mu;
    long n_rows;             /* rows seen: k = 0 .. n_rows - 1 when the stream started at row 0 */
    long first_k;            /* the first row's k */
    double us[READER_MAX];   /* by k */
    double dir[READER_MAX];  /* by k: the direction the robot decoded (rad), NAN when the row carries none */
    double seen[READER_MAX]; /* monotonic s when row k arrived */
    int closed;
} reader_t;

static void reader_parse(reader_t *r, double t)
{
    for (;;) {
        char *d = strstr(r->buf + r->parsed, "data: [");
        char *end = d ? strstr(d, "]\n\n") : NULL;
        if (!end)
            return;
        char *q = d + 7;
        while (q < end && *q == '[') {
            long k;
            double us;
            if (sscanf(q, "[%ld,%*[^,],%*[^,],%*[^,],%*[^,],%lf", &k, &us) == 2 && k >= 0 && k < READER_MAX) {
                /* the direction, when the row has one, is its 14th field (docs/live.md) */
                const char *row_end = strchr(q, ']'), *field = q;
                int commas = 0;
                for (const char *c = q; row_end && c < row_end; ++c)
                    if (*c == ',' && ++commas == 13)
                        field = c + 1;
                const double dir = commas == 13 ? strtod(field, NULL) : NAN;
                pthread_mutex_lock(&r->mu);
                if (r->n_rows == 0)
                    r->first_k = k;
                r->us[k] = us;
                r->dir[k] = dir;
                r->seen[k] = t;
                r->n_rows = k + 1;
                pthread_mutex_unlock(&r->mu);
            }
            q = strchr(q, ']');
            if (!q)
                return;
            q += q[1] == ',' ? 2 : 1;
        }
        r->parsed = (size_t)(end - r->buf) + 3;
    }
}

static void *reader_main(void *arg)
{
    reader_t *r = arg;
    for (;;) {
        if (r->n + 4096 >= (8u << 20))
            break;
        ssize_t got = recv(r->s, r->buf + r->n, 4096, 0);
        if (got <= 0 && !(got < 0 && (errno == EAGAIN || errno == EINTR)))
            break;
        if (got > 0) {
            r->n += (size_t)got;
            r->buf[r->n] = '\0';
            reader_parse(r, now_s());
        }
    }
    pthread_mutex_lock(&r->mu);
    r->closed = 1;
    pthread_mutex_unlock(&r->mu);
    return NULL;
}

static void reader_start(reader_t *r, int s)
{
    memset(r, 0, sizeof *r);
    r->s = s;
    r->buf = malloc(8u << 20);
    CU_ASSERT_FATAL(r->buf != NULL);
    r->buf[0] = '\0';
    pthread_mutex_init(&r->mu, NULL);
    CU_ASSERT_FATAL(pthread_create(&r->thread, NULL, reader_main, r) == 0);
}

/* Waits (at most timeout s) until row k has arrived; its arrival time, or -1. */
static double reader_wait(reader_t *r, long k, double timeout)
{
    double end = now_s() + timeout;
    for (;;) {
        pthread_mutex_lock(&r->mu);
        double t = r->n_rows > k ? r->seen[k] : -1.0;
        int closed = r->closed;
        pthread_mutex_unlock(&r->mu);
        if (t >= 0.0 || closed || now_s() > end)
            return t;
        sleep_s(0.002);
    }
}

static void reader_stop(reader_t *r)
{
    shutdown(r->s, SHUT_RDWR);
    pthread_join(r->thread, NULL);
    close(r->s);
    free(r->buf);
    pthread_mutex_destroy(&r->mu);
}

/* ---- a kept-alive connection, as a browser keeps one for its grasps ----------------------------------- */

typedef struct {
    unsigned port;
    int s;
    int reconnects;
    char cookie[128];
} keepalive_t;

/* Reads one response (headers, then Content-Length bytes of body) into buf; 0, or -1 when it did not come whole. */
static int read_response(int s, char *buf, size_t cap)
{
    size_t n = 0;
    double end = now_s() + IO_TIMEOUT_S;
    buf[0] = '\0';
    while (n + 1 < cap && now_s() < end) {
        char *h = strstr(buf, "\r\n\r\n");
        if (h) {
            const char *cl = strstr(buf, "Content-Length: ");
            size_t want = (size_t)(h - buf) + 4 + (cl && cl < h ? (size_t)atol(cl + 16) : 0);
            if (n >= want)
                return 0;
        }
        ssize_t r = recv(s, buf + n, cap - 1 - n, 0);
        if (r <= 0)
            return -1;
        n += (size_t)r;
        buf[n] = '\0';
    }
    return -1;
}

/* One POST /grasp?tab=A on the kept connection (reopened when the server closed it); status, "k" into *k. */
static int ka_grasp(keepalive_t *c, const char *g, long *k)
{
    char req[512], buf[2048];
    int n = snprintf(req, sizeof req,
                     "POST /grasp?tab=A HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nOrigin: http://127.0.0.1:%u\r\n"
                     "Cookie: %s\r\nContent-Length: %zu\r\n\r\n%s",
                     c->port, c->port, c->cookie, strlen(g), g);
    for (int attempt = 0; attempt < 2; ++attempt) {
        if (c->s < 0) {
            c->s = connect_to(c->port);
            ++c->reconnects;
        }
        if (c->s >= 0 && send_all(c->s, req, (size_t)n) == 0 && read_response(c->s, buf, sizeof buf) == 0) {
            int code = 0;
            const char *j = strstr(buf, "{\"k\":");
            if (k)
                *k = j ? atol(j + 5) : -1;
            if (sscanf(buf, "HTTP/1.1 %d", &code) != 1 || strstr(buf, "Connection: close")) {
                close(c->s);
                c->s = -1;
            }
            return code;
        }
        if (c->s >= 0)
            close(c->s);
        c->s = -1;
    }
    return 0;
}

static char resp[1 << 17];

/* ---- the tests ---------------------------------------------------------------------------------------- */

/* Only the embedded paths exist: no file of the disk, whatever the path says. */
static void test_paths(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 400, 4.0, 0.2) == 0);
    CU_ASSERT_EQUAL(get(f.port, "/", NULL, resp, sizeof resp), 200);
    CU_ASSERT(strstr(resp, "Content-Type: text/html") != NULL);
    CU_ASSERT(strstr(resp, "<canvas id=\"table\"") != NULL);
    CU_ASSERT(strstr(resp, "X-Content-Type-Options: nosniff") != NULL);
    CU_ASSERT(strstr(resp, "Content-Security-Policy: default-src 'none'") != NULL);
    CU_ASSERT_EQUAL(get(f.port, "/app.js", NULL, resp, sizeof resp), 200);
    CU_ASSERT(strstr(resp, "window.dacpaint") != NULL);
    CU_ASSERT_EQUAL(get(f.port, "/style.css", NULL, resp, sizeof resp), 200);
    CU_ASSERT_EQUAL(get(f.port, "/scene.json", NULL, resp, sizeof resp), 200);
    CU_ASSERT(strstr(resp, "\"iterations\":400") != NULL);
    const char *bad[] = {"/../../../../etc/passwd",
                         "/%2e%2e/%2e%2e/etc/passwd",
                         "/..%2f..%2fetc%2fpasswd",
                         "//etc/passwd",
                         "/etc/passwd",
                         "/src/live/page/app.js",
                         "/app.js/",
                         "/app.js%00.html",
                         "/index.html/..",
                         "/nope",
                         "/events/../app.js",
                         "/scene.json.bak"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        int code = get(f.port, bad[i], NULL, resp, sizeof resp);
        CU_ASSERT(code == 404 || code == 400);
        CU_ASSERT(strstr(resp, "root:") == NULL);
        if (code != 404 && code != 400)
            fprintf(stderr, "%s -> %d\n", bad[i], code);
    }
    const char put[] = "PUT /index.html HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\nConnection: close\r\n\r\n";
    char req[256];
    snprintf(req, sizeof req, "DELETE / HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nConnection: close\r\n\r\n", f.port);
    CU_ASSERT_EQUAL(request(f.port, req, strlen(req), resp, sizeof resp), 405);
    CU_ASSERT(request(f.port, put, sizeof put - 1, resp, sizeof resp) >= 400);
    stop_early(&f);
    CU_ASSERT_EQUAL(f.rc, SIGTERM);
}

/* The server answers only to its own names (DNS rebinding), one Host header; the default port may be left out. */
static void test_host(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 400, 4.0, 0.2) == 0);
    const char evil[] = "GET / HTTP/1.1\r\nHost: evil.example:80\r\nConnection: close\r\n\r\n";
    CU_ASSERT_EQUAL(request(f.port, evil, sizeof evil - 1, resp, sizeof resp), 403);
    const char none[] = "GET / HTTP/1.0\r\n\r\n";
    CU_ASSERT_EQUAL(request(f.port, none, sizeof none - 1, resp, sizeof resp), 403);
    char req[512];
    snprintf(req, sizeof req, "GET /app.js HTTP/1.1\r\nHost: localhost:%u\r\nConnection: close\r\n\r\n", f.port);
    CU_ASSERT_EQUAL(request(f.port, req, strlen(req), resp, sizeof resp), 200);
    /* two Host headers: refused, whichever comes first */
    snprintf(req, sizeof req,
             "GET /app.js HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nHost: evil.example\r\nConnection: close\r\n\r\n", f.port);
    CU_ASSERT_EQUAL(request(f.port, req, strlen(req), resp, sizeof resp), 400);
    snprintf(req, sizeof req,
             "GET /app.js HTTP/1.1\r\nHost: evil.example\r\nHost: 127.0.0.1:%u\r\nConnection: close\r\n\r\n", f.port);
    CU_ASSERT_EQUAL(request(f.port, req, strlen(req), resp, sizeof resp), 400);
    stop_early(&f);

    /* Port 80 (on a loopback address of its own, free of other servers): browsers send Host without ":80". */
    const char *ip = "127.0.80.1";
    int started = start_on(&f, 100, 4.0, 0.2, ip, 80, 0) == 0;
    if (!started)
        CU_FAIL("port 80 on 127.0.80.1: cannot listen (this test needs root or ip_unprivileged_port_start <= 80)");
    if (started) {
        const char *hosts[] = {"127.0.80.1", "127.0.80.1:80", "localhost", "127.0.0.1"};
        for (size_t i = 0; i < 4; ++i) {
            int s = connect_at(ip, 80);
            CU_ASSERT_FATAL(s >= 0);
            int n =
                snprintf(req, sizeof req, "GET /app.js HTTP/1.1\r\nHost: %s\r\nConnection: close\r\n\r\n", hosts[i]);
            send_all(s, req, (size_t)n);
            read_all(s, resp, sizeof resp);
            close(s);
            CU_ASSERT(!strncmp(resp, "HTTP/1.1 200", 12));
        }
        stop_early(&f);
    }
}

/*
 * The seat is taken by the person's act only (POST /seat from the page's own origin), never by a GET;
 * a cross-origin page (another port of 127.0.0.1: the same site for SameSite) can neither take it nor
 * open the stream, even with the teacher's cookie sent along.
 */
static void test_seat_same_origin(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 600, 4.0, 0.3) == 0);
    char a[128], target[64];
    for (int i = 0; i < 3; ++i) { /* a GET never gives a seat */
        CU_ASSERT_EQUAL(get(f.port, "/", NULL, resp, sizeof resp), 200);
        CU_ASSERT(strstr(resp, "Set-Cookie") == NULL);
    }
    snprintf(target, sizeof target, "/seat?tab=A");
    CU_ASSERT_EQUAL(post(f.port, target, NULL, "", "", resp, sizeof resp), 403); /* neither Origin nor Sec-Fetch-Site */
    CU_ASSERT_EQUAL(post(f.port, target, NULL, "Origin: http://127.0.0.1:1\r\n", "", resp, sizeof resp), 403);
    CU_ASSERT_EQUAL(post(f.port, target, NULL, "Origin: null\r\n", "", resp, sizeof resp), 403);
    CU_ASSERT_EQUAL(post(f.port, target, NULL, "Sec-Fetch-Site: same-site\r\n", "", resp, sizeof resp), 403);
    char org[128];
    snprintf(org, sizeof org, "Origin: http://127.0.0.1:%u\r\nSec-Fetch-Site: cross-site\r\n", f.port);
    CU_ASSERT_EQUAL(post(f.port, target, NULL, org, "", resp, sizeof resp), 403);
    CU_ASSERT_EQUAL(post(f.port, "/seat", NULL, NULL, "", resp, sizeof resp), 400); /* no tab */
    /* a reloaded page resumes a seat it has, and takes no free one */
    CU_ASSERT_EQUAL(post(f.port, "/seat?tab=A&resume=1", NULL, NULL, "", resp, sizeof resp), 409);
    CU_ASSERT(strstr(resp, "{\"seat\":\"free\"}") != NULL && strstr(resp, "Set-Cookie") == NULL);
    /* the act: the seat, and a cookie for this server only */
    CU_ASSERT_EQUAL(post(f.port, target, NULL, NULL, "", resp, sizeof resp), 200);
    CU_ASSERT_FATAL(cookie_of(resp, a, sizeof a) == 0);
    CU_ASSERT(strstr(resp, "HttpOnly; SameSite=Strict") != NULL);
    CU_ASSERT_EQUAL(take_seat(f.port, "A", a, NULL, 0), 200);
    CU_ASSERT_EQUAL(post(f.port, "/seat?tab=A&resume=1", a, NULL, "", resp, sizeof resp), 200);
    /* the stream: same origin only, cookie or not */
    char ev[4096];
    CU_ASSERT(open_stream_ex(f.port, "/events?tab=A", a, "", ev, sizeof ev) < 0); /* no origin information */
    CU_ASSERT(open_stream_ex(f.port, "/events?tab=A", a, "Sec-Fetch-Site: same-site\r\n", ev, sizeof ev) < 0);
    CU_ASSERT(!strncmp(ev, "HTTP/1.1 403", 12));
    CU_ASSERT(open_stream_ex(f.port, "/events?tab=A", a, "Origin: http://127.0.0.1:1\r\n", ev, sizeof ev) < 0);
    int s = open_stream(f.port, a, "A", ev, sizeof ev);
    CU_ASSERT(s >= 0);
    /* grasps: the cookie, the tab and the origin */
    CU_ASSERT_EQUAL(post(f.port, "/grasp?tab=A", a, "Origin: http://evil.example\r\n", "0.9", resp, sizeof resp), 403);
    CU_ASSERT_EQUAL(post(f.port, "/grasp?tab=A", a, "", "0.9", resp, sizeof resp), 403);
    CU_ASSERT_EQUAL(post(f.port, "/grasp?tab=B", a, NULL, "0.9", resp, sizeof resp), 403);
    CU_ASSERT_EQUAL(post_grasp(f.port, NULL, "A", "0.9", resp, sizeof resp), 403);
    CU_ASSERT_EQUAL(post_grasp(f.port, a, "A", "0.9", resp, sizeof resp), 200);
    CU_ASSERT(strstr(resp, "{\"k\":") != NULL);
    /* someone else */
    CU_ASSERT_EQUAL(post(f.port, "/seat?tab=Z", NULL, NULL, "", resp, sizeof resp), 409);
    CU_ASSERT(strstr(resp, "{\"seat\":\"taken\"}") != NULL && strstr(resp, "Set-Cookie") == NULL);
    if (s >= 0)
        close(s);
    stop_early(&f);
}

/* Requests and headers are bounded: too large is refused, and the server goes on. */
static void test_sizes(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 500, 4.0, 0.2) == 0);
    size_t big = 64 * 1024;
    char *req = malloc(big + 512);
    CU_ASSERT_FATAL(req != NULL);
    /* one header far beyond DP_LIVE_MEMORY_LIMIT */
    int n = snprintf(req, 512, "GET /app.js HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nX-Junk: ", f.port);
    memset(req + n, 'a', big);
    memcpy(req + n + big, "\r\nConnection: close\r\n\r\n", 24);
    int code = request(f.port, req, (size_t)n + big + 23, resp, sizeof resp);
    CU_ASSERT(code == 431 || code == 413 || code == 0); /* an answer that says so, or a closed connection */
    CU_ASSERT(code != 200);
    /* a very long URL */
    memcpy(req, "GET /", 5);
    memset(req + 5, 'b', big);
    n = snprintf(req + 5 + big, 512, " HTTP/1.1\r\nHost: 127.0.0.1:%u\r\n\r\n", f.port);
    code = request(f.port, req, 5 + big + (size_t)n, resp, sizeof resp);
    CU_ASSERT(code == 414 || code == 431 || code == 413 || code == 0);
    char cookie[128], ev[4096];
    int s = teacher(f.port, cookie, sizeof cookie, ev, sizeof ev);
    n = snprintf(req, 512,
                 "POST /grasp?tab=A HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nOrigin: http://127.0.0.1:%u\r\nCookie: %s\r\n"
                 "Content-Length: 1000000\r\n\r\n",
                 f.port, f.port, cookie);
    CU_ASSERT_EQUAL(request(f.port, req, (size_t)n, resp, sizeof resp), 413);
    /* Transfer-Encoding of any kind: refused at once, before a chunk size is read (2^64 - 1, or gzip first) */
    const char *codings[] = {"chunked\r\n\r\n10\r\n0.90000000000000\r\n0\r\n\r\n",
                             "chunked\r\n\r\nffffffffffffffff\r\n0.9", "gzip, chunked\r\n\r\n3\r\n0.9\r\n0\r\n\r\n"};
    for (int i = 0; i < 3; ++i) {
        n = snprintf(req, 1024,
                     "POST /grasp?tab=A HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nOrigin: http://127.0.0.1:%u\r\nCookie: %s\r\n"
                     "Transfer-Encoding: %s",
                     f.port, f.port, cookie, codings[i]);
        double t0 = now_s();
        CU_ASSERT_EQUAL(request(f.port, req, (size_t)n, resp, sizeof resp), 411);
        CU_ASSERT(now_s() - t0 < 1.0);
        printf("\n  Transfer-Encoding: %.*s -> %.3f s", (int)strcspn(codings[i], "\r"), codings[i], now_s() - t0);
    }
    /* bad grasps */
    CU_ASSERT_EQUAL(post_grasp(f.port, cookie, "A", "1.5", resp, sizeof resp), 400);
    CU_ASSERT_EQUAL(post_grasp(f.port, cookie, "A", "nan", resp, sizeof resp), 400);
    CU_ASSERT_EQUAL(post_grasp(f.port, cookie, "A", "", resp, sizeof resp), 400);
    CU_ASSERT_EQUAL(post_grasp(f.port, cookie, "A", "0.9", resp, sizeof resp), 200);
    /* still serving */
    CU_ASSERT_EQUAL(get(f.port, "/app.js", NULL, resp, sizeof resp), 200);
    close(s);
    free(req);
    stop_early(&f);
}

/* Junk on the wire, half requests, abrupt closes: refused or dropped at once, and the server goes on. */
static void test_junk(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 500, 4.0, 0.2) == 0);
    const char *junk[] = {"\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03",
                          "PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n",
                          "GARBAGE\r\n\r\n",
                          "GET\r\n\r\n",
                          "GET / HTTP/9.9\r\n\r\n",
                          "GET /\r\n",
                          "\r\n\r\n\r\n",
                          "GET / HTTP/1.1\r\nHost 127.0.0.1\r\n\r\n",
                          "POST /grasp HTTP/1.1\r\nContent-Length: -5\r\n\r\n"};
    for (size_t i = 0; i < sizeof junk / sizeof junk[0]; ++i) {
        double t0 = now_s();
        int code = request(f.port, junk[i], strlen(junk[i]), resp, sizeof resp);
        CU_ASSERT(code == 0 || code >= 400);
        CU_ASSERT(now_s() - t0 < 1.0); /* not kept until the request deadline */
    }
    for (int i = 0; i < 20; ++i) { /* connect and close at once, and half a request */
        int s = connect_to(f.port);
        if (s >= 0 && i % 2)
            send_all(s, "GET /app", 8);
        if (s >= 0)
            close(s);
    }
    CU_ASSERT_EQUAL(get(f.port, "/app.js", NULL, resp, sizeof resp), 200);
    stop_early(&f);
    CU_ASSERT_EQUAL(f.rc, SIGTERM);
}

/* A request that does not come whole within DP_LIVE_REQUEST_DEADLINE_S is closed, however it trickles. */
static void test_request_deadline(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 300, 2.0, 0.2) == 0);
    int s = connect_to(f.port);
    CU_ASSERT_FATAL(s >= 0);
    double t0 = now_s(), closed_at = -1.0;
    const char *drip = "GET / HTTP/1.1\r\nX-Slow: aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa";
    for (size_t i = 0; i < strlen(drip) && closed_at < 0.0; ++i) { /* a byte every 0.1 s: never idle */
        if (send(s, drip + i, 1, MSG_NOSIGNAL) != 1)
            break;
        struct pollfd pf = {s, POLLIN, 0};
        if (poll(&pf, 1, 100) == 1) {
            char b[512];
            ssize_t r = recv(s, b, sizeof b - 1, 0);
            closed_at = now_s() - t0;
            if (r > 0) {
                b[r] = '\0';
                CU_ASSERT(!strncmp(b, "HTTP/1.1 408", 12));
            }
        }
    }
    close(s);
    printf("\n  a request trickling a byte every 0.1 s: closed after %.2f s (deadline %.1f s)", closed_at,
           DP_LIVE_REQUEST_DEADLINE_S);
    CU_ASSERT(closed_at > DP_LIVE_REQUEST_DEADLINE_S - 0.05 && closed_at < DP_LIVE_REQUEST_DEADLINE_S + 0.5);
    stop_early(&f);
}

/* One teacher at a time; the seat frees itself after its page went away, and the old cookie is then refused. */
static void test_one_teacher(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 300, 4.0, 0.3) == 0);
    char a[128], b[128], ev[8192];
    int s = teacher(f.port, a, sizeof a, ev, sizeof ev);
    CU_ASSERT_EQUAL(take_seat(f.port, "Z", NULL, b, sizeof b), 409);
    CU_ASSERT_EQUAL(take_seat(f.port, "Z", "dp_teacher=00000000000000000000000000000000", b, sizeof b), 409);
    CU_ASSERT_EQUAL(post_grasp(f.port, "dp_teacher=00000000000000000000000000000000", "A", "0.9", resp, sizeof resp),
                    403);
    CU_ASSERT(open_stream(f.port, "dp_teacher=00000000000000000000000000000000", "A", ev, sizeof ev) < 0);
    /* the teacher leaves; within the grace the seat is still theirs, after it anyone's (by their act) */
    close(s);
    sleep_s(0.1);
    CU_ASSERT_EQUAL(take_seat(f.port, "Z", NULL, b, sizeof b), 409);
    sleep_s(0.4);
    CU_ASSERT_EQUAL(take_seat(f.port, "Z", NULL, b, sizeof b), 200);
    CU_ASSERT(strcmp(a, b) != 0);
    CU_ASSERT(open_stream(f.port, a, "A", ev, sizeof ev) < 0); /* the old seat is gone */
    CU_ASSERT_EQUAL(post_grasp(f.port, a, "A", "0.9", resp, sizeof resp), 403);
    stop_early(&f);
}

/* Two tabs of one browser (one cookie): the second is told so and does not take the stream from the first. */
static void test_two_tabs(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 300, 4.0, 5.0) == 0);
    char a[128], ev[1 << 15];
    int s = teacher(f.port, a, sizeof a, ev, sizeof ev);
    CU_ASSERT_EQUAL(post(f.port, "/seat?tab=B", a, NULL, "", resp, sizeof resp), 409);
    CU_ASSERT(strstr(resp, "{\"seat\":\"tab\"}") != NULL);
    CU_ASSERT(open_stream(f.port, a, "B", ev, sizeof ev) < 0);
    CU_ASSERT(!strncmp(ev, "HTTP/1.1 409", 12));
    CU_ASSERT_EQUAL(post_grasp(f.port, a, "B", "0.9", resp, sizeof resp), 403);
    /* the first tab's stream goes on */
    CU_ASSERT(read_until(s, ev, sizeof ev, "data: [[") && read_until(s, ev, sizeof ev, "data: [["));
    CU_ASSERT_EQUAL(post_grasp(f.port, a, "A", "0", resp, sizeof resp), 200);
    /* once the first tab is closed, the second may teach; the first, back, is then refused */
    close(s);
    sleep_s(0.2);
    CU_ASSERT_EQUAL(post(f.port, "/seat?tab=B", a, NULL, "", resp, sizeof resp), 200);
    int s2 = open_stream(f.port, a, "B", ev, sizeof ev);
    CU_ASSERT(s2 >= 0);
    CU_ASSERT(open_stream(f.port, a, "A", ev, sizeof ev) < 0);
    CU_ASSERT_EQUAL(post(f.port, "/seat?tab=A&resume=1", a, NULL, "", resp, sizeof resp), 409);
    if (s2 >= 0)
        close(s2);
    stop_early(&f);
}

/* A reconnection resumes: it gets the rows from the one it names (Last-Event-ID or ?from=), not the whole run. */
static void test_reconnect_resumes(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 400, 4.0, 5.0) == 0);
    char a[128], ev[1 << 15];
    int s = teacher(f.port, a, sizeof a, ev, sizeof ev);
    CU_ASSERT(strstr(ev, "\"from\":0") != NULL);
    CU_ASSERT(strstr(ev, "data: [[0,") || read_until(s, ev, sizeof ev, "data: [[0,"));
    sleep_s(0.3);
    close(s);
    char extra[64], want[32];
    snprintf(extra, sizeof extra, "Sec-Fetch-Site: same-origin\r\nLast-Event-ID: 7\r\n");
    s = open_stream_ex(f.port, "/events?tab=A&from=2", a, extra, ev, sizeof ev);
    CU_ASSERT_FATAL(s >= 0);
    CU_ASSERT(strstr(ev, "\"from\":7") != NULL);
    CU_ASSERT(strstr(ev, "data: [[7,") || read_until(s, ev, sizeof ev, "data: [[7,")); /* from row 7 on */
    CU_ASSERT(strstr(ev, "[0,") == NULL && strstr(ev, "[6,") == NULL);
    close(s);
    s = open_stream_ex(f.port, "/events?tab=A&from=3", a, "Sec-Fetch-Site: same-origin\r\n", ev, sizeof ev);
    CU_ASSERT_FATAL(s >= 0);
    snprintf(want, sizeof want, "data: [[3,");
    CU_ASSERT(strstr(ev, want) || read_until(s, ev, sizeof ev, want));
    /* a second stream of the same tab replaces the first, which ends */
    int s2 = open_stream(f.port, a, "A", ev, sizeof ev);
    CU_ASSERT(s2 >= 0);
    CU_ASSERT(read_until(s, ev, sizeof ev, "\r\n0\r\n\r\n") || recv(s, ev, 1, 0) <= 0);
    close(s);
    /* the end of the run reaches the page */
    if (s2 >= 0) {
        static char tail[1 << 20];
        CU_ASSERT(read_until(s2, tail, sizeof tail, "event: done"));
        close(s2);
    }
    finish(&f);
}

/* A beat thread: confirms `value` every DP_LIVE_GRASP_BEAT_S on a kept-alive connection until stopped. */
typedef struct {
    keepalive_t ka;
    pthread_t thread;
    const char *volatile value;
    volatile int stop;
    long last_ok_k; /* the k of the last acknowledged beat */
    int refused;    /* beats answered 403 */
    pthread_mutex_t mu;
} beat_t;

static void *beat_main(void *arg)
{
    beat_t *b = arg;
    while (!b->stop) {
        long k = -1;
        int code = ka_grasp(&b->ka, b->value, &k);
        pthread_mutex_lock(&b->mu);
        if (code == 200)
            b->last_ok_k = k;
        else if (code == 403)
            ++b->refused;
        pthread_mutex_unlock(&b->mu);
        sleep_s(DP_LIVE_GRASP_BEAT_S);
    }
    return NULL;
}

static void beat_start(beat_t *b, unsigned port, const char *cookie, const char *value)
{
    memset(b, 0, sizeof *b);
    b->ka.port = port;
    b->ka.s = -1;
    snprintf(b->ka.cookie, sizeof b->ka.cookie, "%s", cookie);
    b->value = value;
    b->last_ok_k = -1;
    pthread_mutex_init(&b->mu, NULL);
    CU_ASSERT_FATAL(pthread_create(&b->thread, NULL, beat_main, b) == 0);
}

static void beat_stop(beat_t *b)
{
    b->stop = 1;
    pthread_join(b->thread, NULL);
    if (b->ka.s >= 0)
        close(b->ka.s);
    pthread_mutex_destroy(&b->mu);
}

/*
 * The dead-man grasp: held while confirmed, let go once the confirmations stop (the network cut off,
 * the page frozen), within DP_LIVE_GRASP_HOLD_S + one iteration, well inside 250 ms.
 */
static void test_dead_man(void)
{
    fixture_t f;
    const double speed = 1.0, period = 0.02 / speed; /* s of wall per iteration */
    CU_ASSERT_FATAL(start(&f, 1000, speed, 5.0) == 0);
    char a[128], ev[4096];
    int s = teacher(f.port, a, sizeof a, ev, sizeof ev);
    reader_t rd;
    reader_start(&rd, s);
    /* confirmed for 1 s: held throughout */
    beat_t b;
    beat_start(&b, f.port, a, "0.9");
    sleep_s(1.0);
    pthread_mutex_lock(&b.mu);
    long k_beat_first = 1, k_last = b.last_ok_k;
    pthread_mutex_unlock(&b.mu);
    /* the confirmations stop: the time of the last one is when the person's signal stopped */
    beat_stop(&b);
    pthread_mutex_lock(&b.mu);
    k_last = b.last_ok_k;
    pthread_mutex_unlock(&b.mu);
    double t_last = now_s();
    CU_ASSERT_FATAL(k_last > 0);
    long k_off = -1;
    for (long k = k_last; k < k_last + 50 && k_off < 0; ++k)
        if (reader_wait(&rd, k, 2.0) >= 0.0 && rd.us[k] == 0.0)
            k_off = k;
    double wall = k_off >= 0 ? rd.seen[k_off] - t_last : -1.0;
    long held_wrong = 0;
    for (long k = 10; k < k_last; ++k) /* the beats started before k = 1; held from the first ack on */
        held_wrong += rd.us[k] != 0.9;
    (void)k_beat_first;
    printf("\n  dead-man: confirmations stop after k=%ld; US 0 from k=%ld: %.0f ms of run time, %.0f ms wall "
           "(seen on the stream; bound %.0f ms + one iteration)",
           k_last, k_off, 1000.0 * (double)(k_off - k_last) * period, 1000.0 * wall, 1000.0 * DP_LIVE_GRASP_HOLD_S);
    CU_ASSERT(k_off > k_last);
    CU_ASSERT((double)(k_off - k_last) * period <= 0.25);
    CU_ASSERT(wall > 0.0 && wall <= 0.25);
    CU_ASSERT_EQUAL(held_wrong, 0);
    /* one grasp, never confirmed again: let go within the bound too */
    long k1 = -1;
    keepalive_t ka = {f.port, -1, 0, ""};
    snprintf(ka.cookie, sizeof ka.cookie, "%s", a);
    CU_ASSERT_EQUAL(ka_grasp(&ka, "0.5", &k1), 200);
    long k1_off = -1;
    for (long k = k1; k1 > 0 && k < k1 + 50 && k1_off < 0; ++k)
        if (reader_wait(&rd, k, 2.0) >= 0.0 && k > k1 && rd.us[k] == 0.0)
            k1_off = k;
    CU_ASSERT(k1 > 0 && rd.us[k1] == 0.5);
    CU_ASSERT(k1_off > k1 && (double)(k1_off - k1) * period <= DP_LIVE_GRASP_HOLD_S + 2 * period);
    if (ka.s >= 0)
        close(ka.s);
    reader_stop(&rd);
    stop_early(&f);
}

/*
 * The stream drops while the page goes on confirming its grasp (the mutation of issue #27: "the live
 * server keeps the grasp when the stream drops"): the run lets go within 250 ms and refuses the grasps.
 */
static void test_stream_drop_lets_go(void)
{
    fixture_t f;
    const double period = 0.02;
    CU_ASSERT_FATAL(start(&f, 150, 1.0, 5.0) == 0);
    char a[128], ev[4096];
    int s = teacher(f.port, a, sizeof a, ev, sizeof ev);
    beat_t b;
    beat_start(&b, f.port, a, "0.9");
    sleep_s(0.6);
    close(s); /* the network goes, but the grasps still come */
    pthread_mutex_lock(&b.mu);
    long k_close = b.last_ok_k;
    pthread_mutex_unlock(&b.mu);
    sleep_s(0.8);
    beat_stop(&b);
    pthread_join(f.thread, NULL);
    const dp_trace_t *t = dp_run_trace(f.run);
    CU_ASSERT_FATAL(t->n == 150u && k_close > 0);
    long k_off = -1, held_after = 0;
    for (size_t k = (size_t)k_close; k < t->n; ++k) {
        if (k_off < 0 && t->rows[k].us == 0.0)
            k_off = (long)k;
        if (k_off >= 0 && t->rows[k].us != 0.0)
            ++held_after;
    }
    printf("\n  stream dropped after k=%ld with confirmations going on: US 0 from k=%ld (%.0f ms), %d grasps refused "
           "after",
           k_close, k_off, 1000.0 * (double)(k_off - k_close) * period, b.refused);
    CU_ASSERT(t->rows[k_close].us == 0.9 || t->rows[k_close - 1].us == 0.9);
    CU_ASSERT(k_off > 0 && (double)(k_off - k_close) * period <= 0.25);
    CU_ASSERT_EQUAL(held_after, 0);
    CU_ASSERT(b.refused > 0);
    dp_live_destroy(f.live);
    dp_run_destroy(f.run);
}

/* The grasps confirmed are the run's US, exactly from the iteration the server acknowledged. */
static void test_grasp_recorded(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 600, 4.0, 5.0) == 0);
    char a[128], ev[4096];
    int s = teacher(f.port, a, sizeof a, ev, sizeof ev);
    keepalive_t ka = {f.port, -1, 0, ""};
    snprintf(ka.cookie, sizeof ka.cookie, "%s", a);
    const char *g[] = {"0.9", "0", "0.5", "0.75", "0"};
    long k[5];
    double v[5] = {0.9, 0.0, 0.5, 0.75, 0.0};
    for (int i = 0; i < 5; ++i) {
        k[i] = -1;
        CU_ASSERT_EQUAL(ka_grasp(&ka, g[i], &k[i]), 200);
        for (int beat = 0; beat < 5; ++beat) { /* held: confirmed each beat for 0.25 s */
            sleep_s(DP_LIVE_GRASP_BEAT_S);
            CU_ASSERT_EQUAL(ka_grasp(&ka, g[i], NULL), 200);
        }
    }
    CU_ASSERT(ka.reconnects == 1); /* one kept-alive connection for all the teacher's grasps */
    if (ka.s >= 0)
        close(ka.s);
    close(s);
    pthread_join(f.thread, NULL);
    const dp_trace_t *t = dp_run_trace(f.run);
    CU_ASSERT_EQUAL(t->n, 600u);
    printf("\n  acknowledged at k = %ld %ld %ld %ld %ld", k[0], k[1], k[2], k[3], k[4]);
    for (int i = 0; i < 5; ++i)
        /* an acknowledgement at iteration 0 is one (a grasp before the first step); -1 is none */
        CU_ASSERT(k[i] >= 0 && k[i] < 600 && (i == 0 || k[i] > k[i - 1]));
    long wrong = 0;
    for (size_t r = 0; r < (size_t)k[4]; ++r) {
        double want = 0.0;
        for (int i = 0; i < 5; ++i)
            if ((long)r >= k[i])
                want = v[i];
        wrong += t->rows[r].us != want;
    }
    CU_ASSERT_EQUAL(wrong, 0);
    dp_live_destroy(f.live);
    dp_run_destroy(f.run);
}

#define PUSH_TOL_DEG 3.0    /* decoded vs sent: the skin decodes within 0.75 deg at the default noise (docs/skin.md) */
#define APPLIED_TOL_DEG 5.0 /* the correction's step: the decoded direction, from the pen as sensed (0.5 mm noise) */

/* The angle from b to a in degrees, wrapped to [-180, 180). */
static double angle_diff_deg(double a_rad, double b_deg)
{
    double d = fmod(a_rad * (180.0 / 3.14159265358979323846) - b_deg, 360.0);
    d = d < -180.0 ? d + 360.0 : d;
    return d >= 180.0 ? d - 360.0 : d;
}

/*
 * The person's push (issue #23), as the page sends it ("G D"), reaches the run through the forearm skin and
 * comes back on the stream: a run with teacher.push and reactive.response: correct, three grasps held in turn
 * ("0.9 30", "0.9" and "0.9 -120"). While a pushed grasp holds, every row carries the decoded direction within
 * PUSH_TOL_DEG of the sent one; a grasp without a direction, and no grasp, carry none; the first correction of the
 * first push steps along it.
 */
static void test_push_direction(void)
{
    fixture_t f;
    const long n = 400;
    CU_ASSERT_FATAL(start_on(&f, n, 4.0, 5.0, "127.0.0.1", 0, 1) == 0);
    char a[128], ev[4096];
    int s = teacher(f.port, a, sizeof a, ev, sizeof ev);
    reader_t rd;
    reader_start(&rd, s);
    keepalive_t ka = {f.port, -1, 0, ""};
    snprintf(ka.cookie, sizeof ka.cookie, "%s", a);
    const char *g[] = {"0.9 30", "0.9", "0.9 -120", "0"};
    const double deg[] = {30.0, NAN, -120.0, NAN};
    long k[5];
    for (int i = 0; i < 4; ++i) {
        k[i] = -1;
        CU_ASSERT_EQUAL(ka_grasp(&ka, g[i], &k[i]), 200);
        for (int beat = 0; i < 3 && beat < 6; ++beat) { /* held: confirmed each beat for 0.3 s (60 iterations) */
            sleep_s(DP_LIVE_GRASP_BEAT_S);
            CU_ASSERT_EQUAL(ka_grasp(&ka, g[i], NULL), 200);
        }
    }
    k[4] = n;
    if (ka.s >= 0)
        close(ka.s);
    CU_ASSERT(reader_wait(&rd, n - 1, IO_TIMEOUT_S) >= 0.0);
    pthread_join(f.thread, NULL);
    reader_stop(&rd);
    for (int i = 0; i < 4; ++i)
        CU_ASSERT_FATAL(k[i] > 0 && k[i] < n && (i == 0 || k[i] > k[i - 1]));
    /* the rows the seat's first read took with the hello came before the first grasp: the trace has them */
    CU_ASSERT_FATAL(rd.first_k <= k[0] && rd.n_rows == n);
    const dp_trace_t *t = dp_run_trace(f.run);
    CU_ASSERT_FATAL(t->n == (size_t)n);
    long held[4] = {0}, wrong[4] = {0}, stray = 0, unlike_trace = 0;
    double worst[4] = {0.0};
    for (long r = 0; r < n; ++r) {
        int i = -1; /* the grasp posted last before row r */
        for (int j = 0; j < 4; ++j)
            i = r >= k[j] ? j : i;
        const int seen = r >= rd.first_k;
        const double dir = seen ? rd.dir[r] : (t->rows[r].dir_valid ? t->rows[r].dir : NAN);
        const double us = seen ? rd.us[r] : t->rows[r].us;
        const int has = !isnan(dir);
        unlike_trace += has != (t->rows[r].dir_valid != 0) || (has && fabs(dir - t->rows[r].dir) > 1e-4);
        if (i < 0 || isnan(deg[i]) || us == 0.0) { /* no push: no grasp, a plain grasp, or let go */
            stray += has;
            if (i >= 0)
                held[i] += us > 0.0;
            continue;
        }
        ++held[i];
        const double e = has ? fabs(angle_diff_deg(dir, deg[i])) : 180.0;
        worst[i] = e > worst[i] ? e : worst[i];
        wrong[i] += e > PUSH_TOL_DEG;
    }
    /* The first correction of the first push steps from the pen along it: the pen is still near home when the
       first grasp comes (a few iterations in), far from the area's edges that would clip the step. */
    double applied = -1.0;
    for (long r = k[0]; r < k[1] && applied < 0.0; ++r) {
        const dp_trace_row_t *w = &t->rows[r];
        if (w->issued && w->us > 0.0)
            applied = fabs(angle_diff_deg(atan2(w->ty - w->y, w->tx - w->x), deg[0]));
    }
    printf("\n  push: stream from k=%ld, grasps from k=%ld,%ld,%ld,%ld; rows held %ld/%ld/%ld, worst decoded error "
           "%.2f/%.2f deg (tolerance %.1f), rows out of tolerance %ld/%ld, stray directions %ld, first correction %.2f "
           "deg off",
           rd.first_k, k[0], k[1], k[2], k[3], held[0], held[1], held[2], worst[0], worst[2], PUSH_TOL_DEG, wrong[0],
           wrong[2], stray, applied);
    for (int i = 0; i < 3; ++i)
        CU_ASSERT(held[i] >= 40); /* most of each grasp's 60 iterations held (the dead-man may drop a late beat) */
    CU_ASSERT(wrong[0] == 0 && wrong[2] == 0);
    CU_ASSERT_EQUAL(stray, 0);
    CU_ASSERT_EQUAL(unlike_trace, 0);
    CU_ASSERT(applied >= 0.0 && applied <= APPLIED_TOL_DEG);
    dp_live_destroy(f.live);
    dp_run_destroy(f.run);
}

/* ---- availability under a hostile local client ------------------------------------------------------- */

#define FLOOD_N 200 /* slow connections the attacker holds */

typedef struct {
    unsigned port;
    pthread_t thread;
    volatile int stop;
    long opened, refused; /* connections made; closed or answered by the server (then reopened at once) */
} flood_t;

/* 200 connections each sending a request a byte a second; each one the server ends is reopened at once. */
static void *flood_main(void *arg)
{
    flood_t *fl = arg;
    int s[FLOOD_N];
    double next_byte[FLOOD_N];
    struct pollfd pf[FLOOD_N];
    char head[128];
    int n = snprintf(head, sizeof head, "GET / HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nX-Slow: ", fl->port);
    for (int i = 0; i < FLOOD_N; ++i)
        s[i] = -1;
    while (!fl->stop) {
        double now = now_s();
        for (int i = 0; i < FLOOD_N; ++i) {
            if (s[i] < 0 && (s[i] = connect_to(fl->port)) >= 0) {
                ++fl->opened;
                send(s[i], head, (size_t)n, MSG_NOSIGNAL);
                next_byte[i] = now + 1.0;
            }
            if (s[i] >= 0 && now >= next_byte[i]) {
                send(s[i], "a", 1, MSG_NOSIGNAL);
                next_byte[i] = now + 1.0;
            }
            pf[i] = (struct pollfd){s[i], POLLIN, 0};
        }
        if (poll(pf, FLOOD_N, 20) <= 0)
            continue;
        for (int i = 0; i < FLOOD_N; ++i)
            if (s[i] >= 0 && pf[i].revents) {
                close(s[i]);
                s[i] = -1;
                ++fl->refused;
            }
    }
    for (int i = 0; i < FLOOD_N; ++i)
        if (s[i] >= 0)
            close(s[i]);
    return NULL;
}

/*
 * While a local client holds 200 slow connections and reopens each one the server drops, the teacher's
 * stream goes on and each of their grasps reaches the run (is on the stream) within 100 ms; a new
 * connection of theirs is served too.
 */
static void test_flood(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 10000, 1.0, 5.0) == 0);
    char a[128], ev[4096];
    int s = teacher(f.port, a, sizeof a, ev, sizeof ev);
    reader_t rd;
    reader_start(&rd, s);
    keepalive_t ka = {f.port, -1, 0, ""};
    snprintf(ka.cookie, sizeof ka.cookie, "%s", a);
    CU_ASSERT_EQUAL(ka_grasp(&ka, "0", NULL), 200);
    flood_t fl;
    memset(&fl, 0, sizeof fl);
    fl.port = f.port;
    CU_ASSERT_FATAL(pthread_create(&fl.thread, NULL, flood_main, &fl) == 0);
    sleep_s(1.0);
    double worst = 0.0, sum = 0.0, new_conn_worst = 0.0;
    int n = 0, late = 0, lost = 0;
    for (int i = 0; i < 8; ++i) {
        const char *g = i % 2 ? "0" : "0.9";
        double want = i % 2 ? 0.0 : 0.9;
        double t0 = now_s();
        long k = -1;
        CU_ASSERT_EQUAL(ka_grasp(&ka, g, &k), 200);
        double seen = k > 0 ? reader_wait(&rd, k, 1.0) : -1.0;
        if (seen < 0.0 || rd.us[k] != want) {
            ++lost;
        } else {
            double dt = seen - t0;
            worst = dt > worst ? dt : worst;
            sum += dt;
            ++n;
            late += dt > 0.1;
        }
        for (int beat = 0; beat < 5; ++beat) { /* held or not, confirmed as the page does */
            sleep_s(DP_LIVE_GRASP_BEAT_S);
            ka_grasp(&ka, g, NULL);
        }
        /* the teacher's browser opens a new connection now and then: served through the flood */
        double t1 = now_s();
        char req[512];
        int len = snprintf(req, sizeof req,
                           "GET /app.js HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nCookie: %s\r\nConnection: close\r\n\r\n",
                           f.port, a);
        CU_ASSERT_EQUAL(request(f.port, req, (size_t)len, resp, sizeof resp), 200);
        double dt1 = now_s() - t1;
        new_conn_worst = dt1 > new_conn_worst ? dt1 : new_conn_worst;
    }
    fl.stop = 1;
    pthread_join(fl.thread, NULL);
    pthread_mutex_lock(&rd.mu);
    int stream_alive = !rd.closed;
    pthread_mutex_unlock(&rd.mu);
    printf("\n  flood: %ld connections opened by the attacker, %ld ended by the server; the teacher's grasps on the "
           "stream after %.1f ms on average, %.1f ms at worst (%d of 8, %d over 100 ms, %d lost); a new connection "
           "of theirs answered within %.1f ms",
           fl.opened, fl.refused, n ? 1000.0 * sum / n : -1.0, 1000.0 * worst, n, late, lost, 1000.0 * new_conn_worst);
    CU_ASSERT(fl.opened >= FLOOD_N && fl.refused > 0);
    CU_ASSERT(stream_alive);
    CU_ASSERT_EQUAL(lost, 0);
    CU_ASSERT_EQUAL(late, 0);
    CU_ASSERT(worst <= 0.1);
    CU_ASSERT(new_conn_worst <= 0.5);
    if (ka.s >= 0)
        close(ka.s);
    reader_stop(&rd);
    stop_early(&f);
}

/* The run keeps its pace whatever the clients do: none, one that never reads, one that sends slowly. */
static void test_pace(void)
{
    fixture_t f;
    /* 500 iterations of 20 ms at 5x real time: 2 s */
    CU_ASSERT_FATAL(start(&f, 500, 5.0, 5.0) == 0);
    char a[128];
    CU_ASSERT_FATAL(take_seat(f.port, "A", NULL, a, sizeof a) == 200);
    int slow = connect_to(f.port);
    int rcv = 1024;
    setsockopt(slow, SOL_SOCKET, SO_RCVBUF, &rcv, sizeof rcv);
    char req[512];
    int n = snprintf(
        req, sizeof req,
        "GET /events?tab=A HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nSec-Fetch-Site: same-origin\r\nCookie: %s\r\n\r\n", f.port,
        a);
    CU_ASSERT(send_all(slow, req, (size_t)n) == 0); /* and never read */
    int loris = connect_to(f.port);
    CU_ASSERT(send_all(loris, "GET / HTTP/1.1\r\nHo", 18) == 0);
    for (int i = 0; i < 10; ++i) { /* others are served meanwhile */
        sleep_s(0.1);
        CU_ASSERT_EQUAL(get(f.port, "/style.css", NULL, resp, sizeof resp), 200);
        send_all(loris, "s", 1);
    }
    pthread_join(f.thread, NULL);
    CU_ASSERT_EQUAL(f.rc, 0);
    CU_ASSERT_EQUAL(dp_run_trace(f.run)->n, 500u);
    CU_ASSERT(f.took > 1.9 && f.took < 3.5); /* 2 s of pacing plus at most flush_wait and scheduling */
    printf("\n  500 iterations at 5x with a stalled reader: %.2f s (2.00 paced)", f.took);
    close(slow);
    close(loris);
    dp_live_destroy(f.live);
    dp_run_destroy(f.run);

    /* no page at all: the run goes on, without grasps */
    CU_ASSERT_FATAL(start(&f, 300, 10.0, 5.0) == 0);
    pthread_join(f.thread, NULL);
    CU_ASSERT_EQUAL(f.rc, 0);
    const dp_trace_t *t = dp_run_trace(f.run);
    CU_ASSERT_EQUAL(t->n, 300u);
    long us = 0;
    for (size_t r = 0; r < t->n; ++r)
        us += t->rows[r].us != 0.0;
    CU_ASSERT_EQUAL(us, 0);
    CU_ASSERT(f.took > 0.55 && f.took < 1.5);
    dp_live_destroy(f.live);
    dp_run_destroy(f.run);
}

/* The stream's rows: JSON the page parses (non-finite values as null), cut only between rows. */
static void test_row_format(void)
{
    dp_trace_row_t r[3];
    memset(r, 0, sizeof r);
    for (int i = 0; i < 3; ++i) {
        r[i].k = i;
        r[i].x = 0.1 * i;
        r[i].us = 0.9;
    }
    r[1].y = NAN;
    r[1].cr = INFINITY;
    r[1].q[2] = -INFINITY;
    char row[4096];
    size_t n = dp_live_format_row(row, sizeof row, &r[1]);
    CU_ASSERT_STRING_EQUAL(row, "[1,0.10000,null,0,0,0.9000,null,0.0000,0,0.0000,0.0000,null,0]");
    CU_ASSERT_EQUAL(n, strlen(row));
    CU_ASSERT(strstr(row, "nan") == NULL && strstr(row, "inf") == NULL);
    CU_ASSERT_EQUAL(dp_live_format_row(row, n, &r[1]), 0u); /* no room for its NUL: nothing */
    /* a row with a confident direction (issue #23) carries it last, in rad; without one the row is as before */
    dp_trace_row_t d = r[0];
    d.dir = 1.5;
    d.dir_valid = 1;
    (void)dp_live_format_row(row, sizeof row, &d);
    CU_ASSERT_STRING_EQUAL(row, "[0,0.00000,0.00000,0,0,0.9000,0.0000,0.0000,0,0.0000,0.0000,0.0000,0,1.5000]");
    /* the largest finite values still make one whole row */
    dp_trace_row_t big = r[0];
    big.x = big.y = big.us = big.cr = big.h = big.q[0] = big.q[1] = big.q[2] = -1.7976931348623157e308;
    big.k = -9223372036854775807L;
    n = dp_live_format_row(row, sizeof row, &big);
    CU_ASSERT(n > 2500 && n < sizeof row && row[n - 1] == ']');
    /* a batch takes only the rows that fit, whole; the next batch goes on from the cursor */
    char buf[4096];
    size_t cursor = 0;
    size_t one = dp_live_format_row(row, sizeof row, &r[0]);
    size_t cap = 48 + one + 1 + one + 4; /* room for two rows */
    n = dp_live_format_batch(buf, cap, r, &cursor, 3);
    CU_ASSERT(n > 0 && n < cap);
    CU_ASSERT_EQUAL(cursor, 2u);
    buf[n] = '\0';
    CU_ASSERT(!strncmp(buf, "id: 2\ndata: [[0,", 16));
    CU_ASSERT(!strcmp(buf + n - 3, "]\n\n"));
    n = dp_live_format_batch(buf, sizeof buf, r, &cursor, 3);
    CU_ASSERT_EQUAL(cursor, 3u);
    buf[n] = '\0';
    CU_ASSERT(!strncmp(buf, "id: 3\ndata: [[2,", 16));
    cursor = 0;
    CU_ASSERT_EQUAL(dp_live_format_batch(buf, 60, r, &cursor, 3), 0u); /* not even one row: nothing */
    CU_ASSERT_EQUAL(cursor, 0u);
    dp_trace_row_t *many = calloc(1000, sizeof *many);
    CU_ASSERT_FATAL(many != NULL);
    for (int i = 0; i < 1000; ++i)
        many[i].k = i;
    static char block[32768];
    cursor = 0;
    n = dp_live_format_batch(block, sizeof block, many, &cursor, 1000);
    CU_ASSERT(n > 0 && n <= sizeof block && cursor > 100 && cursor < 1000);
    free(many);
}

/* SIGINT and SIGTERM end a live run early, each reported as itself. */
static void test_interrupt(void)
{
    int sigs[2] = {SIGINT, SIGTERM};
    for (int i = 0; i < 2; ++i) {
        fixture_t f;
        CU_ASSERT_FATAL(start(&f, 100000, 1.0, 5.0) == 0);
        sleep_s(0.2);
        double t0 = now_s();
        kill(getpid(), sigs[i]); /* blocked in every thread: the run's wait takes it */
        pthread_join(f.thread, NULL);
        CU_ASSERT_EQUAL(f.rc, sigs[i]);
        CU_ASSERT(now_s() - t0 < 1.0);
        CU_ASSERT(dp_run_trace(f.run)->n < 1000u);
        dp_live_destroy(f.live);
        dp_run_destroy(f.run);
    }
}

/* A bind beyond loopback is refused without allow_remote, before anything listens. */
static void test_bind_remote(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    cfg.iterations = 10;
    dp_live_def_t d;
    dp_live_def_default(&d);
    const char *addrs[] = {"0.0.0.0", "::", "192.0.2.1"};
    for (int i = 0; i < 3; ++i) {
        snprintf(d.bind, sizeof d.bind, "%s", addrs[i]);
        dp_error_t err;
        dp_live_t *l = dp_live_create(&d, &cfg, DP_COND_ADAPTIVE, &err);
        CU_ASSERT(l == NULL);
        CU_ASSERT(l == NULL && strstr(err.message, "refused without --allow-remote") != NULL);
        dp_live_destroy(l);
    }
}

/* Starts paint_sim with args (NULL-terminated), its stdout's first two lines into line; the pid. */
static pid_t spawn(const char *const *args, const char *err_path, char *line, size_t cap)
{
    char path[400];
    snprintf(path, sizeof path, "%s/paint_sim", dp_test_bin());
    int pipefd[2];
    CU_ASSERT_FATAL(pipe(pipefd) == 0);
    pid_t pid = fork();
    if (pid == 0) {
        int e = open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(pipefd[1], 1);
        if (e >= 0)
            dup2(e, 2);
        close(pipefd[0]);
        execv(path, (char *const *)args);
        _exit(127);
    }
    close(pipefd[1]);
    struct pollfd pf = {pipefd[0], POLLIN, 0};
    size_t n = 0;
    line[0] = '\0';
    while (n + 1 < cap && !(strchr(line, '\n') && strchr(strchr(line, '\n') + 1, '\n')) &&
           poll(&pf, 1, (int)(IO_TIMEOUT_S * 1000)) == 1) {
        ssize_t r = read(pipefd[0], line + n, cap - 1 - n);
        if (r <= 0)
            break;
        n += (size_t)r;
        line[n] = '\0';
    }
    close(pipefd[0]);
    return pid;
}

/* Waits for pid (killed after IO_TIMEOUT_S s); its exit status, or -1. */
static int reap(pid_t pid)
{
    int status = 0;
    double end = now_s() + IO_TIMEOUT_S;
    pid_t w;
    while ((w = waitpid(pid, &status, WNOHANG)) == 0 && now_s() < end)
        sleep_s(0.02);
    if (w == 0) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
        return -1;
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static void first_line(const char *path, char *msg, size_t cap)
{
    FILE *ef = fopen(path, "r");
    msg[0] = '\0';
    if (ef) {
        if (!fgets(msg, (int)cap, ef))
            msg[0] = '\0';
        fclose(ef);
    }
}

/* The program: its options and refusals, the line it prints, signals (130, 143) leaving no file, --no-render. */
static void test_program(void)
{
    char cmd[1024], line[512];
    struct {
        const char *args, *msg;
        int rc;
    } bad[] = {
        {"--serve 70000", "paint_sim: --serve: '70000' is not a port in 0..65535 (see --help)\n", 2},
        {"--serve", "paint_sim: --serve: needs a value (see --help)\n", 2},
        {"--serve -1", "paint_sim: --serve: '-1' is not a port in 0..65535 (see --help)\n", 2},
        {"--serve 0 --speed 0", "paint_sim: --speed: '0' is not a number in (0, 100] (see --help)\n", 2},
        {"--serve 0 --speed nan", "paint_sim: --speed: 'nan' is not a number in (0, 100] (see --help)\n", 2},
        {"--serve 0 --bind localhost",
         "paint_sim: --bind: 'localhost' is not a numeric IPv4 or IPv6 address (see --help)\n", 2},
        {"--allow-remote", "paint_sim: --allow-remote: only with --serve (see --help)\n", 2},
        {"--serve 0 --condition both", NULL, 2},
        {"--serve 0 --bind 0.0.0.0",
         "paint_sim: --bind 0.0.0.0 reaches beyond this machine: refused without "
         "--allow-remote (anyone who reaches it can take the seat; docs/live.md)\n",
         1},
        {"--serve 0 --bind 10.255.255.254 --allow-remote", NULL, 1},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        snprintf(cmd, sizeof cmd, "%s/paint_sim --out %s/o %s", dp_test_bin(), tmpdir, bad[i].args);
        int rc = dp_test_sh(cmd, line, sizeof line, NULL);
        CU_ASSERT_EQUAL(rc, bad[i].rc);
        if (bad[i].msg)
            CU_ASSERT_STRING_EQUAL(line, bad[i].msg);
        if (rc != bad[i].rc || (bad[i].msg && strcmp(line, bad[i].msg)))
            fprintf(stderr, "\n  %s -> %d %s", bad[i].args, rc, line);
    }
    snprintf(cmd, sizeof cmd, "%s/paint_sim --serve 0 --bind 10.255.255.254 --allow-remote --out %s/o", dp_test_bin(),
             tmpdir);
    dp_test_sh(cmd, line, sizeof line, NULL);
    CU_ASSERT(strstr(line, "cannot listen on 10.255.255.254") != NULL);

    /* started, told to stop once it listens: 128 + the signal, the output folder holds no result */
    int sigs[2] = {SIGINT, SIGTERM};
    for (int i = 0; i < 2; ++i) {
        char out[320], err_path[320], got[256], msg[256], want[128];
        snprintf(out, sizeof out, "%s/sig%d", tmpdir, sigs[i]);
        snprintf(err_path, sizeof err_path, "%s/sig.err", tmpdir);
        const char *args[] = {"paint_sim", "--serve", "0", "--quiet", "--out", out, NULL};
        pid_t pid = spawn(args, err_path, got, sizeof got);
        unsigned port = 0, port2 = 0;
        CU_ASSERT(sscanf(got, "paint_sim: open http://127.0.0.1:%u/\npaint_sim: listening on 127.0.0.1:%u\n", &port,
                         &port2) == 2 &&
                  port > 0 && port == port2);
        CU_ASSERT(port == 0 || get(port, "/app.js", NULL, resp, sizeof resp) == 200);
        kill(pid, sigs[i]);
        CU_ASSERT_EQUAL(reap(pid), 128 + sigs[i]);
        first_line(err_path, msg, sizeof msg);
        remove(err_path);
        snprintf(want, sizeof want, "paint_sim: interrupted by signal %d: no partial file left\n", sigs[i]);
        CU_ASSERT_STRING_EQUAL(msg, want);
        const char *files[] = {"summary.csv", "trace_adaptive_0.csv", "config.yaml", "fig_trace.png",
                               "paint_adaptive_0.png"};
        for (size_t j = 0; j < sizeof files / sizeof files[0]; ++j) {
            char path[400];
            snprintf(path, sizeof path, "%s/%s", out, files[j]);
            CU_ASSERT(access(path, F_OK) != 0);
            remove(path);
        }
        rmdir(out);
    }

    /* --no-render: the run goes to its end (it once stopped at once: no rows kept in memory) and writes its files */
    {
        char out[320], err_path[320], got[256], msg[256];
        snprintf(out, sizeof out, "%s/norender", tmpdir);
        snprintf(err_path, sizeof err_path, "%s/norender.err", tmpdir);
        const char *args[] = {"paint_sim", "--serve", "0", "--no-render", "--iterations", "100", "--speed", "20",
                              "--quiet",   "--out",   out, NULL};
        pid_t pid = spawn(args, err_path, got, sizeof got);
        CU_ASSERT(strncmp(got, "paint_sim: open http://127.0.0.1:", 33) == 0);
        CU_ASSERT_EQUAL(reap(pid), 0);
        first_line(err_path, msg, sizeof msg);
        CU_ASSERT_STRING_EQUAL(msg, "");
        remove(err_path);
        char path[400];
        snprintf(path, sizeof path, "%s/trace_adaptive_0.csv", out);
        FILE *t = fopen(path, "r");
        int lines = 0;
        for (int c; t && (c = fgetc(t)) != EOF;)
            lines += c == '\n';
        if (t)
            fclose(t);
        CU_ASSERT_EQUAL(lines, 101); /* the header and every iteration */
        remove(path);
        const char *files[] = {"summary.csv", "config.yaml"};
        for (size_t j = 0; j < 2; ++j) {
            snprintf(path, sizeof path, "%s/%s", out, files[j]);
            CU_ASSERT(access(path, F_OK) == 0);
            remove(path);
        }
        rmdir(out);
    }
    /* --allow-remote says what it allows, and the line names the address bound */
    {
        char err_path[320], got[256], msg[512], out[320];
        snprintf(out, sizeof out, "%s/remote", tmpdir);
        snprintf(err_path, sizeof err_path, "%s/remote.err", tmpdir);
        const char *args[] = {"paint_sim",      "--serve", "0",     "--bind", "127.0.0.1",
                              "--allow-remote", "--quiet", "--out", out,      NULL};
        pid_t pid = spawn(args, err_path, got, sizeof got);
        CU_ASSERT(strstr(got, "\npaint_sim: listening on 127.0.0.1:") != NULL);
        kill(pid, SIGTERM);
        CU_ASSERT_EQUAL(reap(pid), 143);
        first_line(err_path, msg, sizeof msg);
        CU_ASSERT(strncmp(msg, "paint_sim: warning: --allow-remote: listening on 127.0.0.1:", 59) == 0);
        remove(err_path);
        rmdir(out);
    }
}

/*
 * The idle close: a connection kept alive after its answer and then silent is closed by the server after the
 * def's idle seconds (1 here; DP_LIVE_IDLE_TIMEOUT_S = 15 by default), not held open for good; the server goes on.
 */
static void test_idle_close(void)
{
    fixture_t f;
    memset(&f, 0, sizeof f);
    dp_config_default(&f.cfg);
    f.cfg.iterations = 300;
    f.cfg.runs = 1;
    dp_live_def_t d;
    dp_live_def_default(&d);
    CU_ASSERT_EQUAL(d.idle, DP_LIVE_IDLE_TIMEOUT_S);
    d.speed = 2.0;
    d.flush_wait = 0.0;
    dp_error_t err;
    d.idle = 0; /* "never" to libmicrohttpd: refused */
    CU_ASSERT_PTR_NULL(dp_live_create(&d, &f.cfg, DP_COND_ADAPTIVE, &err));
    d.idle = 1;
    f.run = dp_run_create(&f.cfg, DP_COND_ADAPTIVE, 1, &err);
    CU_ASSERT_PTR_NOT_NULL_FATAL(f.run);
    f.live = dp_live_create(&d, &f.cfg, DP_COND_ADAPTIVE, &err);
    CU_ASSERT_PTR_NOT_NULL_FATAL(f.live);
    f.port = dp_live_port(f.live);
    CU_ASSERT_FATAL(pthread_create(&f.thread, NULL, run_thread, &f) == 0);
    /* The teacher's stream (its pings keep it busy), and a kept-alive grasp connection that then falls silent. */
    char a[128], ev[4096], buf[256];
    int st = teacher(f.port, a, sizeof a, ev, sizeof ev);
    CU_ASSERT_FATAL(st >= 0);
    keepalive_t ka = {f.port, -1, 0, ""};
    snprintf(ka.cookie, sizeof ka.cookie, "%s", a);
    CU_ASSERT_EQUAL(ka_grasp(&ka, "0", NULL), 200);
    CU_ASSERT_FATAL(ka.s >= 0 && ka.reconnects == 1); /* kept alive after its answer */
    const double t0 = now_s();
    ssize_t r = recv(ka.s, buf, sizeof buf, 0); /* the client's own timeout is IO_TIMEOUT_S */
    const double waited = now_s() - t0;
    printf("\n    a kept-alive connection, silent after its answer: closed by the server after %.2f s (recv %zd)",
           waited, r);
    CU_ASSERT(r == 0 && waited >= 0.5 && waited < 3.5);
    close(ka.s);
    ka.s = -1;
    CU_ASSERT_EQUAL(ka_grasp(&ka, "0", NULL), 200); /* the server goes on */
    if (ka.s >= 0)
        close(ka.s);
    close(st);
    stop_early(&f);
}

int main(void)
{
    dp_test_tmpsub(tmpdir, sizeof tmpdir, "live");
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("live", NULL, NULL);
    CU_add_test(s, "only the embedded paths: traversal and unknown paths are 404", test_paths);
    CU_add_test(s, "Host: own names only, given once, port 80 without its port", test_host);
    CU_add_test(s, "the seat: by POST from the page's origin only; cross-origin seat, stream, grasp refused",
                test_seat_same_origin);
    CU_add_test(s, "headers, URL and bodies bounded; Transfer-Encoding refused at once", test_sizes);
    CU_add_test(s, "junk and abrupt clients: refused at once, server goes on", test_junk);
    CU_add_test(s, "a request must be in within the deadline, however it trickles", test_request_deadline);
    CU_add_test(s, "one teacher: a second is refused; the seat frees after the grace", test_one_teacher);
    CU_add_test(s, "two tabs of one browser: the second is told, the first keeps its stream", test_two_tabs);
    CU_add_test(s, "a reconnection resumes from the row it names", test_reconnect_resumes);
    CU_add_test(s, "dead-man: a grasp no longer confirmed is let go within 250 ms", test_dead_man);
    CU_add_test(s, "the stream drops while grasps still come: let go within 250 ms, grasps refused",
                test_stream_drop_lets_go);
    CU_add_test(s, "the grasps confirmed are the run's US from the acknowledged iteration", test_grasp_recorded);
    CU_add_test(s, "a pushed grasp (\"G D\") comes back as the decoded direction; a plain grasp has none",
                test_push_direction);
    CU_add_test(s, "200 slow connections reopened as refused: the teacher's grasps on the stream within 100 ms",
                test_flood);
    CU_add_test(s, "pace kept with a stalled reader, a slow sender, or no page", test_pace);
    CU_add_test(s, "rows: non-finite values as null, batches cut between rows only", test_row_format);
    CU_add_test(s, "SIGINT and SIGTERM end the run early, each as itself", test_interrupt);
    CU_add_test(s, "--bind beyond loopback refused without allow_remote", test_bind_remote);
    CU_add_test(s, "paint_sim --serve: options, the line, 130/143 leave no file, --no-render runs", test_program);
    CU_add_test(s, "an idle connection is closed after the def's idle seconds; the server goes on", test_idle_close);
    int rc = dp_cu_run();
    char path[320];
    snprintf(path, sizeof path, "%s/o", tmpdir);
    rmdir(path);
    rmdir(tmpdir);
    return rc;
}
