/* sections.ld - output sections shared by the RISC-V boards. A board's
 * memory.ld defines the FLASH and RAM regions and STACK_SIZE, then INCLUDEs
 * this. As on the Cortex-M boards the stack is a section of its own at the end
 * of RAM, so the linker fails when .data + .bss + stack do not fit, and `size`
 * counts it. */
ENTRY(Reset_Handler)

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))
        *(.text*)
        *(.rodata*)
        *(.srodata*)
        . = ALIGN(4);
    } > FLASH

    .data :
    {
        __data_start = .;
        *(.data*)
        *(.sdata*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > FLASH
    __data_load = LOADADDR(.data);
    /* gp is set but unused (-msmall-data-limit=0); libgcc may still assume it */
    __global_pointer$ = __data_start + 0x800;

    .bss (NOLOAD) :
    {
        __bss_start = .;
        *(.sbss*)
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM

    .stack (NOLOAD) :
    {
        . = ALIGN(16);
        . = . + STACK_SIZE;
        . = ALIGN(16);
        __stack_top = .;
    } > RAM

    /DISCARD/ : { *(.riscv.attributes) *(.comment) }
}
