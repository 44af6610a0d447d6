/* vectors.c - the RP2040's vector table: the Cortex-M0+ exceptions and 26
 * peripheral interrupts, of which this port uses SysTick and UART0. It sits
 * at 0x10000100, behind boot2, where boot2 points VTOR. */
#include "../cortex-m/core_vectors.h"

void uart0_irq(void);
void systick_irq(void);

__attribute__((section(".vectors"), used))
static const vector vectors[16 + 26] = {
    ARMV6M_CORE_VECTORS(systick_irq),
    [16 + 20] = uart0_irq,            /* 20 UART0 */
};
