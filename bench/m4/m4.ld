/*
 * The bench images' memory map (QEMU mps2-an386, Cortex-M4F): code and read-only data in
 * the 4 MB ZBT SSRAM1 at 0 (the vector table there: VTOR's reset value), data, bss and the
 * stack in the 4 MB at 0x20000000. A stand-in for the firmware's firmware/mps2_an386.ld,
 * which was not on a branch yet when the bench was written (bench/m4/README note in
 * bench/README.md); the map is the same.
 */
ENTRY(reset_handler)

MEMORY
{
    CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

__stack_size = 16K;

SECTIONS
{
    .vectors : { KEEP(*(.vectors)) } > CODE
    .text : {
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > CODE
    .ARM.exidx : { *(.ARM.exidx*) } > CODE

    .data : {
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > CODE
    __data_load = LOADADDR(.data);

    .bss (NOLOAD) : {
        __bss_start = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM

    .stack (NOLOAD) : {
        . = ALIGN(8);
        __stack_bottom = .;
        . = . + __stack_size;
        __stack_top = .;
    } > RAM
}
