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
HIL_STACK_SIZE = DEFINED(HIL_STACK_SIZE) ? HIL_STACK_SIZE : 8K;

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  SRAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
  CCM   (rw)  : ORIGIN = 0x10000000, LENGTH = 64K
}

INCLUDE stm32_sections.ld
