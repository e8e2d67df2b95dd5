/* Reset handler for the STM32F405 (Cortex-M4F) and the STM32F205 (Cortex-M3).
 *
 * Written in assembly so that nothing runs before the FPU is enabled: with
 * -mfloat-abi=hard any compiled function may touch s0-s31, and an FPU access
 * while CPACR.CP10/CP11 are off is a UsageFault (NOCP). A core without FPU
 * (__ARM_FP undefined: the M3, soft-float) skips that step.
 * Order: FPU on (M4F), paint the stack, copy .data, zero .bss, static constructors
 * (hil_stm32_init_runtime, C++), main, then hil_stm32_exit(main's result).
 */
  .syntax unified
  .thumb   /* the core (and its FPU) comes from -mcpu/-mfpu (the toolchain file) */

  .equ CPACR, 0xE000ED88
  .equ STACK_PAINT, 0x5A5AA5A5   /* must match kStackPaint in stack_usage.cpp */

  .section .text.Reset_Handler, "ax", %progbits
  .global Reset_Handler
  .type Reset_Handler, %function
  .thumb_func
Reset_Handler:
#if defined(__ARM_FP)
  /* CP10 and CP11 full access (bits 20-23), then barriers so the next
   * instruction sees the FPU enabled (ARMv7-M ARM B3.2.20). */
  ldr r0, =CPACR
  ldr r1, [r0]
  orr r1, r1, #(0xF << 20)
  str r1, [r0]
  dsb
  isb
#endif

  /* Paint the whole stack region; nothing is on it yet (sp = __stack_end). */
  ldr r0, =__stack_start
  ldr r1, =__stack_end
  ldr r2, =STACK_PAINT
1:cmp r0, r1
  bhs 2f
  str r2, [r0], #4
  b 1b
2:
  /* .data: load image in flash -> SRAM. */
  ldr r0, =__data_start
  ldr r1, =__data_end
  ldr r2, =__data_load
3:cmp r0, r1
  bhs 4f
  ldr r3, [r2], #4
  str r3, [r0], #4
  b 3b
4:
  /* .bss: zero. */
  ldr r0, =__bss_start
  ldr r1, =__bss_end
  movs r2, #0
5:cmp r0, r1
  bhs 6f
  str r2, [r0], #4
  b 5b
6:
  bl hil_stm32_init_runtime
  bl main
  bl hil_stm32_exit          /* r0 = main's return value; does not return */
7:b 7b
  .size Reset_Handler, . - Reset_Handler
