/* irq.h - what the shared main.c needs of the Cortex-M core: mask and unmask
 * interrupts (PRIMASK), and sleep until one is pending (WFI wakes on a pending
 * interrupt even while PRIMASK masks it). */
#ifndef IRQ_H
#define IRQ_H

static inline void irq_disable(void) { __asm__ volatile("cpsid i" ::: "memory"); }
static inline void irq_enable(void) { __asm__ volatile("cpsie i" ::: "memory"); }
static inline void irq_wait(void) { __asm__ volatile("wfi" ::: "memory"); }

#endif
