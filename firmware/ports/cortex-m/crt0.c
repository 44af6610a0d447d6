/* crt0.c - reset handler shared by the Cortex-M boards: copy .data from flash,
 * zero .bss, run main. No libc start-up is linked (-nostartfiles), so this is
 * all that runs before main. The symbols come from sections.ld. */
#include <stdint.h>

extern uint32_t __data_load[], __data_start[], __data_end[];
extern uint32_t __bss_start[], __bss_end[];
int main(void);

void Reset_Handler(void);
void Default_Handler(void);

void Reset_Handler(void)
{
    uint32_t *src = __data_load, *dst = __data_start;
#if defined(__ARM_FP)
    /* hardware float: grant CP10/CP11 access before any float instruction */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" ::: "memory");
#endif
    while (dst < __data_end) *dst++ = *src++;
    for (dst = __bss_start; dst < __bss_end;) *dst++ = 0;
    main();
    for (;;) {}
}

/* An unexpected exception (HardFault, a stray IRQ) stops here, where a
 * debugger shows it, rather than running on with a corrupt state. */
void Default_Handler(void)
{
    for (;;) {}
}
