/* libFuzzer target: cereb_replay's CSV header check and row parser, and the cerebellum on the rows it accepts. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/cereb.h"
#include "dacpaint/coeffs.h"
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/num.h"
#include "dacpaint/replay.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);


static void fail(const char *what, const char *line, size_t len)
{
    fprintf(stderr, "fuzz_replay: %s; row '%.*s'\n", what, (int)(len > 200 ? 200 : len), line);
    abort();
}

/* Two cerebella: the default one (D = 15) and an extreme one (D = 0, eta 0.5, k_noi 1, tiny w_max). */
typedef struct {
    dp_cereb_t c;
    dp_cereb_basis_t basis[DP_CEREB_MAX_BASES];
    uint8_t cs_ring[DP_CEREB_MAX_DELAY];
    int32_t cr_ring[DP_CEREB_MAX_DELAY];
} cereb_box_t;

static cereb_box_t boxes[2];
static dp_cereb_config_t cfgs[2];

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_error_t why;
    if (dp_config_map_cereb(&cfg, &cfgs[0], &why) != DP_OK)
        abort();
    cfg.delta = 0.0;
    cfg.eta = 0.5;
    cfg.k_noi = 1.0;
    cfg.weight_limit = 1e-6;
    if (dp_config_map_cereb(&cfg, &cfgs[1], &why) != DP_OK)
        abort();
    return 0;
}

static void check_rejection(const dp_error_t *err, const char *line, size_t len)
{
    size_t n = strnlen(err->message, sizeof err->message);
    if (n == 0 || n == sizeof err->message)
        fail("rejected without a message (or an unterminated one)", line, len);
    if (strchr(err->message, '\n'))
        fail("the message spans more than one line", line, len);
}

static void step_all(const dp_replay_row_t *row, const char *line, size_t len)
{
    if (row->cs >= 1u << DP_CEREB_N_CS || !(row->us >= 0.0 && row->us <= 1.0))
        fail("an accepted row holds values outside the format", line, len);
    for (int b = 0; b < 2; ++b) {
        dp_cereb_t *c = &boxes[b].c;
        uint32_t us_clamp = c->stats.us_clamp;
        dp_cereb_out_t out;
        dp_cereb_step(c, row->cs, dp_q30_from_double_sat(row->us), &out);
        if (out.cr_q30 < 0 || out.cr_q30 > DP_Q30_ONE || out.e_q30 < -DP_Q30_ONE || out.e_q30 > DP_Q30_ONE)
            fail("CR or e outside its range", line, len);
        if (c->stats.us_clamp != us_clamp)
            fail("an accepted US in [0, 1] was clamped", line, len);
        for (size_t i = 0; i < (size_t)DP_CEREB_N_CS * c->cfg.n_replicas; ++i) {
            const dp_cereb_basis_t *s = &c->mem.basis[i];
            if (s->w < -c->cfg.w_max_q28 || s->w > c->cfg.w_max_q28 || s->p > (uint32_t)DP_Q30_ONE ||
                s->u > (uint32_t)DP_Q30_ONE)
                fail("a weight or filter state left its range", line, len);
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    for (int b = 0; b < 2; ++b) {
        dp_cereb_mem_t mem = {boxes[b].basis, DP_CEREB_MAX_BASES, boxes[b].cs_ring, boxes[b].cr_ring,
                              DP_CEREB_MAX_DELAY};
        if (dp_cereb_init(&boxes[b].c, &cfgs[b], mem) != DP_OK)
            abort();
    }
    dp_num_locale_t guard;
    if (dp_num_locale_enter(&guard) != 0)
        abort();
    const char *text = (const char *)data;
    size_t start = 0;
    int first = 1;
    while (start < size || first) {
        const char *nl = start < size ? memchr(text + start, '\n', size - start) : NULL;
        size_t end = nl ? (size_t)(nl - text) : size;
        const char *line = text + start;
        size_t len = end - start;
        dp_error_t err;
        memset(&err, 'X', sizeof err);
        if (first) {
            if (dp_replay_check_header(line, len, &err) != 0)
                check_rejection(&err, line, len);
            first = 0;
        } else {
            dp_replay_row_t row;
            if (dp_replay_parse_row(line, len, &row, &err) != 0)
                check_rejection(&err, line, len);
            else
                step_all(&row, line, len);
        }
        if (!nl)
            break;
        start = end + 1;
    }
    dp_num_locale_leave(&guard);
    return 0;
}
