/* The head camera's definition: its defaults and its check (no GL: the config's loader links it alone). */
#include "dacpaint/camera.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

void dp_camera_def_default(dp_camera_def_t *def)
{
    dp_camera_def_t d;
    memset(&d, 0, sizeof d);
    d.width = 160;
    d.height = 120;
    /* iCub eye (docs/vision.md): 320 x 240 with fx = fy = 257.34 px, halved for 160 x 120. */
    d.fx = d.fy = 257.34 / 2.0;
    d.cx = (d.width - 1) / 2.0;
    d.cy = (d.height - 1) / 2.0;
    /* The eyes: on the body's midline (11 cm left of the right shoulder), 5 cm behind it, 35 cm over the table. */
    d.position[0] = -0.05;
    d.position[1] = 0.11;
    d.position[2] = 0.35;
    d.look_at[0] = 0.235;
    d.look_at[1] = 0.0;
    d.look_at[2] = 0.0;
    d.rate = 30.0;
    d.ink_width = 0.003;
    d.marker_radius = 0.003;
    d.marker_radiance = 3.0;
    d.light = 1.0;
    d.gain = 1.0;
    d.noise = 2.0;
    d.arm_height = 0.02;
    d.arm_width[0] = 0.06;
    d.arm_width[1] = 0.05;
    d.arm_width[2] = 0.04;
    d.pen_reach = 0.035;
    d.seed = 1;
    *def = d;
}

int dp_camera_def_check(const dp_camera_def_t *d, dp_error_t *err)
{
#define BAD(cond, ...)                                                                                                 \
    if (cond) {                                                                                                        \
        return dp_error_set(err, __VA_ARGS__);                                                                         \
    }
    BAD(d->width < 64 || d->width > DP_VISION_MAX_W || d->height < 64 || d->height > DP_VISION_MAX_H,
        "camera.size: %d x %d is outside 64..%d x 64..%d px", d->width, d->height, DP_VISION_MAX_W, DP_VISION_MAX_H)
    BAD(!(d->fx > 1.0 && d->fy > 1.0 && d->fx < 1e4 && d->fy < 1e4), "camera.focal: must be in (1, 10000) px")
    BAD(!(d->rate > 0.0 && d->rate <= 1000.0), "camera.rate: must be in (0, 1000] Hz")
    BAD(!(d->position[2] > 0.05 && d->position[2] < 5.0), "camera.position: the height must be in (0.05, 5) m")
    BAD(!(d->ink_width >= 0.0005 && d->ink_width <= 0.02), "camera.ink_width: must be in [0.0005, 0.02] m")
    BAD(!(d->marker_radius >= 0.001 && d->marker_radius <= 0.02), "camera.marker_radius: must be in [0.001, 0.02] m")
    BAD(!(d->marker_radiance >= 0.5 && d->marker_radiance <= 20.0), "camera.marker_radiance: must be in [0.5, 20]")
    BAD(!(d->light > 0.0 && d->light <= 2.0), "camera.light: must be in (0, 2]")
    BAD(!(d->gain > 0.0 && d->gain <= 4.0), "camera.gain: must be in (0, 4]")
    BAD(!(d->noise >= 0.0 && d->noise <= 50.0), "camera.noise: must be in [0, 50] grey levels")
    BAD(!(d->arm_height >= 0.0 && d->arm_height < 0.5 * d->position[2]),
        "camera.arm_height: must be in [0, half the eye's height)")
    double f[3] = {d->look_at[0] - d->position[0], d->look_at[1] - d->position[1], d->look_at[2] - d->position[2]};
    BAD(!(sqrt(f[0] * f[0] + f[1] * f[1]) > 1e-3 && f[2] < 0.0),
        "camera.look_at: the camera must look down and forward")
#undef BAD
    return 0;
}
