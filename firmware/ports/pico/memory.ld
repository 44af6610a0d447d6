/* memory.ld - Raspberry Pi Pico: 2 MB QSPI flash at 0x10000000, whose first
 * 256 bytes are boot2 (which the boot ROM checks and runs: it sets up the
 * flash for execute-in-place and jumps to the vector table behind it), and
 * 256 KB of striped SRAM (SRAM0-3; the ROM's boot2 copy sits in SRAM5). */
MEMORY
{
    BOOT2 (rx)  : ORIGIN = 0x10000000, LENGTH = 256
    FLASH (rx)  : ORIGIN = 0x10000100, LENGTH = 2048K - 256
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 256K
}
SECTIONS
{
    .boot2 : { KEEP(*(.boot2)) } > BOOT2
}
STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 4096;
INCLUDE sections.ld
