/* crt0.c - machine-mode start-up shared by the RISC-V boards: copy .data from
 * flash, zero .bss, point mtvec at the trap handler, run main. No libc
 * start-up is linked (-nostartfiles); start.S has set sp and gp. */
#include <stdint.h>

extern uint32_t __data_load[], __data_start[], __data_end[];
extern uint32_t __bss_start[], __bss_end[];
int main(void);
void rv_reset(void);
void rv_trap(void);

/* The board's external-interrupt handler (its PLIC sources). */
void board_external_irq(void);

/* mtvec in direct mode needs a 4-byte aligned handler; the interrupt
 * attribute saves every register it uses and returns with mret. A trap
 * that is not an external interrupt (an exception, a stray timer) stops
 * here, where a debugger shows it, rather than running on corrupt. */
__attribute__((interrupt("machine"), aligned(4)))
void rv_trap(void)
{
    uint32_t cause;
    __asm__ volatile("csrr %0, mcause" : "=r"(cause));
    if (cause == 0x8000000bu) {   /* interrupt, machine external */
        board_external_irq();
        return;
    }
    for (;;) {}
}

void rv_reset(void)
{
    uint32_t *src = __data_load, *dst = __data_start;
    while (dst < __data_end) *dst++ = *src++;
    for (dst = __bss_start; dst < __bss_end;) *dst++ = 0;
    __asm__ volatile("csrw mtvec, %0" :: "r"(rv_trap));
    main();
    for (;;) {}
}
