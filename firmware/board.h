/* Facts of QEMU's mps2-an386 board shared by the drivers (hw/arm/mps2.c). */
#ifndef LANDD_FW_BOARD_H
#define LANDD_FW_BOARD_H

#include <stdint.h>

#define BOARD_SYSCLK_HZ 25000000u /* SYSCLK: the core, SysTick's processor clock, the APB */

#define NVIC_ISER0 (*(volatile uint32_t *)0xE000E100u)
#define BOARD_IRQ_UART0_RX 0u
#define BOARD_IRQ_UART0_TX 1u

static inline void board_irq_disable(void)
{
    __asm volatile("cpsid i" ::: "memory");
}

static inline void board_irq_enable(void)
{
    __asm volatile("cpsie i" ::: "memory");
}

/* Sleeps until an interrupt is pending; called with interrupts disabled so that one that
 * arrives between the caller's last check and here still wakes it. */
static inline void board_wait_for_interrupt(void)
{
    __asm volatile("dsb\n\twfi" ::: "memory");
}

/* Every interrupt off and nothing pending (SysTick stopped): a WFI after this sleeps until
 * the NMI (the watchdog) or a reset. */
static inline void board_quiesce(void)
{
    board_irq_disable();
    *(volatile uint32_t *)0xE000E010u = 0u;          /* SYST_CSR: SysTick off */
    *(volatile uint32_t *)0xE000ED04u = (uint32_t)1u << 25; /* ICSR: PENDSTCLR */
    *(volatile uint32_t *)0xE000E180u = 0xFFFFFFFFu; /* NVIC_ICER0 */
    *(volatile uint32_t *)0xE000E280u = 0xFFFFFFFFu; /* NVIC_ICPR0 */
}

/* The core's CPUID (SCB, 0xE000ED00): implementer, variant, part, revision. */
static inline uint32_t board_cpuid(void)
{
    return *(volatile const uint32_t *)0xE000ED00u;
}

/* A system reset (SYSRESETREQ): what a reset button does; RAM outside the image survives it. */
static inline void board_reset(void)
{
    *(volatile uint32_t *)0xE000ED0Cu = 0x05FA0004u; /* AIRCR: VECTKEY | SYSRESETREQ */
    __asm volatile("dsb" ::: "memory");
    for (;;) {
    }
}

#endif
