// hil-firmware's records of a run, written after the loop: firmware.json
// (the task's counters, the bus, the real-time setup and, in real time, the
// timing histograms) and timing.csv (one row per real-time period).
// firmware.csv streams during the run (step_recorder.hpp). HOST-ONLY.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/config/scenario.hpp"
#include "common/error/error.hpp"
#include "common/host/output_files.hpp"
#include "common/host/rt_setup.hpp"
#include "firmware/app/control_task.hpp"
#include "firmware/platform/linux/firmware_options.hpp"
#include "firmware/platform/linux/round_trip_bus.hpp"

namespace hil::firmware {

// The files hil-firmware writes in --out (a reused --out is cleared of them).
[[nodiscard]] const std::vector<std::string>& FirmwareFiles();

// What firmware.json reports besides the loop's own LoopReport: read from
// the process once the loop is over.
struct FirmwareFacts {
  const FirmwareOptions& options;
  const config::ControllerSide& controller;
  double rate_hz;     // [Hz]
  int64_t period_ns;  // [ns]
  const app::TaskCounters& counters;
  uint32_t rejected_frames;
  uint16_t run_nonce;
  bool e2e_fault;
  bus::BusStats bus;
  uint64_t log_rows, log_rows_dropped;  // firmware.csv
  const host::RtReport& rt;
  const HostTiming& timing;
};

/// A histogram's count and quantiles [µs].
[[nodiscard]] host::Json HistogramJson(const HostTiming::Histogram& h);

/// firmware.json's document.
[[nodiscard]] host::Json FirmwareJson(const FirmwareFacts& f, const LoopReport& r);

/// timing.csv: one row per real-time period, the header by trigger.
[[nodiscard]] host::Status WriteTimingCsv(const std::string& path, Trigger trigger,
                                          const std::vector<PeriodTrace>& trace);

}  // namespace hil::firmware
