/* A case a test cannot run here: said in a line make test counts, and a failure unless DP_ALLOW_SKIP=1. */
#ifndef DP_TEST_SKIP_H
#define DP_TEST_SKIP_H

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Prints "DP_SKIP: <reason>" on a line of its own (scripts/test_suite.sh counts these lines) and, unless the
 * environment has DP_ALLOW_SKIP=1, fails the running CUnit test: a case not run never passes silently.
 */
#if defined(__GNUC__)
__attribute__((format(printf, 1, 2)))
#endif
void dp_test_skip(const char *fmt, ...);

/* 1 when DP_ALLOW_SKIP=1 is set (a skip then passes, still counted), else 0. */
int dp_test_skip_allowed(void);

#ifdef __cplusplus
}
#endif

#endif
