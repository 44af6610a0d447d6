/* memory.ld - nRF51822 QFAA as on the micro:bit v1: 256 KB flash, 16 KB RAM. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
}
/* The stack is what is left of the 8 KB RAM budget after .data and .bss
 * (`make size`); the deepest chain it must hold (under fr_render_row's shadow
 * tests) and an interrupt on top are computed from gcc's call graph by
 * `make stack BOARD=microbit`, and tests/test_boards.py checks they fit. */
STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 1168;
INCLUDE sections.ld
