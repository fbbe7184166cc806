/*
 * Memory map of QEMU's mps2-an386 (Cortex-M4F, AN386 FPGA image), as hw/arm/mps2.c models it:
 *   0x00000000  4 MB  ZBT SSRAM1    code and read-only data (the vector table at 0: VTOR reset value)
 *   0x20000000  4 MB  ZBT SSRAM2/3  data, bss, heap-free, stack at the top
 *   0x21000000 16 MB  PSRAM         the emulated flash and the no-init word (below)
 * QEMU loads the ELF's PT_LOAD segments as ROM blobs and writes them again on every system
 * reset (zero-filling their .bss part), so anything that must survive a watchdog or
 * SYSRESETREQ reset has to lie outside every loaded segment: those are linker symbols
 * only (no output section, hence no segment) in PSRAM, which QEMU never clears.
 */
ENTRY(reset_handler)

MEMORY
{
    CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

/* Five 2 KiB flash pages (flash_emul.c): the parameter store's two, the key slot's two, and
 * the provisioning page at 0x21002000, where a programmer writes a key store blob
 * (firmware/key_slot.h); then one no-init block (main.c). */
__flash_start = 0x21000000;
__flash_page_size = 2048;
__flash_pages = 5;
__noinit_start = 0x21010000;
/* Where build/firmware/replay puts a replay's SLCAN stream (QEMU -device loader), 15 MB at most. */
__replay_start = 0x21100000;
__replay_size = 0x00F00000;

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
        . = . + __stack_size;
        __stack_top = .;
    } > RAM
}
