/* The tuned bases loop against the plain C one on random states and inputs: the firmware's and the host's check. */
#ifndef DP_TEST_TUNED_CHECK_H
#define DP_TEST_TUNED_CHECK_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Runs `cases` random cases (n 1..32, gains over 1..INT32_MAX, w_max from 1 LSB to INT32_MAX - 1, states at
 * their bounds, learning gains up to ±1, random CS) through dp_cereb_bases_step (the build's tuned loop) and
 * dp_cereb_bases_step_plain (src/cereb/cereb_bases.c under that name) and returns the number of cases whose
 * states, weights, CR sum or clamp count differ (UINT32_MAX if a config was refused); the clamps into
 * *saturations. Freestanding: runs on the boards (firmware/tuned_main.c) and on the host (tests/test_cereb.c).
 */
uint32_t dp_tuned_check(int cases, uint32_t *saturations);

#ifdef __cplusplus
}
#endif

#endif
