/* vectors.c - the nRF51822's vector table: the Cortex-M0 exceptions and 32
 * peripheral interrupts, of which this port uses UART0 only. */
#include "../cortex-m/core_vectors.h"

void uart0_irq(void);

__attribute__((section(".vectors"), used))
static const vector vectors[16 + 32] = {
    ARMV6M_CORE_VECTORS(Default_Handler),   /* no SysTick on the nRF51 */
    Default_Handler,                        /* 0 POWER_CLOCK */
    Default_Handler,                        /* 1 RADIO */
    uart0_irq,                              /* 2 UART0 */
};
