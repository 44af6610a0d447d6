/* start.S - the first instructions of a RISC-V image: a stack and a global
 * pointer, which C cannot set for itself, then crt0.c's rv_reset. Placed in
 * .vectors so the linker script puts it at the image's entry address. */
    .section .vectors, "ax"
    .globl Reset_Handler
Reset_Handler:
    .option push
    .option norelax
    la gp, __global_pointer$
    .option pop
    la sp, __stack_top
    call rv_reset
1:  j 1b
