// hil-firmware's run loops, one per way of keeping time:
//   Lockstep        the plant owns time: one step per new State
//   RealTime        the firmware's own timer (--trigger timer)
//   EventTriggered  each fresh State answered at once (--trigger state)
// Inside a loop: no heap allocation, no exception, no blocking call but the
// bus wait (lockstep, event-triggered) or the period sleep (timer); the
// allocation and page-fault counts around the loop go into firmware.json.
// Explicitly instantiated for double, float and ControlFixed (Q16) in
// firmware_loops.cpp.
#pragma once

#include <cstdint>
#include <vector>

#include "common/config/scenario.hpp"
#include "common/host/socketcan_bus.hpp"
#include "firmware/app/control_task.hpp"
#include "firmware/platform/linux/firmware_options.hpp"
#include "firmware/platform/linux/round_trip_bus.hpp"

namespace hil::firmware {

// What a loop works on; the process (firmware_process.hpp) owns all of it.
template <typename S>
struct LoopParts {
  const FirmwareOptions& o;
  const config::ControllerSide& c;
  int64_t period_ns;  // [ns]
  host::SocketCanBus& bus;
  RoundTripBus& rt_bus;
  app::ControlTask<S>& task;
  HostTiming& timing;
  std::vector<PeriodTrace>& trace;  // reserved before the loop (real time)
};

template <typename S>
struct RunLoops {
  static void Lockstep(const LoopParts<S>& l, LoopReport& r);
  static void RealTime(const LoopParts<S>& l, LoopReport& r);
  static void EventTriggered(const LoopParts<S>& l, LoopReport& r);
};

extern template struct RunLoops<double>;
extern template struct RunLoops<float>;
extern template struct RunLoops<fixed::ControlFixed>;

}  // namespace hil::firmware
