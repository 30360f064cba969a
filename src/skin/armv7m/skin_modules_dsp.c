/* The skin decoder's module pass tuned for Cortex-M4/M7 (DSP extension): two modules per step, SIMD. */
#include <arm_acle.h>

#include "../skin_modules.h"

#define PAD_MASK 0xff00ffffu /* words 1 and 2 of a module: byte 2 is a thermal pad (points 6 and 10) */

/*
 * dp_skin_module_q12 (skin_geom.c) regrouped by module pairs for SMLAD: {a_m | a_m+1 << 16, l_m | l_m+1 << 16}, the
 * halves two's complement. A wrong word here changes the golden hash on M4/M7 (DPHASH skin, tests/test_embedded.c).
 */
/* clang-format off */
static const uint32_t pair_q12[DP_SKIN_N_MODULES / 2][2] = {
    {0xe550fb9au, 0xe4aee3b1u}, /* modules 0, 1 */
    {0xfb1fce42u, 0x1c47e3a3u}, /* modules 2, 3 */
    {0x12841144u, 0x0f8c1b91u}, /* modules 4, 5 */
    {0xce9ae5b0u, 0x1c0e1b2bu}, /* modules 6, 7 */
    {0xe63dd1f3u, 0x0ee60555u}, /* modules 8, 9 */
    {0xfe15fe2au, 0xfa5f0591u}, /* modules 10, 11 */
    {0xd1e2e615u, 0xfa65f0ebu}, /* modules 12, 13 */
    {0x10dc1259u, 0xe47bf037u}, /* modules 14, 15 */
    {0x1396fb8fu, 0xe48ae3b0u}, /* modules 16, 17 */
    {0x1362fc5au, 0x1b821c49u}, /* modules 18, 19 */
    {0x18b82fc7u, 0x0fc00708u}, /* modules 20, 21 */
    {0x301d186cu, 0xf8e2f008u}, /* modules 22, 23 */
};
/* clang-format on */

/*
 * The plain pass (skin_modules.c) costs about 30 instructions per module here, and GCC's code from the ACLE
 * intrinsics about 20 (it runs out of registers). Two modules per step instead, hand-scheduled, 23 instructions
 * per pair, every register in use (r0-r12, lr). Per line:
 *
 *   ldmia  f!, {t0, t1, t2}          module m's three words
 *   bic    t1, t1, #0xff0000         the thermal pads (byte 2 of words 1 and 2)
 *   bic    t2, t2, #0xff0000
 *   usad8  t0, t0, zero              S_m: USAD8 against zero sums four bytes
 *   usada8 t0, t1, zero, t0
 *   usada8 t0, t2, zero, t0
 *   ldmia  f!, {t1, t2, t3}          module m + 1, the same: S_m+1 in t1
 *   ...
 *   pkhbt  t0, t0, t1, lsl #16       the pair as 16-bit lanes (S <= 2550)
 *   usub16 t1, t0, amin2             GE per lane: S >= active_min
 *   sel    t0, t0, zero              the touched sums, 0 elsewhere
 *   usat16 t1, #1, t0                their flags, 0/1
 *   ldmia  g!, {t2, t3}              the pair's a and l (pair_q12)
 *   smlad  sva, t0, t2, sva          Σ S a, Σ S l, Σ a, Σ l: both lanes' products in one instruction each
 *   smlad  svl, t0, t3, svl
 *   smlad  va, t1, t2, va
 *   smlad  vl, t1, t3, vl
 *   add    tl, tl, t0                the lane sums of S (<= 12 x 2550) and of the flags (<= 12), folded at the end
 *   add    nl, nl, t1
 *
 * Every sum is exact: the same values as the plain C.
 */
void dp_skin_modules(uint32_t active_min, const dp_skin_frame_t *frame, dp_skin_sums_t *out)
{
    register const uint32_t *f __asm__("r0") = frame->w;
    register const uint32_t *g __asm__("r1") = &pair_q12[0][0];
    register uint32_t amin2 __asm__("r2") = active_min * 0x00010001u;
    register uint32_t zero __asm__("r3") = 0;
    register int32_t sva __asm__("r4") = 0;
    register int32_t svl __asm__("r5") = 0;
    register int32_t va __asm__("r6") = 0;
    register int32_t vl __asm__("r7") = 0;
    register uint32_t tl __asm__("r8") = 0;
    register uint32_t nl __asm__("r9") = 0;
    const uint32_t *const g_end = (const uint32_t *)(pair_q12 + DP_SKIN_N_MODULES / 2); /* one past the last pair */
    __asm__ volatile("1:\n\t"
                     ".rept 2\n\t"
                     "ldmia   %[f]!, {r10, r11, r12}\n\t"
                     "bic     r11, r11, #0xff0000\n\t"
                     "bic     r12, r12, #0xff0000\n\t"
                     "usad8   r10, r10, %[zero]\n\t"
                     "usada8  r10, r11, %[zero], r10\n\t"
                     "usada8  r10, r12, %[zero], r10\n\t"
                     "ldmia   %[f]!, {r11, r12, lr}\n\t"
                     "bic     r12, r12, #0xff0000\n\t"
                     "bic     lr, lr, #0xff0000\n\t"
                     "usad8   r11, r11, %[zero]\n\t"
                     "usada8  r11, r12, %[zero], r11\n\t"
                     "usada8  r11, lr, %[zero], r11\n\t"
                     "pkhbt   r10, r10, r11, lsl #16\n\t"
                     "usub16  r11, r10, %[amin2]\n\t"
                     "sel     r10, r10, %[zero]\n\t"
                     "usat16  r11, #1, r10\n\t"
                     "ldmia   %[g]!, {r12, lr}\n\t"
                     "smlad   %[sva], r10, r12, %[sva]\n\t"
                     "smlad   %[svl], r10, lr, %[svl]\n\t"
                     "smlad   %[va], r11, r12, %[va]\n\t"
                     "smlad   %[vl], r11, lr, %[vl]\n\t"
                     "add     %[tl], %[tl], r10\n\t"
                     "add     %[nl], %[nl], r11\n\t"
                     ".endr\n\t"
                     "ldr     r10, %[end]\n\t"
                     "cmp     %[g], r10\n\t"
                     "bne     1b\n\t"
                     : [f] "+r"(f), [g] "+r"(g), [sva] "+r"(sva), [svl] "+r"(svl), [va] "+r"(va), [vl] "+r"(vl),
                       [tl] "+r"(tl), [nl] "+r"(nl)
                     : [amin2] "r"(amin2), [zero] "r"(zero), [end] "m"(g_end)
                     : "r10", "r11", "r12", "lr", "cc", "memory");
    out->n = (nl & 0xffffu) + (nl >> 16);
    out->t = (tl & 0xffffu) + (tl >> 16);
    out->va = va;
    out->vl = vl;
    out->sva = sva;
    out->svl = svl;
}
