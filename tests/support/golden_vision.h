/* The perception's golden stream: synthetic camera frames, run through dp_vision_step on the host and every target. */
#ifndef DP_TEST_GOLDEN_VISION_H
#define DP_TEST_GOLDEN_VISION_H

#include <stdint.h>

#include "dacpaint/vision.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DP_GOLDEN_VISION_FRAMES 12
/* The committed hash: test_vision computes it on the host, every target under QEMU in make test (test_embedded). */
#define DP_GOLDEN_VISION_HASH 0x1cb77fe2u

/* The default head camera's calibration (dp_camera_homography of dp_camera_def_default) in the core's formats. */
extern const dp_vision_config_t dp_golden_vision_config;

/*
 * Frame i of the stream into img (160 x 120): bare table (grey 178) with a small pseudo-random noise, a dark
 * ring (an ellipse in the image, antialiased by 4 x 4 subsamples) and the marker (a bright disc of 1.6 px) at
 * a point that walks across the ring; frame DP_GOLDEN_VISION_FRAMES - 3 has no marker (the pen unseen).
 * Integers only: the same bytes on every target.
 */
void dp_golden_vision_frame(int i, uint8_t *img);

/*
 * Runs dp_vision_step on every frame of the stream and returns the FNV-1a hash of each output's fields and of
 * the window's distance field of the last frame in which the pen was seen. img and work are the caller's.
 */
uint32_t dp_golden_vision_hash(uint8_t *img, dp_vision_work_t *work);

#ifdef __cplusplus
}
#endif

#endif
