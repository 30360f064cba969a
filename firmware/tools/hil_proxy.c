/* The HIL tests' fault injector: a Unix-socket proxy between paint_sim and a board that drops, corrupts, delays or cuts
 * frames. */
#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include "dacpaint/link.h"

static const char usage[] =
    "usage: hil_proxy LISTEN.sock BOARD.sock FAULT [LIFETIME_S]\n"
    "FAULT (N counts frames from 1, host-to-board unless -reply):\n"
    "  none | drop:N | corrupt:N | drop-reply:N | corrupt-reply:N | delay-reply:N:MS\n"
    "  stall:N:MS (host-to-board frames held MS ms from frame N: the board hears nothing)\n"
    "  blackhole:N (nothing passes either way from frame N on) | cut:N (both connections closed at frame N)\n"
    "Counts the board's HOLD replies and prints them, with what it did, on stderr.\n";

/* One direction: the frame being received, and the frames queued with the time each may leave. */
#define QUEUE 512
typedef struct {
    int from, to;
    unsigned char cur[DP_LINK_MAX_WIRE + 16];
    size_t cur_n;
    unsigned char q[QUEUE][DP_LINK_MAX_WIRE + 16];
    size_t q_n[QUEUE];
    double q_at[QUEUE];
    size_t head, tail;
    long frames;
    double hold_until;
} dir_t;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int unix_addr(const char *path, struct sockaddr_un *a)
{
    memset(a, 0, sizeof *a);
    a->sun_family = AF_UNIX;
    if (strlen(path) >= sizeof a->sun_path)
        return -1;
    strcpy(a->sun_path, path);
    return 0;
}

static void enqueue(dir_t *d, const unsigned char *p, size_t n, double at)
{
    if ((d->tail + 1) % QUEUE == d->head)
        return; /* full: the frame is lost, as on an overrun line */
    memcpy(d->q[d->tail], p, n);
    d->q_n[d->tail] = n;
    d->q_at[d->tail] = at;
    d->tail = (d->tail + 1) % QUEUE;
}

/* Frames whose time has come, in order: a held frame holds those behind it. -1 when the peer is gone. */
static int flush(dir_t *d, double t)
{
    while (d->head != d->tail && d->q_at[d->head] <= t && d->hold_until <= t) {
        if (send(d->to, d->q[d->head], d->q_n[d->head], MSG_NOSIGNAL) < 0)
            return -1;
        d->head = (d->head + 1) % QUEUE;
    }
    return 0;
}

/* The next wake-up the queue needs, in ms (-1: none). */
static int next_ms(const dir_t *d, double t)
{
    if (d->head == d->tail)
        return -1;
    double at = d->q_at[d->head] > d->hold_until ? d->q_at[d->head] : d->hold_until;
    const double ms = (at - t) * 1000.0;
    return ms < 0 ? 0 : (int)ms + 1;
}

int main(int argc, char **argv)
{
    if (argc < 4 || argc > 5) {
        fputs(usage, stderr);
        return 2;
    }
    char kind[32] = "none";
    long fn = 0, ms = 0;
    if (strcmp(argv[3], "none") != 0 && sscanf(argv[3], "%31[a-z-]:%ld:%ld", kind, &fn, &ms) < 2) {
        fputs(usage, stderr);
        return 2;
    }
    const int reply_side = strstr(kind, "-reply") != NULL;
    const double lifetime = argc == 5 ? atof(argv[4]) : 120.0;
    signal(SIGPIPE, SIG_IGN);

    struct sockaddr_un la, ba;
    if (unix_addr(argv[1], &la) != 0 || unix_addr(argv[2], &ba) != 0) {
        fprintf(stderr, "hil_proxy: socket path too long\n");
        return 2;
    }
    const int ls = socket(AF_UNIX, SOCK_STREAM, 0);
    if (ls < 0 || bind(ls, (struct sockaddr *)&la, sizeof la) != 0 || listen(ls, 1) != 0) {
        fprintf(stderr, "hil_proxy: %s: %s\n", argv[1], strerror(errno));
        return 1;
    }
    const double t_end = now_s() + lifetime;
    struct pollfd lp = {ls, POLLIN, 0};
    if (poll(&lp, 1, (int)(lifetime * 1000.0)) <= 0) {
        fprintf(stderr, "hil_proxy: nobody connected within %.0f s\n", lifetime);
        unlink(argv[1]);
        return 1;
    }
    const int host = accept(ls, NULL, NULL);
    close(ls);
    unlink(argv[1]);
    const int board = socket(AF_UNIX, SOCK_STREAM, 0);
    if (host < 0 || board < 0 || connect(board, (struct sockaddr *)&ba, sizeof ba) != 0) {
        fprintf(stderr, "hil_proxy: %s: %s\n", argv[2], strerror(errno));
        return 1;
    }

    static dir_t up, down; /* up: host to board; down: board to host */
    up.from = host, up.to = board;
    down.from = board, down.to = host;
    dp_link_rx_t rx;
    dp_link_rx_init(&rx);
    dp_link_frame_t f;
    long holds = 0;
    int blackhole = 0;
    for (;;) {
        const double t = now_s();
        if (t > t_end) {
            fprintf(stderr, "hil_proxy: lifetime over\n");
            break;
        }
        if (flush(&up, t) != 0 || flush(&down, t) != 0)
            break;
        int wait = 200;
        const int a = next_ms(&up, t), b = next_ms(&down, t);
        if (a >= 0 && a < wait)
            wait = a;
        if (b >= 0 && b < wait)
            wait = b;
        struct pollfd pf[2] = {{host, POLLIN, 0}, {board, POLLIN, 0}};
        if (poll(pf, 2, wait) < 0 && errno != EINTR)
            break;
        int closed = 0;
        for (int i = 0; i < 2; ++i) {
            if (!(pf[i].revents & (POLLIN | POLLHUP | POLLERR)))
                continue;
            dir_t *d = i == 0 ? &up : &down;
            unsigned char buf[512];
            const ssize_t r = recv(d->from, buf, sizeof buf, 0);
            if (r <= 0) {
                closed = 1;
                break;
            }
            for (ssize_t j = 0; j < r; ++j) {
                if (d->cur_n < sizeof d->cur)
                    d->cur[d->cur_n++] = buf[j];
                if (buf[j] != 0)
                    continue;
                const long k = ++d->frames;
                const int hit = (d == &down) == reply_side && k == fn;
                if (d == &down) /* what the board said: its HOLD commands are counted */
                    for (size_t m = 0; m < d->cur_n; ++m)
                        if (dp_link_rx_byte(&rx, d->cur[m], &f) && f.type == (DP_LINK_SENSOR | DP_LINK_REPLY) &&
                            f.len > 0 && f.payload[0] == DP_LINK_CMD_HOLD)
                            fprintf(stderr, "hil_proxy: the board answered HOLD (no movement), %ld so far\n", ++holds);
                if (hit && !strcmp(kind, "cut")) {
                    fprintf(stderr, "hil_proxy: cut both connections at frame %ld\n", k);
                    close(host);
                    close(board);
                    return 0;
                }
                if (hit && !strcmp(kind, "blackhole")) {
                    fprintf(stderr, "hil_proxy: nothing passes from frame %ld on\n", k);
                    blackhole = 1;
                }
                if (blackhole) {
                    d->cur_n = 0;
                    continue;
                }
                if (hit && (!strcmp(kind, "drop") || !strcmp(kind, "drop-reply"))) {
                    fprintf(stderr, "hil_proxy: dropped frame %ld\n", k);
                } else {
                    double at = t;
                    if (hit && (!strcmp(kind, "corrupt") || !strcmp(kind, "corrupt-reply"))) {
                        unsigned char *c = &d->cur[d->cur_n / 2];
                        *c = (unsigned char)(*c ^ 0x55u) ? (unsigned char)(*c ^ 0x55u) : (unsigned char)(*c ^ 0xAAu);
                        fprintf(stderr, "hil_proxy: corrupted frame %ld\n", k);
                    } else if (hit && !strcmp(kind, "delay-reply")) {
                        at = t + 1e-3 * (double)ms;
                        fprintf(stderr, "hil_proxy: delayed frame %ld by %ld ms\n", k, ms);
                    } else if (hit && !strcmp(kind, "stall")) {
                        d->hold_until = t + 1e-3 * (double)ms;
                        fprintf(stderr, "hil_proxy: host-to-board held for %ld ms from frame %ld\n", ms, k);
                    }
                    enqueue(d, d->cur, d->cur_n, at);
                }
                d->cur_n = 0;
            }
        }
        if (closed || flush(&up, now_s()) != 0 || flush(&down, now_s()) != 0)
            break;
    }
    close(host);
    close(board);
    return 0;
}
