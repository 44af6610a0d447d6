/* scs.h - the Cortex-M System Control Space registers the ports touch: the
 * SysTick timer, the interrupt control state, the vector table offset and the
 * NVIC's first enable word. Architectural (ARMv6-M and ARMv7-M alike), so
 * every Cortex-M board shares them. */
#ifndef SCS_H
#define SCS_H
#include <stdint.h>

#define SCS_REG(addr) (*(volatile uint32_t *)(addr))

#define SYST_CSR           SCS_REG(0xE000E010u)
#define SYST_CSR_ENABLE    (1u << 0)
#define SYST_CSR_TICKINT   (1u << 1)
#define SYST_CSR_CPUCLK    (1u << 2)
#define SYST_RVR           SCS_REG(0xE000E014u)
#define SYST_CVR           SCS_REG(0xE000E018u)
#define SCB_ICSR           SCS_REG(0xE000ED04u)
#define SCB_ICSR_PENDSTSET (1u << 26)
#define SCB_ICSR_PENDSTCLR (1u << 25)
#define SCB_VTOR           SCS_REG(0xE000ED08u)
#define NVIC_ISER0         SCS_REG(0xE000E100u)

#endif
