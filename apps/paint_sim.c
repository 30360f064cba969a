/* paint_sim: the painting experiment's command line: options, then the protocol (protocol.h), then its result in words. */
#include <arpa/inet.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dacpaint/config.h"
#include "dacpaint/error.h"
#include "dacpaint/file_read.h"
#include "dacpaint/hil.h"
#include "dacpaint/live.h"
#include "dacpaint/num.h"
#include "dacpaint/protocol.h"

#define PROG "paint_sim"
#define PAINT_SIM_MAX_WEIGHTS_BYTES (16u << 20) /* far above any saved cerebellum (1183 B by default) */

static const char usage[] =
    "usage: paint_sim [--config FILE.yaml] [--out DIR] [--runs N] [--seed S]\n"
    "                 [--condition reactive|adaptive|both] [--iterations N]\n"
    "                 [--save-weights FILE] [--load-weights FILE] [--jobs N] [--trace csv|none]\n"
    "                 [--frames DIR] [--frames-every N] [--no-render] [--quiet] [--help]\n"
    "                 [--serve PORT [--speed X] [--bind ADDR [--allow-remote]]]\n"
    "                 [--hil qemu:m4|qemu:m0|qemu:rv32|DEVICE [--baud B]]\n"
    "Runs the paper's painting experiment; writes summary.csv, trace_<condition>_<run>.csv,\n"
    "paintings and figures (PNG) and config.yaml into DIR (default out/).\n"
    "--jobs N runs N runs at a time (default: the machine's cores); the outputs do not depend on N.\n"
    "--trace none writes no trace files.\n"
    "--frames DIR: with cs.source camera, every N-th camera frame (--frames-every, default 1) as PNG in DIR,\n"
    "  of the first run only (DIR/frame_NNNNNN.png, N the frame's number).\n"
    "--save-weights FILE: '-' is stdout; a FIFO, device or symlink is written through, never replaced.\n"
    "--hil: the controller runs on a board over its serial link, the runs one at a time; qemu:* starts the\n"
    "project's board image under QEMU, a DEVICE (e.g. /dev/ttyACM0) is a real board at --baud (115200);\n"
    "the outputs are the same as without --hil (docs/embedded.md, \"Hardware in the loop\").\n"
    "--serve: one run (adaptive unless --condition) paced in real time (x --speed), taught by a person\n"
    "in the browser at the address printed (docs/live.md). --bind beyond loopback needs --allow-remote.\n";

typedef struct {
    const char *config, *out, *save_weights, *load_weights, *condition, *frames, *hil;
    long runs, iterations, jobs, frames_every, baud;
    long long seed;
    int has_runs, has_iterations, has_seed, no_render, quiet, no_trace;
    int serve; /* --serve given: a live run (docs/live.md) */
    dp_live_def_t live;
} options_t;

static int bad_usage(const char *fmt, const char *arg)
{
    fprintf(stderr, PROG ": ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, " (see --help)\n");
    return 2;
}

/* A whole decimal number in [lo, hi], in the config's strict syntax; checked before any work. */
static int parse_long(const char *s, long long lo, long long hi, long long *out)
{
    long long v;
    if (!s || dp_num_parse_integer(s, strlen(s), &v) != DP_NUM_OK || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

/*
 * The options of a live run: "--serve PORT", "--speed X", "--bind ADDR" (each with a value) and
 * "--allow-remote". The number of arguments taken (1 or 2), 0 when name is none of them, -1 with a
 * one-line reason in err when the value is missing or bad.
 */
static int parse_live_option(options_t *o, const char *name, const char *value, char *err, size_t err_len)
{
    dp_live_def_t *d = &o->live;
    if (!strcmp(name, "--allow-remote")) {
        d->allow_remote = 1;
        return 1;
    }
    int which = !strcmp(name, "--serve") ? 1 : !strcmp(name, "--speed") ? 2 : !strcmp(name, "--bind") ? 3 : 0;
    if (!which)
        return 0;
    if (!value) {
        snprintf(err, err_len, "%s: needs a value", name);
        return -1;
    }
    if (which == 1) {
        long long p;
        if (parse_long(value, 0, 65535, &p) != 0) {
            snprintf(err, err_len, "--serve: '%s' is not a port in 0..65535", value);
            return -1;
        }
        o->serve = 1;
        d->port = (unsigned)p;
    } else if (which == 2) {
        double v;
        if (dp_num_parse_double(value, strlen(value), &v) != DP_NUM_OK || !(v > 0.0) || v > DP_LIVE_MAX_SPEED) {
            snprintf(err, err_len, "--speed: '%s' is not a number in (0, %g]", value, DP_LIVE_MAX_SPEED);
            return -1;
        }
        d->speed = v;
    } else {
        unsigned char a[16];
        if (strlen(value) >= sizeof d->bind ||
            (inet_pton(AF_INET, value, a) != 1 && inet_pton(AF_INET6, value, a) != 1)) {
            snprintf(err, err_len, "--bind: '%s' is not a numeric IPv4 or IPv6 address", value);
            return -1;
        }
        snprintf(d->bind, sizeof d->bind, "%s", value);
    }
    return 2;
}

static int parse_options(int argc, char **argv, options_t *o)
{
    memset(o, 0, sizeof *o);
    o->out = "out";
    o->frames_every = 1;
    dp_live_def_default(&o->live);
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        long long n;
        char why[160];
        int live = parse_live_option(o, a, v, why, sizeof why);
        if (live < 0)
            return bad_usage("%s", why);
        if (live > 0) {
            i += live - 1;
        } else if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(usage, stdout);
            exit(0);
        } else if (!strcmp(a, "--no-render")) {
            o->no_render = 1;
        } else if (!strcmp(a, "--quiet")) {
            o->quiet = 1;
        } else if (!strcmp(a, "--config") || !strcmp(a, "--out") || !strcmp(a, "--save-weights") ||
                   !strcmp(a, "--load-weights") || !strcmp(a, "--condition") || !strcmp(a, "--runs") ||
                   !strcmp(a, "--seed") || !strcmp(a, "--iterations") || !strcmp(a, "--jobs") ||
                   !strcmp(a, "--trace") || !strcmp(a, "--frames") || !strcmp(a, "--frames-every") ||
                   !strcmp(a, "--hil") || !strcmp(a, "--baud")) {
            if (!v)
                return bad_usage("%s: needs a value", a);
            ++i;
            if (!strcmp(a, "--config"))
                o->config = v;
            else if (!strcmp(a, "--out"))
                o->out = v;
            else if (!strcmp(a, "--save-weights"))
                o->save_weights = v;
            else if (!strcmp(a, "--load-weights"))
                o->load_weights = v;
            else if (!strcmp(a, "--hil"))
                o->hil = v;
            else if (!strcmp(a, "--baud")) {
                if (parse_long(v, 300, 4000000, &n) != 0)
                    return bad_usage("--baud: '%s' is not a whole number in 300..4000000", v);
                o->baud = (long)n;
            } else if (!strcmp(a, "--condition")) {
                if (strcmp(v, "reactive") && strcmp(v, "adaptive") && strcmp(v, "both"))
                    return bad_usage("--condition: '%s' is not reactive, adaptive or both", v);
                o->condition = v;
            } else if (!strcmp(a, "--runs")) {
                if (parse_long(v, 1, 10000, &n))
                    return bad_usage("--runs: '%s' is not a whole number in 1..10000", v);
                o->runs = (long)n;
                o->has_runs = 1;
            } else if (!strcmp(a, "--jobs")) {
                if (parse_long(v, 1, 256, &n))
                    return bad_usage("--jobs: '%s' is not a whole number in 1..256", v);
                o->jobs = (long)n;
            } else if (!strcmp(a, "--trace")) {
                if (strcmp(v, "csv") && strcmp(v, "none"))
                    return bad_usage("--trace: '%s' is not csv or none", v);
                o->no_trace = !strcmp(v, "none");
            } else if (!strcmp(a, "--frames")) {
                o->frames = v;
            } else if (!strcmp(a, "--frames-every")) {
                if (parse_long(v, 1, 100000000, &n))
                    return bad_usage("--frames-every: '%s' is not a whole number in 1..100000000", v);
                o->frames_every = (long)n;
            } else if (!strcmp(a, "--iterations")) {
                if (parse_long(v, 1, 100000000, &n))
                    return bad_usage("--iterations: '%s' is not a whole number in 1..100000000", v);
                o->iterations = (long)n;
                o->has_iterations = 1;
            } else {
                if (parse_long(v, 0, 4294967295ll, &n))
                    return bad_usage("--seed: '%s' is not a whole number in 0..4294967295", v);
                o->seed = n;
                o->has_seed = 1;
            }
        } else {
            return bad_usage("unknown option '%s'", a);
        }
    }
    return 0;
}

/* Reads a saved cerebellum (--load-weights); 0, or -1 after its one-line message. */
static int read_weights(const char *path, uint8_t **buf, size_t *len)
{
    if ((*buf = (uint8_t *)dp_file_read_all(path, PAINT_SIM_MAX_WEIGHTS_BYTES, len)) != NULL)
        return 0;
    fprintf(stderr, PROG ": %s: cannot read: %s\n", path, strerror(errno));
    return -1;
}

int main(int argc, char **argv)
{
    options_t o;
    int rc = parse_options(argc, argv, &o);
    if (rc)
        return rc;

    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_error_t err;
    if (o.config && dp_config_load_file(&cfg, o.config, &err) != 0) {
        dp_error_print(stderr, PROG, &err);
        return 2;
    }
    if (o.has_runs)
        cfg.runs = o.runs;
    if (o.has_iterations)
        cfg.iterations = o.iterations;
    if (o.has_seed)
        cfg.seed = (unsigned long)o.seed;
    if (o.condition) {
        cfg.run_reactive = strcmp(o.condition, "adaptive") != 0;
        cfg.run_adaptive = strcmp(o.condition, "reactive") != 0;
    }
    if (o.live.allow_remote && !o.serve)
        return bad_usage("%s", "--allow-remote: only with --serve");
    if (o.serve) { /* one run, one condition: adaptive unless said */
        if ((o.has_runs && o.runs != 1) || (o.condition && !strcmp(o.condition, "both")))
            return bad_usage("%s", "--serve: one run of one condition (no --runs, no --condition both)");
        cfg.runs = 1;
        cfg.run_reactive = o.condition && !strcmp(o.condition, "reactive");
        cfg.run_adaptive = !cfg.run_reactive;
    }
    if (dp_config_check(&cfg, &err) != 0) {
        /* The file alone was valid: the clash comes with the command-line options. */
        fprintf(stderr, PROG ": %s: %s (with the command-line options)\n", o.config ? o.config : "(built-in default)",
                err.message);
        return 2;
    }
    /* The config must also build a run (reachable area, valid shapes) before any file is written. */
    if (dp_run_check(&cfg, &err) != 0) {
        fprintf(stderr, PROG ": %s: %s\n", o.config ? o.config : "(built-in default)", err.message);
        return 2;
    }
    dp_protocol_def_t def;
    dp_protocol_def_default(&def);
    def.out_dir = o.out;
    def.traces = !o.no_trace;
    def.render = !o.no_render;
    def.jobs = o.jobs;
    def.save_state = o.save_weights;
    def.state_name = o.load_weights;
    def.progress = isatty(2) && !o.quiet;
    def.frames_dir = o.frames;
    def.frames_every = o.frames_every;
    uint8_t *weights = NULL;
    if (o.load_weights && read_weights(o.load_weights, &weights, &def.state_len) != 0)
        return 2;
    def.state = weights;
    if (dp_protocol_check(&cfg, &def, &err) != 0) {
        dp_error_print(stderr, PROG, &err);
        free(weights);
        return 2;
    }
    if (o.hil && (o.serve || (cfg.context_enabled && cfg.run_adaptive) || (cfg.directional && cfg.run_adaptive))) {
        fprintf(stderr, PROG ": --hil: %s\n",
                o.serve               ? "not with --serve"
                : cfg.context_enabled ? "the board images have no contextual layer (context.enabled)"
                                      : "the board images have no direction-tuned microzones (cerebellum.directional)");
        free(weights);
        return 2;
    }
    /* --hil: the board first (an emulator started, or the device opened, and the handshake), before any file. */
    dp_hil_t *hil = NULL;
    dp_ctrl_backend_t backend;
    if (o.hil) {
        dp_hil_def_t hd;
        dp_hil_def_default(&hd);
        hd.target = o.hil;
        if (o.baud)
            hd.baud = o.baud;
        hd.period = cfg.period;
        hd.verbose = !o.quiet;
        hil = dp_hil_open(&hd, &err);
        if (!hil) {
            dp_error_print(stderr, PROG, &err);
            free(weights);
            return 1;
        }
        dp_hil_backend(hil, &backend);
        def.backend = &backend;
    }
    if (dp_protocol_prepare_dir(o.out, &err) != 0 || (o.frames && dp_protocol_prepare_dir(o.frames, &err) != 0)) {
        dp_error_print(stderr, PROG, &err);
        dp_hil_close(hil);
        free(weights);
        return 1;
    }
    if (o.serve) {
        def.live = dp_live_create(&o.live, &cfg, cfg.run_adaptive ? DP_COND_ADAPTIVE : DP_COND_REACTIVE, &err);
        if (!def.live) {
            dp_error_print(stderr, PROG, &err);
            free(weights);
            return 1;
        }
        if (o.live.allow_remote)
            fprintf(stderr,
                    PROG ": warning: --allow-remote: listening on %s, beyond this machine: anyone who can reach it "
                         "can take the seat and make the robot grasp (plain HTTP, no password; docs/live.md)\n",
                    dp_live_bound(def.live));
        printf(PROG ": open %s\n" PROG ": listening on %s\n", dp_live_url(def.live), dp_live_bound(def.live));
        fflush(stdout);
    }

    dp_protocol_result_t res;
    err.message[0] = '\0';
    int failed = dp_protocol_run(&cfg, &def, &res, &err) != 0;
    dp_live_destroy(def.live);
    if (hil) {
        dp_hil_stats_t hs;
        if (!o.quiet && !failed)
            (void)dp_hil_report(hil, &hs);
        dp_hil_close(hil); /* the emulator, if any, stopped and reaped */
    }
    free(weights);
    const int sig = res.signal;
    if (sig) {
        dp_protocol_result_free(&res);
        fprintf(stderr, PROG ": interrupted by signal %d: no partial file left\n", sig);
        return 128 + sig;
    }
    if (failed && err.message[0])
        dp_error_print(stderr, PROG, &err);
    if (!failed && !o.quiet) {
        dp_protocol_report(stderr, PROG, &res);
        fprintf(stderr, PROG ": results in %s/ (summary.csv, config.yaml%s%s)\n", o.out,
                o.no_trace ? "" : ", trace_<condition>_<run>.csv",
                o.no_render ? "" : "; paintings paint_<condition>_<run>.png, figures fig_*.png");
    }
    dp_protocol_result_free(&res);
    return failed ? 1 : 0;
}
