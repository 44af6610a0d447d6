/* vectors.c - the nRF51822's vector table: 16 Cortex-M0 exceptions and 32
 * peripheral interrupts, of which this port uses UART0 only. */
#include <stdint.h>

extern uint32_t __stack_top[];
void Reset_Handler(void);
void Default_Handler(void);
void uart0_irq(void);

typedef void (*vector)(void);

__attribute__((section(".vectors"), used))
static const vector vectors[16 + 32] = {
    (vector)(uintptr_t)__stack_top,   /* initial stack pointer */
    Reset_Handler,
    Default_Handler,                  /* NMI */
    Default_Handler,                  /* HardFault */
    0, 0, 0, 0, 0, 0, 0,              /* reserved on ARMv6-M */
    Default_Handler,                  /* SVCall */
    0, 0,
    Default_Handler,                  /* PendSV */
    Default_Handler,                  /* SysTick (none on the nRF51) */
    Default_Handler,                  /* 0 POWER_CLOCK */
    Default_Handler,                  /* 1 RADIO */
    uart0_irq,                        /* 2 UART0 */
};
