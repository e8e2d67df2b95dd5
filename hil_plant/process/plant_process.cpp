#include "hil_plant/process/plant_process.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "common/host/linux_clock.hpp"
#include "common/host/output_files.hpp"
#include "common/host/rt_setup.hpp"
#include "common/host/socketcan_bus.hpp"
#include "common/host/stop_signal.hpp"
#include "hil_plant/fmu/fmu_plant.hpp"
#include "hil_plant/process/plant_node.hpp"
#include "hil_plant/run/run_output.hpp"
#include "hil_plant/run/run_plan.hpp"

namespace hil::plant {
namespace {

using host::ExitCode;

constexpr int kReceiveBufferBytes = 1 << 20;  // receive everything: unknown ids are counted
constexpr std::size_t kRtStackBytes = 256 * 1024;
// Real time: periods of the emulator's command queue kept free beside the --latency hold.
constexpr double kHoldSparePeriods = 4.0;

// This run's RunControl nonce: fresh per run (clock and pid), never 0, so a
// stop left on the bus by another run, or forged, does not end this one.
uint16_t RunNonce() {
  uint64_t z =
      static_cast<uint64_t>(host::MonotonicNs()) ^ (static_cast<uint64_t>(::getpid()) << 32);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  const uint16_t n = static_cast<uint16_t>(z ^ (z >> 16) ^ (z >> 32) ^ (z >> 48));
  return n ? n : 1;
}

// The scenario's [run] with the flags applied (ApplyOverrides).
// Lockstep may simulate a command latency (as hil-sim does); in real time the
// latency is physical and measured; --latency adds a hold of each Command
// (HoldFor), nothing else is simulated.
config::RunSettings RunFor(const config::Scenario& s, const PlantProcessOptions& a,
                           config::RunOrigin* origin) {
  config::RunSettings run = ApplyOverrides(
      s.controller.run, {a.rate_hz, a.duration_s, a.bus.lockstep ? a.latency_s : -1, 0}, origin);
  if (!a.bus.lockstep) run.command_latency_s = 0.0;
  return run;
}

// Real time: the injected latency, each Command held this long [s] (0: none).
double HoldFor(const PlantProcessOptions& a) {
  return !a.bus.lockstep && a.latency_s > 0 ? a.latency_s : 0.0;
}

PlantNodeOptions OptionsFor(const config::Scenario& s, const PlantProcessOptions& a) {
  PlantNodeOptions o;
  o.lockstep = a.bus.lockstep;
  o.hold_s = HoldFor(a);
  config::RunOrigin origin;
  o.sim = OptionsFrom(RunFor(s, a, &origin));
  o.start_timeout_s = a.bus.start_timeout_s;
  o.peer_timeout_s = a.bus.peer_timeout_s;
  o.node_id = s.controller.run.node_id;
  o.quiet = a.bus.quiet;
  o.run_nonce = RunNonce();
  return o;
}

// Drives the node: waits on the bus (lockstep, and before the start) or on
// the period clock (real time), until it is done or a signal arrives.
// `loop_wall_s`: wall time from the start to the end of the run loop (two
// clock reads, outside the periods).
void Drive(PlantNode& node, bus::CanBus& bus, const PlantNodeOptions& o, double& loop_wall_s) {
  const int64_t slice_ns = static_cast<int64_t>(o.wait_slice_s * 1e9);
  while (!node.done() && !node.started()) {
    if (host::StopSignalled()) node.Interrupt();
    const bool got = bus.WaitReadable(slice_ns);
    node.Poll();
    node.ServiceStart(!got, host::MonotonicNs());
  }
  const int64_t loop_began_ns = host::MonotonicNs();
  int64_t stall_began_ns = -1;  // lockstep: first wake-up without a period since the last one
  while (!node.done()) {
    if (host::StopSignalled()) {
      node.Interrupt();
      break;
    }
    if (o.lockstep) {
      const bool got = bus.WaitReadable(slice_ns);
      const uint64_t step_before = node.step();
      node.Poll();
      // A flood (any id) keeps the bus readable, so a wait may never end
      // empty: a wake-up that brought frames but no period counts as a wait
      // that ran out once a whole slice has passed on the clock without a
      // period, so re-sends and the peer timeout still come. One clock read
      // per such wake-up; none while periods advance.
      bool waited_out = !got;
      if (got && !node.ready()) {
        const int64_t now_ns = host::MonotonicNs();
        if (stall_began_ns < 0) {
          stall_began_ns = now_ns;
        } else if (now_ns - stall_began_ns >= slice_ns) {
          waited_out = true;
        }
      }
      node.ServiceLockstep(waited_out);
      if (waited_out || node.step() != step_before) stall_began_ns = -1;
    } else {
      host::SleepUntilNs(node.next_tick_ns());
      node.Poll();
      node.TickRealTime(host::MonotonicNs());
    }
  }
  loop_wall_s = 1e-9 * static_cast<double>(host::MonotonicNs() - loop_began_ns);
}

host::Json TimingJson(const PlantNodeStats& st, const host::SocketCanBus& bus,
                      const PlantNodeOptions& o) {
  const bus::BusStats bs = bus.Stats();
  using protocol::E2eResult;
  host::Json timing;
  if (!o.lockstep) {
    // The hold of every Command (--latency), after the latency measured below: the law's
    // latency is their sum.
    timing["injected_latency_s"] = o.hold_s;
    timing["command_latency_samples"] = st.latency_samples;
    timing["command_latency_p50_us"] = st.latency_p50_s * 1e6;
    timing["command_latency_p99_us"] = st.latency_p99_s * 1e6;
    timing["command_latency_p999_us"] = st.latency_p999_s * 1e6;
    timing["command_latency_max_us"] = st.latency_max_s * 1e6;
    // The sample's age when its Command takes effect (wake delay + the above + hold).
    timing["effective_latency_samples"] = st.effective_samples;
    timing["effective_latency_p50_us"] = st.effective_p50_s * 1e6;
    timing["effective_latency_p99_us"] = st.effective_p99_s * 1e6;
    timing["effective_latency_p999_us"] = st.effective_p999_s * 1e6;
    timing["effective_latency_max_us"] = st.effective_max_s * 1e6;
    // Overruns as the plant sees them: its State for a period not answered
    // (Command received, bound to it) before the next State was due.
    timing["states_in_period"] = st.states_in_period;
    timing["states_unanswered_in_period"] = st.states_unanswered_in_period;
    timing["plant_wake_latency"] = host::Json{{"count", st.wake_samples},
                                              {"p50_us", st.wake_p50_s * 1e6},
                                              {"p99_us", st.wake_p99_s * 1e6},
                                              {"p999_us", st.wake_p999_s * 1e6},
                                              {"max_us", st.wake_max_s * 1e6},
                                              {"overruns", st.plant_overruns},
                                              {"late_ticks_integrated", st.late_ticks_integrated}};
  }
  timing["bus_system_calls"] = bus.system_calls();
  timing["bus"] =
      host::Json{{"states_sent", st.states_sent},
                 {"states_resent", st.states_resent},
                 {"commands_applied", st.commands_applied},
                 {"commands_stale", st.commands_stale},
                 {"commands_rejected", st.command_e2e.Rejected()},
                 {"commands_bad_crc", st.command_e2e.Of(E2eResult::kBadCrc)},
                 {"commands_bad_length", st.command_e2e.Of(E2eResult::kBadLength)},
                 {"commands_wrong_sequence", st.command_e2e.Of(E2eResult::kWrongSequence)},
                 {"commands_repeated", st.command_e2e.Of(E2eResult::kRepeated)},
                 {"fault_frames_applied", st.fault_frames_applied},
                 {"fault_frames_rejected", st.fault_e2e.Rejected()},
                 {"unknown_ids", st.unknown_ids},
                 {"frames_other", st.frames_other},
                 {"send_failures", st.send_failures},
                 {"plant_overruns", st.plant_overruns}};
  host::AddBusStats(timing["bus"], bs, "");
  // The Command stream's E2E receive state machine, every result, and the binding.
  host::Json e2e;
  for (std::size_t i = 0; i < protocol::kE2eResultCount; ++i) {
    const auto r = static_cast<E2eResult>(i);
    e2e[protocol::ToString(r)] = st.command_e2e.Of(r);
  }
  e2e["lost_frames"] = st.command_e2e.lost_frames;
  e2e["unbound"] = st.commands_unbound;
  e2e["over_limit"] = st.commands_over_limit;
  e2e["bound_rejected"] = st.bound_commands_rejected;
  e2e["states_lost_by_fault_stage"] = st.states_lost_by_stage;
  e2e["states_reordered_by_fault_stage"] = st.states_reordered_by_stage;
  e2e["commands_reordered_by_fault_stage"] = st.commands_reordered_by_stage;
  timing["e2e_commands"] = e2e;
  timing["supervision"] = host::Json{{"periods_without_command", st.periods_without_command},
                                     {"safe_periods", st.safe_periods},
                                     {"safe_entries", st.safe_entries},
                                     {"first_safe_step", st.first_safe_step},
                                     {"last_command_step", st.last_command_step}};
  timing["run_nonce"] = st.run_nonce;
  return timing;
}

ExitCode ExitFor(PlantRunStatus s) {
  switch (s) {
    case PlantRunStatus::kOk:
      return ExitCode::kOk;
    case PlantRunStatus::kInterrupted:
      return ExitCode::kInterrupted;
    case PlantRunStatus::kPlantModelFailed:
      return ExitCode::kRunFailed;
    default:
      return ExitCode::kPeerTimeout;
  }
}

// The interface (every id: unknown ones are counted), the stop signal and,
// with --rt, mlockall and SCHED_FIFO.
ExitCode OpenBus(host::SocketCanBus& bus, const PlantProcessOptions& a) {
  host::SocketCanOptions bo;
  bo.interface = a.bus.iface.c_str();
  bo.receive_buffer_bytes = kReceiveBufferBytes;
  if (const host::Status opened = bus.Open(bo); !opened) {
    std::fprintf(stderr, "hil-plant: %s\n", opened.Message().c_str());
    return ExitCode::kBusError;
  }
  host::InstallStopSignal();
  if (a.bus.rt) {
    const host::RtReport rt = host::SetUpRealTime(a.bus.priority, kRtStackBytes);
    if (!a.bus.quiet && !rt.notes.empty())
      std::fprintf(stderr, "hil-plant: rt: %s\n", rt.notes.c_str());
  }
  return ExitCode::kOk;
}

// --out cleared of an older run's files, log.csv streaming from the start.
host::Status StartLog(LogStream& log, const std::string& out) {
  host::Status s = host::MakeDirectory(out);
  if (s) s = host::ClearOutputs(out, RunDirectoryFiles());
  if (s) s = log.Start(out + "/log.csv");
  return s;
}

// metrics.json with the bus timing, after log.csv is finished.
host::Status WriteRecords(const config::Scenario& s, const PlantProcessOptions& a,
                          const PlantNodeOptions& o, const PlantNodeStats& st,
                          PlantRunStatus status, const host::SocketCanBus& bus, LogStream& log,
                          const MetricsSummary& m, double loop_wall_s) {
  host::Json timing = TimingJson(st, bus, o);
  timing["loop_wall_s"] = loop_wall_s;
  timing["loop_periods_per_s"] =
      loop_wall_s > 0 ? static_cast<double>(st.periods) / loop_wall_s : 0.0;
  const RunDescription run{o.lockstep ? "lockstep" : "realtime",
                           "",
                           o.sim.control_rate_hz,
                           o.sim.command_latency_s,
                           o.sim.duration_s,
                           ToString(status)};
  host::Status done = log.Finish();
  if (done) done = WriteRunDirectory(a.out, s, run, m, log.counts(), &timing);
  return done;
}

void PrintSummary(const config::Scenario& s, const PlantNodeStats& st, const MetricsSummary& m,
                  bool lockstep) {
  std::fputs(MetricsText(m, s.plant.params.torque_limit_Nm).c_str(), stdout);
  if (lockstep) return;
  std::printf("command latency p50 %.0f us, p99 %.0f us, p99.9 %.0f us, max %.0f us (%llu)\n",
              st.latency_p50_s * 1e6, st.latency_p99_s * 1e6, st.latency_p999_s * 1e6,
              st.latency_max_s * 1e6, static_cast<unsigned long long>(st.latency_samples));
  std::printf(
      "plant wake latency p50 %.0f us, p99 %.0f us, p99.9 %.0f us, max %.0f us; %llu "
      "overruns, %llu late ticks integrated over the elapsed time\n",
      st.wake_p50_s * 1e6, st.wake_p99_s * 1e6, st.wake_p999_s * 1e6, st.wake_max_s * 1e6,
      static_cast<unsigned long long>(st.plant_overruns),
      static_cast<unsigned long long>(st.late_ticks_integrated));
}

// The run's status as an exit code; a run that completed but whose log.csv
// lost rows, or whose tracking error is not finite, did not do what its
// record reports (5).
ExitCode Verdict(PlantRunStatus status, const LogCounts& counts, const MetricsSummary& m) {
  const ExitCode code = ExitFor(status);
  if (const std::string why = NonFiniteErrorReason(m); code == ExitCode::kOk && !why.empty()) {
    std::fprintf(stderr, "hil-plant: %s\n", why.c_str());
    return ExitCode::kRunFailed;
  }
  if (code == ExitCode::kOk && counts.dropped > 0) {
    std::fprintf(stderr,
                 "hil-plant: log.csv is incomplete: %llu of %llu rows dropped (queue full)\n",
                 static_cast<unsigned long long>(counts.dropped),
                 static_cast<unsigned long long>(counts.dropped + counts.rows));
    return ExitCode::kRunFailed;
  }
  return code;
}

}  // namespace

config::Loaded<config::Scenario> LoadPlantScenario(const PlantProcessOptions& a) {
  auto loaded = config::LoadScenario(a.scenario);
  if (!loaded) return loaded;
  config::RunOrigin origin;
  const config::RunSettings run = RunFor(*loaded, a, &origin);
  if (auto e = config::CheckOverrides(*loaded, run, origin)) {
    return config::Loaded<config::Scenario>::Fail(*e);
  }
  // The held Commands wait in the emulator's fixed queue (no allocation): a hold longer
  // than the queue's periods (with a few to spare for the fault stage) is refused.
  const double held_periods = HoldFor(a) * run.control_rate_hz;
  const double max_periods = static_cast<double>(PlantEmulator::kMaxPending) - kHoldSparePeriods;
  if (held_periods > max_periods) {
    char reason[160];
    std::snprintf(reason, sizeof reason,
                  "a hold of %g s is %.1f periods at %g Hz: at most %.0f periods (%g s) in real "
                  "time",
                  a.latency_s, held_periods, run.control_rate_hz, max_periods,
                  max_periods / run.control_rate_hz);
    return config::Loaded<config::Scenario>::Fail(
        config::ConfigError{a.scenario, "--latency", reason});
  }
  return loaded;
}

// The FMU plant's log on stderr: warnings and errors.
void FmuLog(fmi2Status status, const std::string& category, const std::string& message) {
  if (status != fmi2OK) {
    std::fprintf(stderr, "hil-plant: plant FMU [%s] %s\n", category.c_str(), message.c_str());
  }
}

ExitCode RunPlantProcess(const PlantProcessOptions& a, const config::Scenario& s) {
  PlantNodeOptions o = OptionsFor(s, a);
  auto fmu = fmu::OpenScenarioPlant(s, o.sim.duration_s, FmuLog);
  if (!fmu) {
    std::fprintf(stderr, "hil-plant: %s\n", fmu.error.Message().c_str());
    return ExitCode::kBadInput;
  }
  o.sim.dynamics = fmu.value->get();
  host::SocketCanBus bus;
  if (const ExitCode e = OpenBus(bus, a); e != ExitCode::kOk) return e;
  if (!a.bus.quiet) {
    std::fprintf(stderr, "hil-plant: %s on %s, %s, %.0f Hz, %.1f s; waiting for hil-firmware\n",
                 s.controller.name.c_str(), a.bus.iface.c_str(),
                 a.bus.lockstep ? "lockstep" : "real time", o.sim.control_rate_hz,
                 o.sim.duration_s);
  }
  RunMetrics metrics;
  // log.csv streams from a preallocated queue through a writer thread (the
  // loop never waits on the disk); a queue of a second of rows rides out
  // a stalled writer.
  const std::size_t queue_rows = static_cast<std::size_t>(
      std::min(std::max(o.sim.log_rate_hz, 4096.0), static_cast<double>(1 << 18)));
  LogStream log(queue_rows, !o.lockstep);
  if (const host::Status started = StartLog(log, a.out); !started) {
    std::fprintf(stderr, "hil-plant: %s\n", started.Message().c_str());
    return ExitCode::kIoError;
  }
  RunRecorder recorder(s.controller.reference, LogStride(o.sim), metrics, &log);
  PlantNode node(s, o, bus, recorder);
  double loop_wall_s = 0;
  Drive(node, bus, o, loop_wall_s);
  const PlantNodeStats st = node.stats();
  if (node.status() != PlantRunStatus::kOk) {
    std::fprintf(stderr, "\nhil-plant: stopped after %llu periods: %s%s%s\n",
                 static_cast<unsigned long long>(st.periods), ToString(node.status()),
                 *fmu.value && !(*fmu.value)->error().reason.empty() ? ": " : "",
                 *fmu.value ? (*fmu.value)->error().Message().c_str() : "");
  }
  const MetricsSummary m = metrics.Summary();
  if (const host::Status written =
          WriteRecords(s, a, o, st, node.status(), bus, log, m, loop_wall_s);
      !written) {
    std::fprintf(stderr, "hil-plant: %s\n", written.Message().c_str());
    return ExitCode::kIoError;
  }
  if (!a.bus.quiet) PrintSummary(s, st, m, o.lockstep);
  return Verdict(node.status(), log.counts(), m);
}

}  // namespace hil::plant
