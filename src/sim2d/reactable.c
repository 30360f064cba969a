/* The Reactable's reading of the pen: measured position, distance to the boundary, inside or not. */
#include "dacpaint/reactable.h"

void dp_reactable_measure(const double true_xy[2], double noise, dp_rng_t *rng, double meas_xy[2])
{
    double nx = dp_rng_normal(rng);
    double ny = dp_rng_normal(rng);
    meas_xy[0] = true_xy[0] + noise * nx;
    meas_xy[1] = true_xy[1] + noise * ny;
}

void dp_reactable_read(const dp_shape_t *s, const double true_xy[2], double noise, dp_rng_t *rng,
                       dp_reactable_reading_t *out)
{
    dp_reactable_measure(true_xy, noise, rng, out->xy);
    out->d = dp_shape_distance(s, out->xy);
    out->inside = dp_shape_contains(s, out->xy);
}
