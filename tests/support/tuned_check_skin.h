/* The tuned skin module pass against the plain C one on random frames and thresholds (the firmware's check). */
#ifndef DP_TEST_TUNED_CHECK_SKIN_H
#define DP_TEST_TUNED_CHECK_SKIN_H

#include <stdint.h>

/*
 * Runs `cases` random frames (each module empty, below, at or above a random threshold 1..2550, or all 255, the
 * pads random) through dp_skin_modules (the build's pass: armv7m/skin_modules_dsp.c on M4/M7) and
 * dp_skin_modules_plain (src/skin/skin_modules.c under that name, mk/cross.mk) and returns the number of cases
 * whose sums differ; *touched counts the touched modules seen (so that a run that touched none shows).
 */
uint32_t dp_tuned_check_skin(int cases, uint32_t *touched);

#endif
