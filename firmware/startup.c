/**
 * @file startup.c
 * @brief Minimal Cortex-M startup of the nnvsic firmware images (mps2-an500 / mps2-an386).
 *
 * Reset_Handler enables the FPU (CPACR, CP10 and CP11 full access) in assembly before any
 * compiled code runs: with -mfloat-abi=hard the compiler may use FP registers anywhere, and an
 * FP instruction with the FPU off is a UsageFault. Then it copies .data from its load address
 * (behind .rodata, see firmware/mps2.ld) to RAM, zeroes .bss and calls main, then exit.
 * Every exception ends the program through semihosting (SYS_EXIT, "run-time error") when the
 * image runs under QEMU with semihosting, so a fault shows as a non-zero exit, not a hang.
 */
#include <stdint.h>
#include <stdlib.h>

extern uint32_t __data_start__, __data_end__, __data_load__, __bss_start__, __bss_end__;
extern uint32_t __stack_top__;

int main(void);
void Reset_Handler(void);
void reset_continue(void);
void Fault_Handler(void);

__attribute__((naked, noreturn)) void Reset_Handler(void)
{
    __asm__ volatile(
        "ldr r0, =0xE000ED88\n\t" /* CPACR */
        "ldr r1, [r0]\n\t"
        "orr r1, r1, #0x00F00000\n\t" /* CP10, CP11: full access */
        "str r1, [r0]\n\t"
        "dsb\n\t"
        "isb\n\t"
        "b reset_continue\n\t");
}

void reset_continue(void)
{
    const uint32_t *src = &__data_load__;
    uint32_t *dst;
    for (dst = &__data_start__; dst < &__data_end__; ++dst, ++src) {
        *dst = *src;
    }
    for (dst = &__bss_start__; dst < &__bss_end__; ++dst) {
        *dst = 0;
    }
    exit(main());
}

/* -nostartfiles drops crti.o, which defines the (empty on Cortex-M) _init/_fini hooks that
 * newlib's __libc_init_array / __libc_fini_array (called by exit) still reference. */
__attribute__((weak)) void _init(void);
__attribute__((weak)) void _fini(void);
__attribute__((weak)) void _init(void)
{
}
__attribute__((weak)) void _fini(void)
{
}

/* Semihosting SYS_EXIT (0x18) with ADP_Stopped_RunTimeErrorUnknown (0x20024): QEMU exits 1. */
__attribute__((naked, noreturn)) void Fault_Handler(void)
{
    __asm__ volatile(
        "movs r0, #0x18\n\t"
        "ldr r1, =0x20024\n\t"
        "bkpt 0xab\n\t"
        "1: b 1b\n\t");
}

typedef void (*handler)(void);

/** The vector table: initial main stack pointer, reset, then the system exceptions. */
__attribute__((section(".isr_vector"), used)) static const struct {
    const uint32_t *initial_sp;
    handler vectors[15];
} vector_table = {
    &__stack_top__,
    {
        Reset_Handler, /* reset */
        Fault_Handler, /* NMI */
        Fault_Handler, /* HardFault */
        Fault_Handler, /* MemManage */
        Fault_Handler, /* BusFault */
        Fault_Handler, /* UsageFault */
        0, 0, 0, 0,    /* reserved */
        Fault_Handler, /* SVCall */
        Fault_Handler, /* DebugMonitor */
        0,             /* reserved */
        Fault_Handler, /* PendSV */
        Fault_Handler, /* SysTick */
    },
};
