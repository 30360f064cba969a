/* Hardware in the loop, the host's side: a board (emulated or real) that runs the controller over a serial link. */
#ifndef DACPAINT_HIL_H
#define DACPAINT_HIL_H

#include <stddef.h>

#include "dacpaint/error.h"
#include "dacpaint/experiment.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What to connect to and how long to wait (host wall time; docs/embedded.md, "Timeouts"). */
typedef struct {
    /*
     * qemu:m4 | qemu:m0 | qemu:rv32: the project's board image on its emulated board, its UART on a Unix socket;
     * a path: a serial device (termios, raw 8N1 at baud) or a Unix socket a board's UART is on.
     */
    const char *target;
    long baud;          /* serial devices only */
    const char *images; /* folder of <target>-O2/hil.elf (NULL: build/cross beside the program) */
    double period;      /* s, the control period Ts */
    double margin;      /* s, added to the period: the longest a reply may take (0.25) */
    int tries;          /* sends of one request before the board counts as silent (3) */
    double recover;     /* s, how long re-handshakes are tried after that before giving up (5) */
    int verbose;        /* 1: faults and recoveries reported on stderr */
} dp_hil_def_t;

void dp_hil_def_default(dp_hil_def_t *d);

typedef struct dp_hil dp_hil_t;

/*
 * Starts the emulator (qemu:*) or opens the device, and shakes hands: the board's core id must be the
 * host's (the same core sources), its protocol version this one. NULL with the reason in err (no position).
 */
dp_hil_t *dp_hil_open(const dp_hil_def_t *def, dp_error_t *err);
/* Closes the link; an emulator started by dp_hil_open is stopped (SIGTERM, then SIGKILL after 2 s) and reaped. */
void dp_hil_close(dp_hil_t *h);

/* The run's controller backend (experiment.h) served by the board; valid while h is open. */
void dp_hil_backend(dp_hil_t *h, dp_ctrl_backend_t *be);

/* What the link saw: for the report on stderr and the tests. */
typedef struct {
    unsigned long requests, retries, bad_frames, stale_frames, holds, rehandshakes;
    /* The board's own figures (STATS), read at dp_hil_report. */
    unsigned long steps, ticks_sum, ticks_max, ticks_per_ms, stack_used, ram_static;
} dp_hil_stats_t;

/* Reads the board's figures into the stats and prints one line on stderr when verbose. 0, or -1 when it is silent. */
int dp_hil_report(dp_hil_t *h, dp_hil_stats_t *st);

#ifdef __cplusplus
}
#endif

#endif
