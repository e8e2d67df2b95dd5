/* Sections of the STM32 images, shared by the chips' linker scripts
 * (stm32f405.ld, stm32f205.ld), which define the regions FLASH, SRAM and CCM
 * and HIL_STACK_SIZE, then INCLUDE this file.
 */
ENTRY(Reset_Handler)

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
