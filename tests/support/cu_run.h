/* Runs the registered CUnit suites in basic mode and gives the process exit status. */
#ifndef DP_TEST_CU_RUN_H
#define DP_TEST_CU_RUN_H

#ifdef __cplusplus
extern "C" {
#endif

/* Runs every registered suite verbosely; returns 0 when all passed, 1 otherwise. Cleans the registry. */
int dp_cu_run(void);

#ifdef __cplusplus
}
#endif

#endif
