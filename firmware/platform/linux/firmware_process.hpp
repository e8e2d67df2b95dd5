// hil-firmware as a process: the control task (firmware/app) on a SocketCAN
// interface, in the stages of a run, each its own function:
//   OpenBus()        the interface, its filters, real-time setup (--rt)
//   StartRecords()   --out cleared of an older run's files, firmware.csv opened
//   WaitForStart()   announce ourselves until the plant's RunControl start,
//                    and check that both sides agree on mode and period
//   RunLoop()        one of the loops of firmware_loops.hpp (lockstep, timer,
//                    event-triggered), with the heap, page-fault and system
//                    call counts around it
//   Stop()           the summary, the records (firmware_records.hpp) and the
//                    verdict (exit code)
// It knows only the controller side of the scenario ([controller],
// [reference], [run]); the plant's true values are never loaded.
// Explicitly instantiated for double, float and ControlFixed (Q16) in
// firmware_process.cpp.
#pragma once

#include <vector>

#include "common/config/scenario.hpp"
#include "common/host/rt_setup.hpp"
#include "common/host/socketcan_bus.hpp"
#include "firmware/app/control_task.hpp"
#include "firmware/platform/linux/firmware_options.hpp"
#include "firmware/platform/linux/round_trip_bus.hpp"
#include "firmware/platform/linux/step_recorder.hpp"

namespace hil::firmware {

template <typename S>
class FirmwareProcess {
 public:
  FirmwareProcess(const FirmwareOptions& o, const config::ControllerSide& c);

  /// Every stage in order; the process's exit code (hil_firmware_main.cpp's list).
  [[nodiscard]] ExitCode Run();

 private:
  static HostTiming& Timing();
  void Say(const char* fmt, ...) const __attribute__((format(printf, 2, 3)));

  [[nodiscard]] ExitCode OpenBus();
  [[nodiscard]] ExitCode StartRecords();
  [[nodiscard]] ExitCode WaitForStart();
  void RunLoop(LoopReport& r);
  [[nodiscard]] ExitCode Stop(const LoopReport& r);
  void PrintSummary(const LoopReport& r) const;
  [[nodiscard]] ExitCode WriteRecords(const LoopReport& r);
  [[nodiscard]] ExitCode Verdict(const LoopReport& r) const;

  const FirmwareOptions& o_;
  const config::ControllerSide& c_;
  double rate_hz_;
  int64_t period_ns_;
  host::SocketCanBus bus_;
  host::RtReport rt_{};
  RoundTripBus rt_bus_;
  app::ControlTask<S> task_;
  StepRecorder recorder_;
  std::vector<PeriodTrace> trace_;
};

extern template class FirmwareProcess<double>;
extern template class FirmwareProcess<float>;
extern template class FirmwareProcess<fixed::ControlFixed>;

}  // namespace hil::firmware
