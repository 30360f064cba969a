/* CUnit suite of cereb_replay: its row parser, and the program against the double reference on other configs. */
#include <CUnit/CUnit.h>
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/coeffs.h"
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/num.h"
#include "dacpaint/replay.h"
#include "support/cereb_ref.h"
#include "support/cu_run.h"
#include "support/run_cmd.h"
#include "support/tmpdir.h"

static int parse(const char *line, dp_replay_row_t *r, dp_error_t *err)
{
    dp_num_locale_t g;
    CU_ASSERT_FATAL(dp_num_locale_enter(&g) == 0);
    int rc = dp_replay_parse_row(line, strlen(line), r, err);
    dp_num_locale_leave(&g);
    return rc;
}

static void test_parser(void)
{
    dp_replay_row_t r;
    dp_error_t err;
    CU_ASSERT_EQUAL(dp_replay_check_header(DP_REPLAY_HEADER, strlen(DP_REPLAY_HEADER), &err), 0);
    CU_ASSERT_EQUAL(dp_replay_check_header("k,cs0,cs1,cs2,cs3,cs4,us\r", 25, &err), 0);
    CU_ASSERT_EQUAL(dp_replay_check_header("k,cs0,cs1,cs2,cs3,us", 20, &err), -1);
    CU_ASSERT_EQUAL(parse("12,1,0,1,0,1,0.25", &r, &err), 0);
    CU_ASSERT_EQUAL(r.k, 12);
    CU_ASSERT_EQUAL(r.cs, 0x15);
    CU_ASSERT_DOUBLE_EQUAL(r.us, 0.25, 0.0);
    CU_ASSERT_EQUAL(parse("-3,0,0,0,0,0,1\r", &r, &err), 0);
    CU_ASSERT_EQUAL(parse("0,0,0,0,0,0,1e-3", &r, &err), 0);
    CU_ASSERT_DOUBLE_EQUAL(r.us, 0.001, 0.0);
    const char *bad[][2] = {
        {"", "empty"},
        {"1,0,0,0,0,0", "7 fields"},
        {"1,0,0,0,0,0,0,0", "7 fields"},
        {"x,0,0,0,0,0,0", "field 1"},
        {"1.5,0,0,0,0,0,0", "field 1"},
        {"1,2,0,0,0,0,0", "field 2"},
        {"1,0,0,0,0,01,0", "field 6"},
        {"1,0,0,0,0, 1,0", "field 6"},
        {"1,0,0,0,0,0,1.5", "outside [0, 1]"},
        {"1,0,0,0,0,0,-0.1", "outside [0, 1]"},
        {"1,0,0,0,0,0,nan", "field 7"},
        {"1,0,0,0,0,0,inf", "field 7"},
        {"1,0,0,0,0,0,0,5", "7 fields"},
        {"1,0,0,0,0,0,0x1", "field 7"},
        {"1,0,0,0,0,0,", "field 7"},
    };
    for (unsigned i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        CU_ASSERT_EQUAL(parse(bad[i][0], &r, &err), -1);
        CU_ASSERT_PTR_NOT_NULL(strstr(err.message, bad[i][1]));
    }
    /* A comma as decimal point in the program's locale changes nothing. */
    if (setlocale(LC_NUMERIC, "de_DE.UTF-8") || setlocale(LC_NUMERIC, "fr_FR.UTF-8")) {
        CU_ASSERT_EQUAL(parse("1,0,0,0,0,0,0.5", &r, &err), 0);
        CU_ASSERT_DOUBLE_EQUAL(r.us, 0.5, 0.0);
        setlocale(LC_NUMERIC, "C");
    }
}

/* Runs cereb_replay on in_path; returns its exit status and the first stderr line. */
static int replay(const char *config, const char *in_path, const char *out_path, char *line, size_t n)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "%s/cereb_replay %s %s < %s > %s", dp_test_bin(), config ? "--config" : "",
             config ? config : "", in_path, out_path);
    return dp_test_sh(cmd, line, n, NULL);
}

/* Writes the structured stream of CS (from a wandering distance) and US (following the CS) as replay input. */
static void write_stream(const char *path, const dp_config_t *cfg, long n, uint32_t seed)
{
    FILE *f = fopen(path, "w");
    CU_ASSERT_FATAL(f != NULL);
    fprintf(f, "%s\n", DP_REPLAY_HEADER);
    double d = 0.02, v = 0;
    int below = 0;
    uint32_t s = seed;
    for (long k = 0; k < n; ++k) {
        s ^= s << 13, s ^= s >> 17, s ^= s << 5;
        v = 0.9 * v + 0.0006 * ((s >> 8) / 16777216.0 - 0.5);
        d += v;
        if (d < 0)
            d = -d, v = fabs(v);
        if (d > 0.04)
            d = 0.08 - d, v = -fabs(v);
        below = d < cfg->thresholds[0] ? below + 1 : 0;
        double us = below >= 12 ? 0.6 + 0.3 * ((s & 0xFF) / 255.0) : 0.0;
        fprintf(f, "%ld", k);
        for (int i = 0; i < 5; ++i)
            fprintf(f, ",%d", d < cfg->thresholds[i]);
        fprintf(f, ",%.6f\n", us);
    }
    fclose(f);
}

/* cereb_replay against the double reference of model.md (exact gains, stored history) on non-default configs. */
static void test_against_reference(void)
{
    const char *configs[] = {
        "experiment:\n  period: 0.01\ncerebellum:\n  replicas: 6\n  tau_decay: [0.03, 1.5]\n"
        "  tau_rise_ratio: 0.3\n  eta: 0.004\n  k_noi: 0.5\n  delta: 0.25\n",
        "cerebellum:\n  thresholds: [0.004, 0.008, 0.012, 0.02, 0.03]\n  replicas: 12\n  eta: 0.001\n"
        "  k_noi: 0.15\n  delta: 0.5\n  weight_limit: 0.6\n",
        "experiment:\n  period: 0.04\ncerebellum:\n  replicas: 3\n  tau_decay: [0.2, 0.5, 2.0]\n"
        "  tau_rise: [0.05, 0.1, 0.3]\n  delta: 0.0\n",
    };
    for (unsigned c = 0; c < sizeof configs / sizeof configs[0]; ++c) {
        char yaml[1100], in[1100], out[1100];
        dp_test_tmppath(yaml, sizeof yaml, "cfg.yaml");
        dp_test_tmppath(in, sizeof in, "in.csv");
        dp_test_tmppath(out, sizeof out, "out.csv");
        FILE *f = fopen(yaml, "w");
        CU_ASSERT_FATAL(f != NULL);
        fputs(configs[c], f);
        fclose(f);
        dp_config_t cfg;
        dp_config_default(&cfg);
        dp_error_t err;
        CU_ASSERT_FATAL(dp_config_load_file(&cfg, yaml, &err) == 0);
        const long n = 100000;
        write_stream(in, &cfg, n, 17u + c);
        char line[512];
        CU_ASSERT_EQUAL_FATAL(replay(yaml, in, out, line, sizeof line), 0);

        dp_ref_cereb_t *ref = dp_ref_cereb_create(&cfg);
        FILE *fi = fopen(in, "r"), *fo = fopen(out, "r");
        CU_ASSERT_FATAL(fi && fo);
        char a[256], b[256];
        CU_ASSERT(fgets(a, sizeof a, fi) && fgets(b, sizeof b, fo));
        CU_ASSERT_STRING_EQUAL(b, "k,cr,e\n");
        double max_err = 0, sig = 0, noise = 0;
        long rows = 0;
        while (fgets(a, sizeof a, fi) && fgets(b, sizeof b, fo)) {
            long k, ko;
            int cs[5];
            double us, cr, e, cr_ref, e_ref;
            CU_ASSERT_FATAL(sscanf(a, "%ld,%d,%d,%d,%d,%d,%lf", &k, &cs[0], &cs[1], &cs[2], &cs[3], &cs[4], &us) == 7);
            CU_ASSERT_FATAL(sscanf(b, "%ld,%lf,%lf", &ko, &cr, &e) == 3);
            CU_ASSERT_EQUAL(k, ko);
            uint8_t mask = 0;
            for (int i = 0; i < 5; ++i)
                mask = (uint8_t)(mask | (cs[i] ? 1u << i : 0u));
            dp_ref_cereb_step(ref, mask, us, &cr_ref, &e_ref);
            max_err = fmax(max_err, fabs(cr - cr_ref));
            sig += cr_ref * cr_ref;
            noise += (cr - cr_ref) * (cr - cr_ref);
            ++rows;
        }
        fclose(fi);
        fclose(fo);
        dp_ref_cereb_destroy(ref);
        double snr = noise > 0 ? 10 * log10(sig / noise) : 300;
        printf("\n    config %u: %ld rows, max |CR - reference| %.3g, SNR %.1f dB, CR energy %.3g", c, rows, max_err,
               snr, sig);
        CU_ASSERT_EQUAL(rows, n);
        CU_ASSERT(sig > 1.0); /* the stream does drive learning */
        CU_ASSERT(max_err <= 2e-3);
        CU_ASSERT(snr >= 50);
    }
}

static void test_bad_input(void)
{
    const char *cases[][3] = {
        {"", "line 1: no header", NULL},
        {"k,cs0,cs1\n", "line 1: header", NULL},
        {"k,cs0,cs1,cs2,cs3,cs4,us\n0,0,0,0,0,0,0\n1,1,0,0,0,0,2\n", "line 3: field 7 (us)", NULL},
        {"k,cs0,cs1,cs2,cs3,cs4,us\n0,0,0,0,0,0,0\n\n2,0,0,0,0,0,0\n", "line 3: empty row", NULL},
        {"k,cs0,cs1,cs2,cs3,cs4,us\n0,0,0,0,0,0,0,9\n", "line 2: expected 7 fields", NULL},
    };
    char bad[1100], bad_out[1100], bad_cfg[1100];
    dp_test_tmppath(bad, sizeof bad, "bad.csv");
    dp_test_tmppath(bad_out, sizeof bad_out, "bad.out");
    dp_test_tmppath(bad_cfg, sizeof bad_cfg, "badcfg.yaml");
    for (unsigned i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        FILE *f = fopen(bad, "w");
        CU_ASSERT_FATAL(f != NULL);
        fputs(cases[i][0], f);
        fclose(f);
        char line[512];
        CU_ASSERT_EQUAL(replay(NULL, bad, bad_out, line, sizeof line), 2);
        char expect[128];
        snprintf(expect, sizeof expect, "cereb_replay: %s", cases[i][1]);
        CU_ASSERT(strncmp(line, expect, strlen(expect)) == 0);
        if (strncmp(line, expect, strlen(expect)) != 0)
            printf("\n    got '%s', expected '%s'", line, expect);
        /* Nothing on stdout when a row is bad. */
        FILE *o = fopen(bad_out, "r");
        CU_ASSERT_FATAL(o != NULL);
        CU_ASSERT_EQUAL(fgetc(o), EOF);
        fclose(o);
    }
    /* A bad config: exit 2, file:line:column. */
    FILE *y = fopen(bad_cfg, "w");
    CU_ASSERT_FATAL(y != NULL);
    fputs("cerebellum:\n  eta: -1\n", y);
    fclose(y);
    char line[512];
    /* stdin from /dev/null (read only); stdout into the suite's folder, never a device */
    CU_ASSERT_EQUAL(replay(bad_cfg, "/dev/null", bad_out, line, sizeof line), 2);
    char expect[1200];
    snprintf(expect, sizeof expect, "cereb_replay: %s:2:", bad_cfg);
    CU_ASSERT(strncmp(line, expect, strlen(expect)) == 0);
}

/* dp_replay_run on text: rc, and the output or the formatted error in got. */
static int run_text(const char *text, unsigned long max_rows, char *got, size_t cap)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_cereb_config_t cc;
    CU_ASSERT_FATAL(dp_config_map_cereb(&cfg, &cc, NULL) == DP_OK);
    static dp_cereb_storage_t mem;
    static dp_cereb_t c;
    CU_ASSERT_FATAL(dp_cereb_init(&c, &cc, dp_cereb_storage_mem(&mem)) == DP_OK);
    FILE *in = fmemopen((void *)text, strlen(text), "r");
    CU_ASSERT_PTR_NOT_NULL_FATAL(in);
    char *out = NULL;
    size_t len = 0;
    dp_error_t err;
    int rc = dp_replay_run(in, &c, max_rows, &out, &len, &err);
    fclose(in);
    if (rc == 0) {
        snprintf(got, cap, "%.*s", (int)len, out);
        free(out);
    } else {
        dp_error_format(&err, got, cap);
    }
    return rc;
}

/* The library's run: the rows stepped through the cerebellum in order, and each bad input named by its line. */
static void test_run(void)
{
    char got[4096], want[4096];
    const char *rows = DP_REPLAY_HEADER "\n0,1,0,0,0,0,0\n1,0,0,0,0,0,0.5\n2,0,1,0,0,0,1\n";
    CU_ASSERT_EQUAL(run_text(rows, 10, got, sizeof got), 0);
    /* The same rows stepped by hand. */
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_cereb_config_t cc;
    CU_ASSERT_FATAL(dp_config_map_cereb(&cfg, &cc, NULL) == DP_OK);
    static dp_cereb_storage_t mem;
    static dp_cereb_t c;
    CU_ASSERT_FATAL(dp_cereb_init(&c, &cc, dp_cereb_storage_mem(&mem)) == DP_OK);
    const uint8_t cs[3] = {0x01, 0x00, 0x02};
    const double us[3] = {0, 0.5, 1};
    size_t n = (size_t)snprintf(want, sizeof want, "%s\n", DP_REPLAY_OUT_HEADER);
    for (int k = 0; k < 3; ++k) {
        dp_cereb_out_t o;
        dp_cereb_step(&c, cs[k], dp_q30_from_double_sat(us[k]), &o);
        n += (size_t)snprintf(want + n, sizeof want - n, "%d,%.12f,%.12f\n", k, dp_q30_to_double(o.cr_q30),
                              dp_q30_to_double(o.e_q30));
    }
    CU_ASSERT_STRING_EQUAL(got, want);
    CU_ASSERT_EQUAL(run_text("", 10, got, sizeof got), DP_REPLAY_BAD_INPUT);
    CU_ASSERT_STRING_EQUAL(got, "line 1: no header (empty input)");
    CU_ASSERT_EQUAL(run_text("k,cs0\n", 10, got, sizeof got), DP_REPLAY_BAD_INPUT);
    CU_ASSERT(strncmp(got, "line 1: header must be", 22) == 0);
    CU_ASSERT_EQUAL(run_text(DP_REPLAY_HEADER "\n0,0,0,0,0,0,0\n1,0,0,0,0,0,2\n", 10, got, sizeof got),
                    DP_REPLAY_BAD_INPUT);
    CU_ASSERT(strncmp(got, "line 3: ", 8) == 0);
    CU_ASSERT_EQUAL(run_text(rows, 2, got, sizeof got), DP_REPLAY_BAD_INPUT);
    CU_ASSERT_STRING_EQUAL(got, "line 4: more than 2 rows (the output is held until the input ends)");
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("replay", NULL, NULL);
    CU_add_test(s, "row parser", test_parser);
    CU_add_test(s, "dp_replay_run: rows in order, bad lines named", test_run);
    CU_add_test(s, "cereb_replay against the double reference, 3 configs", test_against_reference);
    CU_add_test(s, "bad input exits 2 with the line", test_bad_input);
    return dp_cu_run();
}
