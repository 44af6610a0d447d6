/* vectors.c - the RP2040's vector table: 16 Cortex-M0+ exceptions and 26
 * peripheral interrupts, of which this port uses SysTick and UART0. It sits
 * at 0x10000100, behind boot2, where boot2 points VTOR. */
#include <stdint.h>

extern uint32_t __stack_top[];
void Reset_Handler(void);
void Default_Handler(void);
void uart0_irq(void);
void systick_irq(void);

typedef void (*vector)(void);

__attribute__((section(".vectors"), used))
static const vector vectors[16 + 26] = {
    (vector)(uintptr_t)__stack_top,   /* initial stack pointer */
    Reset_Handler,
    Default_Handler,                  /* NMI */
    Default_Handler,                  /* HardFault */
    0, 0, 0, 0, 0, 0, 0,              /* reserved on ARMv6-M */
    Default_Handler,                  /* SVCall */
    0, 0,
    Default_Handler,                  /* PendSV */
    systick_irq,                      /* SysTick */
    [16 + 20] = uart0_irq,            /* 20 UART0 */
};
