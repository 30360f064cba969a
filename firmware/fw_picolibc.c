/* RISC-V board support through picolibc: its semihosting crt0 starts the image, its stdio and exit use semihosting. */
#include <stdio.h>
#include <stdlib.h>

#include "board.h"

void dp_fw_write(const char *s)
{
    fputs(s, stdout);
    fflush(stdout);
}

void dp_fw_exit(int status)
{
    exit(status);
}

uintptr_t dp_fw_stack_pointer(void)
{
    uintptr_t sp;
    __asm__ volatile("mv %0, sp" : "=r"(sp));
    return sp;
}
