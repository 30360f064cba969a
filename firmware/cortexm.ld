/*
 * Linker script of the Cortex-M images: code and constants from 0x0, data
 * and stack in RAM at 0x20000000. The sizes are a micro:bit v1's (nRF51822:
 * 256 KiB flash, 16 KiB RAM), the smallest board used, so every image
 * would also fit the real part; the MPS2 boards have more of both.
 */
ENTRY(dp_fw_reset)

MEMORY
{
    FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 256K
    RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 16K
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
    ASSERT(__bss_end + __stack_size <= __stack_top, "cortexm.ld: RAM too small for .data + .bss + stack")
}
