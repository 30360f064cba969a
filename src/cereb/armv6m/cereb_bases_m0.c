/* The bases' loop tuned for Cortex-M0/M0+ (ARMv6-M, Thumb-1): the plain C's split products, no spills. */
#include <stddef.h>

#include "../cereb_bases.h"

/*
 * The plain loop compiles to about 246 instructions per basis at -Os here (issue #22's arithmetic): with eight
 * low registers GCC spills the 64-bit CR sums, the gain and w_max to the stack and moves values between low and
 * high registers. The bases are stepped instead by dp_cereb_m0_replicas below, hand-scheduled Thumb-1 with the
 * same split products as the plain C (include/dacpaint/fixed.h, dp_smmulr_s32_split):
 *
 * - each filter stage, x + round(d c / 2^32) half up with d = in - 2x and c the Q31 gain, c = 2^16 ch + cl:
 *   with d = 2^16 dh + dl and S = dh cl, it is dh ch + floor16(S) + ((dl ch + (dl cl >> 16) + (S mod 2^16) +
 *   2^15) >> 16), four MULS; the gain's halves are loaded by LDRH, the low one twice (a MULS takes it);
 * - the weight update, round(g pd / 2^32) half up, four MULS the same way, with g's halves gh = floor16(g),
 *   gl = g mod 2^16 formed once per call;
 * - the CR term w q, q = (p + 2^4) >> 5 <= 2^24: with w = 2^16 wh + wl and q = 2^16 qh + ql (qh <= 2^8), the
 *   products A = wh qh, B = wh ql, C = wl qh, E = wl ql (four MULS, each exact in 32 bits: |A| <= 2^23,
 *   |B| < 2^31 - 2^16, C < 2^24, E < 2^32 unsigned) give w q = 2^32 A + 2^16 (B' + C) + (E mod 2^16) with
 *   B' = B + (E >> 16) (an int32); B' = 2^16 floor16(B') + (B' mod 2^16). So three 32-bit sums, kept in high
 *   registers, hold Σ w q exactly: Σ (A + floor16(B')) (scale 2^32, |term| <= 2^23 + 2^15), Σ (C + B' mod
 *   2^16) (2^16, term < 2^24 + 2^16, summed as a uint32) and Σ (E mod 2^16) (1), at most 160 terms each: no
 *   overflow;
 * - the clamp: x = w + Δw (ADDS: V set if the int32 sum overflows, then the clamp is on
 *   Δw's side), else x is in [-w_max, w_max] exactly when (uint32)(x + w_max) <= 2 w_max.
 *   Like the M4/M7 loop this relies on |w| <= w_max on entry (dp_cereb_update's clamp
 *   keeps it, dp_cereb_load checks it): then "outside" can only be on Δw's side.
 *
 * One call steps every basis: the CSs in turn (the bases are contiguous, basis i n + j), each
 * CS's replicas in turn. Registers in the loop: r0 the basis, r1 the replica's gains (a 0
 * gain, the row after the last replica, ends a CS), r2-r7 work; r8-r10 the three sums, r11
 * 2^15 (the roundings), r12 w_max, lr 2 w_max; the stack: the CS's in and in_d, gh,
 * gl, the clamp count, the CS bits left, the first gains. A constant on the stack costs
 * one LDR where one in a high register costs one MOV.
 */
typedef struct {
    int32_t gh, gl;      /* 0, 4: g's halves (copied onto the stack) */
    uint32_t sat;        /* 8: clamp count, in and out (on the stack in the loop) */
    int32_t w_max;       /* 12 */
    uint32_t w_max2;     /* 16: 2 w_max */
    int32_t round;       /* 20: 2^15 */
    uint32_t cs;         /* 24: the CS bits inverted, a 1 above the last: the bits left, then 1 */
    uint32_t cs_delayed; /* 28: inverted */
    const int32_t *gp;   /* 32: &gain_q31[0][0] */
    dp_cereb_basis_t *s; /* 36: the first basis */
    int32_t xh, xl, y;   /* 40..48: the three sums (out) */
} dp_cereb_m0_k_t;

/* The assembly below addresses the fields by these offsets. */
typedef char dp_cereb_m0_k_layout[(offsetof(dp_cereb_m0_k_t, sat) == 8 && offsetof(dp_cereb_m0_k_t, cs) == 24 &&
                                   offsetof(dp_cereb_m0_k_t, xh) == 40 && offsetof(dp_cereb_m0_k_t, y) == 48)
                                      ? 1
                                      : -1];

void dp_cereb_m0_replicas(dp_cereb_m0_k_t *k);

/* The assembly is laid out as a listing, one instruction per line. */
/* clang-format off */
/*
 * The end of a filter stage: d in r2, X the state (becomes x + round(d c / 2^32)), the Q31 gain c at [r1 + OFF]
 * (OFF and OFF + 2 its low and high halves: the cores are little-endian, and LDRH loads a half directly);
 * r3, r5 and F scratch.
 */
#define DP_M0_STAGE_TAIL(X, F, OFF, OFF_HI)                                                                           \
    "ldrh   " F ", [r1, #" OFF "]\n\t"                                                                                \
    "ldrh   r5, [r1, #" OFF_HI "]\n\t"                                                                               \
    "uxth   r3, r2\n\t"                                                                                            \
    "asrs   r2, r2, #16\n\t"                                                                                       \
    "muls   " F ", r3, " F "\n\t"                                                                                     \
    "lsrs   " F ", " F ", #16\n\t"                                                                                     \
    "muls   r3, r5, r3\n\t"                                                                                        \
    "adds   " F ", " F ", r3\n\t"                                                                                      \
    "muls   r5, r2, r5\n\t"                                                                                        \
    "ldrh   r3, [r1, #" OFF "]\n\t"                                                                                   \
    "muls   r2, r3, r2\n\t"                                                                                        \
    "uxth   r3, r2\n\t"                                                                                            \
    "adds   " F ", " F ", r3\n\t"                                                                                      \
    "add    " F ", r11\n\t"                                                                                          \
    "lsrs   " F ", " F ", #16\n\t"                                                                                     \
    "asrs   r2, r2, #16\n\t"                                                                                       \
    "adds   r2, r2, " F "\n\t"                                                                                       \
    "adds   r2, r2, r5\n\t"                                                                                        \
    "adds   " X ", " X ", r2\n\t"

__asm__(".pushsection .text.dp_cereb_m0_replicas,\"ax\",%progbits\n\t"
        ".syntax unified\n\t"
        ".thumb\n\t"
        ".p2align 2\n\t"
        ".global dp_cereb_m0_replicas\n\t"
        ".type   dp_cereb_m0_replicas, %function\n\t"
        ".thumb_func\n"
        "dp_cereb_m0_replicas:\n\t"
        "push   {r4, r5, r6, r7, lr}\n\t"
        "mov    r4, r8\n\t"
        "mov    r5, r9\n\t"
        "mov    r6, r10\n\t"
        "mov    r7, r11\n\t"
        "push   {r4, r5, r6, r7}\n\t"
        "push   {r0}\n\t"                      /* k, at sp + 32 below */
        "ldmia  r0!, {r2, r3, r4}\n\t"         /* gh, gl, sat */
        "ldmia  r0!, {r5, r6, r7}\n\t"         /* w_max, 2 w_max, 2^15 */
        "mov    r12, r5\n\t"
        "mov    lr, r6\n\t"
        "mov    r11, r7\n\t"
        "ldmia  r0!, {r5, r6, r7}\n\t"         /* cs, cs_delayed, gp */
        "ldr    r1, [r0]\n\t"                  /* s */
        "push   {r0, r1, r2, r3, r4, r5, r6, r7}\n\t" /* in, in_d (set below), gh, gl, sat, cs, cs_delayed, gp */
        "mov    r0, r1\n\t"
        "movs   r2, #0\n\t"
        "mov    r8, r2\n\t"
        "mov    r9, r2\n\t"
        "mov    r10, r2\n"
        "5:\n\t" /* the next CS: in and in_d from its inverted bits (carry clear: 2^31 - 1, else 0), its first gains */
        "ldr    r2, [sp, #20]\n\t"
        "cmp    r2, #1\n\t"
        "bne    6f\n\t"                      /* (the loop is longer than a conditional branch reaches) */
        "b      4f\n"
        "6:\n\t"
        "lsrs   r2, r2, #1\n\t"
        "str    r2, [sp, #20]\n\t"
        "sbcs   r3, r3\n\t"
        "lsrs   r3, r3, #1\n\t"
        "str    r3, [sp, #0]\n\t"
        "ldr    r2, [sp, #24]\n\t"
        "lsrs   r2, r2, #1\n\t"
        "str    r2, [sp, #24]\n\t"
        "sbcs   r3, r3\n\t"
        "lsrs   r3, r3, #1\n\t"
        "str    r3, [sp, #4]\n\t"
        "ldr    r1, [sp, #28]\n\t"
        "ldr    r5, [r1]\n\t"
        "cmp    r5, #0\n\t"                   /* c_r */
        "beq    5b\n"
        "1:\n\t"
        /* u = stage(u, in, c_r) */
        "ldr    r4, [r0, #0]\n\t"
        "lsls   r2, r4, #1\n\t"
        "ldr    r3, [sp, #0]\n\t"
        "subs   r2, r3, r2\n\t" DP_M0_STAGE_TAIL("r4", "r6", "0", "2") "str    r4, [r0, #0]\n\t"
        /* ud = stage(ud, in_d, c_r) */
        "ldr    r6, [r0, #8]\n\t"
        "lsls   r2, r6, #1\n\t"
        "ldr    r3, [sp, #4]\n\t"
        "subs   r2, r3, r2\n\t" DP_M0_STAGE_TAIL("r6", "r7", "0", "2") "str    r6, [r0, #8]\n\t"
        /* p = stage(p, u, c_d) */
        "ldr    r7, [r0, #4]\n\t"
        "lsls   r2, r7, #1\n\t"
        "subs   r2, r4, r2\n\t" DP_M0_STAGE_TAIL("r7", "r4", "4", "6") "str    r7, [r0, #4]\n\t"
        /* pd = stage(pd, ud, c_d) */
        "ldr    r4, [r0, #12]\n\t"
        "lsls   r2, r4, #1\n\t"
        "subs   r2, r6, r2\n\t" DP_M0_STAGE_TAIL("r4", "r6", "4", "6") /* stored with w, below */
        /* the CR term: q, then A, B, C, E and the three sums */
        "adds   r7, #16\n\t"
        "lsrs   r7, r7, #5\n\t"                /* q */
        "ldr    r6, [r0, #16]\n\t"              /* w */
        "asrs   r5, r6, #16\n\t"                /* wh */
        "uxth   r2, r7\n\t"
        "muls   r2, r5, r2\n\t"                 /* B = wh ql */
        "lsrs   r3, r7, #16\n\t"                /* qh */
        "muls   r5, r3, r5\n\t"                 /* A = wh qh */
        "add    r8, r5\n\t"
        "uxth   r5, r6\n\t"                     /* wl */
        "muls   r3, r5, r3\n\t"                 /* C = wl qh */
        "add    r9, r3\n\t"
        "uxth   r7, r7\n\t"
        "muls   r7, r5, r7\n\t"                 /* E = wl ql */
        "lsrs   r3, r7, #16\n\t"
        "adds   r2, r2, r3\n\t"                 /* B' */
        "uxth   r7, r7\n\t"
        "add    r10, r7\n\t"
        "asrs   r3, r2, #16\n\t"
        "add    r8, r3\n\t"
        "uxth   r2, r2\n\t"
        "add    r9, r2\n\t"
        /* Δw = gh bh + floor16(S) + ((gl bh + (gl bl >> 16) + (S mod 2^16) + 2^15) >> 16), S = gh bl */
        "lsrs   r7, r4, #16\n\t"                /* bh */
        "uxth   r5, r4\n\t"                     /* bl */
        "ldr    r3, [sp, #8]\n\t"
        "muls   r3, r5, r3\n\t"                 /* S */
        "ldr    r2, [sp, #12]\n\t"
        "muls   r5, r2, r5\n\t"                 /* gl bl */
        "muls   r2, r7, r2\n\t"                 /* gl bh */
        "lsrs   r5, r5, #16\n\t"
        "adds   r2, r2, r5\n\t"
        "uxth   r5, r3\n\t"
        "adds   r2, r2, r5\n\t"
        "add    r2, r11\n\t"
        "lsrs   r2, r2, #16\n\t"
        "asrs   r3, r3, #16\n\t"
        "adds   r3, r3, r2\n\t"
        "ldr    r2, [sp, #8]\n\t"
        "muls   r2, r7, r2\n\t"
        "adds   r3, r3, r2\n\t"                 /* Δw */
        "adds   r5, r6, r3\n\t"                 /* w + Δw */
        "bvs    3f\n\t"
        "mov    r2, r12\n\t"
        "adds   r2, r2, r5\n\t"
        "cmp    r2, lr\n\t"
        "bhi    3f\n"
        "2:\n\t"
        "adds   r0, #12\n\t"
        "stmia  r0!, {r4, r5}\n\t"              /* pd, w; r0 at the next basis */
        "adds   r1, #8\n\t"
        "ldr    r5, [r1]\n\t"
        "cmp    r5, #0\n\t"
        "beq    7f\n\t"                      /* the loop is longer than a conditional branch reaches back */
        "b      1b\n"
        "7:\n\t"
        "b      5b\n"
        "4:\n\t"
        "ldr    r0, [sp, #32]\n\t"
        "ldr    r1, [sp, #16]\n\t"
        "str    r1, [r0, #8]\n\t"
        "mov    r1, r8\n\t"
        "str    r1, [r0, #40]\n\t"
        "mov    r1, r9\n\t"
        "str    r1, [r0, #44]\n\t"
        "mov    r1, r10\n\t"
        "str    r1, [r0, #48]\n\t"
        "add    sp, #36\n\t"
        "pop    {r4, r5, r6, r7}\n\t"
        "mov    r8, r4\n\t"
        "mov    r9, r5\n\t"
        "mov    r10, r6\n\t"
        "mov    r11, r7\n\t"
        "pop    {r4, r5, r6, r7, pc}\n"
        "3:\n\t" /* (rare) the clamp: counted, w = ±w_max on Δw's side */
        "ldr    r2, [sp, #16]\n\t"
        "adds   r2, #1\n\t"
        "str    r2, [sp, #16]\n\t"
        "mov    r5, r12\n\t"
        "cmp    r3, #0\n\t"
        "bge    2b\n\t"
        "negs   r5, r5\n\t"
        "b      2b\n\t"
        ".size  dp_cereb_m0_replicas, . - dp_cereb_m0_replicas\n\t"
        ".popsection");
/* clang-format on */

int64_t dp_cereb_bases_step(dp_cereb_t *c, unsigned cs, unsigned cs_delayed, int32_t g_q31)
{
    dp_cereb_m0_k_t k;
    k.gh = dp_floor16_s32(g_q31);
    k.gl = (int32_t)((uint32_t)g_q31 & 0xFFFFu);
    k.sat = c->stats.w_sat;
    k.w_max = c->cfg.w_max_q28;
    k.w_max2 = 2u * (uint32_t)c->cfg.w_max_q28;
    k.round = 1 << 15;
    k.cs = (~cs & ((1u << DP_CEREB_N_CS) - 1u)) | (1u << DP_CEREB_N_CS);
    k.cs_delayed = ~cs_delayed;
    k.gp = &c->gain_q31[0][0];
    k.s = c->mem.basis;
    dp_cereb_m0_replicas(&k);
    c->stats.w_sat = k.sat;
    return (int64_t)k.xh * ((int64_t)1 << 32) + (int64_t)(uint32_t)k.xl * 65536 + (uint32_t)k.y;
}
