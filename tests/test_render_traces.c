/* CUnit suite of dp_protocol_render_traces (render_trace's work): pictures drawn again from traces, refusals named. */
#include <CUnit/CUnit.h>
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "dacpaint/config.h"
#include "dacpaint/protocol.h"
#include "support/cu_run.h"
#include "support/tmpdir.h"

/* A trace of 20 rows at the working area's centre, with row 5 on the shape of index shape. */
static void write_trace(const char *path, int shape)
{
    dp_trace_t t;
    CU_ASSERT_EQUAL_FATAL(dp_trace_init(&t, 20), 0);
    for (int k = 0; k < 20; ++k) {
        dp_trace_row_t r;
        memset(&r, 0, sizeof r);
        r.k = k;
        r.shape_index = k == 5 ? shape : 0;
        CU_ASSERT_EQUAL_FATAL(dp_trace_push(&t, &r), 0);
    }
    CU_ASSERT_EQUAL_FATAL(dp_trace_write_csv(&t, path), 0);
    dp_trace_free(&t);
}

static void test_render_traces(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    char trace[1024], out[1024], png[1200];
    dp_error_t err;
    dp_test_tmppath(trace, sizeof trace, "trace_reactive_0.csv");
    write_trace(trace, 0);
    const char *paths[1] = {trace};
    dp_test_tmpsub(out, sizeof out, "pictures");
    CU_ASSERT_EQUAL(dp_protocol_render_traces(&cfg, paths, 1, out, &err), 0);
    snprintf(png, sizeof png, "%s/paint_reactive_0.png", out);
    struct stat st;
    CU_ASSERT(stat(png, &st) == 0 && st.st_size > 0);

    /* A second shape's rows need a config that switches. */
    write_trace(trace, 1);
    CU_ASSERT_EQUAL(dp_protocol_render_traces(&cfg, paths, 1, out, &err), DP_PROTOCOL_BAD_INPUT);
    CU_ASSERT_STRING_EQUAL(err.file, trace);
    CU_ASSERT_STRING_EQUAL(err.message, "rows of a second shape, but the config has no switch (use --config)");

    /* A trace that is not there: the reader's error, with its file. */
    char absent[1024];
    dp_test_tmppath(absent, sizeof absent, "trace_adaptive_9.csv");
    paths[0] = absent;
    CU_ASSERT_EQUAL(dp_protocol_render_traces(&cfg, paths, 1, out, &err), DP_PROTOCOL_BAD_INPUT);
    CU_ASSERT(strstr(err.file, "trace_adaptive_9.csv") != NULL);

    /* An output "folder" that is a file: nothing written, the folder named. */
    write_trace(trace, 0);
    paths[0] = trace;
    CU_ASSERT_EQUAL(dp_protocol_render_traces(&cfg, paths, 1, trace, &err), DP_PROTOCOL_NOT_WRITTEN);
    CU_ASSERT_STRING_EQUAL(err.file, trace);
    CU_ASSERT_STRING_EQUAL(err.message, strerror(ENOTDIR));
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("render_traces", NULL, NULL);
    CU_add_test(s, "paintings drawn again; bad traces and folders refused by name", test_render_traces);
    return dp_cu_run();
}
