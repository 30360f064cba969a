/* HIL board micro:bit (nRF51822, Cortex-M0): UART0 at 0x40002000, and SysTick at the 16 MHz core clock. */
#include "hil_board.h"

/*
 * nRF51 UART registers (nRF51 Series Reference Manual v3.0, ch. 29): tasks STARTRX 0x000, STARTTX 0x008;
 * events RXDRDY 0x108, TXDRDY 0x11C; ENABLE 0x500 (4 = enabled), PSELTXD 0x50C, PSELRXD 0x514, RXD 0x518
 * (reading it takes the byte), TXD 0x51C, BAUDRATE 0x524 (0x01D7E000 = 115200 baud). An event is cleared by
 * writing 0 to it.
 */
#define UART_BASE 0x40002000u
#define UART_REG(off) (*(volatile uint32_t *)(UART_BASE + (off)))
#define TASKS_STARTRX UART_REG(0x000u)
#define TASKS_STARTTX UART_REG(0x008u)
#define EVENTS_RXDRDY UART_REG(0x108u)
#define EVENTS_TXDRDY UART_REG(0x11Cu)
#define UART_ENABLE UART_REG(0x500u)
#define PSELTXD UART_REG(0x50Cu)
#define PSELRXD UART_REG(0x514u)
#define UART_RXD UART_REG(0x518u)
#define UART_TXD UART_REG(0x51Cu)
#define UART_BAUDRATE UART_REG(0x524u)

/* The micro:bit v1 routes the interface chip's serial to P0.24 (TX) and P0.25 (RX). */
#define PIN_TX 24u
#define PIN_RX 25u

/* The BAUDRATE register takes a code per rate (reference manual's table), not a divider: 115200 only here. */
#if DP_HIL_BAUD != 115200
#error "hil_nrf51.c: add the BAUDRATE code of DP_HIL_BAUD"
#endif

const uint8_t dp_hil_target = DP_LINK_T_M0;
const uint32_t dp_hil_ticks_per_ms = 16000u; /* 16 MHz HFCLK */

void dp_hil_timer_init(void);

void dp_hil_board_init(void)
{
    PSELTXD = PIN_TX;
    PSELRXD = PIN_RX;
    UART_BAUDRATE = 0x01D7E000u;
    UART_ENABLE = 4u;
    EVENTS_RXDRDY = 0;
    EVENTS_TXDRDY = 0;
    TASKS_STARTRX = 1u;
    TASKS_STARTTX = 1u;
    dp_hil_timer_init();
}

void dp_hil_uart_put(uint8_t byte)
{
    UART_TXD = byte;
    while (!EVENTS_TXDRDY)
        ;
    EVENTS_TXDRDY = 0;
}

int dp_hil_uart_get(void)
{
    if (!EVENTS_RXDRDY)
        return -1;
    EVENTS_RXDRDY = 0;
    return (int)(UART_RXD & 0xFFu);
}
