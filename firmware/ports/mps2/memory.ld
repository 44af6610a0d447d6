/* memory.ld - MPS2 AN385/AN386: 4 MB SSRAM1 at 0 holds the image (the board
 * loads it there from its SD card; QEMU from the ELF), 4 MB SSRAM2/3 for data. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 4096;
INCLUDE sections.ld
