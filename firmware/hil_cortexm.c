/* The Cortex-M boards' common part of the HIL seam: SysTick as the tick counter, the stack from cortexm.ld. */
#include "hil_board.h"

extern uint32_t __bss_end[], __stack_top[];

/* SysTick (ARMv6-M/ARMv7-M System Control Space): control/status, reload, current value; 24-bit down-counter. */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SYST_MASK 0x00FFFFFFu

void dp_hil_timer_init(void);
void dp_hil_timer_init(void)
{
    SYST_RVR = SYST_MASK;
    SYST_CVR = 0;
    SYST_CSR = 0x5u; /* ENABLE, CLKSOURCE = processor clock, no interrupt */
}

/* The counter counts down: elapsed = last - now modulo 2^24, added to a 32-bit count. */
uint32_t dp_hil_ticks(void)
{
    static uint32_t last, total;
    const uint32_t now = SYST_CVR & SYST_MASK;
    total += (last - now) & SYST_MASK;
    last = now;
    return total;
}

uintptr_t dp_hil_stack_low(void)
{
    return (uintptr_t)__bss_end;
}

uintptr_t dp_hil_stack_top(void)
{
    return (uintptr_t)__stack_top;
}
