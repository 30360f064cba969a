/* render_trace: re-renders paintings and figures from saved trace CSVs, without running the simulation. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/config.h"
#include "dacpaint/protocol.h"

#define PROG "render_trace"

static const char usage[] =
    "usage: render_trace [--out DIR] [--config FILE.yaml] trace_*.csv ...\n"
    "Re-renders the painting of each trace (trace_<condition>_<run>.csv -> paint_<condition>_<run>.png)\n"
    "and, given traces of both conditions, fig_trace.png and fig_feedback.png; fig_switch.png when\n"
    "the config switches shape. Shapes, area and picture size come from the config (default: the\n"
    "built-in one). Pictures go to DIR (default: the folder of the first trace).\n";

static int bad_usage(const char *what, const char *arg)
{
    fprintf(stderr, PROG ": %s%s (see --help)\n", what, arg ? arg : "");
    return 2;
}

int main(int argc, char **argv)
{
    const char *out = NULL, *config = NULL;
    /* options may come anywhere; "--" ends them */
    const char **files = calloc((size_t)argc, sizeof *files);
    if (!files) {
        fprintf(stderr, PROG ": out of memory\n");
        return 1;
    }
    size_t n_in = 0;
    int options = 1;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (options && (!strcmp(a, "--help") || !strcmp(a, "-h"))) {
            fputs(usage, stdout);
            free(files);
            return 0;
        } else if (options && (!strcmp(a, "--out") || !strcmp(a, "--config"))) {
            if (i + 1 >= argc) {
                free(files);
                return bad_usage("missing value after ", a);
            }
            *(!strcmp(a, "--out") ? &out : &config) = argv[++i];
        } else if (options && !strcmp(a, "--")) {
            options = 0;
        } else if (options && a[0] == '-' && a[1] != '\0') {
            free(files);
            return bad_usage("unknown option ", a);
        } else {
            files[n_in++] = a;
        }
    }
    if (n_in == 0) {
        free(files);
        return bad_usage("no trace files given", NULL);
    }

    dp_config_t cfg;
    dp_config_default(&cfg);
    if (config) {
        dp_error_t err;
        if (dp_config_load_file(&cfg, config, &err) != 0 || dp_config_check(&cfg, &err) != 0) {
            if (!err.file[0])
                snprintf(err.file, sizeof err.file, "%s", config);
            dp_error_print(stderr, PROG, &err);
            free(files);
            return 2;
        }
    }

    dp_error_t err;
    int rc = dp_protocol_render_traces(&cfg, files, n_in, out, &err);
    if (rc != 0)
        dp_error_print(stderr, PROG, &err);
    free(files);
    return rc == DP_PROTOCOL_BAD_INPUT ? 2 : rc != 0 ? 1 : 0;
}
