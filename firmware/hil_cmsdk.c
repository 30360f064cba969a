/* HIL board mps2-an386 (Cortex-M4): UART0, an ARM CMSDK APB UART at 0x40004000, and SysTick at 25 MHz. */
#include "hil_board.h"

/*
 * CMSDK APB UART registers (ARM DDI 0479, "Cortex-M System Design Kit", APB UART): DATA 0x00, STATE 0x04
 * (bit 0 TX buffer full, bit 1 RX buffer full), CTRL 0x08 (bit 0 TX enable, bit 1 RX enable), BAUDDIV 0x10
 * (>= 16; the emulated UART ignores the rate but refuses to send with a smaller divider).
 */
#define UART_BASE 0x40004000u
#define UART_DATA (*(volatile uint32_t *)(UART_BASE + 0x00u))
#define UART_STATE (*(volatile uint32_t *)(UART_BASE + 0x04u))
#define UART_CTRL (*(volatile uint32_t *)(UART_BASE + 0x08u))
#define UART_BAUDDIV (*(volatile uint32_t *)(UART_BASE + 0x10u))
#define STATE_TXFULL 0x1u
#define STATE_RXFULL 0x2u

/* The MPS2 FPGA images clock the core and the peripherals at 25 MHz (AN386, "System clocks"). */
#define CLOCK_HZ 25000000u

const uint8_t dp_hil_target = DP_LINK_T_M4;
const uint32_t dp_hil_ticks_per_ms = CLOCK_HZ / 1000u;

void dp_hil_timer_init(void);

void dp_hil_board_init(void)
{
    UART_BAUDDIV = CLOCK_HZ / DP_HIL_BAUD;
    UART_CTRL = 0x3u;
    dp_hil_timer_init();
}

void dp_hil_uart_put(uint8_t byte)
{
    while (UART_STATE & STATE_TXFULL)
        ;
    UART_DATA = byte;
}

int dp_hil_uart_get(void)
{
    if (!(UART_STATE & STATE_RXFULL))
        return -1;
    return (int)(UART_DATA & 0xFFu);
}
