/*
 * Linker script of the nnvsic firmware images for QEMU's MPS2 boards mps2-an500 (Cortex-M7)
 * and mps2-an386 (Cortex-M4). Both map (QEMU hw/arm/mps2.c, as the AN385 layout):
 *   0x00000000 .. 0x003fffff  ZBT SSRAM1, 4 MB: vector table, code, read-only data, and the
 *                             load image of .data ("FLASH" here; it is RAM in QEMU, used as ROM)
 *   0x20000000 .. 0x203fffff  ZBT SSRAM 2&3, 4 MB: .data, .bss, heap and the main stack
 * QEMU loads each ELF segment at its load address (LMA): .data is loaded into FLASH behind
 * .rodata and copied to RAM by Reset_Handler (firmware/startup.c), as on a real board.
 * The reset vector table sits at 0 (VTOR = 0 after reset): initial SP, then Reset_Handler.
 */
ENTRY(Reset_Handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

STACK_SIZE = 0x10000;   /* 64 KB main stack at the top of RAM */

SECTIONS
{
    .isr_vector : ALIGN(4)
    {
        KEEP(*(.isr_vector))
    } > FLASH

    .text : ALIGN(4)
    {
        *(.text .text.*)
        *(.rodata .rodata.*)
        KEEP(*(.init))
        KEEP(*(.fini))
        . = ALIGN(4);
    } > FLASH

    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
    .ARM.exidx :
    {
        __exidx_start = .;
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
        __exidx_end = .;
    } > FLASH

    .preinit_array : ALIGN(4)
    {
        PROVIDE_HIDDEN(__preinit_array_start = .);
        KEEP(*(.preinit_array*))
        PROVIDE_HIDDEN(__preinit_array_end = .);
    } > FLASH
    .init_array : ALIGN(4)
    {
        PROVIDE_HIDDEN(__init_array_start = .);
        KEEP(*(SORT(.init_array.*)))
        KEEP(*(.init_array*))
        PROVIDE_HIDDEN(__init_array_end = .);
    } > FLASH
    .fini_array : ALIGN(4)
    {
        PROVIDE_HIDDEN(__fini_array_start = .);
        KEEP(*(SORT(.fini_array.*)))
        KEEP(*(.fini_array*))
        PROVIDE_HIDDEN(__fini_array_end = .);
    } > FLASH

    .data : ALIGN(8)
    {
        __data_start__ = .;
        *(.data .data.*)
        . = ALIGN(8);
        __data_end__ = .;
    } > RAM AT > FLASH
    __data_load__ = LOADADDR(.data);

    .bss (NOLOAD) : ALIGN(8)
    {
        __bss_start__ = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(8);
        __bss_end__ = .;
    } > RAM

    /* newlib's _sbrk grows the heap from `end` */
    . = ALIGN(8);
    PROVIDE(end = .);
    PROVIDE(_end = .);
    PROVIDE(__end__ = .);

    __stack_top__ = ORIGIN(RAM) + LENGTH(RAM);
    __stack_limit__ = __stack_top__ - STACK_SIZE;
    __heap_limit__ = __stack_limit__;
    ASSERT(__bss_end__ <= __stack_limit__, "RAM overflow: .data + .bss reach the stack")
}
