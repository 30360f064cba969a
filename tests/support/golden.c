/* The golden-vector stream for the core: freestanding, so the same file runs on the host and on the boards. */
#include "golden.h"
#include "xorshift32.h"

const dp_cereb_config_t dp_golden_cereb_config = {
    .threshold_q24 = {83886, 167772, 251658, 335544, 419430},
    .n_replicas = 10,
    .c_rise_q31 = {1856853340, 1635491284, 1379135071, 1119611838, 881180726, 676915444, 510500508, 379732875,
                   279608162, 204360089},
    .c_decay_q31 = {707982310, 535366531, 399024254, 294243570, 215286600, 156622704, 113475287, 81969854, 59084646,
                    42523025},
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

/* The hash of the cerebellum's outputs of one step, then (at the end of a stream) of its weights. */
static uint32_t hash_cereb_out(uint32_t h, const dp_cereb_out_t *out)
{
    h = fnv1a_u32(h, (uint32_t)out->cr_q30);
    return fnv1a_u32(h, (uint32_t)out->e_q30);
}

static uint32_t hash_weights(uint32_t h, const dp_cereb_basis_t *basis, unsigned n)
{
    for (unsigned b = 0; b < n; ++b)
        h = fnv1a_u32(h, (uint32_t)basis[b].w);
    return h;
}

/* A distance in Q24 that wanders over [0, 4 cm] with a bounded, random velocity. */
typedef struct {
    int32_t d_q24, v_q24;
    uint32_t rng;
    int below;
} golden_walk_t;

static void walk_step(golden_walk_t *w)
{
    int32_t kick = (int32_t)(dp_xorshift32(&w->rng) & 0x3FFu) - 0x200; /* ±512 LSB = ±30 um per step */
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
        h = hash_cereb_out(h, &out);
    }
    h = hash_weights(h, basis, 50);
    return h;
}

/* One config of dp_golden_edge_hash: the default with the given gain, k_noi (Q30), w_max (Q28) and delay. */
static uint32_t edge_run(uint32_t h, int32_t k_noi_q30, int32_t w_max_q28, uint16_t delay, int steps)
{
    static dp_cereb_t c;
    static dp_cereb_basis_t basis[50];
    static uint8_t cs_ring[15];
    static int32_t cr_ring[15];
    dp_cereb_config_t cfg = dp_golden_cereb_config;
    cfg.eta_q31 = 1 << 30; /* 0.5, the largest gain */
    cfg.k_noi_q30 = k_noi_q30;
    cfg.w_max_q28 = w_max_q28;
    cfg.delay = delay;
    dp_cereb_mem_t mem = {basis, 50, cs_ring, cr_ring, 15};
    if (dp_cereb_init(&c, &cfg, mem) != DP_OK)
        return 0;
    uint32_t rng = 0x9E3779B9u ^ (uint32_t)w_max_q28;
    uint8_t cs = 0;
    int32_t us = 0;
    for (int k = 0; k < steps; ++k) {
        uint32_t r = dp_xorshift32(&rng);
        if ((r & 0x7u) == 0) /* a CS bit flips every 8 steps on average */
            cs = (uint8_t)(cs ^ (1u << ((r >> 3) % 5u)));
        if (((r >> 8) & 0x3Fu) == 0) { /* a new US level every 64 steps on average */
            static const int32_t levels[6] = {0, 0, 966367642, 1 << 30, -12345, INT32_MAX};
            us = levels[(r >> 14) % 6u];
        }
        dp_cereb_out_t out;
        dp_cereb_step(&c, cs, us, &out);
        h = hash_cereb_out(h, &out);
    }
    h = hash_weights(h, basis, 50);
    h = fnv1a_u32(h, c.stats.w_sat);
    h = fnv1a_u32(h, c.stats.cr_low);
    h = fnv1a_u32(h, c.stats.cr_high);
    return fnv1a_u32(h, c.stats.us_clamp);
}

uint32_t dp_golden_edge_hash(void)
{
    const int32_t w_limit = INT32_MAX - (1 << 27) - 1; /* Q28 w_max just under 7.5 */
    uint32_t h = 2166136261u;
    h = edge_run(h, 1 << 28, 2684355, 3, 3000);  /* k_noi 0.25, w_max 0.01 */
    h = edge_run(h, 1 << 30, w_limit, 15, 3000); /* k_noi 1 */
    return edge_run(h, 1 << 30, w_limit + 1, 15, 3000);
}

/* ---- The controller's closed-loop stream ---- */

/* dp_config_map_reactive of the default config with seed 1 (test_embedded checks it field by field). */
const dp_reactive_config_t dp_golden_reactive_config = {
    .epsilon_q30 = 107374182,
    .rehome_q30 = 107374182,
    .home_q24 = {0, 0},
    .area_min_q24 = {-1258291, -2516582},
    .area_max_q24 = {1258291, 2516582},
    .explore_mean_q24 = 503316,
    .explore_std_q24 = 167772,
    .move_iterations = 25,
    .seed = 1,
    .response = DP_RX_RESPONSE_HOME,
    .correct_q24 = 503316, /* 3 cm: reactive.correct_distance's default, unused with response home */
};

#define GOLDEN_HALF_SIDE_Q24 838861 /* 5 cm: the square's half side */
#define GOLDEN_US_Q30 966367642     /* 0.9 */
#define GOLDEN_US_AFTER 15          /* iterations outside before the teacher grasps */

static int32_t abs_q24(int32_t v)
{
    return v < 0 ? -v : v; /* |v| < 2^31: positions stay within the ±0.15 m area */
}

/* The plant of dp_golden_ctrl_run. */
typedef struct {
    int32_t x_q24[2];
    int32_t outside; /* consecutive iterations outside the square */
} golden_plant_t;

static void plant_init(golden_plant_t *p)
{
    p->x_q24[0] = dp_golden_reactive_config.home_q24[0];
    p->x_q24[1] = dp_golden_reactive_config.home_q24[1];
    p->outside = 0;
}

static void plant_input(const golden_plant_t *p, dp_ctrl_in_t *in)
{
    int32_t ax = abs_q24(p->x_q24[0]), ay = abs_q24(p->x_q24[1]);
    int32_t m = ax > ay ? ax : ay;
    in->x_q24[0] = p->x_q24[0];
    in->x_q24[1] = p->x_q24[1];
    in->d_q24 = abs_q24(GOLDEN_HALF_SIDE_Q24 - m);
    in->push.turn = 0; /* the default controller reads none of these three */
    in->push.valid = 0;
    in->push.back_q24 = 0;
    in->outward_turn = 0;
    in->inside = (uint8_t)(m < GOLDEN_HALF_SIDE_Q24);
    in->us_q30 = p->outside >= GOLDEN_US_AFTER ? GOLDEN_US_Q30 : 0;
}

static void plant_advance(golden_plant_t *p, const dp_ctrl_out_t *out)
{
    for (unsigned a = 0; a < 2; ++a) {
        /* C99 division truncates toward zero: defined, and by a power of two, so no division instruction. */
        p->x_q24[a] += (out->target_q24[a] - p->x_q24[a]) / 8;
    }
    int32_t m = abs_q24(p->x_q24[0]) > abs_q24(p->x_q24[1]) ? abs_q24(p->x_q24[0]) : abs_q24(p->x_q24[1]);
    p->outside = m >= GOLDEN_HALF_SIDE_Q24 ? p->outside + 1 : 0;
}

dp_status_t dp_golden_ctrl_init(dp_golden_ctrl_box_t *box)
{
    dp_cereb_mem_t mem = {box->basis, DP_GOLDEN_N_BASIS, box->cs_ring, box->cr_ring, DP_GOLDEN_DELAY};
    return dp_ctrl_init(&box->ctrl, &dp_golden_cereb_config, mem, &dp_golden_reactive_config, 1);
}

static uint32_t hash_out(uint32_t h, const dp_ctrl_out_t *o)
{
    h = fnv1a_u32(h, (uint32_t)o->target_q24[0]);
    h = fnv1a_u32(h, (uint32_t)o->target_q24[1]);
    h = fnv1a_u32(h, (uint32_t)o->h_q30);
    h = fnv1a_u32(h, (uint32_t)o->cr_q30);
    h = fnv1a_u32(h, (uint32_t)o->e_q30);
    return fnv1a_u32(h, (uint32_t)o->cs | (uint32_t)o->new_target << 8 | (uint32_t)o->mode << 16 |
                            (uint32_t)o->cause << 24);
}

uint32_t dp_golden_ctrl_run(dp_golden_ctrl_box_t *box, int iterations, dp_golden_step_fn step)
{
    golden_plant_t plant;
    plant_init(&plant);
    uint32_t h = 2166136261u;
    for (int k = 0; k < iterations; ++k) {
        dp_ctrl_in_t in;
        dp_ctrl_out_t out;
        plant_input(&plant, &in);
        step(&box->ctrl, &in, &out);
        h = hash_out(h, &out);
        plant_advance(&plant, &out);
    }
    h = hash_weights(h, box->basis, DP_GOLDEN_N_BASIS);
    const dp_cereb_stats_t *cs = &box->ctrl.cereb.stats;
    const dp_reactive_stats_t *rs = &box->ctrl.reactive.stats;
    const uint32_t counters[10] = {cs->w_sat,        cs->cr_low,  cs->cr_high, cs->us_clamp,      rs->explore_clipped,
                                   rs->home_clipped, rs->h_clamp, rs->go_home, rs->anticipations, rs->explorations};
    for (unsigned i = 0; i < 10; ++i)
        h = fnv1a_u32(h, counters[i]);
    return h;
}

static dp_golden_ctrl_box_t golden_box;

uint32_t dp_golden_ctrl_hash(int iterations)
{
    if (dp_golden_ctrl_init(&golden_box) != DP_OK)
        return 0;
    return dp_golden_ctrl_run(&golden_box, iterations, dp_ctrl_step);
}

size_t dp_golden_ctrl_save(int iterations, uint8_t *buf, size_t cap)
{
    if (dp_golden_ctrl_init(&golden_box) != DP_OK)
        return 0;
    (void)dp_golden_ctrl_run(&golden_box, iterations, dp_ctrl_step);
    return dp_cereb_save(&golden_box.ctrl.cereb, buf, cap);
}

dp_status_t dp_golden_ctrl_hash_loaded(const uint8_t *saved, size_t len, int iterations, uint32_t *hash)
{
    dp_status_t st = dp_golden_ctrl_init(&golden_box);
    if (st != DP_OK)
        return st;
    st = dp_cereb_load(&golden_box.ctrl.cereb, saved, len);
    if (st != DP_OK)
        return st;
    *hash = dp_golden_ctrl_run(&golden_box, iterations, dp_ctrl_step);
    return DP_OK;
}
