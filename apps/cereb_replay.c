/* cereb_replay: the fixed-point cerebellum alone, offline: CS and US rows in, CR and e rows out. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/cereb.h"
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/replay.h"

#define PROG "cereb_replay"
/* Rows of input at most: the output (about 32 B a row) is held in memory until the last row is read, so a bad
 * row leaves stdout empty; 10^7 rows hold about 320 MB (docs/reliability.md, "Limits"). */
#define REPLAY_MAX_ROWS 10000000ul

static const char usage[] = "usage: cereb_replay [--config FILE.yaml] < in.csv > out.csv\n"
                            "Input header " DP_REPLAY_HEADER " (cs as 0/1, us in [0, 1]);\n"
                            "output header " DP_REPLAY_OUT_HEADER ", one row per input row.\n"
                            "Uses the cerebellum and experiment.period sections of the config.\n";

int main(int argc, char **argv)
{
    const char *config = NULL;
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(usage, stdout);
            return 0;
        } else if (!strcmp(argv[i], "--config") && i + 1 < argc) {
            config = argv[++i];
        } else {
            fprintf(stderr, PROG ": unknown or incomplete option '%s' (see --help)\n", argv[i]);
            return 2;
        }
    }
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_error_t err;
    if (config && (dp_config_load_file(&cfg, config, &err) != 0 || dp_config_check(&cfg, &err) != 0)) {
        dp_error_print(stderr, PROG, &err);
        return 2;
    }
    dp_cereb_config_t cc;
    dp_error_t why;
    if (dp_config_map_cereb(&cfg, &cc, &why) != DP_OK) {
        fprintf(stderr, PROG ": %s: %s\n", config ? config : "(built-in default)", why.message);
        return 2;
    }
    static dp_cereb_storage_t mem;
    static dp_cereb_t c;
    if (dp_cereb_init(&c, &cc, dp_cereb_storage_mem(&mem)) != DP_OK) {
        fprintf(stderr, PROG ": the cerebellum refused the config\n");
        return 2;
    }

    char *out;
    size_t out_len;
    int rc = dp_replay_run(stdin, &c, REPLAY_MAX_ROWS, &out, &out_len, &err);
    if (rc != 0) {
        dp_error_print(stderr, PROG, &err); /* the forms of interfaces.md: "cereb_replay: line N: what is wrong" */
        return rc == DP_REPLAY_NO_MEMORY ? 1 : 2;
    }
    size_t written = fwrite(out, 1, out_len, stdout);
    free(out);
    if (written != out_len || fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, PROG ": cannot write the output\n");
        return 1;
    }
    return 0;
}
