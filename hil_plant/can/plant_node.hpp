// hil-plant's bus side: the plant emulator on a CAN bus, in lockstep (the
// plant owns time and advances one period per answered State) or real time
// (the plant integrates against CLOCK_MONOTONIC and applies each Command at
// its kernel receive time). Every frame is validated (decode + E2E) before
// use; rejected ones are counted by reason and never applied.
#pragma once

#include <cstdint>
#include <string>

#include "common/config/scenario.hpp"
#include "common/protocol/e2e.hpp"
#include "common/bus/can_bus.hpp"
#include "hil_plant/core/run_plan.hpp"
#include "hil_plant/core/run_log.hpp"
#include "hil_plant/core/run_metrics.hpp"

namespace hil::plant {

struct PlantNodeOptions {
  bool lockstep = true;
  SimOptions sim{};                 // rate, duration, (lockstep) simulated latency
  double start_timeout_s = 30.0;    // waiting for the firmware's first Command
  double peer_timeout_s = 10.0;     // firmware silent this long: give up
  double resend_interval_s = 0.1;   // lockstep: re-send an unanswered State
  int node_id = 1;
  bool quiet = false;
};

struct PlantNodeStats {
  uint64_t periods = 0;
  uint64_t states_sent = 0;
  uint64_t states_resent = 0;       // lockstep re-sends
  uint64_t commands_applied = 0;
  uint64_t commands_stale = 0;      // valid but answering an older State
  uint64_t fault_frames_applied = 0;
  uint64_t frames_other = 0;        // valid frames of other messages/nodes
  uint64_t unknown_ids = 0;         // ids that are no message of the protocol
  uint64_t send_failures = 0;
  uint64_t plant_overruns = 0;      // real time: ticks woken later than a period
  uint8_t firmware_protocol_version = 0;  // from its FirmwareStatus (0: not seen)
  protocol::E2eCounters command_e2e{};
  protocol::E2eCounters fault_e2e{};
  uint64_t latency_samples = 0;
  double latency_p50_s = 0, latency_p99_s = 0, latency_p999_s = 0, latency_max_s = 0;
};

enum class PlantRunStatus { kOk = 0, kStartTimeout, kPeerTimeout, kInterrupted, kVersionMismatch };

// Runs the whole scenario; fills metrics/log/stats. `stop_flag` (if given) is
// polled: set it from a signal handler to end early.
[[nodiscard]] PlantRunStatus RunPlantNode(const config::Scenario& scenario,
                                          const PlantNodeOptions& options, bus::CanBus& bus,
                                          RunMetrics& metrics, RunLog& log, PlantNodeStats& stats,
                                          volatile const int* stop_flag);

[[nodiscard]] const char* ToString(PlantRunStatus s);

}  // namespace hil::plant
