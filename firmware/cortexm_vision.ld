/*
 * Linker script of the perception images (firmware/vision_main.c): cortexm.ld with 64 KiB of RAM, the budget
 * of issue #24 for a 160 x 120 frame, its work memory and the controller (an STM32F4 or nRF52 has it; the
 * micro:bit board under QEMU is given 2 MiB, docs/embedded.md). Everything else as in cortexm.ld:
 * code and constants from 0x0, data and stack in RAM at 0x20000000.
 */
ENTRY(dp_fw_reset)

MEMORY
{
    FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 256K
    RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 64K
}

/* Stack reserved above .bss (the probe in the images measures what is used). */
__stack_size = 4K;

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH

    /* libgcc's unwind tables; never used (no C++ exceptions), kept only so the link places them. */
    .ARM.exidx : { *(.ARM.exidx .ARM.exidx.*) } > FLASH

    .data :
    {
        . = ALIGN(4);
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > FLASH
    __data_load = LOADADDR(.data);

    .bss (NOLOAD) :
    {
        . = ALIGN(4);
        __bss_start = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM

    __stack_top = ORIGIN(RAM) + LENGTH(RAM);
    ASSERT(__bss_end + __stack_size <= __stack_top, "cortexm_vision.ld: RAM too small for .data + .bss + stack")
}
