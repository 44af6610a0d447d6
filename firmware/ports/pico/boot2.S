/* boot2.S - the RP2040's second-stage boot: the first 256 bytes of flash,
 * which the boot ROM copies to SRAM, checks (the CRC-32 that
 * tools/rp2040_image.py appends) and calls with lr = 0. It sets the flash
 * interface (XIP SSI) to plain serial reads (command 03h, 24-bit address),
 * which every QSPI flash a Pico carries answers, then points VTOR at the
 * vector table behind it and enters the image as a reset would. Position
 * independent: it runs from wherever the ROM put it. (Written from the RP2040
 * datasheet's description of boot2 and the SSI; not yet run on a chip.) */
    .syntax unified
    .cpu cortex-m0plus
    .thumb
    .section .text.boot2, "ax"
    .global boot2_entry
    .type boot2_entry, %function
boot2_entry:
    push {lr}
    ldr r3, =0x18000000     /* XIP_SSI */
    movs r1, #0
    str r1, [r3, #0x08]     /* SSIENR: off while it is configured */
    movs r1, #4
    str r1, [r3, #0x14]     /* BAUDR: clk_sys / 4 */
    ldr r1, =0x001F0300     /* CTRLR0: standard SPI, 32-bit frames, EEPROM read */
    str r1, [r3, #0x00]
    ldr r1, =0x03000218     /* SPI_CTRLR0: XIP command 03h, 8-bit instruction, 24-bit address */
    movs r2, #0xF4
    str r1, [r3, r2]
    movs r1, #0
    str r1, [r3, #0x04]     /* CTRLR1: one frame a read */
    movs r1, #1
    str r1, [r3, #0x08]     /* SSIENR: on */
    pop {r0}
    cmp r0, #0
    beq 1f
    bx r0                   /* called by someone else: return */
1:  ldr r0, =0x10000100     /* the vector table, behind boot2 */
    ldr r1, =0xE000ED08     /* VTOR */
    str r0, [r1]
    ldmia r0, {r0, r1}
    msr msp, r0
    bx r1
    .ltorg
