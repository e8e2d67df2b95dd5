// The images' main loop once RunControl(start) has arrived, shared by the
// bxCAN controller image and the PIL image: lockstep answers each State as
// soon as it is read (the loop polls); real time steps once per SysTick
// release at the period the plant announced (ControlTick::WaitForRelease,
// WFI). `service` runs once per loop turn: a serial transport's pump (SLCAN
// over USART) or nothing (bxCAN's mailboxes need none).
#pragma once

#include <cstdint>

#include "common/protocol/messages.hpp"
#include "firmware/platform/stm32/board.hpp"
#include "firmware/platform/stm32/console.hpp"
#include "firmware/platform/stm32/systick.hpp"

namespace hil::stm32f4 {

enum class RunTaskResult { kStopped, kUnusablePeriod };

// `core_clock_hz`: SysTick's clock (HCLK) [Hz].
template <class Task, class Service>
RunTaskResult RunStartedTask(Task& task, const char* unusable_period_line, Service&& service,
                             std::uint32_t core_clock_hz = kCoreClockHz) {
  const bool lockstep = task.start_command() == protocol::RunCommand::kStartLockstep;
  if (!lockstep) {
    const std::uint32_t period_ns = task.announced_period_ns();
    if (period_ns == 0 ||
        ControlTick::Start(core_clock_hz, 1'000'000'000U / period_ns) != TickError::kNone) {
      PrintLine(unusable_period_line);
      return RunTaskResult::kUnusablePeriod;
    }
  }
  while (!task.stop_requested()) {
    if (lockstep) {
      task.Poll();
      (void)task.ServiceLockstep();
    } else {
      const std::uint32_t elapsed = ControlTick::WaitForRelease();
      task.Poll();
      task.TickRealTime(elapsed > 1);
    }
    service();
  }
  ControlTick::Stop();
  return RunTaskResult::kStopped;
}

}  // namespace hil::stm32f4
