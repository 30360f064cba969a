/* The Reactable: the table's noisy reading of the pen against the shape shown on it (model.md §1). */
#ifndef DACPAINT_REACTABLE_H
#define DACPAINT_REACTABLE_H

#include <stdbool.h>

#include "dacpaint/rng.h"
#include "dacpaint/shape.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What the table reports for one pen position. */
typedef struct {
    double xy[2]; /* measured pen position, m (same frame as the shape) */
    double d;     /* distance from the measured position to the boundary, m */
    bool inside;  /* measured position in the shape */
} dp_reactable_reading_t;

/*
 * The measured pen position: true_xy plus independent N(0, noise^2) on each axis (noise in m,
 * >= 0). Always draws two normals from rng, also when noise is 0, so a stream's later draws do
 * not depend on the noise level.
 */
void dp_reactable_measure(const double true_xy[2], double noise, dp_rng_t *rng, double meas_xy[2]);
/* Measures, then gives d and inside from the measured position (model.md §1, Reactable). */
void dp_reactable_read(const dp_shape_t *s, const double true_xy[2], double noise, dp_rng_t *rng,
                       dp_reactable_reading_t *out);

#ifdef __cplusplus
}
#endif

#endif
