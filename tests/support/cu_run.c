/* Runs the registered CUnit suites in basic mode; the exit status counts failures (CUnit's own does not). */
#include "cu_run.h"

#include <CUnit/Basic.h>

int dp_cu_run(void)
{
    CU_basic_set_mode(CU_BRM_VERBOSE);
    CU_basic_run_tests();
    unsigned failed =
        CU_get_number_of_tests_failed() + CU_get_number_of_suites_failed() + CU_get_number_of_failure_records();
    unsigned error = CU_get_error() != CUE_SUCCESS;
    CU_cleanup_registry();
    return (failed || error) ? 1 : 0;
}
