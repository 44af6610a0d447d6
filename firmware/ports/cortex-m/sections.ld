/* sections.ld - output sections shared by the Cortex-M boards. A board's
 * memory.ld defines the FLASH and RAM regions and STACK_SIZE, then INCLUDEs
 * this. The stack is reserved as a section of its own at the end of RAM, so
 * the linker fails when .data + .bss + stack do not fit, and `size` counts it. */
ENTRY(Reset_Handler)

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))
        *(.text*)
        *(.rodata*)
        . = ALIGN(4);
    } > FLASH

    /* exception-unwind tables are never used (no C++, no unwinding) */
    /DISCARD/ : { *(.ARM.exidx*) *(.ARM.extab*) }

    .data :
    {
        __data_start = .;
        *(.data*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > FLASH
    __data_load = LOADADDR(.data);

    .bss (NOLOAD) :
    {
        __bss_start = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM

    .stack (NOLOAD) :
    {
        . = ALIGN(8);
        . = . + STACK_SIZE;
        . = ALIGN(8);
        __stack_top = .;
    } > RAM
}
