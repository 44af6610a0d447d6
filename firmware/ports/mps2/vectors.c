/* vectors.c - MPS2 AN385/AN386 vector table: 16 Cortex-M exceptions and the
 * first peripheral interrupts, of which this port uses UART0 receive and transmit. */
#include <stdint.h>

extern uint32_t __stack_top[];
void Reset_Handler(void);
void Default_Handler(void);
void uart0_rx_irq(void);
void uart0_tx_irq(void);
void systick_irq(void);

typedef void (*vector)(void);

__attribute__((section(".vectors"), used))
static const vector vectors[16 + 32] = {
    (vector)(uintptr_t)__stack_top,   /* initial stack pointer */
    Reset_Handler,
    Default_Handler,                  /* NMI */
    Default_Handler,                  /* HardFault */
    Default_Handler,                  /* MemManage */
    Default_Handler,                  /* BusFault */
    Default_Handler,                  /* UsageFault */
    0, 0, 0, 0,
    Default_Handler,                  /* SVCall */
    Default_Handler,                  /* DebugMonitor */
    0,
    Default_Handler,                  /* PendSV */
    systick_irq,                      /* SysTick */
    uart0_rx_irq,                     /* 0 UART0 RX */
    uart0_tx_irq,                     /* 1 UART0 TX */
};
