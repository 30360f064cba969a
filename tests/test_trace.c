/* Tests of the trace module: fixed-capacity rows, exact CSV round trip, strict reader errors. */
#include "dacpaint/trace.h"

#include "support/cu_run.h"
#include "support/tmpdir.h"

#include <CUnit/CUnit.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define HEADER "k,x,y,d,inside,cs0,cs1,cs2,cs3,cs4,us,cr,h,mode,cause,tx,ty,q0,q1,q2,shape"

static char tmpdir[256];

static void path_in_tmp(char *buf, size_t len, const char *name)
{
    snprintf(buf, len, "%s/%s", tmpdir, name);
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    fputs(text, f);
    fclose(f);
}

/* xorshift64: reproducible test rows without libc's rand. */
static uint64_t rng_state;
static double rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) / 9007199254740992.0;
}

static void random_row(dp_trace_row_t *r, long k)
{
    memset(r, 0, sizeof *r);
    r->k = k;
    r->x = (rnd() - 0.5) * 0.15;
    r->y = (rnd() - 0.5) * 0.30;
    r->d = rnd() * 0.05;
    r->inside = rnd() < 0.7;
    r->cs = (uint8_t)(rnd() * 32.0);
    r->us = rnd() < 0.3 ? rnd() : 0.0;
    r->cr = rnd();
    r->h = rnd() < 0.5 ? 1.0 : rnd();
    r->mode = (dp_mode_t)(int)(rnd() * 3.0);
    r->tx = (rnd() - 0.5) * 1e-7;
    r->ty = k % 7 == 0 ? -0.0 : 1e300 * rnd();
    r->q[0] = (rnd() - 0.5) * 3.0;
    r->q[1] = rnd() * 1.8;
    r->q[2] = k % 11 == 0 ? 5e-324 : (rnd() - 0.5) * 3.0;
    r->shape_index = k > 500;
}

static int same_double(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

static int same_row(const dp_trace_row_t *a, const dp_trace_row_t *b)
{
    return a->k == b->k && same_double(a->x, b->x) && same_double(a->y, b->y) && same_double(a->d, b->d) &&
           a->inside == b->inside && a->cs == b->cs && same_double(a->us, b->us) && same_double(a->cr, b->cr) &&
           same_double(a->h, b->h) && a->mode == b->mode && same_double(a->tx, b->tx) && same_double(a->ty, b->ty) &&
           same_double(a->q[0], b->q[0]) && same_double(a->q[1], b->q[1]) && same_double(a->q[2], b->q[2]) &&
           a->shape_index == b->shape_index;
}

static void test_capacity(void)
{
    dp_trace_t t;
    CU_ASSERT_EQUAL_FATAL(dp_trace_init(&t, 3), 0);
    CU_ASSERT_EQUAL(t.cap, 3);
    CU_ASSERT_EQUAL(t.n, 0);
    dp_trace_row_t r;
    for (long k = 0; k < 3; ++k) {
        random_row(&r, k);
        CU_ASSERT_EQUAL(dp_trace_push(&t, &r), 0);
    }
    random_row(&r, 3);
    CU_ASSERT_EQUAL(dp_trace_push(&t, &r), -1);
    CU_ASSERT_EQUAL(t.n, 3);
    CU_ASSERT_EQUAL(t.rows[2].k, 2);
    dp_trace_free(&t);
    CU_ASSERT_PTR_NULL(t.rows);
    CU_ASSERT_EQUAL(t.n, 0);
    CU_ASSERT_EQUAL(t.cap, 0);

    CU_ASSERT_EQUAL(dp_trace_init(&t, 0), 0);
    CU_ASSERT_EQUAL(dp_trace_push(&t, &r), -1);
    dp_trace_free(&t);
}

static void test_round_trip(void)
{
    enum { N = 3000 };
    dp_trace_t t, back = {0};
    CU_ASSERT_EQUAL_FATAL(dp_trace_init(&t, N), 0);
    rng_state = 0x9e3779b97f4a7c15ull;
    dp_trace_row_t r;
    for (long k = 0; k < N; ++k) {
        random_row(&r, k);
        dp_trace_push(&t, &r);
    }
    char path[512];
    dp_error_t err;
    path_in_tmp(path, sizeof path, "round.csv");
    CU_ASSERT_EQUAL_FATAL(dp_trace_write_csv(&t, path), 0);
    CU_ASSERT_EQUAL_FATAL(dp_trace_read_csv(&back, path, &err), 0);
    CU_ASSERT_EQUAL_FATAL(back.n, N);
    size_t bad = 0;
    for (size_t i = 0; i < N; ++i)
        bad += !same_row(&t.rows[i], &back.rows[i]);
    CU_ASSERT_EQUAL(bad, 0);

    /* the header line, and the words of mode/cause, as documented */
    FILE *f = fopen(path, "rb");
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    char line[1024];
    CU_ASSERT_PTR_NOT_NULL(fgets(line, sizeof line, f));
    CU_ASSERT_STRING_EQUAL(line, HEADER "\n");
    int words[3] = {0, 0, 0};
    while (fgets(line, sizeof line, f)) {
        words[0] += strstr(line, ",explore,none,") != NULL;
        words[1] += strstr(line, ",home,grasp,") != NULL;
        words[2] += strstr(line, ",home,anticipation,") != NULL;
    }
    fclose(f);
    size_t count[3] = {0, 0, 0};
    for (size_t i = 0; i < N; ++i)
        count[t.rows[i].mode]++;
    CU_ASSERT_EQUAL((size_t)words[0], count[0]);
    CU_ASSERT_EQUAL((size_t)words[1], count[1]);
    CU_ASSERT_EQUAL((size_t)words[2], count[2]);
    CU_ASSERT(count[0] > 0 && count[1] > 0 && count[2] > 0);

    /* writing what was read gives the same bytes */
    char path2[512];
    path_in_tmp(path2, sizeof path2, "round2.csv");
    CU_ASSERT_EQUAL(dp_trace_write_csv(&back, path2), 0);
    FILE *a = fopen(path, "rb"), *b = fopen(path2, "rb");
    CU_ASSERT_PTR_NOT_NULL_FATAL(a);
    CU_ASSERT_PTR_NOT_NULL_FATAL(b);
    int ca, cb, differ = 0;
    do {
        ca = fgetc(a);
        cb = fgetc(b);
        differ |= ca != cb;
    } while (ca != EOF && cb != EOF);
    fclose(a);
    fclose(b);
    CU_ASSERT_FALSE(differ);
    remove(path);
    remove(path2);
    dp_trace_free(&t);
    dp_trace_free(&back);
}

static void test_short_numbers(void)
{
    dp_trace_t t;
    CU_ASSERT_EQUAL_FATAL(dp_trace_init(&t, 1), 0);
    dp_trace_row_t r;
    memset(&r, 0, sizeof r);
    r.k = 7;
    r.x = 0.1;
    r.us = 0.9;
    r.h = 1.0;
    r.cs = 0x15;
    r.mode = DP_MODE_HOME_GRASP;
    r.shape_index = 1;
    dp_trace_push(&t, &r);
    char path[512];
    path_in_tmp(path, sizeof path, "short.csv");
    CU_ASSERT_EQUAL_FATAL(dp_trace_write_csv(&t, path), 0);
    FILE *f = fopen(path, "rb");
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    char line[1024];
    CU_ASSERT_PTR_NOT_NULL(fgets(line, sizeof line, f));
    CU_ASSERT_PTR_NOT_NULL(fgets(line, sizeof line, f));
    fclose(f);
    CU_ASSERT_STRING_EQUAL(line, "7,0.1,0,0,0,1,0,1,0,1,0.9,0,1,home,grasp,0,0,0,0,0,1\n");
    remove(path);
    dp_trace_free(&t);
}

static void test_empty_trace(void)
{
    dp_trace_t t = {0}, back = {0};
    char path[512];
    dp_error_t err;
    path_in_tmp(path, sizeof path, "empty.csv");
    CU_ASSERT_EQUAL_FATAL(dp_trace_write_csv(&t, path), 0);
    CU_ASSERT_EQUAL(dp_trace_read_csv(&back, path, &err), 0);
    CU_ASSERT_EQUAL(back.n, 0);
    dp_trace_free(&back);
    remove(path);
}

static void test_write_refuses(void)
{
    dp_trace_t t;
    CU_ASSERT_EQUAL_FATAL(dp_trace_init(&t, 2), 0);
    dp_trace_row_t r;
    random_row(&r, 0);
    dp_trace_push(&t, &r);
    random_row(&r, 1);
    r.cr = NAN;
    dp_trace_push(&t, &r);
    char path[512];
    path_in_tmp(path, sizeof path, "nan.csv");
    errno = 0;
    CU_ASSERT_EQUAL(dp_trace_write_csv(&t, path), -1);
    CU_ASSERT_EQUAL(errno, EINVAL);
    CU_ASSERT_NOT_EQUAL(access(path, F_OK), 0);
    /* what the reader would refuse, the writer refuses */
    t.rows[1].cr = 0.5;
    t.rows[1].us = 1.5;
    CU_ASSERT_EQUAL(dp_trace_write_csv(&t, path), -1);
    t.rows[1].us = 0.5;
    t.rows[1].k = t.rows[0].k;
    CU_ASSERT_EQUAL(dp_trace_write_csv(&t, path), -1);
    t.rows[1].k = t.rows[0].k + 1;
    t.rows[1].shape_index = 2;
    CU_ASSERT_EQUAL(dp_trace_write_csv(&t, path), -1);
    t.rows[1].shape_index = 1;
    CU_ASSERT_EQUAL(errno, EINVAL);
    CU_ASSERT_NOT_EQUAL(access(path, F_OK), 0);
    CU_ASSERT_EQUAL(dp_trace_write_csv(&t, path), 0);
    remove(path);
    t.n = 1;
    CU_ASSERT_EQUAL(dp_trace_write_csv(&t, "/nonexistent-dir/x/trace.csv"), -1);
    dp_trace_free(&t);
}

/* A file that is the header then `body`: reading fails with exactly `want`. */
static void expect_error(const char *body, const char *want)
{
    char path[512];
    dp_error_t err;
    path_in_tmp(path, sizeof path, "bad.csv");
    char text[4096];
    snprintf(text, sizeof text, "%s", body);
    write_text(path, text);
    dp_trace_t t = {0};
    int rc = dp_trace_read_csv(&t, path, &err);
    CU_ASSERT_EQUAL(rc, -1);
    CU_ASSERT_PTR_NULL(t.rows);
    CU_ASSERT_EQUAL(t.n, 0);
    /* the error names the file; without it, its form is "line N: what is wrong" */
    CU_ASSERT_STRING_EQUAL(err.file, path);
    err.file[0] = '\0';
    char got[600];
    dp_error_format(&err, got, sizeof got);
    if (strcmp(got, want) != 0) {
        printf("\n  got  '%s'\n  want '%s'\n", got, want);
        CU_FAIL("error message");
    }
    CU_ASSERT_PTR_NULL(strchr(got, '\n'));
    remove(path);
}

#define GOOD0 "0,0.01,-0.02,0.003,1,1,1,0,0,0,0,0.25,0.25,explore,none,0.02,0.03,0.1,0.5,-0.2,0\n"
#define GOOD1 "1,0.01,-0.02,0.003,1,1,1,0,0,0,0.9,0.25,1,home,grasp,0.02,0.03,0.1,0.5,-0.2,0\n"

static void test_bad_rows(void)
{
    expect_error("", "line 1: empty file (no header)");
    expect_error("k,x,y\n" GOOD0, "line 1: header is not '" HEADER "'");
    expect_error(HEADER "\r\n" GOOD0, "line 1: carriage return (the format uses \\n line ends)");
    expect_error(HEADER "\n" GOOD0 "\n" GOOD1, "line 3: empty line");
    expect_error(HEADER "\n" GOOD0 "1,2,3\n", "line 3: 3 fields, expected 21");
    expect_error(HEADER "\n" GOOD0 GOOD1 GOOD1, "line 4: k: 1 does not follow 1");
    expect_error(HEADER "\n1.5,0.01,-0.02,0.003,1,1,1,0,0,0,0,0,0,explore,none,0,0,0,0,0,0\n",
                 "line 2: k: '1.5' is not an integer");
    expect_error(HEADER "\n-1,0.01,-0.02,0.003,1,1,1,0,0,0,0,0,0,explore,none,0,0,0,0,0,0\n",
                 "line 2: k: -1 is negative");
    expect_error(HEADER "\n0,0.01,nan,0.003,1,1,1,0,0,0,0,0,0,explore,none,0,0,0,0,0,0\n",
                 "line 2: y: 'nan' is not a number");
    expect_error(HEADER "\n0, 0.01,0,0.003,1,1,1,0,0,0,0,0,0,explore,none,0,0,0,0,0,0\n",
                 "line 2: x: ' 0.01' is not a number");
    expect_error(HEADER "\n0,0x10,0,0.003,1,1,1,0,0,0,0,0,0,explore,none,0,0,0,0,0,0\n",
                 "line 2: x: '0x10' is not a number");
    expect_error(HEADER "\n0,0,0,0.003,1,1,1,0,0,0,0,0,0,explore,none,0,0,1e999,0,0,0\n",
                 "line 2: q0: '1e999' is out of range");
    expect_error(HEADER "\n0,0,0,0,1,1,1,0,0,0,0,0,0,explore,none,0,0,0,0,1e,0\n", "line 2: q2: '1e' is not a number");
    expect_error(HEADER "\n0,0,0,0,1,1,1,0,0,0,0,0,0,explore,none,0,0,0,0,0,\n", "line 2: shape: '' is not an integer");
    expect_error(HEADER "\n0,0,0,-0.001,1,1,1,0,0,0,0,0,0,explore,none,0,0,0,0,0,0\n", "line 2: d: -0.001 is negative");
    expect_error(HEADER "\n0,0,0,0,2,1,1,0,0,0,0,0,0,explore,none,0,0,0,0,0,0\n", "line 2: inside: '2' is not 0 or 1");
    expect_error(HEADER "\n0,0,0,0,1,1,1,0,0,01,0,0,0,explore,none,0,0,0,0,0,0\n", "line 2: cs4: '01' is not 0 or 1");
    expect_error(HEADER "\n0,0,0,0,1,1,1,0,0,0,1.5,0,0,explore,none,0,0,0,0,0,0\n",
                 "line 2: us: 1.5 is outside [0, 1]");
    expect_error(HEADER "\n0,0,0,0,1,1,1,0,0,0,0,-0.1,0,explore,none,0,0,0,0,0,0\n",
                 "line 2: cr: -0.1 is outside [0, 1]");
    expect_error(HEADER "\n0,0,0,0,1,1,1,0,0,0,0,0,0,Explore,none,0,0,0,0,0,0\n",
                 "line 2: mode: 'Explore' is not explore or home");
    expect_error(HEADER "\n0,0,0,0,1,1,1,0,0,0,0,0,0,explore,grasp,0,0,0,0,0,0\n",
                 "line 2: cause: 'grasp' with mode explore (only none)");
    expect_error(HEADER "\n0,0,0,0,1,1,1,0,0,0,0,0,0,home,none,0,0,0,0,0,0\n",
                 "line 2: cause: 'none' with mode home (grasp or anticipation)");
    expect_error(HEADER "\n0,0,0,0,1,1,1,0,0,0,0,0,0,explore,none,0,0,0,0,0,2\n", "line 2: shape: 2 is not 0 or 1");
    expect_error(HEADER "\n" GOOD0 GOOD1 "2,0,0,0,1,1,1,0,0,0,0,0,0,explore,none,0,0,0,0,0,0,7\n",
                 "line 4: 22 fields, expected 21");

    dp_error_t err;
    dp_trace_t t = {0};
    CU_ASSERT_EQUAL(dp_trace_read_csv(&t, "/nonexistent-dir/trace.csv", &err), -1);
    CU_ASSERT_PTR_NOT_NULL(strstr(err.message, "No such file"));
    CU_ASSERT_STRING_EQUAL(err.file, "/nonexistent-dir/trace.csv");
    CU_ASSERT_EQUAL(err.line, 0);
}

static void test_last_line_without_newline(void)
{
    char path[512];
    dp_error_t err;
    path_in_tmp(path, sizeof path, "nonl.csv");
    write_text(path,
               HEADER "\n" GOOD0 "1,0.01,-0.02,0.003,0,1,1,0,0,0,0.9,0.25,1,home,anticipation,0.5,0.03,0.1,0.5,-0.2,1");
    dp_trace_t t = {0};
    CU_ASSERT_EQUAL_FATAL(dp_trace_read_csv(&t, path, &err), 0);
    CU_ASSERT_EQUAL_FATAL(t.n, 2);
    CU_ASSERT_EQUAL(t.rows[1].mode, DP_MODE_HOME_ANTICIP);
    CU_ASSERT_EQUAL(t.rows[1].shape_index, 1);
    CU_ASSERT_EQUAL(t.rows[1].inside, 0);
    CU_ASSERT_EQUAL(t.rows[0].cs, 0x03);
    CU_ASSERT_DOUBLE_EQUAL(t.rows[1].tx, 0.5, 0.0);
    CU_ASSERT_DOUBLE_EQUAL(t.rows[1].q[2], -0.2, 0.0);
    dp_trace_free(&t);
    remove(path);
}

/* With the camera (issue #24): the header gains d_seen,seen at its end, and the file reads back. */
static void test_vision_columns(void)
{
    dp_trace_t t, back = {0};
    CU_ASSERT_EQUAL_FATAL(dp_trace_init(&t, 3), 0);
    t.vision = 1;
    dp_trace_row_t r;
    for (long k = 0; k < 3; ++k) {
        random_row(&r, k);
        r.d_seen = 0.001 * (double)(k + 1);
        r.seen = (int)(k != 1);
        dp_trace_push(&t, &r);
    }
    char path[512];
    dp_error_t err;
    path_in_tmp(path, sizeof path, "vision.csv");
    CU_ASSERT_EQUAL_FATAL(dp_trace_write_csv(&t, path), 0);
    FILE *f = fopen(path, "rb");
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    char line[1024];
    CU_ASSERT_PTR_NOT_NULL(fgets(line, sizeof line, f));
    CU_ASSERT_STRING_EQUAL(line, HEADER ",d_seen,seen\n");
    fclose(f);
    CU_ASSERT_EQUAL_FATAL(dp_trace_read_csv(&back, path, &err), 0);
    CU_ASSERT_EQUAL(back.vision, 1);
    CU_ASSERT_EQUAL_FATAL(back.n, 3);
    for (size_t i = 0; i < 3; ++i) {
        CU_ASSERT(same_row(&t.rows[i], &back.rows[i]));
        CU_ASSERT_DOUBLE_EQUAL(back.rows[i].d_seen, t.rows[i].d_seen, 0.0);
        CU_ASSERT_EQUAL(back.rows[i].seen, t.rows[i].seen);
    }
    remove(path);
    dp_trace_free(&t);
    dp_trace_free(&back);
}

int main(void)
{
    dp_test_tmpsub(tmpdir, sizeof tmpdir, "trace");
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("trace", NULL, NULL);
    CU_add_test(s, "capacity is fixed at init", test_capacity);
    CU_add_test(s, "CSV round trip is exact (3000 rows)", test_round_trip);
    CU_add_test(s, "camera columns d_seen, seen round trip", test_vision_columns);
    CU_add_test(s, "short numbers print short", test_short_numbers);
    CU_add_test(s, "empty trace round trip", test_empty_trace);
    CU_add_test(s, "writer refuses NaN and leaves no file", test_write_refuses);
    CU_add_test(s, "bad rows: one-line errors with line numbers", test_bad_rows);
    CU_add_test(s, "last line without newline", test_last_line_without_newline);
    int rc = dp_cu_run();
    rmdir(tmpdir);
    return rc;
}
