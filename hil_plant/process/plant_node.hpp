// hil-plant's bus side: the plant emulator as a node on a CAN bus, shaped
// like the firmware's ControlTask — a non-blocking class the process shell
// (plant_process.cpp) drives, unit-tested over bus::MemoryBus:
//   Poll()                 read and validate every queued frame
//   ServiceStart(...)      wait for the firmware's hello, check its protocol
//                          version, send the RunControl start
//   ServiceLockstep(...)   lockstep: the plant owns time; one period per
//                          answered State (LockstepPlant), re-sends, timeouts
//   TickRealTime(now)      real time: integrate every period the wall clock
//                          passed, apply Commands at their receive time,
//                          publish the newest State
// The shell owns waiting, the clock and signals. Every frame is validated
// (decode + E2E) before use (PlantPort); rejected ones are counted by reason
// and never applied.
#pragma once

#include <cstdint>
#include <vector>

#include "common/bus/can_bus.hpp"
#include "common/config/scenario.hpp"
#include "common/host/progress.hpp"
#include "common/protocol/e2e.hpp"
#include "hil_plant/emulator/lockstep_plant.hpp"
#include "hil_plant/emulator/plant_emulator.hpp"
#include "hil_plant/emulator/plant_port.hpp"
#include "hil_plant/run/run_log.hpp"
#include "hil_plant/run/run_plan.hpp"

namespace hil::plant {

// The plant sends a PlantStatus heartbeat every this many periods.
inline constexpr uint64_t kPlantStatusEvery = 100;
// RunControl stop is sent this many times (a lost frame must not leave the
// firmware waiting for its peer timeout).
inline constexpr int kStopFrames = 3;

struct PlantNodeOptions {
  bool lockstep = true;
  SimOptions sim{};                 // rate, duration, (lockstep) simulated latency
  // Real time: each bound Command is held this long after its receive time
  // before it takes effect (injected latency, hil-plant --latency) [s].
  double hold_s = 0.0;
  double start_timeout_s = 30.0;    // waiting for the firmware's first answer [s]
  double peer_timeout_s = 10.0;     // firmware silent this long: give up [s]
  double wait_slice_s = 0.1;        // one wait of the shell; lockstep re-send interval [s]
  int node_id = 1;
  bool quiet = false;
  uint16_t run_nonce = 0;           // RunControl nonce of this run (the shell draws it)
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
  uint64_t commands_unbound = 0;    // CRC-valid Commands answering no State sent (binding)
  uint64_t commands_over_limit = 0; // bound Commands with |u| above the limit: rejected
  uint64_t bound_commands_rejected = 0;  // lockstep: a bound answer refused by E2E
  uint64_t periods_without_command = 0;  // integrated without a fresh Command
  // Real time: periods that opened with a State (not a late wake's catch-up),
  // and those whose State was not answered before the next was due.
  uint64_t states_in_period = 0;
  uint64_t states_unanswered_in_period = 0;
  uint64_t safe_periods = 0;        // supervision: periods under the safe reaction
  uint64_t safe_entries = 0;        // times the safe reaction began
  uint64_t states_lost_by_stage = 0;  // lockstep: States the fault stage kept from the firmware
  uint64_t states_reordered_by_stage = 0;    // real time: held back, sent after the next
  uint64_t commands_reordered_by_stage = 0;  // real time: held back, offered after the next
  int64_t first_safe_step = -1;     // first period under the safe reaction (-1: none)
  int64_t last_command_step = -1;   // last period a fresh Command was applied in (-1: none)
  uint16_t run_nonce = 0;           // this run's RunControl nonce
  uint8_t firmware_protocol_version = 0;  // from its FirmwareStatus (0: not seen)
  protocol::E2eCounters command_e2e{};
  protocol::E2eCounters fault_e2e{};
  uint64_t latency_samples = 0;
  double latency_p50_s = 0, latency_p99_s = 0, latency_p999_s = 0, latency_max_s = 0;
  // Real time: the age of a State's sample (its period's start) when its Command takes
  // effect: the plant's wake delay + State -> Command + any hold (the design check's L) [s].
  uint64_t effective_samples = 0;
  double effective_p50_s = 0, effective_p99_s = 0, effective_p999_s = 0, effective_max_s = 0;
  // Real time: the plant's own wake latency (woken − planned tick) [s].
  uint64_t wake_samples = 0;
  double wake_p50_s = 0, wake_p99_s = 0, wake_p999_s = 0, wake_max_s = 0;
  uint64_t late_ticks_integrated = 0;  // ticks that integrated more than one period
};

enum class PlantRunStatus {
  kRunning = 0,
  kOk,
  kStartTimeout,
  kPeerTimeout,
  kInterrupted,
  kVersionMismatch,
  kE2eDivergence,  ///< lockstep: a bound Command refused by E2E: the ends disagree
  kPlantModelFailed,  ///< the plant's model ([plant.fmu]) failed: its error says why
};

[[nodiscard]] const char* ToString(PlantRunStatus s);

class PlantNode {
 public:
  PlantNode(const config::Scenario& scenario, const PlantNodeOptions& options, bus::CanBus& bus,
            RunRecorder& recorder);

  /// Reads and validates every queued frame. Real time: a Command takes
  /// effect at its kernel receive time (SO_TIMESTAMPNS, shifted from
  /// CLOCK_REALTIME onto CLOCK_MONOTONIC by an offset read at the start).
  /// Non-blocking.
  void Poll();

  /// Before the run, after each wait of wait_slice_s (`waited_out`: it ended
  /// without a frame). Real time: `now_ns` [CLOCK_MONOTONIC] is t = 0 when
  /// the start frame leaves.
  void ServiceStart(bool waited_out, int64_t now_ns);
  [[nodiscard]] bool started() const { return phase_ == Phase::kRunning; }

  /// Lockstep, after each wait of wait_slice_s.
  void ServiceLockstep(bool waited_out);
  /// Lockstep: periods integrated so far, and whether the current one may
  /// advance (its Command came, or it was decided without one).
  [[nodiscard]] uint64_t step() const { return plant_.step(); }
  [[nodiscard]] bool ready() const { return plant_.ready(); }

  /// Real time: one tick of the plant's clock, woken at `now_ns`.
  void TickRealTime(int64_t now_ns);
  /// When the next real-time tick is due [ns, CLOCK_MONOTONIC].
  [[nodiscard]] int64_t next_tick_ns() const;

  /// A signal asked the run to end.
  void Interrupt() { Finish(PlantRunStatus::kInterrupted); }

  [[nodiscard]] bool done() const { return status_ != PlantRunStatus::kRunning; }
  [[nodiscard]] PlantRunStatus status() const { return status_; }
  /// Everything counted so far (latency quantiles once the run is over).
  [[nodiscard]] PlantNodeStats stats() const;

 private:
  enum class Phase { kHello, kRunning, kDone };

  void Send(const protocol::CanFrame& f);
  void SendState();
  void SendRunControl(protocol::RunCommand cmd);
  void SendPlantStatus(bool saturated);
  void Finish(PlantRunStatus s);
  void AcceptRealTime(const protocol::CanFrame& frame);
  void ApplyRealTime(const protocol::CanFrame& f, const protocol::CommandMsg& c, double delay_s);
  void NoteRecord(const PeriodRecord& rec, bool fresh);
  void SuperviseAfterPeerLoss();

  const PlantNodeOptions& o_;
  bus::CanBus& bus_;
  RunRecorder& recorder_;
  uint8_t node_;
  uint64_t n_;           // periods in the run
  int64_t period_ns_;
  LockstepPlant plant_;      // the emulator and its port; lockstep also steps it
  host::ProgressLine progress_;
  Phase phase_ = Phase::kHello;
  PlantRunStatus status_ = PlantRunStatus::kRunning;
  PlantNodeStats own_{};     // what the node itself counts (the rest: port/stepper)
  uint8_t run_control_counter_ = 0;
  uint8_t status_counter_ = 0;
  int64_t waits_ = 0;        // consecutive waits without progress
  int64_t hello_began_ns_ = 0;  // first ServiceStart() [ns, CLOCK_MONOTONIC]
  // Real time
  int64_t t0_ns_ = 0;
  int64_t realtime_offset_ns_ = 0;
  int64_t last_command_ns_ = 0;
  uint32_t state_frames_ = 0;          // +1 per State sent: the E2E counter
  int64_t state_sent_ns_[protocol::kCounterModulus] = {};
  int64_t state_sampled_ns_[protocol::kCounterModulus] = {};  // its period's start [ns]
  double period_latency_s_ = 0;        // latency of the period's Command (NaN: none)
  bool fresh_command_ = false;         // real time: a bound Command arrived this period
  bool answered_in_period_ = false;    // real time: ... and it answered the newest State
  uint32_t missed_ = 0;                // real time: periods in a row without one
  uint16_t nonce_ = 0;                 // this run's RunControl nonce
  // Real time, fault stage: frames held back to arrive after their successor.
  protocol::CanFrame held_state_{};
  bool has_held_state_ = false;
  protocol::CanFrame held_command_{};
  bool has_held_command_ = false;
  std::vector<double> latencies_;      // reserved before the run
  std::vector<double> effective_;      // reserved before the run [s]
  std::vector<double> wake_latencies_;  // reserved before the run [s]
};

}  // namespace hil::plant
