/* The golden-vector stream for the core: freestanding, so the same file runs on the host and on the boards. */
#include "golden.h"

const dp_cereb_config_t dp_golden_cereb_config = {
    .threshold_q24 = {83886, 167772, 251658, 335544, 419430},
    .n_replicas = 10,
    .c_rise_u16 = {56667, 49911, 42088, 34168, 26892, 20658, 15579, 11589, 8533, 6237},
    .c_decay_u16 = {21606, 16338, 12177, 8980, 6570, 4780, 3463, 2502, 1803, 1298},
    .delay = 15,
    .eta_q31 = 4294967,
    .k_noi_q30 = 322122547,
    .w_max_q28 = 268435456,
};

static uint32_t fnv1a_u32(uint32_t h, uint32_t v)
{
    for (unsigned i = 0; i < 4; ++i) {
        h ^= (v >> (8u * i)) & 0xFFu;
        h *= 16777619u;
    }
    return h;
}

static uint32_t xorshift32(uint32_t *s)
{
    uint32_t x = *s;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return *s = x;
}

/* A distance in Q24 that wanders over [0, 4 cm] with a bounded, random velocity. */
typedef struct {
    int32_t d_q24, v_q24;
    uint32_t rng;
    int below;
} golden_walk_t;

static void walk_step(golden_walk_t *w)
{
    int32_t kick = (int32_t)(xorshift32(&w->rng) & 0x3FFu) - 0x200; /* ±512 LSB = ±30 um per step */
    w->v_q24 = w->v_q24 - w->v_q24 / 16 + kick;
    w->d_q24 += w->v_q24;
    const int32_t top = 671089; /* 4 cm */
    if (w->d_q24 < 0) {
        w->d_q24 = -w->d_q24;
        w->v_q24 = -w->v_q24;
    }
    if (w->d_q24 > top) {
        w->d_q24 = 2 * top - w->d_q24;
        w->v_q24 = -w->v_q24;
    }
}

uint32_t dp_golden_cereb_hash(int iterations)
{
    static dp_cereb_t c;
    static dp_cereb_basis_t basis[50];
    static uint8_t cs_ring[15];
    static int32_t cr_ring[15];
    dp_cereb_mem_t mem = {basis, 50, cs_ring, cr_ring, 15};
    if (dp_cereb_init(&c, &dp_golden_cereb_config, mem) != DP_OK)
        return 0;
    golden_walk_t w = {335544, 0, 2463534242u, 0};
    uint32_t h = 2166136261u;
    for (int k = 0; k < iterations; ++k) {
        walk_step(&w);
        uint8_t cs = dp_cereb_cs_from_distance(&c.cfg, w.d_q24);
        w.below = (cs & 1u) ? w.below + 1 : 0;
        int32_t us = w.below >= 15 ? 966367642 : 0; /* 0.9 in Q30 */
        dp_cereb_out_t out;
        dp_cereb_step(&c, cs, us, &out);
        h = fnv1a_u32(h, (uint32_t)out.cr_q30);
        h = fnv1a_u32(h, (uint32_t)out.e_q30);
    }
    for (unsigned b = 0; b < 50; ++b)
        h = fnv1a_u32(h, (uint32_t)basis[b].w);
    return h;
}
