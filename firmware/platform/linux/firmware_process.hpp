// hil-firmware as a process: the control task (firmware/app) on a SocketCAN
// interface, in the four stages of a run, each its own function:
//   OpenBus()       the interface, its filters, real-time setup (--rt)
//   WaitForStart()  announce ourselves until the plant's RunControl start,
//                   and check that both sides agree on mode and period
//   RunLockstep() / RunRealTime()   the loop: no allocation, no blocking call
//                   but the bus wait (lockstep) or the period sleep (real time)
//   WriteRecords()  firmware.csv, firmware.json, timing.csv
// It knows only the controller side of the scenario ([controller],
// [reference], [run]); the plant's true values are never loaded.
#pragma once

#include <algorithm>
#include <cinttypes>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "common/config/law_config.hpp"
#include "common/host/alloc_counter.hpp"
#include "common/host/cli.hpp"
#include "common/host/exit_codes.hpp"
#include "common/host/linux_clock.hpp"
#include "common/host/output_files.hpp"
#include "common/host/rt_setup.hpp"
#include "common/host/scalar_kind.hpp"
#include "common/host/socketcan_bus.hpp"
#include "firmware/app/control_task.hpp"
#include "firmware/app/loop_timing.hpp"
#include "firmware/platform/linux/round_trip_bus.hpp"
#include "firmware/platform/linux/step_recorder.hpp"

namespace hil::firmware {

using host::ExitCode;

// While waiting (for the start, or for frames in lockstep) the process
// wakes this often [ns]; silence is counted in such waits, so the lockstep
// loop reads no clock.
inline constexpr int64_t kWaitSliceNs = 100'000'000;
inline constexpr double kWaitSliceS = 1e-9 * static_cast<double>(kWaitSliceNs);
// Kernel receive buffer [bytes]: a VM stall must not overflow it.
inline constexpr int kReceiveBufferBytes = 1 << 20;
// Stack prefaulted and locked with --rt [bytes].
inline constexpr std::size_t kRtStackBytes = 256 * 1024;
// Records reserved beyond the scenario's periods (VM stalls, re-sends).
inline constexpr double kRecordMargin = 1.05;
inline constexpr std::size_t kRecordSlack = 1024;
// firmware.csv's queue to its writer thread: a second of steps (at least
// 4096, at most 2^18 rows) rides out a stalled writer.
inline constexpr double kRecordQueueS = 1.0;
// Event-triggered: one period in this many reads the clock after its send.
inline constexpr uint64_t kClockSampleEvery = 16;
// The files hil-firmware writes in --out (a reused --out is cleared of them).
inline const std::vector<std::string>& FirmwareFiles() {
  static const std::vector<std::string> files = {"firmware.csv", "firmware.json", "timing.csv"};
  return files;
}

// SIGINT/SIGTERM: the loop ends at its next period, the records are written
// complete, and the exit code is 130 (ExitCode::kInterrupted).
inline volatile std::sig_atomic_t g_stop_signal = 0;
inline void OnStopSignal(int) { g_stop_signal = 1; }

// What starts a real-time period: the State's arrival (event-triggered, the
// default on Linux: the firmware blocks on the bus and answers each fresh
// State at once) or the firmware's own timer (an MCU sampling its sensors).
enum class Trigger { kState, kTimer };

struct FirmwareOptions {
  std::string scenario, out;
  host::BusNodeFlags bus;
  host::ScalarKind scalar = host::ScalarKind::kDouble;
  double rate_hz = 0;  // 0: the scenario's
  // Real time: first wake this long after the plant's start frame arrives.
  // The plant sends State k at its tick k; waking a little later lets State k
  // arrive first, so the command answers the newest sample [s].
  double phase_s = 250e-6;
  // Enter the safe state after k consecutive overruns (loop_timing.hpp). A
  // bench on a host that cannot keep the period (User-Mode Linux) may turn it
  // off to study the controller under jitter instead.
  bool overrun_safe_state = true;
  Trigger trigger = Trigger::kState;
  // Real time: a run with more than this share of its periods in the safe
  // state did not run the controller it reports: it exits 5 (kRunFailed).
  double max_safe_share = 0.25;
};

// What the loop did, for the summary and the records.
struct LoopReport {
  ExitCode status = ExitCode::kOk;
  uint64_t periods = 0;
  uint64_t overrun_periods = 0, skipped_periods = 0, safe_state_entries = 0;
  uint32_t longest_streak = 0;
  int64_t first_wake_ns = 0, next_wake_ns = 0, last_done_ns = 0;
  uint64_t allocations = 0;  // heap allocations inside the loop
  long page_faults = 0;      // page faults inside the loop
  uint64_t stale_waits = 0;  // event-triggered: waits of 1.5 T that ended without a State
  int64_t latency_estimate_ns = 0;  // event-triggered: the last L the compensation used
  uint64_t clock_samples = 0;       // event-triggered: periods whose State -> Command was timed
  uint64_t late_in_samples = 0;     // ... of which answered after the next State was due
  uint64_t system_calls = 0;  // on the socket, inside the loop
};

struct PeriodTrace {
  uint64_t period;
  int64_t wake_latency_ns, compute_ns, period_ns;
  uint32_t skipped;
  bool safe;  // event-triggered: the task was in its safe state after this period
};

[[nodiscard]] inline host::Json HistogramJson(const HostTiming::Histogram& h) {
  return host::Json{{"count", h.count()},
                    {"p50_us", h.Quantile(0.5) / 1e3},
                    {"p99_us", h.Quantile(0.99) / 1e3},
                    {"p999_us", h.Quantile(0.999) / 1e3},
                    {"max_us", h.max() / 1e3},
                    {"mean_us", h.mean() / 1e3}};
}

template <typename S>
class FirmwareProcess {
 public:
  FirmwareProcess(const FirmwareOptions& o, const config::ControllerSide& c)
      : o_(o),
        c_(c),
        rate_hz_(o.rate_hz > 0 ? o.rate_hz : c.run.control_rate_hz),
        period_ns_(std::llround(1e9 / rate_hz_)),
        rt_bus_(bus_, Timing()),
        task_(TaskConfig(c, rate_hz_, o.bus.lockstep), rt_bus_),
        recorder_(static_cast<std::size_t>(
            std::min(std::max(rate_hz_ * kRecordQueueS, 4096.0), static_cast<double>(1 << 18)))) {
    task_.set_observer(&recorder_);
    Timing().period_target_ns = period_ns_;
    if (!o.bus.lockstep) {
      trace_.reserve(static_cast<std::size_t>(c.run.duration_s * rate_hz_ * kRecordMargin) +
                     kRecordSlack);
    }
  }

  [[nodiscard]] ExitCode Run() {
    if (const ExitCode e = OpenBus(); e != ExitCode::kOk) return e;
    std::signal(SIGINT, OnStopSignal);
    std::signal(SIGTERM, OnStopSignal);
    if (const ExitCode e = StartRecords(); e != ExitCode::kOk) return e;
    if (const ExitCode e = WaitForStart(); e != ExitCode::kOk) {
      std::string ignored;
      (void)recorder_.Finish(&ignored);
      return e;
    }
    LoopReport r;
    const uint64_t allocs_before = host::AllocationCount();
    const long faults_before = host::PageFaults();
    const uint64_t calls_before = bus_.system_calls();
    if (o_.bus.lockstep) {
      RunLockstep(r);
    } else if (o_.trigger == Trigger::kState) {
      RunEventTriggered(r);
    } else {
      RunRealTime(r);
    }
    r.system_calls = bus_.system_calls() - calls_before;
    r.allocations = host::AllocationCount() - allocs_before;
    r.page_faults = host::PageFaults() - faults_before;
    if (g_stop_signal && r.status == ExitCode::kOk) r.status = ExitCode::kInterrupted;
    PrintSummary(r);
    const ExitCode w = o_.out.empty() ? ExitCode::kOk : WriteRecords(r);
    if (w != ExitCode::kOk) return w;
    return r.status != ExitCode::kOk ? r.status : Verdict(r);
  }

 private:
  static HostTiming& Timing() {
    static HostTiming timing;  // 400 KB of histograms: static, not on the stack
    return timing;
  }

  static app::ControlTaskConfig TaskConfig(const config::ControllerSide& c, double rate_hz,
                                           bool lockstep) {
    app::ControlTaskConfig tc;
    tc.law = config::LawConfigFor(c, 1.0 / rate_hz);
    tc.node_id = static_cast<uint8_t>(c.run.node_id);
    tc.max_counter_gap = static_cast<uint8_t>(c.e2e.max_counter_gap);
    // Only the start of this setup starts the task (a forged or stray
    // RunControl frame with a valid CRC does not, nor a plant of another
    // mode or rate: that one is reported when no start came).
    tc.expected_start =
        lockstep ? protocol::RunCommand::kStartLockstep : protocol::RunCommand::kStartRealTime;
    tc.expected_period_ns = static_cast<uint32_t>(std::llround(1e9 / rate_hz));
    return tc;
  }

  void Say(const char* fmt, ...) const __attribute__((format(printf, 2, 3))) {
    if (o_.bus.quiet) return;
    va_list args;
    va_start(args, fmt);
    std::fputs("hil-firmware: ", stderr);
    std::vfprintf(stderr, fmt, args);
    va_end(args);
  }

  // A reused --out is cleared of the files this run writes; firmware.csv
  // streams from the start.
  ExitCode StartRecords() {
    if (o_.out.empty()) return ExitCode::kOk;
    std::string err;
    if (!host::MakeDirectory(o_.out, &err) || !host::ClearOutputs(o_.out, FirmwareFiles(), &err) ||
        !recorder_.Start(o_.out + "/firmware.csv", &err)) {
      std::fprintf(stderr, "hil-firmware: %s\n", err.c_str());
      return ExitCode::kIoError;
    }
    return ExitCode::kOk;
  }

  // A run that ran to its end may still not have done what it reports: its
  // record lost rows, or (real time) the controller sat in the safe state
  // for more than max_safe_share of the periods. Both exit 5 with figures.
  [[nodiscard]] ExitCode Verdict(const LoopReport& r) const {
    if (recorder_.dropped() > 0) {
      std::fprintf(stderr,
                   "hil-firmware: firmware.csv is incomplete: %" PRIu64 " of %" PRIu64
                   " rows dropped (queue full)\n",
                   recorder_.dropped(), recorder_.dropped() + recorder_.rows());
      return ExitCode::kRunFailed;
    }
    const uint64_t safe = task_.counters().safe_periods;
    if (!o_.bus.lockstep && r.periods > 0 &&
        static_cast<double>(safe) > o_.max_safe_share * static_cast<double>(r.periods)) {
      std::fprintf(stderr,
                   "hil-firmware: %" PRIu64 " of %" PRIu64 " periods (%.1f %%) in the safe state, "
                   "more than the %.1f %% allowed (--max-safe-share): the run failed\n",
                   safe, r.periods, 100.0 * static_cast<double>(safe) / static_cast<double>(r.periods),
                   100.0 * o_.max_safe_share);
      return ExitCode::kRunFailed;
    }
    return ExitCode::kOk;
  }

  ExitCode OpenBus() {
    const bus::IdFilter filters[] = {
        bus::MessageFilter(protocol::MessageId::kState, c_.run.node_id),
        bus::MessageFilter(protocol::MessageId::kRunControl, c_.run.node_id)};
    host::SocketCanOptions opt;
    opt.interface = o_.bus.iface.c_str();
    opt.filters = filters;
    opt.filter_count = 2;
    opt.receive_buffer_bytes = kReceiveBufferBytes;
    const host::SocketCanError err = bus_.Open(opt);
    if (!err.ok()) {
      std::fprintf(stderr, "hil-firmware: %s\n", err.what());
      return ExitCode::kBusError;
    }
    if (o_.bus.rt) {
      rt_ = host::SetUpRealTime(o_.bus.priority, kRtStackBytes);
      Say("rt: mlockall %s, SCHED_FIFO %s%s%s\n", rt_.memory_locked ? "ok" : "no",
          rt_.fifo ? "ok" : "no", rt_.notes.empty() ? "" : " - ", rt_.notes.c_str());
    }
    return ExitCode::kOk;
  }

  ExitCode WaitForStart() {
    const int64_t began = host::MonotonicNs();
    while (!task_.started()) {
      if (g_stop_signal) return ExitCode::kInterrupted;
      if (host::MonotonicNs() - began > static_cast<int64_t>(o_.bus.start_timeout_s * 1e9)) {
        std::fprintf(stderr,
                     "hil-firmware: no RunControl start from the plant on %s (node %d) within "
                     "%.0f s: is hil-plant running?\n",
                     o_.bus.iface.c_str(), c_.run.node_id, o_.bus.start_timeout_s);
        if (task_.counters().starts_refused > 0) {
          const protocol::RunControlMsg& rc = task_.refused_start();
          std::fprintf(stderr,
                       "hil-firmware: %" PRIu64 " other RunControl frame(s) refused; the last: "
                       "command %u, period %u ns (this firmware: %s, %lld ns)\n",
                       task_.counters().starts_refused, static_cast<unsigned>(rc.command),
                       rc.period_ns, o_.bus.lockstep ? "lockstep" : "real time",
                       static_cast<long long>(period_ns_));
        }
        return ExitCode::kPeerTimeout;
      }
      task_.AnnounceWaiting();
      if (bus_.WaitReadable(kWaitSliceNs)) task_.Poll();
    }
    const bool plant_lockstep = task_.start_command() == protocol::RunCommand::kStartLockstep;
    if (plant_lockstep != o_.bus.lockstep) {
      std::fprintf(stderr, "hil-firmware: the plant runs %s but this firmware was started %s\n",
                   plant_lockstep ? "lockstep" : "real time",
                   o_.bus.lockstep ? "--lockstep" : "--realtime");
      return ExitCode::kPeerTimeout;
    }
    if (std::llabs(static_cast<long long>(task_.announced_period_ns()) - period_ns_) > 1) {
      std::fprintf(stderr, "hil-firmware: the plant's period is %u ns, ours %lld ns\n",
                   task_.announced_period_ns(), static_cast<long long>(period_ns_));
      return ExitCode::kPeerTimeout;
    }
    Say("%s, %s, %.0f Hz, controller %s (%s)\n", o_.bus.iface.c_str(),
        o_.bus.lockstep ? "lockstep" : "real time", rate_hz_, control::ToString(c_.kind),
        host::ToString(o_.scalar));
    return ExitCode::kOk;
  }

  // The plant owns time: one step per new State. Silence is counted in
  // empty waits of kWaitSliceNs: no clock read per period. A flood (any id)
  // keeps the bus readable, so waits may never end empty: wake-ups that
  // serve no period read the clock, and peer_timeout_s of them without a
  // period is the same peer timeout.
  void RunLockstep(LoopReport& r) {
    const int max_silent_waits = static_cast<int>(o_.bus.peer_timeout_s / kWaitSliceS) + 1;
    const auto peer_timeout_ns = static_cast<int64_t>(o_.bus.peer_timeout_s * 1e9);
    int silent_waits = 0;
    int64_t stall_began_ns = -1;  // first wake-up without a period since the last one
    while (!task_.stop_requested() && !g_stop_signal) {
      if (!bus_.WaitReadable(kWaitSliceNs)) {
        if (++silent_waits > max_silent_waits) {
          r.status = ExitCode::kPeerTimeout;
          return;
        }
        continue;
      }
      silent_waits = 0;
      task_.Poll();
      if (task_.e2e_fault()) {
        // Two different States under one counter: not the run the plant
        // runs (a forged or stray State got through). Stop, never exit 0.
        std::fprintf(stderr,
                     "hil-firmware: E2E error: conflicting States under one counter (%" PRIu64
                     " conflicts, %u frames rejected): the run is not what the plant runs\n",
                     task_.counters().state_conflicts, task_.rejected_frames());
        r.status = ExitCode::kPeerTimeout;
        return;
      }
      if (task_.ServiceLockstep()) {
        ++r.periods;
        stall_began_ns = -1;
      } else {
        const int64_t now_ns = host::MonotonicNs();
        if (stall_began_ns < 0) {
          stall_began_ns = now_ns;
        } else if (now_ns - stall_began_ns > peer_timeout_ns) {
          r.status = ExitCode::kPeerTimeout;
          return;
        }
      }
    }
  }

  // Both on their own clocks: clock_nanosleep to each period's planned wake,
  // phase-shifted after the plant's tick; skip policy and k-overrun safe
  // state from PeriodScheduler (loop_timing.hpp).
  void RunRealTime(LoopReport& r) {
    HostTiming& timing = Timing();
    const int64_t phase_ns = static_cast<int64_t>(o_.phase_s * 1e9) % period_ns_;
    rt_bus_.Arm(host::RealtimeMinusMonotonicNs());
    app::PeriodScheduler sched(host::MonotonicNs() + phase_ns - period_ns_, period_ns_);
    bool overran = false;
    int64_t last_state_ns = host::MonotonicNs();
    uint64_t last_states = 0;
    while (!task_.stop_requested() && !g_stop_signal) {
      const int64_t planned = sched.next_wake_ns();
      host::SleepUntilNs(planned);
      const int64_t woke = host::MonotonicNs();
      task_.Poll();
      task_.TickRealTime(overran);
      const int64_t done = host::MonotonicNs();
      rt_bus_.CommitSend(done);
      const int64_t p = timing.Record(planned, woke, done);
      const uint32_t skipped = sched.Finish(done);
      overran = skipped > 0;
      r.last_done_ns = done;
      if (o_.overrun_safe_state && sched.safe_state_due()) {
        if (sched.consecutive_overruns() == app::kSafeStateAfterOverruns) ++r.safe_state_entries;
        task_.EnterSafeState();
      }
      if (trace_.size() < trace_.capacity()) {
        trace_.push_back({r.periods, woke - planned, done - woke, p, skipped, task_.safe()});
      }
      ++r.periods;
      // Peer watchdog on States received (the controller does not step
      // while in the safe state; the plant may still be talking).
      if (task_.counters().states_received != last_states) {
        last_states = task_.counters().states_received;
        last_state_ns = done;
      } else if (done - last_state_ns > static_cast<int64_t>(o_.bus.peer_timeout_s * 1e9)) {
        r.status = ExitCode::kPeerTimeout;
        break;
      }
    }
    r.overrun_periods = sched.overrun_periods();
    r.skipped_periods = sched.total_skipped();
    r.longest_streak = sched.longest_overrun_streak();
    r.first_wake_ns = sched.first_wake_ns();
    r.next_wake_ns = sched.next_wake_ns();
  }

  // Event-triggered real time: block on the bus; each fresh State is served
  // at once (ServeState) and its Command sent. Per period: one blocking
  // recvmmsg (it also reads any backlog) and one send; a clock read (a system
  // call under UML) only in one period of kClockSampleEvery, after the send,
  // to time State -> Command for the statistics and the measured latency.
  // The sample period of a State is (its kernel receive stamp − the start
  // frame's) / T, so the reference follows the plant's clock. Deadline: the
  // Command is out before the next State is due. The plant times every
  // Command against its State (metrics.json: states_unanswered_in_period,
  // the overrun count the gates use); here, States skipped in a backlog are
  // counted exactly and late answers in the sampled periods. Overruns are
  // never a reason for the safe state: that is for a blind controller, no
  // fresh State for stale_limit waits of 1.5 T (ControlTask).
  void RunEventTriggered(LoopReport& r) {
    HostTiming& timing = Timing();
    rt_bus_.Arm(host::RealtimeMinusMonotonicNs());
    const int64_t t0 = rt_bus_.start_rx_ns() ? rt_bus_.start_rx_ns() : host::MonotonicNs();
    const int64_t wait_ns = period_ns_ + period_ns_ / 2;
    // Peer timeout on the clock, read only on an empty wait (never in the steady state):
    // a count of waits would stretch with every late wake-up of a loaded host.
    const auto peer_timeout_ns = static_cast<int64_t>(o_.bus.peer_timeout_s * 1e9);
    const bool measured = c_.compensation == control::LatencyCompensation::kMeasured;
    // State -> Command time is sampled: one clock read every kClockSampleEvery
    // periods (each read is a system call under UML; the steady state makes
    // only the wait and the send). Its running median moves in bigger steps to
    // adapt as fast per second as a per-period one would.
    app::RunningMedian compute_median(0, 4000);
    int64_t prev_rx = -1;
    uint64_t last_states = task_.counters().states_received;
    while (!task_.stop_requested() && !g_stop_signal) {
      if (!bus_.WaitReadable(wait_ns)) {
        if (host::MonotonicNs() - (prev_rx >= 0 ? prev_rx : t0) > peer_timeout_ns) {
          r.status = ExitCode::kPeerTimeout;
          break;
        }
        ++r.stale_waits;
        task_.TickRealTime(false);  // held command, flagged stale; safe after stale_limit
        continue;
      }
      task_.Poll();
      const uint64_t states = task_.counters().states_received;
      if (states == last_states) continue;  // RunControl, repeat
      // A backlog (this process was not scheduled while the plant went on):
      // the wait read it whole and the task serves the newest State; the
      // older ones were never answered before the next was due (overruns).
      const uint64_t skipped = states - last_states - 1;
      r.skipped_periods += skipped;
      r.overrun_periods += skipped;
      last_states = states;
      const int64_t rx = rt_bus_.last_state_rx_ns();
      // The sample period: the window of its receive stamp. Not forced above the previous
      // one: a State whose send was delayed into the next window takes that window's index
      // (one period off, once) and the next State, in the same window, repeats it rather
      // than pushing every later index one period ahead.
      const int64_t k = (rx - t0) / period_ns_;
      const int64_t sampled = t0 + k * period_ns_;  // <= rx
      if (measured) {
        r.latency_estimate_ns = rx - sampled + compute_median.median_ns();
        task_.SetLatencyEstimate(1e-9 * static_cast<double>(r.latency_estimate_ns));
      }
      task_.ServeState(static_cast<uint32_t>(k));
      const int64_t p = timing.RecordArrival(sampled, rx);
      int64_t served_ns = -1;  // State -> Command [ns]; -1: not sampled this period
      if (r.periods % kClockSampleEvery == 0) {
        const int64_t done = host::MonotonicNs();
        rt_bus_.CommitSend(done);
        served_ns = done - rx;
        compute_median.Add(served_ns);
        timing.compute.Add(served_ns);
        ++r.clock_samples;
        // Sampled: answered after the next State was due (the plant counts every period).
        if (done >= rx + period_ns_) ++r.late_in_samples;
      }
      if (trace_.size() < trace_.capacity()) {
        trace_.push_back({static_cast<uint64_t>(k), rx - sampled, served_ns,
                          prev_rx >= 0 ? rx - prev_rx : p, skipped > 0 ? 1u : 0u, task_.safe()});
      }
      prev_rx = rx;
      ++r.periods;
    }
    r.safe_state_entries = task_.counters().safe_entries;
    r.first_wake_ns = t0;
  }

  void PrintSummary(const LoopReport& r) const {
    if (r.status == ExitCode::kPeerTimeout) {
      std::fprintf(stderr, "hil-firmware: no frame from the plant for %.0f s: giving up\n",
                   o_.bus.peer_timeout_s);
    }
    const app::TaskCounters& k = task_.counters();
    Say("%" PRIu64 " steps, %" PRIu64 " commands, %" PRIu64 " repeats answered, %u frames "
        "rejected, %" PRIu64 " stale periods, %" PRIu64 " safe periods, heap allocations in "
        "loop %" PRIu64 ", page faults %ld\n",
        k.steps, k.commands_sent, k.states_repeated, task_.rejected_frames(), k.stale_periods,
        k.safe_periods, r.allocations, r.page_faults);
    if (o_.bus.lockstep) return;
    const HostTiming& t = Timing();
    if (o_.trigger == Trigger::kState) {
      Say("event-triggered: %" PRIu64 " States served, %" PRIu64 " overrun periods (%" PRIu64
          " States skipped in a backlog), %" PRIu64 " stale waits, %" PRIu64
          " safe-state entries, %.2f socket calls per period\n",
          r.periods, r.overrun_periods, r.skipped_periods, r.stale_waits, r.safe_state_entries,
          r.periods ? static_cast<double>(r.system_calls) / static_cast<double>(r.periods) : 0.0);
      const auto line = [this](const char* what, const HostTiming::Histogram& h) {
        Say("%s p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us\n", what,
            h.Quantile(0.5) / 1e3, h.Quantile(0.99) / 1e3, h.Quantile(0.999) / 1e3,
            h.max() / 1e3);
      };
      line("state -> command", t.compute);
      line("sample age at receipt", t.wake_latency);
      return;
    }
    Say("wake latency p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us; overrun periods "
        "%" PRIu64 " (skipped %" PRIu64 ")\n",
        t.wake_latency.Quantile(0.5) / 1e3, t.wake_latency.Quantile(0.99) / 1e3,
        t.wake_latency.Quantile(0.999) / 1e3, t.wake_latency.max() / 1e3, r.overrun_periods,
        r.skipped_periods);
    const auto line_of = [this](const char* what, const HostTiming::Histogram& h) {
      Say("%s p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us (%" PRIu64 " samples)\n", what,
          h.Quantile(0.5) / 1e3, h.Quantile(0.99) / 1e3, h.Quantile(0.999) / 1e3, h.max() / 1e3,
          h.count());
    };
    line_of("compute", t.compute);
    line_of("period jitter", t.jitter);
    line_of("round trip (command -> next state)", t.round_trip);
  }

  [[nodiscard]] static host::Json E2eJson(const protocol::E2eCounters& c) {
    host::Json j;
    for (std::size_t i = 0; i < protocol::kE2eResultCount; ++i) {
      j[protocol::ToString(static_cast<protocol::E2eResult>(i))] = c.by_result[i];
    }
    j["lost_frames"] = c.lost_frames;
    return j;
  }

  [[nodiscard]] host::Json FirmwareJson(const LoopReport& r) const {
    const app::TaskCounters& k = task_.counters();
    const bus::BusStats bs = bus_.Stats();
    host::Json e2e;
    for (std::size_t i = 0; i < protocol::kE2eResultCount; ++i) {
      e2e[protocol::ToString(static_cast<protocol::E2eResult>(i))] = k.state_e2e.by_result[i];
    }
    host::Json j{{"mode", o_.bus.lockstep ? "lockstep" : "realtime"},
                 {"scalar", host::ToString(o_.scalar)},
                 {"control_rate_hz", rate_hz_},
                 {"steps", k.steps},
                 {"commands_sent", k.commands_sent},
                 {"send_failures", k.send_failures},
                 {"states_repeated", k.states_repeated},
                 {"stale_periods", k.stale_periods},
                 {"safe_periods", k.safe_periods},
                 {"safe_entries", k.safe_entries},
                 {"safe_exits", k.safe_exits},
                 {"rejected_frames", task_.rejected_frames()},
                 {"rejected_by_controller", k.rejected_by_controller},
                 {"readings_unavailable", k.readings_unavailable},
                 {"frames_ignored", k.frames_ignored},
                 {"state_e2e", e2e},
                 {"run_control_e2e", E2eJson(k.control_e2e)},
                 {"state_conflicts", k.state_conflicts},
                 {"run_control_unbound", k.stops_unbound},
                 {"run_control_refused_before_start", k.starts_refused},
                 {"run_nonce", task_.run_nonce()},
                 {"e2e_fault", task_.e2e_fault()},
                 {"heap_allocations_in_loop", r.allocations},
                 {"page_faults_in_loop", r.page_faults},
                 {"loop_periods", r.periods},
                 {"run_status", r.status == ExitCode::kOk            ? "completed"
                                : r.status == ExitCode::kInterrupted ? "interrupted"
                                                                     : "peer_timeout"},
                 {"log_rows", recorder_.rows()},
                 {"log_rows_dropped", recorder_.dropped()},
                 {"record_complete", recorder_.dropped() == 0},
                 {"max_safe_share", o_.max_safe_share},
                 {"rt_memory_locked", rt_.memory_locked},
                 {"rt_sched_fifo", rt_.fifo},
                 {"bus_system_calls_in_loop", r.system_calls},
                 {"latency_compensation", control::ToString(c_.compensation)},
                 {"latency_compensation_s", c_.compensation_latency_s}};
    host::AddBusStats(j, bs, "bus_");
    if (o_.bus.lockstep) return j;
    const HostTiming& t = Timing();
    if (o_.trigger == Trigger::kState) {
      j["trigger"] = "state";
      j["timing"] = host::Json{
          {"state_to_command", HistogramJson(t.compute)},
          {"sample_age_at_receipt", HistogramJson(t.wake_latency)},
          {"state_interval", HistogramJson(t.period)},
          {"round_trip", HistogramJson(t.round_trip)},
          {"period_target_ns", period_ns_},
          // The start frame's receive time: sample window k is [origin + kT, origin + (k+1)T).
          {"sample_grid_origin_ns", r.first_wake_ns},
          {"periods", r.periods},
          {"overrun_periods", r.overrun_periods},
          // States read in one backlog behind a newer one: never served (overruns too).
          {"skipped_states", r.skipped_periods},
          // State -> Command timed in one period of kClockSampleEvery (no clock read in
          // the others); the plant's metrics.json times every Command.
          {"clock_sampled_periods", r.clock_samples},
          {"late_in_clock_samples", r.late_in_samples},
          {"stale_waits", r.stale_waits},
          {"safe_state_entries", r.safe_state_entries},
          {"latency_estimate_us", 1e-3 * static_cast<double>(r.latency_estimate_ns)},
          {"system_calls_per_period",
           r.periods ? static_cast<double>(r.system_calls) / static_cast<double>(r.periods) : 0.0}};
      return j;
    }
    j["trigger"] = "timer";
    j["timing"] = host::Json{
        {"wake_latency", HistogramJson(t.wake_latency)},
        {"compute", HistogramJson(t.compute)},
        {"period", HistogramJson(t.period)},
        {"period_jitter", HistogramJson(t.jitter)},
        {"round_trip", HistogramJson(t.round_trip)},
        {"period_target_us", static_cast<double>(period_ns_) / 1e3},
        {"period_target_ns", period_ns_},
        {"periods", r.periods},
        {"overrun_periods", r.overrun_periods},
        {"skipped_periods", r.skipped_periods},
        {"longest_overrun_streak", r.longest_streak},
        {"safe_state_after_overruns", app::kSafeStateAfterOverruns},
        {"safe_state_entries", r.safe_state_entries},
        // Grid accounting: next_planned = first_planned + (periods + skipped)·T
        // and next_planned − T ≤ last_done < next_planned (no drift).
        {"first_planned_wake_ns", r.first_wake_ns},
        {"next_planned_wake_ns", r.next_wake_ns},
        {"last_done_ns", r.last_done_ns}};
    return j;
  }

  [[nodiscard]] ExitCode WriteRecords(const LoopReport& r) {
    std::string err;
    char line[256];
    bool ok = recorder_.Finish(&err) &&
              host::WriteJsonFile(o_.out + "/firmware.json", FirmwareJson(r), &err);
    if (ok && !o_.bus.lockstep) {
      // Event-triggered: the sample's period, its age when received, State →
      // Command (-1: not timed in this period), the interval since the
      // previous State, overrun (1: older States were skipped for this one).
      std::string timing_csv = o_.trigger == Trigger::kState
                                   ? "period,sample_age_ns,state_to_command_ns,state_interval_ns,"
                                     "overrun,safe"
                                   : "period,wake_latency_ns,compute_ns,period_ns,overrun,safe";
      for (const PeriodTrace& t : trace_) {
        std::snprintf(line, sizeof line, "\n%" PRIu64 ",%" PRId64 ",%" PRId64 ",%" PRId64 ",%u,%d",
                      t.period, t.wake_latency_ns, t.compute_ns, t.period_ns, t.skipped,
                      t.safe ? 1 : 0);
        timing_csv += line;
      }
      ok = host::WriteTextFile(o_.out + "/timing.csv", timing_csv, &err);
    }
    if (!ok) {
      std::fprintf(stderr, "hil-firmware: %s\n", err.c_str());
      return ExitCode::kIoError;
    }
    return ExitCode::kOk;
  }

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

}  // namespace hil::firmware
