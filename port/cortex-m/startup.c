/*
 * Cortex-M start-up for fixel's firmware (QEMU mps2-an385; any ARMv6-M or
 * ARMv7-M part with the memory map of mps2-an385.ld).
 *
 * Reset: paint the stack (for the peak measurement), copy .data from flash,
 * zero .bss, bound newlib's heap below the stack, open the semihosting
 * handles, run the constructors, then exit(main()). exit() ends the
 * semihosting session with main's status, so QEMU exits with it.
 *
 * The handler names are CMSIS's (Reset_Handler, SysTick_Handler, ...): a
 * board's CMSIS device code overrides the weak defaults by name. Every
 * default handler is Default_Handler, which reports the exception number
 * over semihosting and stops with a failure status instead of hanging, so
 * a fault under QEMU fails the test at once rather than at the timeout.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "fw_port.h"

/* Linker script symbols (mps2-an385.ld). Arrays, so no address-of games. */
extern uint32_t __data_start__[], __data_end__[], __data_load__[];
extern uint32_t __bss_start__[], __bss_end__[];
extern uint32_t __StackTop[], __StackLimit[];
extern char end[];                          /* newlib's heap starts here */

/* newlib / libgloss (rdimon) entry points; the names are theirs. */
extern unsigned int __heap_limit;           /* rdimon's _sbrk honours it */
void initialise_monitor_handles(void);
void __libc_init_array(void);
void *_sbrk(ptrdiff_t incr);
int main(void);

/* newlib's __libc_init_array and exit call these; with -nostartfiles there
 * is no crti.o to provide them, and nothing to do in them. */
void _init(void);
void _fini(void);
void _init(void) {}
void _fini(void) {}

#define FW_STACK_PAINT 0xA5C3A5C3u
#define FW_NVECTORS (16 + 32)               /* system exceptions + AN385's 32 IRQs */

/* ---- semihosting, for the fault path (newlib is not trusted there) ---- */

#define SYS_WRITE0 0x04u
#define SYS_EXIT 0x18u
#define ADP_STOPPED_RUNTIME_ERROR 0x20023u  /* QEMU exits with status 1 */

static void semihost(uint32_t op, uintptr_t arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register uintptr_t r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
}

void Default_Handler(void);
void Default_Handler(void)
{
    char msg[] = "fixel: unexpected exception 000, stopping\n";
    uint32_t ipsr;
    __asm__ volatile("mrs %0, ipsr" : "=r"(ipsr));
    ipsr &= 0x1FFu;
    msg[28] = (char)('0' + ipsr / 100u);
    msg[29] = (char)('0' + ipsr / 10u % 10u);
    msg[30] = (char)('0' + ipsr % 10u);
    semihost(SYS_WRITE0, (uintptr_t)msg);
    semihost(SYS_EXIT, ADP_STOPPED_RUNTIME_ERROR);
    for (;;) {
    }
}

void Reset_Handler(void) __attribute__((noreturn));
void NMI_Handler(void) __attribute__((weak, alias("Default_Handler")));
void HardFault_Handler(void) __attribute__((weak, alias("Default_Handler")));
void MemManage_Handler(void) __attribute__((weak, alias("Default_Handler")));
void BusFault_Handler(void) __attribute__((weak, alias("Default_Handler")));
void UsageFault_Handler(void) __attribute__((weak, alias("Default_Handler")));
void SVC_Handler(void) __attribute__((weak, alias("Default_Handler")));
void DebugMon_Handler(void) __attribute__((weak, alias("Default_Handler")));
void PendSV_Handler(void) __attribute__((weak, alias("Default_Handler")));
void SysTick_Handler(void) __attribute__((weak, alias("Default_Handler")));

typedef void (*fw_handler_t)(void);

/* The vector table, placed at address 0 by the linker script: the initial
 * stack pointer, then the handlers. Entries 7..10 and 13 are reserved;
 * MemManage, BusFault, UsageFault and DebugMon are reserved on ARMv6-M
 * (Cortex-M0) and never taken there. */
typedef struct fw_vector_table {
    uint32_t *initial_sp;
    fw_handler_t handler[FW_NVECTORS - 1];
} fw_vector_table_t;

#define FW_IRQ4 Default_Handler, Default_Handler, Default_Handler, Default_Handler

__attribute__((section(".vectors"), used))
static const fw_vector_table_t fw_vector_table = {
    .initial_sp = __StackTop,
    .handler = {
        Reset_Handler,      /*  1 */
        NMI_Handler,        /*  2 */
        HardFault_Handler,  /*  3 */
        MemManage_Handler,  /*  4 */
        BusFault_Handler,   /*  5 */
        UsageFault_Handler, /*  6 */
        NULL, NULL, NULL, NULL,
        SVC_Handler,        /* 11 */
        DebugMon_Handler,   /* 12 */
        NULL,
        PendSV_Handler,     /* 14 */
        SysTick_Handler,    /* 15 */
        /* 16..47: device interrupts (UARTs, timers, ... of the AN385
         * image); fixel enables none of them */
        FW_IRQ4, FW_IRQ4, FW_IRQ4, FW_IRQ4, FW_IRQ4, FW_IRQ4, FW_IRQ4, FW_IRQ4,
    },
};
_Static_assert(sizeof(fw_vector_table_t) == 4 * FW_NVECTORS, "vector table is 4 bytes per entry");

static uintptr_t current_sp(void)
{
    uintptr_t sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    return sp;
}

void Reset_Handler(void)
{
    /* Paint the stack below this frame (64 bytes of margin for it), so
     * that fw_ram_usage can find the deepest use. Nothing below the
     * current frame is live yet. */
    uintptr_t stop = current_sp() - 64u;
    for (volatile uint32_t *p = __StackLimit; (uintptr_t)p < stop; p++)
        *p = FW_STACK_PAINT;

    size_t ndata = (size_t)(__data_end__ - __data_start__);
    for (size_t i = 0; i < ndata; i++)
        __data_start__[i] = __data_load__[i];
    size_t nbss = (size_t)(__bss_end__ - __bss_start__);
    for (size_t i = 0; i < nbss; i++)
        __bss_start__[i] = 0;

    /* __heap_limit lives in .data: set it after the copy. The heap (from
     * `end`) may grow up to the stack reserve, no further. */
    __heap_limit = (unsigned int)(uintptr_t)__StackLimit;
    initialise_monitor_handles();
    __libc_init_array();
    exit(main());
}

void fw_ram_usage(fw_ram_t *ram)
{
    const uint32_t *p = __StackLimit;
    while (p < __StackTop && *p == FW_STACK_PAINT)
        p++;
    ram->static_bytes = (size_t)((uintptr_t)__bss_end__ - (uintptr_t)__data_start__);
    ram->heap_bytes = (size_t)((uintptr_t)_sbrk(0) - (uintptr_t)end);
    ram->stack_size = (size_t)((uintptr_t)__StackTop - (uintptr_t)__StackLimit);
    ram->stack_peak = (size_t)((uintptr_t)__StackTop - (uintptr_t)p);
}
