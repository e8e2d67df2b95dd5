#include "firmware/platform/linux/firmware_process.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/config/law_config.hpp"
#include "common/host/alloc_counter.hpp"
#include "common/host/linux_clock.hpp"
#include "common/host/output_files.hpp"
#include "common/host/stop_signal.hpp"
#include "firmware/platform/linux/firmware_loops.hpp"
#include "firmware/platform/linux/firmware_records.hpp"

namespace hil::firmware {
namespace {

app::ControlTaskConfig TaskConfig(const config::ControllerSide& c, double rate_hz, bool lockstep) {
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

}  // namespace

template <typename S>
FirmwareProcess<S>::FirmwareProcess(const FirmwareOptions& o, const config::ControllerSide& c)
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

template <typename S>
ExitCode FirmwareProcess<S>::Run() {
  if (const ExitCode e = OpenBus(); e != ExitCode::kOk) return e;
  host::InstallStopSignal();
  if (const ExitCode e = StartRecords(); e != ExitCode::kOk) return e;
  if (const ExitCode e = WaitForStart(); e != ExitCode::kOk) {
    (void)recorder_.Finish();
    return e;
  }
  LoopReport r;
  RunLoop(r);
  return Stop(r);
}

template <typename S>
HostTiming& FirmwareProcess<S>::Timing() {
  static HostTiming timing;  // 400 KB of histograms: static, not on the stack
  return timing;
}

template <typename S>
void FirmwareProcess<S>::Say(const char* fmt, ...) const {
  if (o_.bus.quiet) return;
  va_list args;
  va_start(args, fmt);
  std::fputs("hil-firmware: ", stderr);
  std::vfprintf(stderr, fmt, args);
  va_end(args);
}

template <typename S>
ExitCode FirmwareProcess<S>::OpenBus() {
  const bus::IdFilter filters[] = {
      bus::MessageFilter(protocol::MessageId::kState, c_.run.node_id),
      bus::MessageFilter(protocol::MessageId::kRunControl, c_.run.node_id)};
  host::SocketCanOptions opt;
  opt.interface = o_.bus.iface.c_str();
  opt.filters = filters;
  opt.filter_count = 2;
  opt.receive_buffer_bytes = kReceiveBufferBytes;
  if (const host::Status opened = bus_.Open(opt); !opened) {
    std::fprintf(stderr, "hil-firmware: %s\n", opened.Message().c_str());
    return ExitCode::kBusError;
  }
  if (o_.bus.rt) {
    rt_ = host::SetUpRealTime(o_.bus.priority, kRtStackBytes);
    Say("rt: mlockall %s, SCHED_FIFO %s%s%s\n", rt_.memory_locked ? "ok" : "no",
        rt_.fifo ? "ok" : "no", rt_.notes.empty() ? "" : " - ", rt_.notes.c_str());
  }
  return ExitCode::kOk;
}

// A reused --out is cleared of the files this run writes; firmware.csv
// streams from the start.
template <typename S>
ExitCode FirmwareProcess<S>::StartRecords() {
  if (o_.out.empty()) return ExitCode::kOk;
  host::Status s = host::MakeDirectory(o_.out);
  if (s) s = host::ClearOutputs(o_.out, FirmwareFiles());
  if (s) s = recorder_.Start(o_.out + "/firmware.csv");
  if (!s) {
    std::fprintf(stderr, "hil-firmware: %s\n", s.Message().c_str());
    return ExitCode::kIoError;
  }
  return ExitCode::kOk;
}

template <typename S>
ExitCode FirmwareProcess<S>::WaitForStart() {
  const int64_t began = host::MonotonicNs();
  while (!task_.started()) {
    if (host::StopSignalled()) return ExitCode::kInterrupted;
    if (host::MonotonicNs() - began > static_cast<int64_t>(o_.bus.start_timeout_s * 1e9)) {
      std::fprintf(stderr,
                   "hil-firmware: no RunControl start from the plant on %s (node %d) within "
                   "%.0f s: is hil-plant running?\n",
                   o_.bus.iface.c_str(), c_.run.node_id, o_.bus.start_timeout_s);
      if (task_.counters().starts_refused > 0) {
        const protocol::RunControlMsg& rc = task_.refused_start();
        std::fprintf(stderr,
                     "hil-firmware: %" PRIu64
                     " other RunControl frame(s) refused; the last: "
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

// The loop of the mode, and what it cost: heap allocations, page faults and
// socket system calls between its first and its last period.
template <typename S>
void FirmwareProcess<S>::RunLoop(LoopReport& r) {
  const LoopParts<S> parts{o_, c_, period_ns_, bus_, rt_bus_, task_, Timing(), trace_};
  const uint64_t allocs_before = host::AllocationCount();
  const long faults_before = host::PageFaults();
  const uint64_t calls_before = bus_.system_calls();
  if (!o_.bus.lockstep && o_.extra_latency_s > 0 &&
      c_.compensation != control::LatencyCompensation::kOff) {
    // A known delay after the bus (--extra-latency): in the compensation's L from the start.
    task_.SetLatencyEstimate(c_.compensation_latency_s + o_.extra_latency_s);
  }
  if (o_.bus.lockstep) {
    RunLoops<S>::Lockstep(parts, r);
  } else if (o_.trigger == Trigger::kState) {
    RunLoops<S>::EventTriggered(parts, r);
  } else {
    RunLoops<S>::RealTime(parts, r);
  }
  r.system_calls = bus_.system_calls() - calls_before;
  r.allocations = host::AllocationCount() - allocs_before;
  r.page_faults = host::PageFaults() - faults_before;
  if (host::StopSignalled() && r.status == ExitCode::kOk) r.status = ExitCode::kInterrupted;
}

// After the loop: the summary, the records (with --out), the exit code.
template <typename S>
ExitCode FirmwareProcess<S>::Stop(const LoopReport& r) {
  PrintSummary(r);
  const ExitCode w = o_.out.empty() ? ExitCode::kOk : WriteRecords(r);
  if (w != ExitCode::kOk) return w;
  return r.status != ExitCode::kOk ? r.status : Verdict(r);
}

template <typename S>
void FirmwareProcess<S>::PrintSummary(const LoopReport& r) const {
  if (r.status == ExitCode::kPeerTimeout) {
    std::fprintf(stderr, "hil-firmware: no frame from the plant for %.0f s: giving up\n",
                 o_.bus.peer_timeout_s);
  }
  const app::TaskCounters& k = task_.counters();
  Say("%" PRIu64 " steps, %" PRIu64 " commands, %" PRIu64
      " repeats answered, %u frames "
      "rejected, %" PRIu64 " stale periods, %" PRIu64
      " safe periods, heap allocations in "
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
      Say("%s p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us\n", what, h.Quantile(0.5) / 1e3,
          h.Quantile(0.99) / 1e3, h.Quantile(0.999) / 1e3, h.max() / 1e3);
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

template <typename S>
ExitCode FirmwareProcess<S>::WriteRecords(const LoopReport& r) {
  host::Status s = recorder_.Finish();  // before the facts: its final row counts
  const FirmwareFacts facts{o_,
                            c_,
                            rate_hz_,
                            period_ns_,
                            task_.counters(),
                            task_.rejected_frames(),
                            task_.run_nonce(),
                            task_.e2e_fault(),
                            bus_.Stats(),
                            recorder_.rows(),
                            recorder_.dropped(),
                            rt_,
                            Timing()};
  if (s) s = host::WriteJsonFile(o_.out + "/firmware.json", FirmwareJson(facts, r));
  if (s && !o_.bus.lockstep) s = WriteTimingCsv(o_.out + "/timing.csv", o_.trigger, trace_);
  if (!s) {
    std::fprintf(stderr, "hil-firmware: %s\n", s.Message().c_str());
    return ExitCode::kIoError;
  }
  return ExitCode::kOk;
}

// A run that ran to its end may still not have done what it reports: its
// record lost rows, or (real time) the controller sat in the safe state
// for more than max_safe_share of the periods. Both exit 5 with figures.
template <typename S>
ExitCode FirmwareProcess<S>::Verdict(const LoopReport& r) const {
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
                 "hil-firmware: %" PRIu64 " of %" PRIu64
                 " periods (%.1f %%) in the safe state, "
                 "more than the %.1f %% allowed (--max-safe-share): the run failed\n",
                 safe, r.periods,
                 100.0 * static_cast<double>(safe) / static_cast<double>(r.periods),
                 100.0 * o_.max_safe_share);
    return ExitCode::kRunFailed;
  }
  return ExitCode::kOk;
}

template class FirmwareProcess<double>;
template class FirmwareProcess<float>;
template class FirmwareProcess<fixed::ControlFixed>;

}  // namespace hil::firmware
