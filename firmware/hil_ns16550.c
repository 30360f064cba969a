/* HIL board RISC-V virt (RV32): the NS16550A UART at 0x10000000, the CLINT's mtime at 10 MHz, picolibc's crt0. */
#include "hil_board.h"

/*
 * NS16550A registers, one byte apart on this machine: RBR/THR 0 (DLAB = 0), IER 1, LCR 3, LSR 5
 * (bit 0 data ready, bit 5 transmit holding register empty). QEMU's virt places it at 0x10000000.
 */
#define UART_BASE 0x10000000u
#define UART_REG(off) (*(volatile uint8_t *)(UART_BASE + (off)))
#define UART_RBR UART_REG(0u)
#define UART_THR UART_REG(0u)
#define UART_IER UART_REG(1u)
#define UART_LCR UART_REG(3u)
#define UART_LSR UART_REG(5u)
#define LSR_DR 0x01u
#define LSR_THRE 0x20u

/* The CLINT's machine timer, low word (the device tree's timebase-frequency: 10 MHz). */
#define MTIME_LO (*(volatile uint32_t *)0x0200BFF8u)

const uint8_t dp_hil_target = DP_LINK_T_RV32;
const uint32_t dp_hil_ticks_per_ms = 10000u;

extern uint32_t __bss_end[], __stack[];

void dp_hil_board_init(void)
{
    UART_IER = 0;
    UART_LCR = 0x03u; /* 8N1, DLAB = 0. The FIFO stays off: turning it on clears bytes already received. */
}

void dp_hil_uart_put(uint8_t byte)
{
    while (!(UART_LSR & LSR_THRE))
        ;
    UART_THR = byte;
}

int dp_hil_uart_get(void)
{
    if (!(UART_LSR & LSR_DR))
        return -1;
    return (int)UART_RBR;
}

uint32_t dp_hil_ticks(void)
{
    return MTIME_LO;
}

uintptr_t dp_hil_stack_low(void)
{
    return (uintptr_t)__bss_end;
}

uintptr_t dp_hil_stack_top(void)
{
    return (uintptr_t)__stack;
}
