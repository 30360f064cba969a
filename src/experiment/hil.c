/* The host's side of hardware in the loop: transport, handshake, retries and recovery (docs/embedded.md). */
#include "dacpaint/hil.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <termios.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif
#include <time.h>
#include <unistd.h>

#include "dacpaint/link.h"

/* The core id of this build (mk/hil.mk): a board built from other core sources is refused at HELLO. */
#ifndef DP_CORE_ID
#error "DP_CORE_ID: build this file through mk/hil.mk"
#endif

/* The largest learned-state image (dp_cereb_save_size at the core's capacities). */
#define IMAGE_CAP 4096u
/* How long the emulator may take to open its UART socket. */
#define QEMU_START_S 10.0
/*
 * The reply window of the requests outside the control loop (CONFIG, LOAD, SAVE, RESUME, STATS): their frames are
 * up to 7 times a sensor frame, and an emulated UART moves a byte in 0.1-1 ms, more on a loaded machine.
 */
#define BULK_WINDOW_S 2.0
/* How long a stopped emulator may take to exit before SIGKILL. */
#define QEMU_STOP_S 2.0

struct dp_hil {
    dp_hil_def_t def;
    char target[128];
    int fd, is_socket;
    pid_t qemu;
    char dir[256], sock[320], log[320];
    dp_link_rx_t rx;
    dp_link_frame_t frame;
    uint8_t in[512];
    size_t in_n, in_pos;
    uint8_t tx[DP_LINK_MAX_WIRE];
    uint8_t payload[DP_LINK_MAX_PAYLOAD];
    uint16_t ctl_seq; /* sequence numbers of the requests other than SENSOR */
    uint16_t seq;     /* the last SENSOR sequence number sent */
    long k;           /* iterations served in the current run, for the messages */
    dp_link_hello_t hello;
    uint32_t config_hash;
    uint8_t image[IMAGE_CAP];
    dp_hil_stats_t st;
};

void dp_hil_def_default(dp_hil_def_t *d)
{
    memset(d, 0, sizeof *d);
    d->baud = 115200;
    d->period = 0.02;
    d->margin = 0.25;
    d->tries = 3;
    d->recover = 5.0;
    /* An emulator slowed down on purpose (instruction tracing) needs a longer reply window: seconds. */
    const char *m = getenv("DP_HIL_MARGIN");
    if (m && atof(m) > 0)
        d->margin = atof(m);
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void say(const dp_hil_t *h, const char *fmt, ...)
{
    if (!h->def.verbose)
        return;
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "paint_sim: hil %s: ", h->target);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

/* The reason into *err (no file position: the link has none); returns -1. */
static int fail(dp_error_t *err, const char *fmt, ...)
{
    char m[sizeof err->message];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(m, sizeof m, fmt, ap);
    va_end(ap);
    return dp_error_set(err, "%s", m);
}

/* ---- bytes ---- */

static int send_frame(dp_hil_t *h, uint8_t type, uint16_t seq, const uint8_t *p, size_t len)
{
    const size_t n = dp_link_encode(type, seq, p, len, h->tx, sizeof h->tx);
    const double deadline = now_s() + BULK_WINDOW_S; /* a port that never drains is a dead link */
    for (size_t off = 0; off < n;) {
        if (now_s() > deadline)
            return -1;
        const ssize_t w =
            h->is_socket ? send(h->fd, h->tx + off, n - off, MSG_NOSIGNAL) : write(h->fd, h->tx + off, n - off);
        if (w > 0) {
            off += (size_t)w;
        } else if (w < 0 && (errno == EAGAIN || errno == EINTR)) {
            struct pollfd pf = {h->fd, POLLOUT, 0};
            (void)poll(&pf, 1, 100);
        } else {
            return -1;
        }
    }
    ++h->st.requests;
    return 0;
}

/* The next frame before the deadline: 1 (in h->frame), 0 on time-out, -1 when the link closed, -2 on a bad frame. */
static int recv_frame(dp_hil_t *h, double deadline)
{
    for (;;) {
        while (h->in_pos < h->in_n) {
            const uint32_t bad0 = h->rx.bad_crc + h->rx.bad_cobs + h->rx.bad_version + h->rx.too_long;
            const int got = dp_link_rx_byte(&h->rx, h->in[h->in_pos++], &h->frame);
            if (got)
                return 1;
            if (h->rx.bad_crc + h->rx.bad_cobs + h->rx.bad_version + h->rx.too_long != bad0) {
                ++h->st.bad_frames;
                return -2;
            }
        }
        const double left = deadline - now_s();
        if (left <= 0)
            return 0;
        struct pollfd pf = {h->fd, POLLIN, 0};
        const int pr = poll(&pf, 1, (int)(left * 1000.0) + 1);
        if (pr < 0 && errno != EINTR)
            return -1;
        if (pr <= 0)
            continue;
        const ssize_t r = read(h->fd, h->in, sizeof h->in);
        if (r == 0)
            return -1;
        if (r < 0) {
            if (errno == EAGAIN || errno == EINTR)
                continue;
            return -1;
        }
        h->in_n = (size_t)r;
        h->in_pos = 0;
    }
}

/*
 * One request and its reply (or the board's ERROR about it), each try waiting one period plus the margin (the
 * control loop's requests) or BULK_WINDOW_S (the others);
 * replies to other requests (late, repeated) are skipped. 0 (reply in h->frame), -1 silent after every
 * try, -2 the link closed.
 */
static int transact(dp_hil_t *h, uint8_t type, uint16_t seq, const uint8_t *p, size_t len)
{
    const double loop = h->def.period + h->def.margin;
    const double window =
        type == DP_LINK_SENSOR || type == DP_LINK_HELLO ? loop : (loop > BULK_WINDOW_S ? loop : BULK_WINDOW_S);
    for (int t = 0; t < h->def.tries; ++t) {
        if (t > 0)
            ++h->st.retries;
        if (send_frame(h, type, seq, p, len) != 0)
            return -2;
        const double deadline = now_s() + window;
        for (;;) {
            const int r = recv_frame(h, deadline);
            if (r == -1)
                return -2;
            if (r == 0 || r == -2)
                break; /* silent or garbled: send again */
            const dp_link_frame_t *f = &h->frame;
            const int ours = f->seq == seq && (f->type == (type | DP_LINK_REPLY) ||
                                               (f->type == DP_LINK_ERROR && f->len == 3 && f->payload[2] == type));
            if (ours)
                return 0;
            ++h->st.stale_frames;
        }
    }
    return -1;
}

static const char *err_name(uint8_t code)
{
    switch (code) {
    case DP_LINK_ERR_TYPE:
        return "unknown request";
    case DP_LINK_ERR_LENGTH:
        return "malformed request";
    case DP_LINK_ERR_STATE:
        return "request out of order";
    case DP_LINK_ERR_SEQ:
        return "sequence number out of order";
    case DP_LINK_ERR_CONFIG:
        return "controller config refused by the board's core";
    case DP_LINK_ERR_CAPACITY:
        return "controller config larger than the board's memory";
    case DP_LINK_ERR_IMAGE:
        return "learned state refused by the board's core";
    default:
        return "unknown error";
    }
}

/* ---- handshake ---- */

static int hello(dp_hil_t *h, dp_error_t *err)
{
    uint8_t p[4];
    dp_link_put_u32(p, DP_CORE_ID);
    const uint16_t seq = ++h->ctl_seq;
    const int r = transact(h, DP_LINK_HELLO, seq, p, sizeof p);
    if (r != 0)
        return r;
    if (h->frame.type != (DP_LINK_HELLO | DP_LINK_REPLY) ||
        dp_link_get_hello(h->frame.payload, h->frame.len, &h->hello) != DP_OK) {
        fail(err, "%s: the board's HELLO reply is malformed", h->target);
        return -3;
    }
    if (h->hello.core_id != DP_CORE_ID) {
        fail(err,
             "%s: the board runs another core build (core id %08x, this host %08x): rebuild and flash its image "
             "(make hil-firmware)",
             h->target, (unsigned)h->hello.core_id, (unsigned)DP_CORE_ID);
        return -3;
    }
    return 0;
}

/* HELLO until it is answered or the recovery time is over: 0, or -1 with the reason. */
static int hello_within(dp_hil_t *h, double seconds, const char *when, dp_error_t *err)
{
    const double t0 = now_s();
    for (;;) {
        const int r = hello(h, err);
        if (r == 0)
            return 0;
        if (r == -3)
            return -1;
        if (r == -2)
            return fail(err, "%s: the link closed %s", h->target, when);
        if (now_s() - t0 > seconds)
            return fail(err, "%s: the board is silent (no reply for %.1f s %s): link cut or board stopped", h->target,
                        now_s() - t0, when);
    }
}

/*
 * After a silent board or a watchdog hold: the plant waits (the run does not advance) while the host shakes
 * hands again; the board must still hold this run's controller at the last step sent or the one before.
 */
static int recover(dp_hil_t *h, const char *why, dp_error_t *err)
{
    char when[96];
    snprintf(when, sizeof when, "at iteration %ld", h->k);
    say(h, "%s %s: safe hold, re-handshake", why, when);
    if (hello_within(h, h->def.recover, when, err) != 0)
        return -1;
    const dp_link_hello_t *b = &h->hello;
    if (!(b->flags & DP_LINK_F_CONFIGURED) || b->config_hash != h->config_hash)
        return fail(err, "%s: the board lost the run's controller %s (reset?): the run cannot continue exactly",
                    h->target, when);
    if (b->last_seq != h->seq && b->last_seq != (uint16_t)(h->seq - 1u))
        return fail(err, "%s: the board is at step %u, the host at %u %s", h->target, (unsigned)b->last_seq,
                    (unsigned)h->seq, when);
    if (b->flags & DP_LINK_F_HELD) {
        ++h->st.holds;
        say(h, "the board's watchdog stopped its movements %s (host silent for more than %u ms)", when,
            (unsigned)b->watchdog_ms);
        uint8_t p[2];
        dp_link_put_u16(p, b->last_seq);
        const int r = transact(h, DP_LINK_RESUME, ++h->ctl_seq, p, sizeof p);
        if (r != 0 || h->frame.type != (DP_LINK_RESUME | DP_LINK_REPLY))
            return fail(err, "%s: the board did not resume %s", h->target, when);
    }
    ++h->st.rehandshakes;
    say(h, "resumed %s", when);
    return 0;
}

/* A request that must be answered; a silent board is recovered (once per failure) before trying again. */
static int must(dp_hil_t *h, uint8_t type, uint16_t seq, const uint8_t *p, size_t len, const char *what,
                dp_error_t *err)
{
    for (;;) {
        const int r = transact(h, type, seq, p, len);
        if (r == 0) {
            if (h->frame.type == DP_LINK_ERROR)
                return fail(err, "%s: the board refused %s at iteration %ld: %s (%u)", h->target, what, h->k,
                            err_name(h->frame.payload[0]), (unsigned)h->frame.payload[1]);
            return 0;
        }
        if (r == -2)
            return fail(err, "%s: the link closed at iteration %ld", h->target, h->k);
        if (recover(h, "the board is silent", err) != 0)
            return -1;
    }
}

/* ---- the controller backend ---- */

static int be_start(void *ctx, const dp_ctrl_t *ctrl, dp_error_t *err)
{
    dp_hil_t *h = ctx;
    const dp_cereb_config_t *cc = &ctrl->cereb.cfg;
    if (ctrl->context)
        return fail(err, "%s: the board image has no contextual layer (context.enabled: false)", h->target);
    if (ctrl->dirzones)
        return fail(err, "%s: the board image has no direction-tuned microzones (cerebellum.directional: false)",
                    h->target);
    if (cc->n_replicas > h->hello.max_replicas || cc->delay > h->hello.max_delay)
        return fail(err, "%s: cerebellum.replicas %u and delay %u iterations exceed the board's %u and %u", h->target,
                    (unsigned)cc->n_replicas, (unsigned)cc->delay, (unsigned)h->hello.max_replicas,
                    (unsigned)h->hello.max_delay);
    const size_t image_len = dp_cereb_save(&ctrl->cereb, h->image, sizeof h->image);
    if (image_len == 0 || image_len > h->hello.max_image)
        return fail(err, "%s: the learned state (%zu bytes) exceeds the board's %u", h->target,
                    dp_cereb_save_size(&ctrl->cereb), (unsigned)h->hello.max_image);
    h->k = 0;
    h->seq = 0;
    h->config_hash = dp_link_config_hash(cc, &ctrl->reactive.cfg, ctrl->adaptive, (uint16_t)image_len);
    const size_t len = dp_link_put_config(cc, &ctrl->reactive.cfg, ctrl->adaptive, (uint16_t)image_len, h->payload);
    uint8_t cfg[DP_LINK_CONFIG_MAX_BYTES];
    memcpy(cfg, h->payload, len);
    const int r = transact(h, DP_LINK_CONFIG, ++h->ctl_seq, cfg, len);
    if (r != 0)
        return fail(err, "%s: the board did not answer CONFIG", h->target);
    if (h->frame.type == DP_LINK_ERROR)
        return fail(err, "%s: the board refused the config: %s (%u)", h->target, err_name(h->frame.payload[0]),
                    (unsigned)h->frame.payload[1]);
    if (h->frame.len != 4 || dp_link_get_u32(h->frame.payload) != h->config_hash)
        return fail(err, "%s: the board's config hash %08x is not the host's %08x", h->target,
                    h->frame.len == 4 ? (unsigned)dp_link_get_u32(h->frame.payload) : 0u, (unsigned)h->config_hash);
    for (size_t off = 0; off < image_len; off += DP_LINK_CHUNK) {
        const size_t c = image_len - off < DP_LINK_CHUNK ? image_len - off : DP_LINK_CHUNK;
        uint8_t chunk[4 + DP_LINK_CHUNK];
        const size_t cl = dp_link_put_chunk((uint16_t)off, (uint16_t)image_len, h->image + off, c, chunk);
        if (transact(h, DP_LINK_LOAD, ++h->ctl_seq, chunk, cl) != 0)
            return fail(err, "%s: the board did not answer LOAD", h->target);
        if (h->frame.type == DP_LINK_ERROR)
            return fail(err, "%s: the board refused the learned state: %s (%u)", h->target,
                        err_name(h->frame.payload[0]), (unsigned)h->frame.payload[1]);
        if (h->frame.len != 2 || dp_link_get_u16(h->frame.payload) != off + c)
            return fail(err, "%s: the board acknowledged the wrong LOAD chunk", h->target);
    }
    return 0;
}

static int be_step(void *ctx, const dp_ctrl_in_t *in, const int32_t *home_q24, dp_ctrl_out_t *out, dp_error_t *err)
{
    dp_hil_t *h = ctx;
    dp_link_sensor_t s;
    memset(&s, 0, sizeof s);
    s.in = *in;
    if (home_q24) {
        s.set_home = 1;
        s.home_q24[0] = home_q24[0];
        s.home_q24[1] = home_q24[1];
    }
    uint8_t p[DP_LINK_SENSOR_BYTES];
    const size_t len = dp_link_put_sensor(&s, p);
    ++h->seq;
    for (;;) {
        if (must(h, DP_LINK_SENSOR, h->seq, p, len, "a sensor frame", err) != 0)
            return -1;
        dp_link_command_t c;
        if (dp_link_get_command(h->frame.payload, h->frame.len, &c) != DP_OK)
            return fail(err, "%s: malformed command at iteration %ld", h->target, h->k);
        if (c.status == DP_LINK_CMD_STEP) {
            *out = c.out;
            ++h->k;
            return 0;
        }
        /* The board's watchdog fired: it holds until the host has shaken hands again. */
        if (recover(h, "the board's watchdog holds", err) != 0)
            return -1;
    }
}

static int be_finish(void *ctx, dp_ctrl_t *ctrl, dp_error_t *err)
{
    dp_hil_t *h = ctx;
    size_t total = 0, got = 0;
    do {
        uint8_t p[2];
        dp_link_put_u16(p, (uint16_t)got);
        if (must(h, DP_LINK_SAVE, ++h->ctl_seq, p, sizeof p, "SAVE", err) != 0)
            return -1;
        uint16_t off, tot;
        const uint8_t *data;
        size_t c;
        if (dp_link_get_chunk(h->frame.payload, h->frame.len, &off, &tot, &data, &c) != DP_OK || off != got ||
            tot > sizeof h->image || (c == 0 && got < tot))
            return fail(err, "%s: malformed SAVE chunk", h->target);
        total = tot;
        memcpy(h->image + got, data, c);
        got += c;
    } while (got < total);
    const dp_status_t st = dp_cereb_load(&ctrl->cereb, h->image, total);
    if (st != DP_OK)
        return fail(err, "%s: the board's learned state does not load on the host (status %d)", h->target, (int)st);
    return 0;
}

void dp_hil_backend(dp_hil_t *h, dp_ctrl_backend_t *be)
{
    be->ctx = h;
    be->start = be_start;
    be->step = be_step;
    be->finish = be_finish;
}

int dp_hil_report(dp_hil_t *h, dp_hil_stats_t *st)
{
    const int r = transact(h, DP_LINK_STATS, ++h->ctl_seq, NULL, 0);
    dp_link_stats_t s;
    if (r != 0 || h->frame.type != (DP_LINK_STATS | DP_LINK_REPLY) ||
        dp_link_get_stats(h->frame.payload, h->frame.len, &s) != DP_OK) {
        *st = h->st;
        return -1;
    }
    h->st.steps = s.steps;
    h->st.ticks_sum = s.ticks_sum;
    h->st.ticks_max = s.ticks_max;
    h->st.ticks_per_ms = s.ticks_per_ms;
    h->st.stack_used = s.stack_used;
    h->st.ram_static = s.ram_static;
    *st = h->st;
    const double us = s.ticks_per_ms ? 1000.0 / (double)s.ticks_per_ms : 0.0;
    say(h,
        "%lu steps, %.3f us mean, %.3f us worst per step (board clock); stack %u B, static RAM %u B; "
        "link: %lu requests, %lu retries, %lu bad frames, %lu stale, %lu holds, %lu re-handshakes",
        (unsigned long)s.steps, s.steps ? us * (double)s.ticks_sum / (double)s.steps : 0.0, us * (double)s.ticks_max,
        (unsigned)s.stack_used, (unsigned)s.ram_static, h->st.requests, h->st.retries, h->st.bad_frames,
        h->st.stale_frames, h->st.holds, h->st.rehandshakes);
    return 0;
}

/* ---- transports ---- */

/* The image folder: def->images, $DP_HIL_IMAGES, or build/cross beside this program (build/bin or build/asan/bin). */
static int image_path(const dp_hil_def_t *d, const char *dir, char *out, size_t n)
{
    const char *base = d->images ? d->images : getenv("DP_HIL_IMAGES");
    if (base) {
        snprintf(out, n, "%s/%s/hil.elf", base, dir);
        return access(out, R_OK);
    }
    char exe[PATH_MAX];
    const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len <= 0)
        return -1;
    exe[len] = '\0';
    char *slash = strrchr(exe, '/');
    if (!slash)
        return -1;
    *slash = '\0';
    static const char *const ups[] = {"/../cross", "/../../cross"};
    for (size_t i = 0; i < sizeof ups / sizeof ups[0]; ++i) {
        snprintf(out, n, "%s%s/%s/hil.elf", exe, ups[i], dir);
        if (access(out, R_OK) == 0)
            return 0;
    }
    return -1;
}

static int connect_unix(const char *path)
{
    struct sockaddr_un a;
    memset(&a, 0, sizeof a);
    a.sun_family = AF_UNIX;
    if (strlen(path) >= sizeof a.sun_path) {
        errno = ENAMETOOLONG;
        return -1;
    }
    strcpy(a.sun_path, path);
    const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    if (fd < 0)
        return -1;
    if (connect(fd, (const struct sockaddr *)&a, sizeof a) != 0) {
        const int e = errno;
        close(fd);
        errno = e;
        return -1;
    }
    return fd;
}

static int baud_speed(long baud, speed_t *sp)
{
    static const struct {
        long b;
        speed_t s;
    } t[] = {{9600, B9600}, {19200, B19200}, {38400, B38400}, {57600, B57600}, {115200, B115200}, {230400, B230400}};
    for (size_t i = 0; i < sizeof t / sizeof t[0]; ++i)
        if (t[i].b == baud) {
            *sp = t[i].s;
            return 0;
        }
    return -1;
}

/* A serial device, raw 8N1 at the rate asked, non-blocking reads (poll does the waiting). */
static int open_tty(dp_hil_t *h, dp_error_t *err)
{
    speed_t sp;
    if (baud_speed(h->def.baud, &sp) != 0)
        return fail(err, "--baud %ld: not one of 9600 19200 38400 57600 115200 230400", h->def.baud);
    h->fd = open(h->target, O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (h->fd < 0)
        return fail(err, "%s: %s", h->target, strerror(errno));
    struct termios t;
    if (tcgetattr(h->fd, &t) != 0)
        return fail(err, "%s: not a serial port (%s)", h->target, strerror(errno));
    t.c_iflag &= ~(tcflag_t)(IGNBRK | BRKINT | PARMRK | ISTRIP | INLCR | IGNCR | ICRNL | IXON | IXOFF);
    t.c_oflag &= ~(tcflag_t)OPOST;
    t.c_lflag &= ~(tcflag_t)(ECHO | ECHONL | ICANON | ISIG | IEXTEN);
    t.c_cflag &= ~(tcflag_t)(CSIZE | PARENB | CSTOPB);
    t.c_cflag |= CS8 | CLOCAL | CREAD;
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    if (cfsetispeed(&t, sp) != 0 || cfsetospeed(&t, sp) != 0 || tcsetattr(h->fd, TCSANOW, &t) != 0)
        return fail(err, "%s: cannot set raw %ld baud (%s)", h->target, h->def.baud, strerror(errno));
    (void)tcflush(h->fd, TCIOFLUSH);
    return 0;
}

/* The project's board image on its emulated board, the UART on a Unix socket in a private folder. */
static int start_qemu(dp_hil_t *h, const char *board, dp_error_t *err)
{
    const char *dir, *machine;
    if (!strcmp(board, "m4"))
        dir = "m4-O2", machine = "mps2-an386";
    else if (!strcmp(board, "m0"))
        dir = "m0plus-O2", machine = "microbit";
    else if (!strcmp(board, "rv32"))
        dir = "rv32-O2", machine = "virt";
    else
        return fail(err, "--hil qemu:%s: not one of qemu:m4, qemu:m0, qemu:rv32", board);
    char elf[PATH_MAX + 64];
    if (image_path(&h->def, dir, elf, sizeof elf) != 0)
        return fail(err, "--hil %s: no board image %s/hil.elf (make hil-firmware)", h->target, dir);
    const char *tmp = getenv("TMPDIR");
    snprintf(h->dir, sizeof h->dir, "%s/dacpaint-hil-XXXXXX", tmp && *tmp && strlen(tmp) < 64 ? tmp : "/tmp");
    if (!mkdtemp(h->dir)) {
        h->dir[0] = '\0';
        return fail(err, "--hil %s: no temporary folder (%s)", h->target, strerror(errno));
    }
    snprintf(h->sock, sizeof h->sock, "%s/uart.sock", h->dir);
    snprintf(h->log, sizeof h->log, "%s/qemu.log", h->dir);
    char serial[400], loader[PATH_MAX + 100];
    snprintf(serial, sizeof serial, "unix:%s,server=on,wait=on", h->sock);
    snprintf(loader, sizeof loader, "loader,file=%s", elf);
    const char *argv[40];
    int a = 0;
    argv[a++] = strcmp(board, "rv32") ? "qemu-system-arm" : "qemu-system-riscv32";
    argv[a++] = "-M";
    argv[a++] = machine;
    if (!strcmp(board, "m4"))
        argv[a++] = "-cpu", argv[a++] = "cortex-m4";
    if (!strcmp(board, "rv32"))
        argv[a++] = "-bios", argv[a++] = "none", argv[a++] = "-kernel", argv[a++] = elf;
    else
        argv[a++] = "-device", argv[a++] = loader;
    argv[a++] = "-nographic";
    argv[a++] = "-monitor";
    argv[a++] = "none";
    argv[a++] = "-nic";
    argv[a++] = "none";
    argv[a++] = "-serial";
    argv[a++] = serial;
    /* Extra emulator options, e.g. "-icount shift=0" for the instruction counts (scripts/hil_rt.sh). */
    char extra[256] = "";
    const char *ex = getenv("DP_HIL_QEMU_ARGS");
    if (ex)
        snprintf(extra, sizeof extra, "%s", ex);
    for (char *tok = strtok(extra, " "); tok && a < 38; tok = strtok(NULL, " "))
        argv[a++] = tok;
    argv[a] = NULL;
    h->qemu = fork();
    if (h->qemu < 0)
        return fail(err, "--hil %s: fork: %s", h->target, strerror(errno));
    if (h->qemu == 0) {
#ifdef __linux__
        (void)prctl(PR_SET_PDEATHSIG, SIGKILL); /* a host killed outright leaves no emulator behind */
#endif
        const int in = open("/dev/null", O_RDONLY), lg = open(h->log, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        if (in >= 0)
            dup2(in, 0);
        if (lg >= 0)
            dup2(lg, 1), dup2(lg, 2);
        execvp(argv[0], (char *const *)argv);
        _exit(127);
    }
    const double t0 = now_s();
    for (;;) {
        int status;
        if (waitpid(h->qemu, &status, WNOHANG) == h->qemu) {
            h->qemu = 0;
            char tail[200] = "";
            FILE *f = fopen(h->log, "r");
            if (f) {
                size_t m = fread(tail, 1, sizeof tail - 1, f);
                tail[m] = '\0';
                fclose(f);
                for (char *c = tail; *c; ++c)
                    if (*c == '\n')
                        *c = ' ';
            }
            return fail(err, "--hil %s: %s exited at start (%s)", h->target, argv[0],
                        WIFEXITED(status) && WEXITSTATUS(status) == 127 ? "not installed" : tail);
        }
        h->fd = connect_unix(h->sock);
        if (h->fd >= 0)
            break;
        if (now_s() - t0 > QEMU_START_S)
            return fail(err, "--hil %s: the emulator did not open its UART within %.0f s", h->target, QEMU_START_S);
        nanosleep(&(struct timespec){0, 10 * 1000 * 1000}, NULL);
    }
    h->is_socket = 1;
    return 0;
}

dp_hil_t *dp_hil_open(const dp_hil_def_t *def, dp_error_t *err)
{
    dp_hil_t *h = calloc(1, sizeof *h);
    if (!h) {
        dp_error_set(err, "out of memory");
        return NULL;
    }
    h->def = *def;
    h->fd = -1;
    snprintf(h->target, sizeof h->target, "%s", def->target);
    h->def.target = h->target;
    if (h->def.tries < 1)
        h->def.tries = 1;
    dp_link_rx_init(&h->rx);
    int r;
    if (!strncmp(def->target, "qemu:", 5)) {
        r = start_qemu(h, def->target + 5, err);
    } else {
        struct stat s;
        if (stat(def->target, &s) != 0)
            r = fail(err, "--hil %s: %s", def->target, strerror(errno));
        else if (S_ISSOCK(s.st_mode)) {
            h->fd = connect_unix(def->target);
            h->is_socket = 1;
            r = h->fd < 0 ? fail(err, "--hil %s: %s", def->target, strerror(errno)) : 0;
        } else if (S_ISCHR(s.st_mode))
            r = open_tty(h, err);
        else
            r = fail(err, "--hil %s: neither qemu:m4|m0|rv32, a serial device nor a socket", def->target);
    }
    if (r == 0)
        r = hello_within(h, h->def.recover, "at the handshake", err);
    if (r != 0) {
        dp_hil_close(h);
        return NULL;
    }
    say(h, "board target %u, core %08x, capacity %u replicas, delay %u, image %u B, watchdog %u ms",
        (unsigned)h->hello.target, (unsigned)h->hello.core_id, (unsigned)h->hello.max_replicas,
        (unsigned)h->hello.max_delay, (unsigned)h->hello.max_image, (unsigned)h->hello.watchdog_ms);
    return h;
}

void dp_hil_close(dp_hil_t *h)
{
    if (!h)
        return;
    if (h->fd >= 0)
        close(h->fd);
    if (h->qemu > 0) {
        kill(h->qemu, SIGTERM);
        const double t0 = now_s();
        int status;
        while (waitpid(h->qemu, &status, WNOHANG) == 0) {
            if (now_s() - t0 > QEMU_STOP_S) {
                kill(h->qemu, SIGKILL);
                (void)waitpid(h->qemu, &status, 0);
                break;
            }
            nanosleep(&(struct timespec){0, 10 * 1000 * 1000}, NULL);
        }
    }
    if (h->dir[0]) {
        (void)unlink(h->sock);
        (void)unlink(h->log);
        (void)rmdir(h->dir);
    }
    free(h);
}
