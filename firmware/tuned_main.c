/* Tuned-variant check firmware: the tuned bases loop (M0+, M4/M7) and skin module pass (M4/M7) against the plain
 * C ones (tests/support/tuned_check.c, tuned_check_skin.c). */
#include <stdint.h>

#include "board.h"
#include "fw_util.h"
#include "support/tuned_check.h"
#include "support/tuned_check_skin.h"

#define CASES 3000
#define SKIN_CASES 500

int main(void)
{
    uint32_t saturations = 0;
    const uint32_t mismatches = dp_tuned_check(CASES, &saturations);
    if (mismatches == UINT32_MAX)
        return 1;
    dp_fw_print_dec("DPINFO tuned_cases", CASES);
    dp_fw_print_dec("DPINFO tuned_saturations", saturations);
    dp_fw_print_dec("DPINFO tuned_mismatches", mismatches);
    uint32_t touched = 0;
    const uint32_t skin_mismatches = dp_tuned_check_skin(SKIN_CASES, &touched);
    dp_fw_print_dec("DPINFO skin_cases", SKIN_CASES);
    dp_fw_print_dec("DPINFO skin_touched", touched);
    dp_fw_print_dec("DPINFO skin_mismatches", skin_mismatches);
    dp_fw_write("DPDONE\n");
    return 0;
}
