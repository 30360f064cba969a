/* The bases' loop tuned for Cortex-M4/M7 (DSP extension): the plain C's arithmetic, one instruction per product. */
#include "../cereb_bases.h"

/*
 * The plain loop (src/cereb/cereb_bases.c) compiles to about 36 instructions per basis
 * here: GCC builds SMMLAR and SMMULR from SMULL plus adds (ACLE has no intrinsic for the
 * most-significant-word multiplies), keeps the five state words in separate loads and
 * stores, and runs out of registers. One CS's replicas are therefore stepped by the
 * hand-scheduled sequence below: 23 instructions per basis, every register in use
 * (r0-r12, lr). Per line, the plain C it computes:
 *
 *   ldmia  s!, {u, p, ud, pd}        load the filter states
 *   sub    t, in, u, lsl #1          u  = dp_cereb_stage(u, in, c_r):  in - 2u
 *   smmlar u, t, c, u                     u + round(t c / 2^32), half up
 *   sub    t, in_d, ud, lsl #1       ud = dp_cereb_stage(ud, in_d, c_r)
 *   smmlar ud, t, c, ud
 *   ldr    c, [gp], #8               c = c_d (gp then at the next replica's c_d)
 *   sub    t, u, p, lsl #1           p  = dp_cereb_stage(p, u, c_d)
 *   smmlar p, t, c, p
 *   sub    t, ud, pd, lsl #1         pd = dp_cereb_stage(pd, ud, c_d)
 *   smmlar pd, t, c, pd
 *   ldr    w, [s], #4                w (s now points at the next basis)
 *   add    t, p, #16                 q = dp_cereb_cr_factor(p) = (p + 2^4) >> 5
 *   asr    t, t, #5
 *   smlal  lo, hi, w, t              acc += (int64_t)w q
 *   smmulr t, g, pd                  Δw = dp_smmulr_s32(g, pd)
 *   qadd   w, w, t                   w + Δw, saturated to int32 (clamped the same as the exact sum,
 *                                    since w_max < INT32_MAX)
 *   add    t, w, wmax                in [-w_max, w_max] exactly when (uint32) (w + w_max) <= 2 w_max:
 *   cmp    t, wmax, lsl #1           w + w_max maps int32 one to one onto uint32
 *   bhi    clamp                     (rare) count it, w = ±w_max by its sign
 *   stmdb  s, {u, p, ud, pd, w}      store the basis
 *   ldr    c, [gp, #-4]              the next replica's c_r; 0 (no gain is) ends the replicas
 *   cmp    c, #0
 *   bne    loop
 */
int64_t dp_cereb_bases_step(dp_cereb_t *c, unsigned cs, unsigned cs_delayed, int32_t g_q31)
{
    const int32_t w_max = c->cfg.w_max_q28;
    uint32_t sat = c->stats.w_sat;
    register uint32_t lo __asm__("r12") = 0;
    register int32_t hi __asm__("lr") = 0;
    register dp_cereb_basis_t *s __asm__("r0") = c->mem.basis;
    register int32_t g __asm__("r10") = g_q31;
    register int32_t wm __asm__("r11") = w_max;
    for (unsigned i = 0; i < DP_CEREB_N_CS; ++i, cs >>= 1, cs_delayed >>= 1) {
        register int32_t in __asm__("r2") = (cs & 1u) ? DP_CEREB_CS_ONE_Q31 : 0;
        register int32_t in_d __asm__("r3") = (cs_delayed & 1u) ? DP_CEREB_CS_ONE_Q31 : 0;
        register int32_t *gp __asm__("r1") = &c->gain_q31[0][1]; /* at c_d; c_r, the word before, is loaded here */
        register int32_t cr __asm__("r8") = c->gain_q31[0][0];
        __asm__ volatile("1:\n\t"
                         "ldmia   %[s]!, {r4, r5, r6, r7}\n\t"
                         "sub.w   r9, %[in], r4, lsl #1\n\t"
                         "smmlar  r4, r9, %[c], r4\n\t"
                         "sub.w   r9, %[ind], r6, lsl #1\n\t"
                         "smmlar  r6, r9, %[c], r6\n\t"
                         "ldr     %[c], [%[gp]], #8\n\t"
                         "sub.w   r9, r4, r5, lsl #1\n\t"
                         "smmlar  r5, r9, %[c], r5\n\t"
                         "sub.w   r9, r6, r7, lsl #1\n\t"
                         "smmlar  r7, r9, %[c], r7\n\t"
                         "ldr     %[c], [%[s]], #4\n\t"
                         "add.w   r9, r5, #16\n\t"
                         "asrs    r9, r9, #5\n\t"
                         "smlal   %[lo], %[hi], %[c], r9\n\t"
                         "smmulr  r9, %[g], r7\n\t"
                         "qadd    %[c], %[c], r9\n\t"
                         "add.w   r9, %[c], %[wm]\n\t"
                         "cmp.w   r9, %[wm], lsl #1\n\t"
                         "bhi     3f\n"
                         "2:\n\t"
                         "stmdb   %[s], {r4, r5, r6, r7, %[c]}\n\t"
                         "ldr     %[c], [%[gp], #-4]\n\t"
                         "cmp     %[c], #0\n\t"
                         "bne     1b\n\t"
                         "b       4f\n"
                         "3:\n\t"
                         "ldr     r9, %[sat]\n\t"
                         "adds    r9, #1\n\t"
                         "str     r9, %[sat]\n\t"
                         "cmp     %[c], #0\n\t"
                         "ite     gt\n\t"
                         "movgt   %[c], %[wm]\n\t"
                         "rsble   %[c], %[wm], #0\n\t"
                         "b       2b\n"
                         "4:\n"
                         : [s] "+r"(s), [gp] "+r"(gp), [c] "+r"(cr), [lo] "+r"(lo), [hi] "+r"(hi), [sat] "+m"(sat)
                         : [in] "r"(in), [ind] "r"(in_d), [g] "r"(g), [wm] "r"(wm)
                         : "r4", "r5", "r6", "r7", "r9", "cc", "memory");
    }
    c->stats.w_sat = sat;
    return (int64_t)(((uint64_t)(uint32_t)hi << 32) | lo);
}
