/*
 * Minimal reset code for the bench images (QEMU mps2-an386): FPU on, .data copied, .bss
 * zeroed, main(), then the semihosting exit with main's status. No interrupt is used; any
 * fault or exception reports itself over semihosting and exits 1, so a crashed bench
 * fails instead of hanging. A stand-in for the firmware's firmware/startup.c (not on a
 * branch when this was written), kept this small so that the size rows' empty image
 * (bench/m4/size_main.c, LEVEL 0) is almost nothing.
 */
#include <stdint.h>

#include "semihost.h"

extern uint32_t __data_start[], __data_end[], __data_load[], __bss_start[], __bss_end[], __stack_top[];

int main(void);
void reset_handler(void);
void fault_handler(void);

#define CPACR (*(volatile uint32_t *)0xE000ED88u)

void reset_handler(void)
{
    CPACR |= (0xFu << 20); /* CP10, CP11: the core is built with -mfloat-abi=hard */
    __asm volatile("dsb\n\tisb" ::: "memory");
    const uint32_t *src = __data_load;
    for (uint32_t *dst = __data_start; dst < __data_end; dst++) {
        *dst = *src++;
    }
    for (uint32_t *dst = __bss_start; dst < __bss_end; dst++) {
        *dst = 0u;
    }
    sh_exit(main());
}

void fault_handler(void)
{
    sh_write0("m4: fault or unexpected exception\n");
    sh_exit(1);
}

typedef void (*vector_t)(void);

__attribute__((section(".vectors"), used)) static const vector_t vectors[16] = {
    (vector_t)(uintptr_t)__stack_top, reset_handler, fault_handler, fault_handler, fault_handler, fault_handler,
    fault_handler, 0, 0, 0, 0, fault_handler, fault_handler, 0, fault_handler, fault_handler,
};
