/*
 * What the firmware's main.c needs from the board it runs on.
 *
 *   port/cortex-m/startup.c + systick.c   QEMU mps2-an385 (and any Cortex-M
 *                                         with SysTick and semihosting)
 *   port/cortex-m/host.c                  the same main.c as a host program,
 *                                         for the host equivalence test
 *
 * A real board replaces these two files (or keeps them and changes the
 * linker script, see README.md); main.c stays as it is.
 */
#ifndef FIXEL_FW_PORT_H
#define FIXEL_FW_PORT_H

#include <stddef.h>
#include <stdint.h>

/* Start the free-running instruction counter (restarts it from 0). */
void fw_counter_start(void);

/* Instructions since fw_counter_start, monotonic, 64 bits (no wrap in
 * practice). Cortex-M under QEMU -icount shift=0: 40 x SysTick ticks, so
 * each reading is exact to 40 instructions. 0 when fw_counter_present()
 * is 0. */
uint64_t fw_counter_read(void);

/* 1 when fw_counter_read counts something, 0 on the host build. */
int fw_counter_present(void);

/* RAM as the linker laid it out (all 0 on the host build). */
typedef struct fw_ram {
    size_t static_bytes;    /* .data + .bss: everything static, buffers included */
    size_t heap_bytes;      /* taken from the heap so far (newlib's stdio buffers) */
    size_t stack_size;      /* the stack reserve */
    size_t stack_peak;      /* deepest stack use so far (painted at reset) */
} fw_ram_t;

void fw_ram_usage(fw_ram_t *ram);

#endif /* FIXEL_FW_PORT_H */
