/* memory.ld - SiFive HiFive1 Rev B (FE310-G002): 4 MB SPI flash mapped at
 * 0x20000000, user code at 0x20010000 behind the board's bootloader (where
 * QEMU's sifive_e,revb=true jumps too); 16 KB of data RAM (DTIM). */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x20010000, LENGTH = 4M - 64K
    RAM   (rwx) : ORIGIN = 0x80000000, LENGTH = 16K
}
STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 2048;
INCLUDE sections.ld
