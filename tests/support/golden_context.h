/* The contextual layer's golden stream: the controller's closed loop with the layer, the teacher away for a while. */
#ifndef DP_TEST_GOLDEN_CONTEXT_H
#define DP_TEST_GOLDEN_CONTEXT_H

#include <stdint.h>

#include "dacpaint/context.h"
#include "golden.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DP_GOLDEN_CONTEXT_ITERATIONS 10000
#define DP_GOLDEN_CONTEXT_ABSENCE 500 /* absence_iterations of the layer */
#define DP_GOLDEN_CONTEXT_AWAY 4000   /* the teacher's US is withheld from this iteration ... */
#define DP_GOLDEN_CONTEXT_BACK 8000   /* ... to this one */
/* The committed hash of dp_golden_context_hash(DP_GOLDEN_CONTEXT_ITERATIONS), on the host and every target
 * (regenerated once with the cerebellum golden hashes of issue #12: the bases' arithmetic changed, docs/fixed-point.md). */
#define DP_GOLDEN_CONTEXT_HASH 0xaa7e52f9u

/* The golden controller box with the layer joined to it (what a firmware image with the layer declares). */
typedef struct {
    dp_golden_ctrl_box_t box;
    dp_context_t context;
    int32_t ltm[DP_GOLDEN_N_BASIS];
    int32_t onset[DP_GOLDEN_N_BASIS];
} dp_golden_context_box_t;

/* dp_golden_ctrl_init, then the layer (absence DP_GOLDEN_CONTEXT_ABSENCE) joined to the controller. */
dp_status_t dp_golden_context_init(dp_golden_context_box_t *b);

/*
 * dp_golden_ctrl_run's stream over `iterations` on an initialised box, the US withheld over
 * [DP_GOLDEN_CONTEXT_AWAY, DP_GOLDEN_CONTEXT_BACK): its hash, then the LTM, the layer's flags and counters.
 */
uint32_t dp_golden_context_run(dp_golden_context_box_t *b, int iterations);

/* dp_golden_context_run of a fresh box. Freestanding; state in a static buffer. */
uint32_t dp_golden_context_hash(int iterations);

/* Deployment: the bundle (cerebellum + layer) saved after this many iterations, inside the teacher's absence. */
#define DP_GOLDEN_CONTEXT_SAVE_ITERATIONS 6000
/* Its size for the default config: the bundle's header, the cerebellum's image, the layer's (50 bases). */
#define DP_GOLDEN_CONTEXT_SAVE_BYTES                                                                                   \
    (DP_CONTEXT_BUNDLE_HEADER_BYTES + DP_GOLDEN_SAVE_BYTES + DP_CONTEXT_SAVE_HEADER_BYTES + 40u +                      \
     8u * DP_GOLDEN_N_BASIS)

/* The committed hash of dp_golden_context_hash_loaded from that bundle, on the host and every deployment image. */
#define DP_GOLDEN_CONTEXT_LOAD_HASH 0xdc3de268u

/* The stream run for `iterations`, then the bundle of its cerebellum and layer into buf; the bytes written. */
size_t dp_golden_context_save(int iterations, uint8_t *buf, size_t cap);

/*
 * A fresh box loaded from a bundle (dp_context_bundle_load), then the stream as in dp_golden_context_hash from a
 * fresh plant and reactive layer; *hash is set when the load succeeded (its status is returned).
 */
dp_status_t dp_golden_context_hash_loaded(const uint8_t *bundle, size_t len, int iterations, uint32_t *hash);

#ifdef __cplusplus
}
#endif

#endif
