// The controller image: the firmware's control task (firmware/app/
// control_task.hpp, the same code hil-firmware runs on Linux) on CAN1 through
// the bxCAN driver, released by SysTick at the period the plant announces in
// its RunControl frame. The controller runs in float; the scenario's
// controller side is compiled in (hil-scenario-header); the plant is
// elsewhere on the bus.
//
// Lockstep runs answer each State as soon as it is read (the loop polls);
// real-time runs step once per tick (ControlTick::WaitForRelease, WFI).
//
// Under QEMU (no CAN model) bxCAN never acknowledges initialisation: the
// image reports it and exits with status 3; tests/qemu checks exactly that.
#include <cstdint>

#include "firmware/app/control_task.hpp"
#include "firmware/platform/stm32/board.hpp"
#include "firmware/platform/stm32/bxcan.hpp"
#include "firmware/platform/stm32/bxcan_bus.hpp"
#include "firmware/platform/stm32/console.hpp"
#include "firmware/platform/stm32/images/run_task.hpp"
#include "firmware/platform/stm32/systick.hpp"
#include "sil_scenario.hpp"  // generated: hil::sil_scenario

namespace {

using hil::stm32f4::ConsoleLine;
using hil::stm32f4::PrintLine;

constexpr std::uint8_t kNodeId = 1;
constexpr int kExitNoCan = 3;
constexpr int kExitBadPeriod = 4;

}  // namespace

int main() {
  hil::stm32f4::EnableCan1();
  static hil::stm32f4::BxCan can(
      *reinterpret_cast<hil::stm32f4::bxcan::CanRegisters*>(hil::stm32f4::bxcan::kCan1Base));
  hil::stm32f4::BxCanConfig can_config;
  can_config.apb1_clock_hz = hil::stm32f4::kApb1ClockHz;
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
  config.law = hil::sil_scenario::MakeLawConfig(1.0 / hil::sil_scenario::kControlRateHz);
  config.node_id = kNodeId;
  static hil::app::ControlTask<float> task(config, bus);

  // Wait for RunControl(start), polling.
  while (!task.started()) task.Poll();
  if (hil::stm32f4::RunStartedTask(task, "[hil] unusable control period", [] {}) !=
      hil::stm32f4::RunTaskResult::kStopped) {
    return kExitBadPeriod;
  }
  return 0;
}
