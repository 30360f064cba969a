/* A case a test cannot run here: counted by make test, and failed unless DP_ALLOW_SKIP=1 (skip.h). */
#include "skip.h"

#include <CUnit/CUnit.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int dp_test_skip_allowed(void)
{
    const char *v = getenv("DP_ALLOW_SKIP");
    return v && !strcmp(v, "1");
}

void dp_test_skip(const char *fmt, ...)
{
    char why[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, sizeof why, fmt, ap);
    va_end(ap);
    printf("\n    DP_SKIP: %s%s\n    ", why, dp_test_skip_allowed() ? " (allowed: DP_ALLOW_SKIP=1)" : "");
    fflush(stdout);
    CU_assertImplementation(dp_test_skip_allowed(), __LINE__, "case not run (DP_ALLOW_SKIP=1 allows it)", __FILE__,
                            "", CU_FALSE);
}
