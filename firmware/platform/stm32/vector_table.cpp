// Vector table of the STM32F405 (RM0090 table 61): the Cortex-M4 core
// exceptions and the 82 peripheral interrupts; on the STM32F205 (RM0033
// table 20, HIL_STM32F205) the same first 81, without IRQ81 (FPU). Handlers are weak aliases of
// one "unhandled" entry that reports the exception number and stops; a module
// that owns an interrupt defines the strong symbol (e.g. systick.cpp defines
// SysTick_Handler, a CAN glue file CAN1_RX0_IRQHandler).
#include <array>
#include <cstddef>
#include <cstdint>

extern "C" {
extern std::uint32_t __stack_end[];  // NOLINT: linker script symbol
void Reset_Handler();
void hil_default_handler();

void hil_unhandled_vector() { hil_default_handler(); }

#define HIL_WEAK_HANDLER(name) void name() __attribute__((weak, alias("hil_unhandled_vector")))
HIL_WEAK_HANDLER(NMI_Handler);
HIL_WEAK_HANDLER(HardFault_Handler);
HIL_WEAK_HANDLER(MemManage_Handler);
HIL_WEAK_HANDLER(BusFault_Handler);
HIL_WEAK_HANDLER(UsageFault_Handler);
HIL_WEAK_HANDLER(SVC_Handler);
HIL_WEAK_HANDLER(DebugMon_Handler);
HIL_WEAK_HANDLER(PendSV_Handler);
HIL_WEAK_HANDLER(SysTick_Handler);
HIL_WEAK_HANDLER(CAN1_TX_IRQHandler);
HIL_WEAK_HANDLER(CAN1_RX0_IRQHandler);
HIL_WEAK_HANDLER(CAN1_RX1_IRQHandler);
HIL_WEAK_HANDLER(CAN1_SCE_IRQHandler);
HIL_WEAK_HANDLER(TIM2_IRQHandler);
HIL_WEAK_HANDLER(TIM3_IRQHandler);
HIL_WEAK_HANDLER(USART2_IRQHandler);
HIL_WEAK_HANDLER(TIM6_DAC_IRQHandler);
HIL_WEAK_HANDLER(TIM7_IRQHandler);
HIL_WEAK_HANDLER(CAN2_TX_IRQHandler);
HIL_WEAK_HANDLER(CAN2_RX0_IRQHandler);
HIL_WEAK_HANDLER(CAN2_RX1_IRQHandler);
HIL_WEAK_HANDLER(CAN2_SCE_IRQHandler);
HIL_WEAK_HANDLER(FPU_IRQHandler);
#undef HIL_WEAK_HANDLER
}

namespace {

using Handler = void (*)();
constexpr std::size_t kCoreVectors = 16;     // including the initial SP slot
#if defined(HIL_STM32F205)
constexpr std::size_t kPeripheralIrqs = 81;  // IRQ0 WWDG .. IRQ80 HASH_RNG
#else
constexpr std::size_t kPeripheralIrqs = 82;  // IRQ0 WWDG .. IRQ81 FPU
#endif
constexpr std::size_t kHandlers = kCoreVectors - 1 + kPeripheralIrqs;

// Index into the handler array of exception `number` (slot 0 is the SP).
constexpr std::size_t Exception(std::size_t number) { return number - 1; }
constexpr std::size_t Irq(std::size_t irqn) { return kCoreVectors - 1 + irqn; }

constexpr std::array<Handler, kHandlers> MakeHandlers() {
  std::array<Handler, kHandlers> h{};
  for (auto& entry : h) entry = hil_unhandled_vector;
  h[Exception(1)] = Reset_Handler;
  h[Exception(2)] = NMI_Handler;
  h[Exception(3)] = HardFault_Handler;
  h[Exception(4)] = MemManage_Handler;
  h[Exception(5)] = BusFault_Handler;
  h[Exception(6)] = UsageFault_Handler;
  h[Exception(11)] = SVC_Handler;
  h[Exception(12)] = DebugMon_Handler;
  h[Exception(14)] = PendSV_Handler;
  h[Exception(15)] = SysTick_Handler;
  h[Irq(19)] = CAN1_TX_IRQHandler;
  h[Irq(20)] = CAN1_RX0_IRQHandler;
  h[Irq(21)] = CAN1_RX1_IRQHandler;
  h[Irq(22)] = CAN1_SCE_IRQHandler;
  h[Irq(28)] = TIM2_IRQHandler;
  h[Irq(29)] = TIM3_IRQHandler;
  h[Irq(38)] = USART2_IRQHandler;
  h[Irq(54)] = TIM6_DAC_IRQHandler;
  h[Irq(55)] = TIM7_IRQHandler;
  h[Irq(63)] = CAN2_TX_IRQHandler;
  h[Irq(64)] = CAN2_RX0_IRQHandler;
  h[Irq(65)] = CAN2_RX1_IRQHandler;
  h[Irq(66)] = CAN2_SCE_IRQHandler;
#if !defined(HIL_STM32F205)
  h[Irq(81)] = FPU_IRQHandler;
#endif
  return h;
}

struct VectorTable {
  const void* initial_stack_pointer;
  std::array<Handler, kHandlers> handlers;
};
static_assert(sizeof(VectorTable) == (kCoreVectors + kPeripheralIrqs) * 4);

// VTOR needs the table aligned to its size rounded up to a power of two (512 B).
__attribute__((section(".isr_vector"), used, aligned(512)))
const VectorTable kVectorTable = {__stack_end, MakeHandlers()};

}  // namespace
