/* The live server at the protocol level: what it serves, what it refuses, one teacher, slow and lost clients. */
#include "dacpaint/live.h"

#include <CUnit/CUnit.h>
#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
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

/* A run of n iterations at speed, its seat kept grace s after a disconnect; started. 0 or -1. */
static int start(fixture_t *f, long n, double speed, double grace)
{
    memset(f, 0, sizeof *f);
    dp_config_default(&f->cfg);
    f->cfg.iterations = n;
    f->cfg.runs = 1;
    dp_live_def_t d;
    dp_live_def_default(&d);
    d.serve = 1;
    d.speed = speed;
    d.grace = grace;
    d.flush_wait = 0.5;
    char err[256];
    f->run = dp_run_create(&f->cfg, DP_COND_ADAPTIVE, 1, err, sizeof err);
    f->live = f->run ? dp_live_create(&d, &f->cfg, DP_COND_ADAPTIVE, err, sizeof err) : NULL;
    if (!f->live) {
        fprintf(stderr, "test_live: %s\n", err);
        dp_run_destroy(f->run);
        return -1;
    }
    f->port = dp_live_port(f->live);
    return pthread_create(&f->thread, NULL, run_thread, f) == 0 ? 0 : -1;
}

static void finish(fixture_t *f)
{
    pthread_join(f->thread, NULL);
    dp_live_destroy(f->live);
    dp_run_destroy(f->run);
}

/* ---- a small HTTP client: raw bytes, so that the tests can send what a browser would not -------------- */

static int connect_to(unsigned port)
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
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (connect(s, (struct sockaddr *)&a, sizeof a) != 0) {
        close(s);
        return -1;
    }
    return s;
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

static int post_grasp(unsigned port, const char *cookie, const char *body, char *resp, size_t cap)
{
    char req[1024];
    int n = snprintf(req, sizeof req,
                     "POST /grasp HTTP/1.1\r\nHost: 127.0.0.1:%u\r\n%s%s%sContent-Type: text/plain\r\n"
                     "Content-Length: %zu\r\nConnection: close\r\n\r\n%s",
                     port, cookie ? "Cookie: " : "", cookie ? cookie : "", cookie ? "\r\n" : "", strlen(body), body);
    return request(port, req, (size_t)n, resp, cap);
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

/* Opens the event stream of a seat; the socket (the stream stays open), -1 when refused. */
static int open_stream(unsigned port, const char *cookie, char *buf, size_t cap)
{
    int s = connect_to(port);
    if (s < 0)
        return -1;
    char req[512];
    int n = snprintf(req, sizeof req, "GET /events HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nCookie: %s\r\n\r\n", port, cookie);
    if (send_all(s, req, (size_t)n) != 0 || !read_until(s, buf, cap, "event: hello") ||
        strncmp(buf, "HTTP/1.1 200", 12) != 0) {
        close(s);
        return -1;
    }
    return s;
}

static char resp[1 << 17];

/* ---- the tests ---------------------------------------------------------------------------------------- */

static void test_parse_arg(void)
{
    dp_live_def_t d;
    dp_live_def_default(&d);
    char err[160];
    CU_ASSERT_EQUAL(dp_live_parse_arg(&d, "--runs", "3", err, sizeof err), 0);
    CU_ASSERT_EQUAL(dp_live_parse_arg(&d, "--serve", "8080", err, sizeof err), 1);
    CU_ASSERT(d.serve == 1 && d.port == 8080);
    CU_ASSERT_EQUAL(dp_live_parse_arg(&d, "--serve", "0", err, sizeof err), 1);
    CU_ASSERT_EQUAL(d.port, 0u);
    CU_ASSERT_EQUAL(dp_live_parse_arg(&d, "--serve", "65536", err, sizeof err), -1);
    CU_ASSERT_STRING_EQUAL(err, "--serve: '65536' is not a port in 0..65535");
    CU_ASSERT_EQUAL(dp_live_parse_arg(&d, "--serve", "-1", err, sizeof err), -1);
    CU_ASSERT_EQUAL(dp_live_parse_arg(&d, "--serve", NULL, err, sizeof err), -1);
    CU_ASSERT_STRING_EQUAL(err, "--serve: needs a value");
    CU_ASSERT_EQUAL(dp_live_parse_arg(&d, "--speed", "4", err, sizeof err), 1);
    CU_ASSERT_EQUAL(d.speed, 4.0);
    CU_ASSERT_EQUAL(dp_live_parse_arg(&d, "--speed", "0", err, sizeof err), -1);
    CU_ASSERT_EQUAL(dp_live_parse_arg(&d, "--speed", "101", err, sizeof err), -1);
    CU_ASSERT_EQUAL(dp_live_parse_arg(&d, "--speed", "nan", err, sizeof err), -1);
    CU_ASSERT_EQUAL(dp_live_parse_arg(&d, "--bind", "localhost", err, sizeof err), -1);
    CU_ASSERT_STRING_EQUAL(err, "--bind: 'localhost' is not a numeric IPv4 or IPv6 address");
    CU_ASSERT_EQUAL(dp_live_parse_arg(&d, "--bind", "::1", err, sizeof err), 1);
    CU_ASSERT_STRING_EQUAL(d.bind, "::1");
    CU_ASSERT_EQUAL(dp_live_parse_arg(&d, "--bind", "0.0.0.0", err, sizeof err), 1);
}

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
    CU_ASSERT_EQUAL(get(f.port, "/", NULL, resp, sizeof resp), 409); /* the first GET took the seat */
    const char put[] = "PUT /index.html HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\nConnection: close\r\n\r\n";
    char req[256];
    snprintf(req, sizeof req, "DELETE / HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nConnection: close\r\n\r\n", f.port);
    CU_ASSERT_EQUAL(request(f.port, req, strlen(req), resp, sizeof resp), 405);
    CU_ASSERT(request(f.port, put, sizeof put - 1, resp, sizeof resp) >= 400);
    finish(&f);
    CU_ASSERT_EQUAL(f.rc, 0);
}

/* A loopback server answers only to its own names (DNS rebinding), and a grasp only from its own page. */
static void test_host_and_origin(void)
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

    char cookie[128];
    CU_ASSERT_EQUAL(get(f.port, "/", NULL, resp, sizeof resp), 200);
    CU_ASSERT_FATAL(cookie_of(resp, cookie, sizeof cookie) == 0);
    CU_ASSERT(strstr(resp, "HttpOnly; SameSite=Strict") != NULL);
    char ev[4096];
    int s = open_stream(f.port, cookie, ev, sizeof ev);
    CU_ASSERT(s >= 0);
    snprintf(req, sizeof req,
             "POST /grasp HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nOrigin: http://evil.example\r\nCookie: %s\r\n"
             "Content-Length: 3\r\nConnection: close\r\n\r\n0.9",
             f.port, cookie);
    CU_ASSERT_EQUAL(request(f.port, req, strlen(req), resp, sizeof resp), 403);
    snprintf(req, sizeof req,
             "POST /grasp HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nOrigin: http://127.0.0.1:%u\r\nCookie: %s\r\n"
             "Content-Length: 3\r\nConnection: close\r\n\r\n0.9",
             f.port, f.port, cookie);
    CU_ASSERT_EQUAL(request(f.port, req, strlen(req), resp, sizeof resp), 200);
    CU_ASSERT(strstr(resp, "{\"k\":") != NULL);
    if (s >= 0)
        close(s);
    finish(&f);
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
    /* a body larger than a grasp, declared and chunked */
    char cookie[128], ev[4096];
    CU_ASSERT_EQUAL(get(f.port, "/", NULL, resp, sizeof resp), 200);
    CU_ASSERT_FATAL(cookie_of(resp, cookie, sizeof cookie) == 0);
    int s = open_stream(f.port, cookie, ev, sizeof ev);
    CU_ASSERT(s >= 0);
    n = snprintf(req, 512,
                 "POST /grasp HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nCookie: %s\r\nContent-Length: 1000000\r\n\r\n", f.port,
                 cookie);
    CU_ASSERT_EQUAL(request(f.port, req, (size_t)n, resp, sizeof resp), 413);
    n = snprintf(req, 512,
                 "POST /grasp HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nCookie: %s\r\nTransfer-Encoding: chunked\r\n"
                 "Connection: close\r\n\r\n",
                 f.port, cookie);
    for (int i = 0; i < 10; ++i)
        n += snprintf(req + n, 512, "10\r\n0.90000000000000\r\n");
    n += snprintf(req + n, 64, "0\r\n\r\n");
    CU_ASSERT_EQUAL(request(f.port, req, (size_t)n, resp, sizeof resp), 413);
    /* bad grasps */
    CU_ASSERT_EQUAL(post_grasp(f.port, cookie, "1.5", resp, sizeof resp), 400);
    CU_ASSERT_EQUAL(post_grasp(f.port, cookie, "nan", resp, sizeof resp), 400);
    CU_ASSERT_EQUAL(post_grasp(f.port, cookie, "", resp, sizeof resp), 400);
    CU_ASSERT_EQUAL(post_grasp(f.port, cookie, "0.9", resp, sizeof resp), 200);
    /* still serving */
    CU_ASSERT_EQUAL(get(f.port, "/app.js", NULL, resp, sizeof resp), 200);
    if (s >= 0)
        close(s);
    free(req);
    finish(&f);
}

/* Junk on the wire, half requests, abrupt closes: refused or dropped, and the server goes on. */
static void test_junk(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 500, 4.0, 0.2) == 0);
    const char *junk[] = {"\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03",
                          "GARBAGE\r\n\r\n",
                          "GET\r\n\r\n",
                          "GET / HTTP/9.9\r\n\r\n",
                          "\r\n\r\n\r\n",
                          "GET / HTTP/1.1\r\nHost 127.0.0.1\r\n\r\n",
                          "POST /grasp HTTP/1.1\r\nContent-Length: -5\r\n\r\n"};
    for (size_t i = 0; i < sizeof junk / sizeof junk[0]; ++i) {
        int code = request(f.port, junk[i], strlen(junk[i]), resp, sizeof resp);
        CU_ASSERT(code == 0 || code >= 400);
    }
    for (int i = 0; i < 20; ++i) { /* connect and close at once, and half a request */
        int s = connect_to(f.port);
        if (s >= 0 && i % 2)
            send_all(s, "GET /app", 8);
        if (s >= 0)
            close(s);
    }
    CU_ASSERT_EQUAL(get(f.port, "/app.js", NULL, resp, sizeof resp), 200);
    finish(&f);
    CU_ASSERT_EQUAL(f.rc, 0);
}

/* One teacher at a time: a second page gets "in use"; the seat frees itself after its page went away. */
static void test_one_teacher(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 1000, 2.0, 0.3) == 0);
    char a[128], b[128], ev[8192];
    CU_ASSERT_EQUAL(get(f.port, "/", NULL, resp, sizeof resp), 200);
    CU_ASSERT_FATAL(cookie_of(resp, a, sizeof a) == 0);
    int s = open_stream(f.port, a, ev, sizeof ev);
    CU_ASSERT_FATAL(s >= 0);
    /* the second visitor */
    CU_ASSERT_EQUAL(get(f.port, "/", NULL, resp, sizeof resp), 409);
    CU_ASSERT(strstr(resp, "In use") != NULL);
    CU_ASSERT(strstr(resp, "Set-Cookie") == NULL);
    CU_ASSERT_EQUAL(get(f.port, "/", "dp_teacher=00000000000000000000000000000000", resp, sizeof resp), 409);
    CU_ASSERT_EQUAL(post_grasp(f.port, NULL, "0.9", resp, sizeof resp), 403);
    CU_ASSERT_EQUAL(post_grasp(f.port, "dp_teacher=00000000000000000000000000000000", "0.9", resp, sizeof resp), 403);
    CU_ASSERT_EQUAL(get(f.port, "/events", NULL, resp, sizeof resp), 403);
    /* the teacher reloads: same seat */
    CU_ASSERT_EQUAL(get(f.port, "/", a, resp, sizeof resp), 200);
    CU_ASSERT_EQUAL(post_grasp(f.port, a, "0.9", resp, sizeof resp), 200);
    /* the teacher leaves; within the grace the seat is still theirs, after it anyone's */
    close(s);
    sleep_s(0.1);
    CU_ASSERT_EQUAL(get(f.port, "/", NULL, resp, sizeof resp), 409);
    sleep_s(0.4);
    CU_ASSERT_EQUAL(get(f.port, "/", NULL, resp, sizeof resp), 200);
    CU_ASSERT_FATAL(cookie_of(resp, b, sizeof b) == 0);
    CU_ASSERT(strcmp(a, b) != 0);
    CU_ASSERT_EQUAL(get(f.port, "/events", a, resp, sizeof resp), 403); /* the old seat is gone */
    CU_ASSERT_EQUAL(post_grasp(f.port, a, "0.9", resp, sizeof resp), 403);
    finish(&f);
}

/* A dropped stream lets go of the grasp; the same page reconnects and gets the whole run again. */
static void test_reconnect(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 1000, 4.0, 5.0) == 0);
    char a[128], ev[1 << 15];
    CU_ASSERT_EQUAL(get(f.port, "/", NULL, resp, sizeof resp), 200);
    CU_ASSERT_FATAL(cookie_of(resp, a, sizeof a) == 0);
    int s = open_stream(f.port, a, ev, sizeof ev);
    CU_ASSERT_FATAL(s >= 0);
    CU_ASSERT(strstr(ev, "data: [[0,") || read_until(s, ev, sizeof ev, "data: [[0,"));
    CU_ASSERT_EQUAL(post_grasp(f.port, a, "0.9", resp, sizeof resp), 200);
    sleep_s(0.3);
    close(s); /* the network goes: the run must not keep the grasp */
    sleep_s(0.3);
    s = open_stream(f.port, a, ev, sizeof ev);
    CU_ASSERT_FATAL(s >= 0);
    CU_ASSERT(strstr(ev, "data: [[0,") || read_until(s, ev, sizeof ev, "data: [[0,")); /* the history from the start */
    /* a second stream of the same seat replaces the first, which ends */
    int s2 = open_stream(f.port, a, ev, sizeof ev);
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

/* The grasps posted are the run's US, exactly from the iteration the server acknowledged. */
static void test_grasp_recorded(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 600, 4.0, 5.0) == 0);
    char a[128], ev[4096];
    CU_ASSERT_EQUAL(get(f.port, "/", NULL, resp, sizeof resp), 200);
    CU_ASSERT_FATAL(cookie_of(resp, a, sizeof a) == 0);
    int s = open_stream(f.port, a, ev, sizeof ev);
    CU_ASSERT_FATAL(s >= 0);
    const char *g[] = {"0.9", "0", "0.5", "0.75", "0"};
    long k[5];
    double v[5] = {0.9, 0.0, 0.5, 0.75, 0.0};
    for (int i = 0; i < 5; ++i) {
        sleep_s(0.25);
        k[i] = -1;
        CU_ASSERT_EQUAL(post_grasp(f.port, a, g[i], resp, sizeof resp), 200);
        const char *j = strstr(resp, "{\"k\":");
        if (j)
            k[i] = atol(j + 5);
    }
    close(s);
    pthread_join(f.thread, NULL);
    const dp_trace_t *t = dp_run_trace(f.run);
    CU_ASSERT_EQUAL(t->n, 600u);
    for (int i = 0; i < 5; ++i)
        CU_ASSERT(k[i] > 0 && k[i] < 600 && (i == 0 || k[i] > k[i - 1]));
    long wrong = 0;
    for (size_t r = 0; r < t->n; ++r) {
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

/* The run keeps its pace whatever the clients do: none, one that never reads, one that sends slowly. */
static void test_pace(void)
{
    fixture_t f;
    /* 500 iterations of 20 ms at 5x real time: 2 s */
    CU_ASSERT_FATAL(start(&f, 500, 5.0, 5.0) == 0);
    char a[128];
    CU_ASSERT_EQUAL(get(f.port, "/", NULL, resp, sizeof resp), 200);
    CU_ASSERT_FATAL(cookie_of(resp, a, sizeof a) == 0);
    int slow = connect_to(f.port);
    int rcv = 1024;
    setsockopt(slow, SOL_SOCKET, SO_RCVBUF, &rcv, sizeof rcv);
    char req[512];
    int n = snprintf(req, sizeof req, "GET /events HTTP/1.1\r\nHost: 127.0.0.1:%u\r\nCookie: %s\r\n\r\n", f.port, a);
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
    printf("\n  500 iterations at 5x with a stalled reader: %.2f s (2.00 paced)\n", f.took);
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

/* SIGINT (Ctrl-C) ends a live run early and says so. */
static void test_interrupt(void)
{
    fixture_t f;
    CU_ASSERT_FATAL(start(&f, 100000, 1.0, 5.0) == 0);
    sleep_s(0.2);
    double t0 = now_s();
    kill(getpid(), SIGINT); /* blocked in every thread: the run's wait takes it */
    pthread_join(f.thread, NULL);
    CU_ASSERT_EQUAL(f.rc, 1);
    CU_ASSERT(now_s() - t0 < 1.0);
    CU_ASSERT(dp_run_trace(f.run)->n < 1000u);
    dp_live_destroy(f.live);
    dp_run_destroy(f.run);
}

/* The program: the line it prints, its refusals, and Ctrl-C leaving no file. */
static void test_program(void)
{
    char cmd[1024], line[512];
    snprintf(cmd, sizeof cmd, "%s/paint_sim --serve 70000", dp_test_bin());
    CU_ASSERT_EQUAL(dp_test_sh(cmd, line, sizeof line, NULL), 2);
    CU_ASSERT_STRING_EQUAL(line, "paint_sim: --serve: '70000' is not a port in 0..65535 (see --help)\n");
    snprintf(cmd, sizeof cmd, "%s/paint_sim --serve 0 --condition both", dp_test_bin());
    CU_ASSERT_EQUAL(dp_test_sh(cmd, line, sizeof line, NULL), 2);
    snprintf(cmd, sizeof cmd, "%s/paint_sim --serve 0 --bind 10.255.255.254 --out %s/o", dp_test_bin(), tmpdir);
    CU_ASSERT_EQUAL(dp_test_sh(cmd, line, sizeof line, NULL), 1);
    CU_ASSERT(strstr(line, "cannot listen on 10.255.255.254") != NULL);

    /* started, told to stop once it listens: exit 130, the output folder holds no result */
    char out[320], path[400];
    snprintf(out, sizeof out, "%s/ctrlc", tmpdir);
    int pipefd[2];
    CU_ASSERT_FATAL(pipe(pipefd) == 0);
    snprintf(path, sizeof path, "%s/paint_sim", dp_test_bin());
    pid_t pid = fork();
    if (pid == 0) {
        char err_path[320];
        snprintf(err_path, sizeof err_path, "%s/ctrlc.err", tmpdir);
        int e = open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(pipefd[1], 1);
        if (e >= 0)
            dup2(e, 2);
        close(pipefd[0]);
        execl(path, "paint_sim", "--serve", "0", "--quiet", "--out", out, (char *)NULL);
        _exit(127);
    }
    close(pipefd[1]);
    struct pollfd pf = {pipefd[0], POLLIN, 0};
    char got[256] = "";
    size_t n = 0;
    while (n + 1 < sizeof got && !strchr(got, '\n') && poll(&pf, 1, (int)(IO_TIMEOUT_S * 1000)) == 1) {
        ssize_t r = read(pipefd[0], got + n, sizeof got - 1 - n);
        if (r <= 0)
            break;
        n += (size_t)r;
        got[n] = '\0';
    }
    close(pipefd[0]);
    unsigned port = 0;
    CU_ASSERT(sscanf(got, "paint_sim: open http://127.0.0.1:%u/\n", &port) == 1 && port > 0);
    CU_ASSERT(port == 0 || get(port, "/app.js", NULL, resp, sizeof resp) == 200);
    kill(pid, SIGINT);
    int status = 0;
    double end = now_s() + IO_TIMEOUT_S;
    pid_t w;
    while ((w = waitpid(pid, &status, WNOHANG)) == 0 && now_s() < end)
        sleep_s(0.02);
    if (w == 0) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
    }
    CU_ASSERT(w == pid && WIFEXITED(status) && WEXITSTATUS(status) == 130);
    snprintf(path, sizeof path, "%s/ctrlc.err", tmpdir);
    FILE *ef = fopen(path, "r");
    char msg[256] = "";
    if (ef) {
        if (!fgets(msg, sizeof msg, ef))
            msg[0] = '\0';
        fclose(ef);
    }
    remove(path);
    CU_ASSERT_STRING_EQUAL(msg, "paint_sim: interrupted by signal 2: no partial file left\n");
    const char *files[] = {"summary.csv", "trace_adaptive_0.csv", "config.yaml", "fig_trace.png",
                           "paint_adaptive_0.png"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; ++i) {
        snprintf(path, sizeof path, "%s/%s", out, files[i]);
        CU_ASSERT(access(path, F_OK) != 0);
        remove(path);
    }
    rmdir(out);
}

/*
 * The idle close: a connection that sends half a request and then nothing is closed by the server after
 * the def's idle seconds (1 here; DP_LIVE_IDLE_TIMEOUT_S = 15 by default), not held open for good; the server goes on.
 */
static void test_idle_close(void)
{
    fixture_t f;
    memset(&f, 0, sizeof f);
    dp_config_default(&f.cfg);
    f.cfg.iterations = 50;
    f.cfg.runs = 1;
    dp_live_def_t d;
    dp_live_def_default(&d);
    CU_ASSERT_EQUAL(d.idle, DP_LIVE_IDLE_TIMEOUT_S);
    d.serve = 1;
    d.speed = DP_LIVE_MAX_SPEED;
    d.flush_wait = 0.0;
    char err[256];
    d.idle = 0; /* "never" to libmicrohttpd: refused */
    CU_ASSERT_PTR_NULL(dp_live_create(&d, &f.cfg, DP_COND_ADAPTIVE, err, sizeof err));
    d.idle = 1;
    f.run = dp_run_create(&f.cfg, DP_COND_ADAPTIVE, 1, err, sizeof err);
    CU_ASSERT_PTR_NOT_NULL_FATAL(f.run);
    f.live = dp_live_create(&d, &f.cfg, DP_COND_ADAPTIVE, err, sizeof err);
    CU_ASSERT_PTR_NOT_NULL_FATAL(f.live);
    f.port = dp_live_port(f.live);
    CU_ASSERT_FATAL(pthread_create(&f.thread, NULL, run_thread, &f) == 0);
    int s = connect_to(f.port);
    CU_ASSERT_FATAL(s >= 0);
    const char half[] = "GET /app.js HTTP/1.1\r\nHost: 127.0.0.1";
    CU_ASSERT_EQUAL(send_all(s, half, strlen(half)), 0);
    const double t0 = now_s();
    char buf[256];
    ssize_t r = recv(s, buf, sizeof buf, 0); /* the client's own timeout is IO_TIMEOUT_S = 5 s */
    const double waited = now_s() - t0;
    printf("\n    half a request, then silence: closed by the server after %.2f s (recv %zd)", waited, r);
    CU_ASSERT(r == 0 && waited >= 0.5 && waited < 3.5);
    close(s);
    CU_ASSERT_EQUAL(get(f.port, "/app.js", NULL, resp, sizeof resp), 200);
    finish(&f);
}

int main(void)
{
    dp_test_tmpsub(tmpdir, sizeof tmpdir, "live");
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("live", NULL, NULL);
    CU_add_test(s, "options: --serve, --speed, --bind and their refusals", test_parse_arg);
    CU_add_test(s, "only the embedded paths: traversal and unknown paths are 404", test_paths);
    CU_add_test(s, "Host checked on loopback, grasp Origin checked", test_host_and_origin);
    CU_add_test(s, "headers, URL and bodies bounded", test_sizes);
    CU_add_test(s, "junk and abrupt clients: refused, server goes on", test_junk);
    CU_add_test(s, "one teacher: a second gets in use; the seat frees after the grace", test_one_teacher);
    CU_add_test(s, "a dropped stream lets go; reconnection gets the whole run", test_reconnect);
    CU_add_test(s, "the grasps posted are the run's US from the acknowledged iteration", test_grasp_recorded);
    CU_add_test(s, "pace kept with a stalled reader, a slow sender, or no page", test_pace);
    CU_add_test(s, "SIGINT ends the run early", test_interrupt);
    CU_add_test(s, "paint_sim --serve: the line, the refusals, Ctrl-C leaves no file", test_program);
    CU_add_test(s, "an idle connection is closed after the def's idle seconds; the server goes on", test_idle_close);
    int rc = dp_cu_run();
    char path[320];
    snprintf(path, sizeof path, "%s/o", tmpdir);
    rmdir(path);
    rmdir(tmpdir);
    return rc;
}
