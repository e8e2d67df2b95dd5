/* STM32F205xG memory map (RM0033 section 2.3, DS6329 figure 13) as QEMU's
 * netduino2 models it (hw/arm/stm32f205_soc.c: flash 1 MiB at 0x08000000,
 * SRAM 128 KiB at 0x20000000: SRAM1 112 KiB + SRAM2 16 KiB, contiguous).
 * No CCM on the F2: the CCM region is empty, so the shared sections link and
 * anything placed in .ccmram fails the link (region overflow).
 *
 * No heap and a stack region at the top of SRAM, as on the F405
 * (stm32f405.ld, stm32_sections.ld).
 */
HIL_STACK_SIZE = DEFINED(HIL_STACK_SIZE) ? HIL_STACK_SIZE : 8K;

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  SRAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
  CCM   (rw)  : ORIGIN = 0x10000000, LENGTH = 0
}

INCLUDE stm32_sections.ld
