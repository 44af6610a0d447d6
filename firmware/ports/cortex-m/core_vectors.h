/* core_vectors.h - the 16 entries every Cortex-M vector table starts with, so a
 * board's vectors.c lists only its own interrupts. ARMv6-M (M0, M0+) has no
 * MemManage, BusFault, UsageFault or DebugMonitor: reserved (0) there. */
#ifndef CORE_VECTORS_H
#define CORE_VECTORS_H
#include <stdint.h>

extern uint32_t __stack_top[];
void Reset_Handler(void);
void Default_Handler(void);

typedef void (*vector)(void);

#define ARMV6M_CORE_VECTORS(systick)                                  \
    (vector)(uintptr_t)__stack_top,   /* initial stack pointer */     \
    Reset_Handler,                                                    \
    Default_Handler,                  /* NMI */                       \
    Default_Handler,                  /* HardFault */                 \
    0, 0, 0, 0, 0, 0, 0,              /* reserved on ARMv6-M */       \
    Default_Handler,                  /* SVCall */                    \
    0, 0,                                                             \
    Default_Handler,                  /* PendSV */                    \
    systick                           /* SysTick */

#endif
