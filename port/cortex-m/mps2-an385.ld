/*
 * fixel firmware memory map for QEMU's mps2-an385 (ARM MPS2 board, AN385
 * Cortex-M3 image; Cortex-M0 code runs on it unchanged).
 *
 *   0x00000000  4 MB  "flash" (ZBT SSRAM1, loaded by QEMU -kernel): vector
 *                     table at 0, code, const data (the compiled-in scene),
 *                     then the initial values of .data
 *   0x20000000  4 MB  RAM: .data, .bss, newlib's heap from `end` upward,
 *                     and the stack reserve at the top, growing down
 *
 * For a real part, change MEMORY (and __stack_size if the stack peak the
 * firmware prints says so); nothing else here is board specific.
 * The start-up code (startup.c) uses the symbols defined below.
 */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

/* Stack reserve; override with -Wl,--defsym=__stack_size=N. The firmware's
 * peak, newlib's stdio included, is about 2.5 KB (its "stack peak" line). */
__stack_size = DEFINED(__stack_size) ? __stack_size : 16K;

ENTRY(Reset_Handler)

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))               /* must be first: the core reads SP and PC at 0 */
        *(.text .text.* .gnu.linkonce.t.*)
        *(.rodata .rodata.* .gnu.linkonce.r.*)
        . = ALIGN(4);
    } > FLASH

    /* unwind tables newlib's objects may carry */
    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
    .ARM.exidx :
    {
        __exidx_start = .;
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
        __exidx_end = .;
    } > FLASH

    /* constructors and destructors, run by newlib's __libc_init_array
     * and exit */
    .preinit_array :
    {
        PROVIDE_HIDDEN(__preinit_array_start = .);
        KEEP(*(.preinit_array))
        PROVIDE_HIDDEN(__preinit_array_end = .);
    } > FLASH
    .init_array :
    {
        PROVIDE_HIDDEN(__init_array_start = .);
        KEEP(*(SORT(.init_array.*)))
        KEEP(*(.init_array))
        PROVIDE_HIDDEN(__init_array_end = .);
    } > FLASH
    .fini_array :
    {
        PROVIDE_HIDDEN(__fini_array_start = .);
        KEEP(*(SORT(.fini_array.*)))
        KEEP(*(.fini_array))
        PROVIDE_HIDDEN(__fini_array_end = .);
    } > FLASH

    /* initialised data: runs in RAM, its initial values stored in flash
     * right after the code; Reset_Handler copies them */
    .data : ALIGN(8)
    {
        __data_start__ = .;
        *(.data .data.* .gnu.linkonce.d.*)
        . = ALIGN(4);
        __data_end__ = .;
    } > RAM AT > FLASH
    __data_load__ = LOADADDR(.data);

    /* zeroed by Reset_Handler */
    .bss (NOLOAD) : ALIGN(8)
    {
        __bss_start__ = .;
        *(.bss .bss.* .gnu.linkonce.b.*)
        *(COMMON)
        . = ALIGN(8);
        __bss_end__ = .;
    } > RAM

    /* newlib's heap (_sbrk) starts at `end` and may grow up to the stack
     * reserve (Reset_Handler sets rdimon's __heap_limit to __StackLimit) */
    end = .;
    PROVIDE(_end = .);

    __StackTop = ORIGIN(RAM) + LENGTH(RAM);
    __StackLimit = __StackTop - __stack_size;
    ASSERT(end <= __StackLimit, "RAM overflow: .data + .bss + the stack reserve do not fit")

    /DISCARD/ : { *(.note.GNU-stack) *(.gnu_debuglink) }
}
