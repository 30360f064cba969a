/* The HIL image's seam to its board: one UART driven by its registers, a free-running tick counter, the stack. */
#ifndef DP_FW_HIL_BOARD_H
#define DP_FW_HIL_BOARD_H

#include <stdint.h>

#include "dacpaint/link.h"

/* Which board this is (the HELLO reply says it) and its tick rate: ticks per millisecond. */
extern const uint8_t dp_hil_target;
extern const uint32_t dp_hil_ticks_per_ms;

/* Enables the UART (8N1; the emulated ones ignore the baud rate, a real part would take DP_HIL_BAUD) and the timer. */
void dp_hil_board_init(void);
/* Sends one byte, waiting while the transmitter is full. */
void dp_hil_uart_put(uint8_t byte);
/* The next received byte (0..255), or -1 when none is waiting. Never blocks. */
int dp_hil_uart_get(void);
/* A free-running 32-bit tick count (wraps; compare differences). Call at least every 0.5 s (SysTick is 24 bits). */
uint32_t dp_hil_ticks(void);
/* The stack's region: [lowest address it may reach, its top). */
uintptr_t dp_hil_stack_low(void);
uintptr_t dp_hil_stack_top(void);

#endif
