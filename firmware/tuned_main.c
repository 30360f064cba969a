/* Tuned-variant check firmware: the tuned bases loop (M0+, M4/M7) against the plain C one
 * (tests/support/tuned_check.c). */
#include <stdint.h>

#include "board.h"
#include "fw_util.h"
#include "support/tuned_check.h"

#define CASES 3000

int main(void)
{
    uint32_t saturations = 0;
    const uint32_t mismatches = dp_tuned_check(CASES, &saturations);
    if (mismatches == UINT32_MAX)
        return 1;
    dp_fw_print_dec("DPINFO tuned_cases", CASES);
    dp_fw_print_dec("DPINFO tuned_saturations", saturations);
    dp_fw_print_dec("DPINFO tuned_mismatches", mismatches);
    dp_fw_write("DPDONE\n");
    return 0;
}
