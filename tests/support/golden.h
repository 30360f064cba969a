/* The golden-vector stream: a deterministic synthetic input for the core, run on the host and on every target. */
#ifndef DP_TEST_GOLDEN_H
#define DP_TEST_GOLDEN_H

#include <stddef.h>
#include <stdint.h>

#include "dacpaint/cereb.h"
#include "dacpaint/ctrl.h"
#include "dacpaint/reactive.h"
#include "dacpaint/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DP_GOLDEN_ITERATIONS 10000
/* The committed hash: the host computes it in tests/test_cereb.c, every target under QEMU in make test. */
#define DP_GOLDEN_CEREB_HASH 0x1c0ebeb0u

/* The default config (model.md §2) in the core's formats, as a firmware image holds it (no host conversion). */
extern const dp_cereb_config_t dp_golden_cereb_config;

/*
 * Runs a fresh cerebellum with learning on over `iterations` steps of the
 * synthetic stream (a wandering distance, a US that follows 15 iterations
 * under 5 mm) and returns the FNV-1a hash of every CR_k and e_k, then of the
 * final weights. Freestanding: no libc, no heap (state in a static buffer).
 */
uint32_t dp_golden_cereb_hash(int iterations);

/*
 * The cerebellum at its limits: three configs with a large gain (eta = 0.5)
 * whose weights saturate at both bounds (w_max = 0.01, and w_max at 7.5 - 1
 * LSB of Q28 and one LSB above it, where 32-bit sums of w and its update
 * come closest to overflowing), random CS, US at 0, 0.9, 1 and outside
 * [0, 1]. FNV-1a of every CR_k, e_k, the final weights and the counters.
 * The committed hash was computed on the host with the plain C loop
 * (src/cereb/cereb_bases.c); every target, the tuned Cortex-M4/M7 loop
 * included, must reproduce it.
 */
#define DP_GOLDEN_EDGE_HASH 0x79bf1dccu
uint32_t dp_golden_edge_hash(void);

/* ---- The whole controller (cerebellum + reactive layer) in a closed loop with a small integer plant ---- */

#define DP_GOLDEN_CTRL_ITERATIONS 10000
/* The committed hash of dp_golden_ctrl_hash(DP_GOLDEN_CTRL_ITERATIONS), checked by tests/test_embedded.c. */
#define DP_GOLDEN_CTRL_HASH 0xeda5ff40u
/* Deployment: the cerebellum saved after this many iterations is what the load images start from. */
#define DP_GOLDEN_SAVE_ITERATIONS 5000
/* The committed hash of a fresh stream continued for DP_GOLDEN_CTRL_ITERATIONS from that saved cerebellum. */
#define DP_GOLDEN_LOAD_HASH 0xe0acb3b8u

/* The default config's sizes: 5 CS x 10 replicas, D = 15. */
#define DP_GOLDEN_N_BASIS 50
#define DP_GOLDEN_DELAY 15
/* Bytes dp_cereb_save writes for the default config. */
#define DP_GOLDEN_SAVE_BYTES                                                                                           \
    (DP_CEREB_SAVE_HEADER_BYTES + 4u * DP_CEREB_N_CS + 8u * (DP_GOLDEN_N_BASIS / DP_CEREB_N_CS) + 12u +                \
     20u * DP_GOLDEN_N_BASIS + 5u * DP_GOLDEN_DELAY + 16u + 4u)

/* The default reactive config (model.md §2.4, seed 1) in the core's formats, as a firmware image holds it. */
extern const dp_reactive_config_t dp_golden_reactive_config;

/* The controller with memory for the default config (what a firmware image declares). */
typedef struct {
    dp_ctrl_t ctrl;
    dp_cereb_basis_t basis[DP_GOLDEN_N_BASIS];
    uint8_t cs_ring[DP_GOLDEN_DELAY];
    int32_t cr_ring[DP_GOLDEN_DELAY];
} dp_golden_ctrl_box_t;

/* dp_ctrl_init of box with the two const configs, adaptive, learning on. */
dp_status_t dp_golden_ctrl_init(dp_golden_ctrl_box_t *box);

/*
 * The closed loop: a pen that moves 1/8 of the way to the controller's
 * target each iteration, starting at home, and a square of half-side 5 cm
 * centred on home. d is the (Chebyshev) distance to the square's border,
 * from either side; the teacher gives US = 0.9 once the pen has been outside
 * for 15 iterations. Integers only, so every target computes the same
 * stream. Runs `iterations` on an initialised box, each through step
 * (dp_ctrl_step, or a firmware's wrapper that records or measures it), and
 * returns the FNV-1a hash of every output (targets, h, CR, e, cs,
 * new_target, mode, cause), then of the final weights and of the saturation
 * and event counters.
 */
typedef void (*dp_golden_step_fn)(dp_ctrl_t *c, const dp_ctrl_in_t *in, dp_ctrl_out_t *out);
uint32_t dp_golden_ctrl_run(dp_golden_ctrl_box_t *box, int iterations, dp_golden_step_fn step);

/* dp_golden_ctrl_run of a fresh controller with dp_ctrl_step. Freestanding; state in a static buffer. */
uint32_t dp_golden_ctrl_hash(int iterations);

/* The same run for `iterations`, then dp_cereb_save of its cerebellum into buf; the bytes written (0: cap too small).
 */
size_t dp_golden_ctrl_save(int iterations, uint8_t *buf, size_t cap);

/*
 * A fresh controller whose cerebellum is loaded from saved (dp_cereb_load),
 * then the stream as in dp_golden_ctrl_hash from a fresh plant and reactive
 * layer; *hash is set when the load succeeded (its status is returned).
 */
dp_status_t dp_golden_ctrl_hash_loaded(const uint8_t *saved, size_t len, int iterations, uint32_t *hash);

#ifdef __cplusplus
}
#endif

#endif
