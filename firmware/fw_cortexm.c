/* Cortex-M start-up, fault handlers and ARM semihosting: the whole board support of the M0+/M3/M4/M7 images. */
#include <stdint.h>

#include "board.h"

int main(void);

/* Linker-script symbols (cortexm.ld): the .data image in flash, its place in RAM, .bss, the stack's top. */
extern uint32_t __data_load[], __data_start[], __data_end[], __bss_start[], __bss_end[], __stack_top[];

/*
 * Semihosting: a BKPT 0xAB traps to the debugger (here QEMU), r0 the
 * operation, r1 its argument. Operation numbers from ARM's "Semihosting for
 * AArch32 and AArch64", v3.
 */
#define SEMI_SYS_WRITE0 0x04u
#define SEMI_SYS_EXIT_EXTENDED 0x20u
#define SEMI_ADP_STOPPED_APPLICATION_EXIT 0x20026u

static uint32_t semihost(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void dp_fw_write(const char *s)
{
    (void)semihost(SEMI_SYS_WRITE0, s);
}

void dp_fw_exit(int status)
{
    /* SYS_EXIT_EXTENDED carries the status; plain SYS_EXIT on AArch32 can only say "stopped". */
    const uint32_t block[2] = {SEMI_ADP_STOPPED_APPLICATION_EXIT, (uint32_t)status};
    for (;;)
        (void)semihost(SEMI_SYS_EXIT_EXTENDED, block);
}

uintptr_t dp_fw_stack_pointer(void)
{
    uintptr_t sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    return sp;
}

void dp_fw_reset(void);
void dp_fw_fault(void);

/* On reset the core loads SP from word 0 and jumps to word 1; .data is copied and .bss cleared before main. */
void dp_fw_reset(void)
{
    const uint32_t *src = __data_load;
    for (uint32_t *dst = __data_start; dst < __data_end; ++dst, ++src)
        *dst = *src;
    for (uint32_t *dst = __bss_start; dst < __bss_end; ++dst)
        *dst = 0;
#if defined(__ARM_FP)
    /* The float32 comparison images use the FPU: grant CP10/CP11 full access (CPACR) before any VFP instruction. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" ::: "memory");
#endif
    dp_fw_exit(main());
}

/* Any fault (a wild pointer, an undefined instruction, an FPU used while disabled) ends the run with status 3. */
void dp_fw_fault(void)
{
    dp_fw_write("DPFAULT\n");
    dp_fw_exit(3);
}

/* The 16 system exception vectors; no peripheral interrupt is used. */
typedef void (*dp_fw_vector_t)(void);
__attribute__((section(".vectors"), used)) static const dp_fw_vector_t vectors[16] = {
    (dp_fw_vector_t)(uintptr_t)__stack_top, /* initial SP */
    dp_fw_reset,
    dp_fw_fault, /* NMI */
    dp_fw_fault, /* HardFault */
    dp_fw_fault, /* MemManage (M3+) */
    dp_fw_fault, /* BusFault (M3+) */
    dp_fw_fault, /* UsageFault (M3+) */
    0,
    0,
    0,
    0,
    dp_fw_fault, /* SVCall */
    dp_fw_fault, /* DebugMonitor */
    0,
    dp_fw_fault, /* PendSV */
    dp_fw_fault, /* SysTick */
};
