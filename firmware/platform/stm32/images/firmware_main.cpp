// The controller image: the firmware's control task (firmware/app/
// control_task.hpp, the same code hil-firmware runs on Linux) on CAN1 through
// the bxCAN driver, released by SysTick at the period the plant announces in
// its RunControl frame. The controller runs in float; the scenario's
// controller side, its CAN node id and its control rate are compiled in
// (hil-scenario-header); the plant is elsewhere on the bus.
//
// Start-up: the clock tree (HSE + PLL, clock_tree.hpp), then bxCAN with its
// bit timing computed from the APB1 clock actually running; a banner line
// names the node, the rate and the clocks (the PLL, or HSI and why).
//
// Lockstep runs answer each State as soon as it is read (the loop polls);
// real-time runs step once per tick (ControlTick::WaitForRelease, WFI), and
// refuse a period other than the compiled rate's.
//
// Under QEMU (no RCC, no CAN model) the clock tree times out onto HSI and
// bxCAN never acknowledges initialisation: the image reports both and exits
// with status 3; tests/qemu checks exactly that.
#include <cstdint>

#include "firmware/app/control_task.hpp"
#include "firmware/platform/stm32/board.hpp"
#include "firmware/platform/stm32/bxcan.hpp"
#include "firmware/platform/stm32/bxcan_bus.hpp"
#include "firmware/platform/stm32/clock_tree.hpp"
#include "firmware/platform/stm32/console.hpp"
#include "firmware/platform/stm32/images/run_task.hpp"
#include "firmware/platform/stm32/systick.hpp"
#include "sil_scenario.hpp"  // generated: hil::sil_scenario

namespace {

using hil::stm32f4::ConsoleLine;
using hil::stm32f4::PrintLine;

static_assert(hil::sil_scenario::kNodeId >= 0 && hil::sil_scenario::kNodeId <= 15,
              "CAN node id out of the protocol's 0..15");
static_assert(hil::sil_scenario::kControlRateHz >= 1.0, "control rate below 1 Hz");
constexpr auto kNodeId = static_cast<std::uint8_t>(hil::sil_scenario::kNodeId);
constexpr double kPeriodS = 1.0 / hil::sil_scenario::kControlRateHz;
constexpr auto kPeriodNs = static_cast<std::uint32_t>(1e9 * kPeriodS + 0.5);
constexpr int kExitNoCan = 3;
constexpr int kExitBadPeriod = 4;

void PrintBanner(const hil::stm32f4::ClockState& clocks) {
  ConsoleLine line;
  line.Append("[hil] hil-mcu-firmware: ")
      .Append(hil::sil_scenario::kName)
      .Append(", node ")
      .AppendUnsigned(kNodeId)
      .Append(", ")
      .AppendUnsigned(static_cast<unsigned>(hil::sil_scenario::kControlRateHz + 0.5))
      .Append(" Hz");
  PrintLine(line);
  line.Append("[hil] clock: ")
      .Append(clocks.source == hil::stm32f4::ClockSource::kPll ? "PLL" : "HSI")
      .Append(" HCLK ")
      .AppendUnsigned(clocks.hclk_hz / 1'000'000U)
      .Append(" MHz, APB1 ")
      .AppendUnsigned(clocks.pclk1_hz / 1'000'000U)
      .Append(" MHz, APB2 ")
      .AppendUnsigned(clocks.pclk2_hz / 1'000'000U)
      .Append(" MHz");
  if (clocks.failure != hil::stm32f4::ClockFailure::kNone) {
    line.Append(" (").Append(hil::stm32f4::ClockFailureText(clocks.failure)).Append(")");
  }
  PrintLine(line);
}

// A real-time period within 1 ns of the compiled rate's.
template <class Task>
bool PeriodMatchesCompiledRate(const Task& task) {
  if (task.start_command() == hil::protocol::RunCommand::kStartLockstep) return true;
  const std::uint32_t announced = task.announced_period_ns();
  return announced + 1 >= kPeriodNs && announced <= kPeriodNs + 1;
}

}  // namespace

int main() {
  const hil::stm32f4::ClockState clocks = hil::stm32f4::ConfigureBoardClocks();
  PrintBanner(clocks);
  hil::stm32f4::EnableCan1();
  static hil::stm32f4::BxCan can(
      *reinterpret_cast<hil::stm32f4::bxcan::CanRegisters*>(hil::stm32f4::bxcan::kCan1Base));
  hil::stm32f4::BxCanConfig can_config;
  can_config.apb1_clock_hz = clocks.pclk1_hz;
  const hil::stm32f4::BxCanStatus init = can.Init(can_config);
  if (init != hil::stm32f4::BxCanStatus::kOk) {
    ConsoleLine line;
    line.Append("[hil] bxCAN init failed: status ")
        .AppendUnsigned(static_cast<unsigned>(init))
        .Append(" (no CAN controller answering)");
    PrintLine(line);
    return kExitNoCan;
  }
  static hil::stm32f4::BxCanBus bus(can);
  // Frames for this node: State and RunControl (one mask filter per message).
  (void)bus.AddFilter(0, hil::bus::MessageFilter(hil::protocol::MessageId::kState, kNodeId));
  (void)bus.AddFilter(1, hil::bus::MessageFilter(hil::protocol::MessageId::kRunControl, kNodeId));

  hil::app::ControlTaskConfig config;
  config.law = hil::sil_scenario::MakeLawConfig(kPeriodS);
  config.node_id = kNodeId;
  static hil::app::ControlTask<float> task(config, bus);

  // Wait for RunControl(start), polling.
  while (!task.started()) task.Poll();
  if (!PeriodMatchesCompiledRate(task)) {
    PrintLine("[hil] the plant's period is not the compiled control rate's");
    return kExitBadPeriod;
  }
  const hil::stm32f4::RunTaskResult result = hil::stm32f4::RunStartedTask(
      task, "[hil] unusable control period", [] {}, clocks.hclk_hz);
  return result == hil::stm32f4::RunTaskResult::kStopped ? 0 : kExitBadPeriod;
}
