/* memory.ld - nRF51822 QFAA as on the micro:bit v1: 256 KB flash, 16 KB RAM. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
}
/* The deepest call chain (fr_device_handle -> fr_render_row -> shadow test ->
 * 128-bit helpers -> libgcc, plus an interrupt frame) needs about 1 KB by
 * gcc -fstack-usage; this is what is left of 8 KB after .bss. */
STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 1088;
INCLUDE sections.ld
