/* The firmware's one seam to the board: console output, exit status and the stack pointer, over semihosting. */
#ifndef DP_FW_BOARD_H
#define DP_FW_BOARD_H

#include <stdint.h>

/* Writes a NUL-terminated string to the host console (semihosting; the emulator prints it). */
void dp_fw_write(const char *s);

/* Ends the program with an exit status that the emulator returns as its own. */
void dp_fw_exit(int status);

/* The current stack pointer, for the stack high-water probe. */
uintptr_t dp_fw_stack_pointer(void);

#endif
