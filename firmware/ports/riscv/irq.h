/* irq.h - what the shared main.c needs of a RISC-V hart in machine mode: mask
 * and unmask interrupts (mstatus.MIE), and sleep until one is pending (WFI
 * wakes on an interrupt pending and enabled in mie even while mstatus.MIE
 * masks it, so the shared wait-for-byte loop cannot miss one). */
#ifndef IRQ_H
#define IRQ_H

static inline void irq_disable(void) { __asm__ volatile("csrc mstatus, 8" ::: "memory"); }
static inline void irq_enable(void) { __asm__ volatile("csrs mstatus, 8" ::: "memory"); }
static inline void irq_wait(void) { __asm__ volatile("wfi" ::: "memory"); }

#endif
