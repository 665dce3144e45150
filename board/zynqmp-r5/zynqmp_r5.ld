/* Linker script of the R5 images (board/zynqmp-r5). The R5's TCM is not modelled by QEMU, so the
 * image lives in DDR at 0x00100000 (the first R5; the second's at 0x00300000: NTRFC_R5_ORIGIN),
 * 2 MiB each: code, data, .bss and the stack (no heap). Entered at its first byte (_reset). */
MEMORY
{
  DDR (rwx) : ORIGIN = NTRFC_R5_ORIGIN, LENGTH = 2M
}
ENTRY(_reset)
__stack_size = 64K;

SECTIONS
{
  .text :
  {
    __image_start = .;
    KEEP(*(.text.reset))
    . = ALIGN(8);
    KEEP(*(.vectors))
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(8);
  } > DDR
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > DDR
  .init_array :
  {
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > DDR
  .data : { . = ALIGN(8); *(.data .data.*) . = ALIGN(8); } > DDR
  .bss (NOLOAD) :
  {
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > DDR
  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    __stack_bottom = .;
    . += __stack_size;
    __stack_top = .;
    . += 1K;
    __abort_stack_top = .;
    __image_end = .;
  } > DDR
}
