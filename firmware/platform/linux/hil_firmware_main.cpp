// hil-firmware: the Linux build of the firmware. Runs the control task on a
// SocketCAN interface against hil-plant, in lockstep (the plant owns time) or
// real time (clock_nanosleep on CLOCK_MONOTONIC, TIMER_ABSTIME).
//
//   hil-firmware SCENARIO.toml [--iface vcan0] [--lockstep | --realtime] [--rt]
//                [--priority N] [--scalar double|float|fixed] [--rate HZ] [--out DIR]
//                [--start-timeout S] [--peer-timeout S] [--phase-us US]
//                [--no-overrun-safe-state] [--quiet]
//
// It reads only the controller side of the scenario ([controller],
// [reference], [run]); the plant's true values are never loaded.
// Exit codes: 0 ok, 2 bad arguments/scenario, 3 bus error, 4 peer timeout or
// protocol mismatch, 1 I/O error writing outputs.
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "common/config/scenario.hpp"
#include "common/fixed/fixed_scalar_math.hpp"
#include "firmware/app/control_task.hpp"
#include "firmware/app/loop_timing.hpp"
#include "common/host/alloc_counter.hpp"
#include "common/host/exit_codes.hpp"
#include "common/host/output_files.hpp"
#include "common/host/bus_node_cli.hpp"
#include "common/host/linux_clock.hpp"
#include "common/host/rt_setup.hpp"
#include "common/host/socketcan_bus.hpp"

namespace {

using hil::host::Json;

struct Args {
  std::string scenario, out, scalar = "double";
  hil::host::BusNodeFlags bus;
  double rate = 0;
  // Real time: first wake this long after the plant's start frame arrives.
  // The plant sends State k at its tick k; waking a little later lets State k
  // arrive first, so the command answers the newest sample (like a timer
  // phase-locked to the plant's sampling; default 0.25 ms).
  double phase_s = 250e-6;
  // Enter the safe state after k consecutive overruns (loop_timing.hpp). A
  // bench on a host that cannot keep the period (User-Mode Linux) may turn it
  // off to study the controller under jitter instead: --no-overrun-safe-state.
  bool overrun_safe_state = true;
};

void Usage() {
  std::fprintf(stderr,
               "usage: hil-firmware SCENARIO.toml [--iface vcan0] [--lockstep|--realtime] [--rt]\n"
               "                    [--priority N] [--scalar double|float|fixed] [--rate HZ]\n"
               "                    [--out DIR] [--start-timeout S] [--peer-timeout S]\n"
               "                    [--phase-us US] [--no-overrun-safe-state] [--quiet]\n");
}

bool Parse(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string f = argv[i];
    const bool has = i + 1 < argc;
    const hil::host::FlagResult shared = hil::host::ParseBusNodeFlag(argc, argv, i, a.bus);
    if (shared == hil::host::FlagResult::kBad) {
      std::fprintf(stderr, "hil-firmware: %s: missing or invalid value\n", f.c_str());
      return false;
    }
    if (shared == hil::host::FlagResult::kTaken) continue;
    if (f == "--scalar" && has) {
      a.scalar = argv[++i];
      if (a.scalar != "double" && a.scalar != "float" && a.scalar != "fixed") return false;
    } else if (f == "--rate" && has) {
      if (!hil::host::ParseNumber(argv[++i], a.rate)) return false;
    } else if (f == "--no-overrun-safe-state") {
      a.overrun_safe_state = false;
    } else if (f == "--phase-us" && has) {
      if (!hil::host::ParseNumber(argv[++i], a.phase_s, /*allow_zero=*/true)) return false;
      a.phase_s *= 1e-6;
    } else if (f == "--out" && has) {
      a.out = argv[++i];
    } else if (!f.empty() && f[0] != '-' && a.scenario.empty()) {
      a.scenario = f;
    } else {
      std::fprintf(stderr, "hil-firmware: unknown or incomplete argument '%s'\n", f.c_str());
      return false;
    }
  }
  return !a.scenario.empty();
}

// Per-step record for the host log, in a buffer reserved before the loop.
struct StepRow {
  uint32_t step;
  double u_Nm;
  double theta_hat[4];
};

class StepRecorder final : public hil::app::StepObserver {
 public:
  explicit StepRecorder(std::size_t capacity) { rows_.reserve(capacity); }
  void OnStep(uint32_t step, const hil::control::ControlLawOutput& out) override {
    if (rows_.size() == rows_.capacity()) {
      ++dropped_;
      return;
    }
    rows_.push_back({step, out.u_Nm, {out.theta_hat[0], out.theta_hat[1], out.theta_hat[2],
                                       out.theta_hat[3]}});
  }
  const std::vector<StepRow>& rows() const { return rows_; }
  uint64_t dropped() const { return dropped_; }

 private:
  std::vector<StepRow> rows_;
  uint64_t dropped_ = 0;
};

struct PeriodTrace {
  uint64_t period;
  int64_t wake_latency_ns, compute_ns, period_ns;
  uint32_t skipped;
};

using HostTiming = hil::app::LoopTiming<>;

// Sits between the task and the SocketCAN bus in real time mode and feeds the
// round-trip meter: the send time of each Command and the kernel receive time
// stamp of each State (SO_TIMESTAMPNS is CLOCK_REALTIME: shifted by an offset
// read before the loop). The send time is the loop's own `done` clock read
// right after TickRealTime() (CommitSend), so measuring adds no clock read
// (each is a system call under UML). No allocation.
class RoundTripBus final : public hil::bus::CanBus {
 public:
  RoundTripBus(hil::bus::CanBus& inner, HostTiming& timing)
      : inner_(inner), timing_(timing) {}
  void Arm(int64_t realtime_minus_monotonic_ns) {
    offset_ns_ = realtime_minus_monotonic_ns;
    armed_ = true;
  }
  // The Command sent this period (if any) left at `sent_ns`.
  void CommitSend(int64_t sent_ns) {
    if (!send_pending_) return;
    send_pending_ = false;
    meter_.OnCommandSent(sent_echo_, sent_ns);
  }

 private:
  bool DoReceive(hil::protocol::CanFrame& f) override {
    if (!inner_.Receive(f)) return false;
    if (armed_ && hil::protocol::MessageIdOf(f.id) ==
                      static_cast<uint8_t>(hil::protocol::MessageId::kState)) {
      hil::protocol::StateMsg s{};
      if (hil::protocol::Decode(f, s) == hil::protocol::DecodeStatus::kOk) {
        const int64_t rx = f.rx_timestamp_ns
                               ? static_cast<int64_t>(f.rx_timestamp_ns) - offset_ns_
                               : hil::host::MonotonicNs();
        const int64_t rt = meter_.OnStateReceived(s.counter, rx);
        if (rt >= 0) timing_.round_trip.Add(rt);
      }
    }
    return true;
  }
  bool DoSend(const hil::protocol::CanFrame& f) override {
    if (!inner_.Send(f)) return false;
    if (armed_ && hil::protocol::MessageIdOf(f.id) ==
                      static_cast<uint8_t>(hil::protocol::MessageId::kCommand)) {
      hil::protocol::CommandMsg c{};
      if (hil::protocol::Decode(f, c) == hil::protocol::DecodeStatus::kOk) {
        sent_echo_ = c.echo_counter;
        send_pending_ = true;
      }
    }
    return true;
  }
  bool DoWaitReadable(int64_t timeout_ns) override { return inner_.WaitReadable(timeout_ns); }
  hil::bus::BusStats DoStats() const override { return inner_.Stats(); }

  hil::bus::CanBus& inner_;
  HostTiming& timing_;
  hil::app::RoundTripMeter meter_{};
  int64_t offset_ns_ = 0;
  uint8_t sent_echo_ = 0;
  bool send_pending_ = false;
  bool armed_ = false;
};

Json HistogramJson(const HostTiming::Histogram& h) {
  return Json{{"count", h.count()},
              {"p50_us", h.Quantile(0.5) / 1e3},
              {"p99_us", h.Quantile(0.99) / 1e3},
              {"p999_us", h.Quantile(0.999) / 1e3},
              {"max_us", h.max() / 1e3},
              {"mean_us", h.mean() / 1e3}};
}

template <typename S>
int Run(const Args& a, const hil::config::ControllerSide& c) {
  const double rate = a.rate > 0 ? a.rate : c.run.control_rate_hz;
  const double period_s = 1.0 / rate;
  const int64_t period_ns = static_cast<int64_t>(std::llround(period_s * 1e9));

  hil::app::ControlTaskConfig tc;
  tc.law.kind = c.kind;
  tc.law.spsd = c.spsd;
  tc.law.z00 = c.z00;
  tc.law.pd = c.pd;
  tc.law.reference = c.reference;
  tc.law.period_s = period_s;
  tc.node_id = static_cast<uint8_t>(c.run.node_id);

  hil::host::SocketCanBus bus;
  const hil::bus::IdFilter filters[] = {
      hil::bus::MessageFilter(hil::protocol::MessageId::kState, c.run.node_id),
      hil::bus::MessageFilter(hil::protocol::MessageId::kRunControl, c.run.node_id)};
  hil::host::SocketCanOptions opt;
  opt.interface = a.bus.iface.c_str();
  opt.filters = filters;
  opt.filter_count = 2;
  opt.receive_buffer_bytes = 1 << 20;
  const hil::host::SocketCanError err = bus.Open(opt);
  if (!err.ok()) {
    std::fprintf(stderr, "hil-firmware: %s\n", err.what());
    return 3;
  }

  static HostTiming timing;  // 400 KB of histograms: static, not on the stack
  timing.period_target_ns = period_ns;
  RoundTripBus rt_bus(bus, timing);
  hil::app::ControlTask<S> task(tc, rt_bus);
  const std::size_t expected =
      static_cast<std::size_t>(c.run.duration_s * rate * 1.05) + 1024;  // margin for stalls
  StepRecorder recorder(expected);
  task.set_observer(&recorder);
  std::vector<PeriodTrace> trace;
  if (!a.bus.lockstep) trace.reserve(expected);

  hil::host::RtReport rt;
  if (a.bus.rt) {
    rt = hil::host::SetUpRealTime(a.bus.priority, 256 * 1024);
    if (!a.bus.quiet) {
      std::fprintf(stderr, "hil-firmware: rt: mlockall %s, SCHED_FIFO %s%s%s\n",
                   rt.memory_locked ? "ok" : "no", rt.fifo ? "ok" : "no",
                   rt.notes.empty() ? "" : " - ", rt.notes.c_str());
    }
  }

  // Wait for the plant's RunControl start.
  const int64_t t_begin = hil::host::MonotonicNs();
  while (!task.started()) {
    if (hil::host::MonotonicNs() - t_begin > static_cast<int64_t>(a.bus.start_timeout_s * 1e9)) {
      std::fprintf(stderr,
                   "hil-firmware: no RunControl start from the plant on %s (node %d) within "
                   "%.0f s: is hil-plant running?\n",
                   a.bus.iface.c_str(), c.run.node_id, a.bus.start_timeout_s);
      return 4;
    }
    task.AnnounceWaiting();
    if (bus.WaitReadable(100000000)) task.Poll();
  }
  const bool plant_lockstep = task.start_command() == hil::protocol::RunCommand::kStartLockstep;
  if (plant_lockstep != a.bus.lockstep) {
    std::fprintf(stderr, "hil-firmware: the plant runs %s but this firmware was started %s\n",
                 plant_lockstep ? "lockstep" : "real time", a.bus.lockstep ? "--lockstep" : "--realtime");
    return 4;
  }
  if (std::llabs(static_cast<long long>(task.announced_period_ns()) - period_ns) > 1) {
    std::fprintf(stderr, "hil-firmware: the plant's period is %u ns, ours %lld ns\n",
                 task.announced_period_ns(), static_cast<long long>(period_ns));
    return 4;
  }
  if (!a.bus.quiet) {
    std::fprintf(stderr, "hil-firmware: %s, %s, %.0f Hz, controller %s (%s)\n", a.bus.iface.c_str(),
                 a.bus.lockstep ? "lockstep" : "real time", rate, hil::control::ToString(c.kind),
                 a.scalar.c_str());
  }

  // ---- the loop: no allocation, no blocking call but the wait -------------
  const uint64_t allocs_before = hil::host::AllocationCount();
  const long faults_before = hil::host::PageFaults();
  int status = 0;
  uint64_t periods = 0;
  uint64_t overrun_periods = 0, skipped_periods = 0, safe_state_entries = 0;
  uint32_t longest_streak = 0;
  int64_t first_wake_ns = 0, next_wake_ns = 0, last_done_ns = 0;
  if (a.bus.lockstep) {
    // Silence is counted in empty 100 ms waits: no clock read per period.
    const int max_silent_waits = static_cast<int>(a.bus.peer_timeout_s / 0.1) + 1;
    int silent_waits = 0;
    while (!task.stop_requested()) {
      if (!bus.WaitReadable(100000000)) {
        if (++silent_waits > max_silent_waits) {
          status = 4;
          break;
        }
        continue;
      }
      silent_waits = 0;
      task.Poll();
      if (task.ServiceLockstep()) ++periods;
    }
  } else {
    const int64_t phase_ns = static_cast<int64_t>(a.phase_s * 1e9) % period_ns;
    rt_bus.Arm(hil::host::RealtimeMinusMonotonicNs());
    hil::app::PeriodScheduler sched(hil::host::MonotonicNs() + phase_ns - period_ns,
                                    period_ns);
    bool overran = false;
    int64_t last_state_ns = hil::host::MonotonicNs();
    uint64_t last_steps = 0;
    while (!task.stop_requested()) {
      const int64_t planned = sched.next_wake_ns();
      hil::host::SleepUntilNs(planned);
      const int64_t woke = hil::host::MonotonicNs();
      task.Poll();
      task.TickRealTime(overran);
      const int64_t done = hil::host::MonotonicNs();
      rt_bus.CommitSend(done);
      const int64_t p = timing.Record(planned, woke, done);
      const uint32_t skipped = sched.Finish(done);
      overran = skipped > 0;
      last_done_ns = done;
      if (a.overrun_safe_state && sched.safe_state_due()) {
        if (sched.consecutive_overruns() == hil::app::kSafeStateAfterOverruns) {
          ++safe_state_entries;
        }
        task.EnterSafeState();
      }
      if (trace.size() < trace.capacity()) {
        trace.push_back({periods, woke - planned, done - woke, p, skipped});
      }
      ++periods;
      // Peer watchdog on States received (the controller does not step
      // while in the safe state, the plant may still be talking).
      if (task.counters().states_received != last_steps) {
        last_steps = task.counters().states_received;
        last_state_ns = done;
      } else if (done - last_state_ns > static_cast<int64_t>(a.bus.peer_timeout_s * 1e9)) {
        status = 4;
        break;
      }
    }
    overrun_periods = sched.overrun_periods();
    skipped_periods = sched.total_skipped();
    longest_streak = sched.longest_overrun_streak();
    first_wake_ns = sched.first_wake_ns();
    next_wake_ns = sched.next_wake_ns();
  }
  const uint64_t loop_allocs = hil::host::AllocationCount() - allocs_before;
  const long loop_faults = hil::host::PageFaults() - faults_before;
  // --------------------------------------------------------------------------

  if (status == 4) {
    std::fprintf(stderr, "hil-firmware: no frame from the plant for %.0f s: giving up\n",
                 a.bus.peer_timeout_s);
  }
  const auto& k = task.counters();
  const hil::bus::BusStats bs = bus.Stats();
  if (!a.bus.quiet) {
    std::fprintf(stderr,
                 "hil-firmware: %" PRIu64 " steps, %" PRIu64 " commands, %" PRIu64
                 " repeats answered, %u frames rejected, %" PRIu64 " stale periods, %" PRIu64
                 " safe periods, heap allocations in loop %" PRIu64 ", page faults %ld\n",
                 k.steps, k.commands_sent, k.states_repeated, task.rejected_frames(),
                 k.stale_periods, k.safe_periods, loop_allocs, loop_faults);
    if (!a.bus.lockstep) {
      std::fprintf(stderr,
                   "hil-firmware: wake latency p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f "
                   "us; overrun periods %" PRIu64 " (skipped %" PRIu64 ")\n",
                   timing.wake_latency.Quantile(0.5) / 1e3, timing.wake_latency.Quantile(0.99) / 1e3,
                   timing.wake_latency.Quantile(0.999) / 1e3, timing.wake_latency.max() / 1e3,
                   overrun_periods, skipped_periods);
      const auto line_of = [](const char* what, const HostTiming::Histogram& h) {
        std::fprintf(stderr,
                     "hil-firmware: %s p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us "
                     "(%" PRIu64 " samples)\n",
                     what, h.Quantile(0.5) / 1e3, h.Quantile(0.99) / 1e3,
                     h.Quantile(0.999) / 1e3, h.max() / 1e3, h.count());
      };
      line_of("compute", timing.compute);
      line_of("period jitter", timing.jitter);
      line_of("round trip (command -> next state)", timing.round_trip);
    }
  }
  if (a.out.empty()) return status;

  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  std::string csv = "step,u_Nm,theta_hat1,theta_hat2,theta_hat3,theta_hat4\n";
  char line[256];
  for (const StepRow& r : recorder.rows()) {
    std::snprintf(line, sizeof line, "%u,%.9g,%.9g,%.9g,%.9g,%.9g\n", r.step, r.u_Nm,
                  r.theta_hat[0], r.theta_hat[1], r.theta_hat[2], r.theta_hat[3]);
    csv += line;
  }
  Json e2e;
  for (std::size_t i = 0; i < hil::protocol::kE2eResultCount; ++i) {
    e2e[hil::protocol::ToString(static_cast<hil::protocol::E2eResult>(i))] =
        k.state_e2e.by_result[i];
  }
  Json j{{"mode", a.bus.lockstep ? "lockstep" : "realtime"},
         {"scalar", a.scalar},
         {"control_rate_hz", rate},
         {"steps", k.steps},
         {"commands_sent", k.commands_sent},
         {"send_failures", k.send_failures},
         {"states_repeated", k.states_repeated},
         {"stale_periods", k.stale_periods},
         {"safe_periods", k.safe_periods},
         {"safe_entries", k.safe_entries},
         {"safe_exits", k.safe_exits},
         {"rejected_frames", task.rejected_frames()},
         {"frames_ignored", k.frames_ignored},
         {"state_e2e", e2e},
         {"heap_allocations_in_loop", loop_allocs},
         {"page_faults_in_loop", loop_faults},
         {"loop_periods", periods},
         {"log_rows_dropped", recorder.dropped()},
         {"rt_memory_locked", rt.memory_locked},
         {"rt_sched_fifo", rt.fifo},
         {"bus_rx", bs.rx},
         {"bus_tx", bs.tx},
         {"bus_tx_dropped_enobufs", bs.tx_dropped_enobufs},
         {"bus_rx_error_frames", bs.rx_error_frames},
         {"bus_rx_overruns", bs.rx_overruns}};
  std::string timing_csv;
  if (!a.bus.lockstep) {
    j["timing"] = Json{
        {"wake_latency", HistogramJson(timing.wake_latency)},
        {"compute", HistogramJson(timing.compute)},
        {"period", HistogramJson(timing.period)},
        {"period_jitter", HistogramJson(timing.jitter)},
        {"round_trip", HistogramJson(timing.round_trip)},
        {"period_target_us", static_cast<double>(period_ns) / 1e3},
        {"period_target_ns", period_ns},
        {"periods", periods},
        {"overrun_periods", overrun_periods},
        {"skipped_periods", skipped_periods},
        {"longest_overrun_streak", longest_streak},
        {"safe_state_after_overruns", hil::app::kSafeStateAfterOverruns},
        {"safe_state_entries", safe_state_entries},
        // Grid accounting: next_planned = first_planned + (periods + skipped)·T
        // and next_planned − T ≤ last_done < next_planned (no drift).
        {"first_planned_wake_ns", first_wake_ns},
        {"next_planned_wake_ns", next_wake_ns},
        {"last_done_ns", last_done_ns}};
    timing_csv = "period,wake_latency_ns,compute_ns,period_ns,overrun\n";
    for (const PeriodTrace& r : trace) {
      std::snprintf(line, sizeof line, "%" PRIu64 ",%" PRId64 ",%" PRId64 ",%" PRId64 ",%u\n",
                    r.period, r.wake_latency_ns, r.compute_ns, r.period_ns, r.skipped);
      timing_csv += line;
    }
  }
  std::string werr;
  bool ok = hil::host::WriteTextFile(a.out + "/firmware.csv", csv.substr(0, csv.size() - 1), &werr) &&
            hil::host::WriteJsonFile(a.out + "/firmware.json", j, &werr);
  if (ok && !timing_csv.empty()) {
    ok = hil::host::WriteTextFile(a.out + "/timing.csv",
                                   timing_csv.substr(0, timing_csv.size() - 1), &werr);
  }
  if (!ok) {
    std::fprintf(stderr, "hil-firmware: %s\n", werr.c_str());
    return 1;
  }
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (!Parse(argc, argv, a)) {
    Usage();
    return 2;
  }
  auto loaded = hil::config::LoadControllerSide(a.scenario);
  if (!loaded) {
    std::fprintf(stderr, "hil-firmware: %s\n", loaded.error.Message().c_str());
    return 2;
  }
  if (a.scalar == "float") return Run<float>(a, *loaded.value);
  if (a.scalar == "fixed") return Run<hil::fixed::ControlFixed>(a, *loaded.value);
  return Run<double>(a, *loaded.value);
}
