/*
 * Instruction counter from SysTick (ARMv6-M / ARMv7-M, registers at
 * 0xE000E010, ARM DDI 0403 B3.3).
 *
 * SysTick runs from the processor clock (CLKSOURCE = 1) as a 24-bit down
 * counter reloaded with 0xFFFFFF: a period of 2^24 ticks. Under QEMU with
 * `-icount shift=0` every instruction advances virtual time by 1 ns and
 * mps2-an385's processor clock is 25 MHz, so one tick is 40 instructions,
 * deterministically (docs: /work/shared/notes/QEMU-CORTEX-M.md).
 * On real hardware the same code counts processor cycles; set
 * FW_COUNTS_PER_TICK to 1 there.
 *
 * The period wraps every 2^24 * 40 = 671 M instructions, well inside a big
 * frame on a Cortex-M0, so the SysTick interrupt counts the wraps
 * (CSR = 7: ENABLE | TICKINT | CLKSOURCE; its handler costs a handful of
 * instructions per 671 M). A reading takes (wraps, CVR) with interrupts
 * masked; if a wrap is pending and not yet counted, CVR is read again
 * (the wrap happened before that second read) and the wrap added.
 */
#include <stdint.h>

#include "fw_port.h"

#ifndef FW_COUNTS_PER_TICK
#define FW_COUNTS_PER_TICK 40u
#endif

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SCB_ICSR (*(volatile uint32_t *)0xE000ED04u)

#define SYST_CSR_ENABLE (1u << 0)
#define SYST_CSR_TICKINT (1u << 1)
#define SYST_CSR_CLKSOURCE (1u << 2)
#define SCB_ICSR_PENDSTSET (1u << 26)
#define SYST_RELOAD 0xFFFFFFu

static volatile uint32_t systick_wraps;

void SysTick_Handler(void);
void SysTick_Handler(void)
{
    systick_wraps++;
}

void fw_counter_start(void)
{
    SYST_CSR = 0;
    SYST_RVR = SYST_RELOAD;
    SYST_CVR = 0;               /* any write clears the count (and COUNTFLAG) */
    SCB_ICSR = 1u << 25;        /* PENDSTCLR: drop a wrap left pending */
    systick_wraps = 0;
    SYST_CSR = SYST_CSR_ENABLE | SYST_CSR_TICKINT | SYST_CSR_CLKSOURCE;
    /* The count is 0 until the first tick loads the reload value; wait for
     * it, so that readings are monotonic from here on. */
    while (SYST_CVR == 0) {
    }
}

uint64_t fw_counter_read(void)
{
    uint32_t primask, v, w;
    __asm__ volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask)::"memory");
    v = SYST_CVR;
    w = systick_wraps;
    if (SCB_ICSR & SCB_ICSR_PENDSTSET) {
        v = SYST_CVR;           /* the wrap happened: read after the reload */
        w++;
    }
    __asm__ volatile("msr primask, %0" ::"r"(primask) : "memory");
    /* The wrap is counted when the count reaches 0, the last tick of a
     * period; the reload to 0xFFFFFF starts the next one. */
    uint64_t ticks = v == 0 ? ((uint64_t)w << 24) - 1u
                            : ((uint64_t)w << 24) + (SYST_RELOAD - v);
    return ticks * FW_COUNTS_PER_TICK;
}

int fw_counter_present(void)
{
    return 1;
}
