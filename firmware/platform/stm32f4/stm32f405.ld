/* STM32F405xG memory map (RM0090 section 2.3, DS8626 figure 18).
 * Flash 1 MiB at 0x08000000, SRAM1+SRAM2 128 KiB contiguous at 0x20000000,
 * CCM 64 KiB at 0x10000000 (CPU-only, no DMA; nothing is placed there by
 * default, code may opt in with __attribute__((section(".ccmram")))).
 *
 * No heap: there is no heap section and no end/_end symbol for an _sbrk to
 * grow from; the runtime provides no _sbrk, so anything pulling malloc fails
 * the link (and tools/internal/check-no-heap checks the image's symbols as well).
 *
 * The stack is a region of its own at the top of SRAM, HIL_STACK_SIZE bytes
 * (override with -Wl,--defsym=HIL_STACK_SIZE=...); the startup code paints
 * it so the image can report its high-water mark.
 */
ENTRY(Reset_Handler)

HIL_STACK_SIZE = DEFINED(HIL_STACK_SIZE) ? HIL_STACK_SIZE : 8K;

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  SRAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
  CCM   (rw)  : ORIGIN = 0x10000000, LENGTH = 64K
}

SECTIONS
{
  .isr_vector : ALIGN(4)
  {
    __isr_vector_start = .;
    KEEP(*(.isr_vector))
  } > FLASH

  .text : ALIGN(4)
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    KEEP(*(.init)) KEEP(*(.fini))
    . = ALIGN(4);
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  .init_array : ALIGN(4)
  {
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  /* Initialised data: stored in flash after the code, copied by Reset_Handler. */
  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > SRAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > SRAM

  /* Full-descending stack at the top of SRAM, 8-byte aligned (AAPCS). */
  .stack (ORIGIN(SRAM) + LENGTH(SRAM) - HIL_STACK_SIZE) (NOLOAD) :
  {
    __stack_start = .;
    . += HIL_STACK_SIZE;
    __stack_end = .;
  }
  ASSERT(__stack_start >= __bss_end, "static RAM and stack overlap")

  .ccmram (NOLOAD) : ALIGN(4)
  {
    *(.ccmram .ccmram.*)
  } > CCM

  /DISCARD/ : { *(.ARM.attributes.discard) }
}
