/*
 * fw_port.h for a host build of the firmware's main.c: no counter, no
 * linker-script RAM figures. tests/qemu.sh builds main.c with the scene
 * fixel-scene2c compiled, runs it on the host and compares its frame with
 * the one fixel-sim renders from the scene file loaded at run time.
 */
#include <string.h>

#include "fw_port.h"

void fw_counter_start(void) {}

uint64_t fw_counter_read(void)
{
    return 0;
}

int fw_counter_present(void)
{
    return 0;
}

void fw_ram_usage(fw_ram_t *ram)
{
    memset(ram, 0, sizeof *ram);
}
