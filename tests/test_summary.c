/* CUnit suite of summary.csv read back (dp_summary_read, results_md's input): numbers, statistics, refusals by line. */
#include <CUnit/CUnit.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dacpaint/protocol.h"
#include "support/cu_run.h"
#include "support/tmpdir.h"

/* A file of the suite's folder holding text; its path in path. */
static void write_file(char *path, size_t n, const char *name, const char *text)
{
    dp_test_tmppath(path, n, name);
    FILE *f = fopen(path, "w");
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    fprintf(f, "%s\n%s", dp_summary_header(), text);
    fclose(f);
}

static void test_read_and_stats(void)
{
    char path[1024];
    write_file(path, sizeof path, "ok.csv",
               "reactive,0,1,10,2,4,0,0.5,0.6,0.4,0,0.9,0.1,0,-1,0.8\n"
               "reactive,1,2,10,2,6,0,0.3,0.6,0.2,0,0.9,0.1,0,-1,0.8\n"
               "adaptive,0,1,10,1,2,0,0.1,0.2,0.0,0,0.9,0.1,3,120,0.8\n");
    dp_summary_table_t t;
    dp_error_t err;
    CU_ASSERT_EQUAL_FATAL(dp_summary_read(path, &t, &err), 0);
    CU_ASSERT_EQUAL(t.n, 3);
    CU_ASSERT_EQUAL(dp_summary_count(&t, DP_COND_REACTIVE), 2);
    CU_ASSERT_EQUAL(dp_summary_count(&t, DP_COND_ADAPTIVE), 1);
    double m, sd;
    CU_ASSERT_EQUAL(dp_summary_stats(&t, DP_COND_REACTIVE, "us_width_mean", 0.5, &m, &sd), 2);
    CU_ASSERT_DOUBLE_EQUAL(m, 5.0, 1e-12);
    CU_ASSERT_DOUBLE_EQUAL(sd, sqrt(2.0), 1e-12);
    /* A "none" of -1 is skipped with min_valid 0; no row gives a NaN mean. */
    CU_ASSERT_EQUAL(dp_summary_stats(&t, DP_COND_REACTIVE, "first_anticipation", 0.0, &m, &sd), 0);
    CU_ASSERT(isnan(m));
    CU_ASSERT_EQUAL(dp_summary_stats(&t, DP_COND_ADAPTIVE, "first_anticipation", 0.0, &m, &sd), 1);
    CU_ASSERT_DOUBLE_EQUAL(m, 120.0, 0.0);
    CU_ASSERT_DOUBLE_EQUAL(sd, 0.0, 0.0);
    dp_summary_table_free(&t);
}

static void test_refusals(void)
{
    static const struct {
        const char *rows, *want; /* want: after "PATH" */
    } bad[] = {
        {"reactive,0,1,x,2,4,0,0.5,0.6,0.4,0,0.9,0.1,0,-1,0.8\n", ":2: column iterations is not a number"},
        {"reactive,0,1\n", ":2: expected 16 columns"},
    };
    char path[1024], line[2048], want[2048];
    dp_summary_table_t t;
    dp_error_t err;
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        write_file(path, sizeof path, "bad.csv", bad[i].rows);
        CU_ASSERT_EQUAL(dp_summary_read(path, &t, &err), -1);
        dp_error_format(&err, line, sizeof line);
        snprintf(want, sizeof want, "%s%s", path, bad[i].want);
        CU_ASSERT_STRING_EQUAL(line, want);
    }
    dp_test_tmppath(path, sizeof path, "header.csv");
    FILE *f = fopen(path, "w");
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    fputs("condition,run\n", f);
    fclose(f);
    CU_ASSERT_EQUAL(dp_summary_read(path, &t, &err), -1);
    CU_ASSERT_EQUAL(err.line, 1);
    CU_ASSERT_STRING_EQUAL(err.message, "not a paint_sim summary (header differs)");
    dp_test_tmppath(path, sizeof path, "absent.csv");
    CU_ASSERT_EQUAL(dp_summary_read(path, &t, &err), -1);
    CU_ASSERT_EQUAL(err.line, 0);
    CU_ASSERT_STRING_EQUAL(err.message, "cannot open");
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("summary", NULL, NULL);
    CU_add_test(s, "read back: rows, counts, mean and std", test_read_and_stats);
    CU_add_test(s, "refusals name the file and line", test_refusals);
    return dp_cu_run();
}
