// hil-plant: the plant emulator process on a SocketCAN interface. Integrates
// eq. (1) with the scenario's Δ(t) (and live FaultInject frames), saturates at
// T, and logs what the actuator did in hil-sim's format. The node itself is
// plant_node.hpp; this file is its shell: command line, bus, waiting, clock,
// signals and the run directory.
//
//   hil-plant SCENARIO.toml --out DIR [--iface vcan0] [--lockstep | --realtime]
//             [--rate HZ] [--duration S] [--latency S] [--rt] [--priority N]
//             [--start-timeout S] [--peer-timeout S] [--quiet]
//
// Exit codes (common/host/exit_codes.hpp): 0 ok, 1 I/O error, 2 bad
// arguments/scenario, 3 bus error, 4 firmware timeout or protocol mismatch,
// 130 interrupted.
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <string>

#include <unistd.h>

#include "common/config/scenario.hpp"
#include "common/host/cli.hpp"
#include "common/host/exit_codes.hpp"
#include "common/host/linux_clock.hpp"
#include "common/host/output_files.hpp"
#include "common/host/rt_setup.hpp"
#include "common/host/socketcan_bus.hpp"
#include "hil_plant/process/plant_node.hpp"
#include "hil_plant/run/run_output.hpp"
#include "hil_plant/run/run_plan.hpp"

namespace {

using hil::host::ExitCode;
using hil::host::ToInt;

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

constexpr double kMaxRateHz = 1e6;     // [Hz]
constexpr double kMaxDurationS = 1e5;  // [s]
constexpr double kMaxLatencyS = 1.0;   // [s]
constexpr int kReceiveBufferBytes = 1 << 20;   // receive everything: unknown ids are counted
constexpr std::size_t kRtStackBytes = 256 * 1024;

struct Args {
  std::string scenario, out;
  hil::host::BusNodeFlags bus;
  double rate = 0, duration = 0, latency = -1;
};

void DefineFlags(CLI::App& app, Args& a) {
  using hil::host::FiniteIn;
  app.add_option("scenario", a.scenario, "scenario file (TOML)")->required();
  app.add_option("--out", a.out, "run directory (log.csv, metrics.json)")->required();
  hil::host::AddBusNodeFlags(app, a.bus);
  app.add_option("--rate", a.rate, "control rate [Hz] instead of the scenario's")
      ->check(FiniteIn(0.0, kMaxRateHz, false));
  app.add_option("--duration", a.duration, "run length [s] instead of the scenario's")
      ->check(FiniteIn(0.0, kMaxDurationS, false));
  app.add_option("--latency", a.latency, "lockstep: simulated command latency [s]")
      ->check(FiniteIn(0.0, kMaxLatencyS));
}

// This run's RunControl nonce: fresh per run (clock and pid), never 0, so a
// stop left on the bus by another run, or forged, does not end this one.
uint16_t RunNonce() {
  uint64_t z = static_cast<uint64_t>(hil::host::MonotonicNs()) ^
               (static_cast<uint64_t>(::getpid()) << 32);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  const uint16_t n = static_cast<uint16_t>(z ^ (z >> 16) ^ (z >> 32) ^ (z >> 48));
  return n ? n : 1;
}

// The scenario's [run] with the flags applied (hil::plant::ApplyOverrides).
// Lockstep may simulate a command latency (as hil-sim does); in real time the
// latency is physical, measured, and nothing is added.
hil::config::RunSettings RunFor(const hil::config::Scenario& s, const Args& a,
                                hil::config::RunOrigin* origin) {
  hil::config::RunSettings run = hil::plant::ApplyOverrides(
      s.controller.run, {a.rate, a.duration, a.bus.lockstep ? a.latency : -1, 0}, origin);
  if (!a.bus.lockstep) run.command_latency_s = 0.0;
  return run;
}

hil::plant::PlantNodeOptions OptionsFor(const hil::config::Scenario& s, const Args& a) {
  hil::plant::PlantNodeOptions o;
  o.lockstep = a.bus.lockstep;
  hil::config::RunOrigin origin;
  o.sim = hil::plant::OptionsFrom(RunFor(s, a, &origin));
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
void Drive(hil::plant::PlantNode& node, hil::bus::CanBus& bus,
           const hil::plant::PlantNodeOptions& o, double& loop_wall_s) {
  const int64_t slice_ns = static_cast<int64_t>(o.wait_slice_s * 1e9);
  while (!node.done() && !node.started()) {
    if (g_stop) node.Interrupt();
    const bool got = bus.WaitReadable(slice_ns);
    node.Poll();
    node.ServiceStart(!got, hil::host::MonotonicNs());
  }
  const int64_t loop_began_ns = hil::host::MonotonicNs();
  int64_t stall_began_ns = -1;  // lockstep: first wake-up without a period since the last one
  while (!node.done()) {
    if (g_stop) {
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
        const int64_t now_ns = hil::host::MonotonicNs();
        if (stall_began_ns < 0) {
          stall_began_ns = now_ns;
        } else if (now_ns - stall_began_ns >= slice_ns) {
          waited_out = true;
        }
      }
      node.ServiceLockstep(waited_out);
      if (waited_out || node.step() != step_before) stall_began_ns = -1;
    } else {
      hil::host::SleepUntilNs(node.next_tick_ns());
      node.Poll();
      node.TickRealTime(hil::host::MonotonicNs());
    }
  }
  loop_wall_s = 1e-9 * static_cast<double>(hil::host::MonotonicNs() - loop_began_ns);
}

hil::host::Json TimingJson(const hil::plant::PlantNodeStats& st,
                           const hil::host::SocketCanBus& bus, bool lockstep) {
  const hil::bus::BusStats bs = bus.Stats();
  using hil::protocol::E2eResult;
  hil::host::Json timing;
  if (!lockstep) {
    timing["command_latency_samples"] = st.latency_samples;
    timing["command_latency_p50_us"] = st.latency_p50_s * 1e6;
    timing["command_latency_p99_us"] = st.latency_p99_s * 1e6;
    timing["command_latency_p999_us"] = st.latency_p999_s * 1e6;
    timing["command_latency_max_us"] = st.latency_max_s * 1e6;
    // Overruns as the plant sees them: its State for a period not answered
    // (Command received, bound to it) before the next State was due.
    timing["states_in_period"] = st.states_in_period;
    timing["states_unanswered_in_period"] = st.states_unanswered_in_period;
    timing["plant_wake_latency"] = hil::host::Json{
        {"count", st.wake_samples},          {"p50_us", st.wake_p50_s * 1e6},
        {"p99_us", st.wake_p99_s * 1e6},     {"p999_us", st.wake_p999_s * 1e6},
        {"max_us", st.wake_max_s * 1e6},     {"overruns", st.plant_overruns},
        {"late_ticks_integrated", st.late_ticks_integrated}};
  }
  timing["bus_system_calls"] = bus.system_calls();
  timing["bus"] = hil::host::Json{
      {"states_sent", st.states_sent},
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
  hil::host::AddBusStats(timing["bus"], bs, "");
  // The Command stream's E2E receive state machine, every result, and the binding.
  hil::host::Json e2e;
  for (std::size_t i = 0; i < hil::protocol::kE2eResultCount; ++i) {
    const auto r = static_cast<E2eResult>(i);
    e2e[hil::protocol::ToString(r)] = st.command_e2e.Of(r);
  }
  e2e["lost_frames"] = st.command_e2e.lost_frames;
  e2e["unbound"] = st.commands_unbound;
  e2e["over_limit"] = st.commands_over_limit;
  e2e["bound_rejected"] = st.bound_commands_rejected;
  e2e["states_lost_by_fault_stage"] = st.states_lost_by_stage;
  e2e["states_reordered_by_fault_stage"] = st.states_reordered_by_stage;
  e2e["commands_reordered_by_fault_stage"] = st.commands_reordered_by_stage;
  timing["e2e_commands"] = e2e;
  timing["supervision"] = hil::host::Json{
      {"periods_without_command", st.periods_without_command},
      {"safe_periods", st.safe_periods},
      {"safe_entries", st.safe_entries},
      {"first_safe_step", st.first_safe_step},
      {"last_command_step", st.last_command_step}};
  timing["run_nonce"] = st.run_nonce;
  return timing;
}

ExitCode ExitFor(hil::plant::PlantRunStatus s) {
  switch (s) {
    case hil::plant::PlantRunStatus::kOk: return ExitCode::kOk;
    case hil::plant::PlantRunStatus::kInterrupted: return ExitCode::kInterrupted;
    default: return ExitCode::kPeerTimeout;
  }
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{"hil-plant: the plant emulator on a SocketCAN interface"};
  DefineFlags(app, a);
  if (const int rc = hil::host::ParseCommandLine(app, argc, argv); rc >= 0) return rc;
  auto loaded = hil::config::LoadScenario(a.scenario);
  if (!loaded) {
    std::fprintf(stderr, "hil-plant: %s\n", loaded.error.Message().c_str());
    return ToInt(ExitCode::kBadInput);
  }
  const hil::config::Scenario& s = *loaded.value;
  {
    hil::config::RunOrigin origin;
    const hil::config::RunSettings run = RunFor(s, a, &origin);
    if (auto e = hil::config::CheckOverrides(s, run, origin)) {
      std::fprintf(stderr, "hil-plant: %s\n", e->Message().c_str());
      return ToInt(ExitCode::kBadInput);
    }
  }
  const hil::plant::PlantNodeOptions o = OptionsFor(s, a);

  hil::host::SocketCanBus bus;
  hil::host::SocketCanOptions bo;
  bo.interface = a.bus.iface.c_str();
  bo.receive_buffer_bytes = kReceiveBufferBytes;
  if (const hil::host::SocketCanError err = bus.Open(bo); !err.ok()) {
    std::fprintf(stderr, "hil-plant: %s\n", err.what());
    return ToInt(ExitCode::kBusError);
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  if (a.bus.rt) {
    const hil::host::RtReport rt = hil::host::SetUpRealTime(a.bus.priority, kRtStackBytes);
    if (!a.bus.quiet && !rt.notes.empty()) std::fprintf(stderr, "hil-plant: rt: %s\n", rt.notes.c_str());
  }
  if (!a.bus.quiet) {
    std::fprintf(stderr, "hil-plant: %s on %s, %s, %.0f Hz, %.1f s; waiting for hil-firmware\n",
                 s.controller.name.c_str(), a.bus.iface.c_str(),
                 a.bus.lockstep ? "lockstep" : "real time", o.sim.control_rate_hz, o.sim.duration_s);
  }

  hil::plant::RunMetrics metrics;
  // log.csv streams from a preallocated queue through a writer thread (the
  // loop never waits on the disk); a queue of a second of rows rides out
  // a stalled writer.
  const std::size_t queue_rows = static_cast<std::size_t>(
      std::min(std::max(o.sim.log_rate_hz, 4096.0), static_cast<double>(1 << 18)));
  hil::plant::LogStream log(queue_rows, !o.lockstep);
  std::string werr;
  if (!hil::host::MakeDirectory(a.out, &werr) ||
      !hil::host::ClearOutputs(a.out, hil::plant::RunDirectoryFiles(), &werr) ||
      !log.Start(a.out + "/log.csv", &werr)) {
    std::fprintf(stderr, "hil-plant: %s\n", werr.c_str());
    return ToInt(ExitCode::kIoError);
  }
  const uint64_t stride = hil::plant::LogStride(o.sim);
  hil::plant::RunRecorder recorder(s.controller.reference, stride, metrics, &log);
  hil::plant::PlantNode node(s, o, bus, recorder);
  double loop_wall_s = 0;
  Drive(node, bus, o, loop_wall_s);
  const hil::plant::PlantNodeStats st = node.stats();
  if (node.status() != hil::plant::PlantRunStatus::kOk) {
    std::fprintf(stderr, "\nhil-plant: stopped after %llu periods: %s\n",
                 static_cast<unsigned long long>(st.periods), hil::plant::ToString(node.status()));
  }

  const hil::plant::MetricsSummary m = metrics.Summary();
  hil::host::Json timing = TimingJson(st, bus, o.lockstep);
  timing["loop_wall_s"] = loop_wall_s;
  timing["loop_periods_per_s"] = loop_wall_s > 0 ? static_cast<double>(st.periods) / loop_wall_s : 0.0;
  const hil::plant::RunDescription run{o.lockstep ? "lockstep" : "realtime", "",
                                       o.sim.control_rate_hz, o.sim.command_latency_s,
                                       o.sim.duration_s, hil::plant::ToString(node.status())};
  if (!log.Finish(&werr) ||
      !hil::plant::WriteRunDirectory(a.out, s, run, m, log.counts(), &timing, &werr)) {
    std::fprintf(stderr, "hil-plant: %s\n", werr.c_str());
    return ToInt(ExitCode::kIoError);
  }
  if (!a.bus.quiet) {
    std::fputs(hil::plant::MetricsText(m, s.plant.params.torque_limit_Nm).c_str(), stdout);
    if (!o.lockstep) {
      std::printf("command latency p50 %.0f us, p99 %.0f us, p99.9 %.0f us, max %.0f us (%llu)\n",
                  st.latency_p50_s * 1e6, st.latency_p99_s * 1e6, st.latency_p999_s * 1e6,
                  st.latency_max_s * 1e6, static_cast<unsigned long long>(st.latency_samples));
      std::printf("plant wake latency p50 %.0f us, p99 %.0f us, p99.9 %.0f us, max %.0f us; %llu "
                  "overruns, %llu late ticks integrated over the elapsed time\n",
                  st.wake_p50_s * 1e6, st.wake_p99_s * 1e6, st.wake_p999_s * 1e6,
                  st.wake_max_s * 1e6, static_cast<unsigned long long>(st.plant_overruns),
                  static_cast<unsigned long long>(st.late_ticks_integrated));
    }
  }
  const ExitCode status = ExitFor(node.status());
  if (status == ExitCode::kOk && log.counts().dropped > 0) {
    // The record is incomplete: the run did not do what log.csv reports.
    std::fprintf(stderr, "hil-plant: log.csv is incomplete: %llu of %llu rows dropped (queue full)\n",
                 static_cast<unsigned long long>(log.counts().dropped),
                 static_cast<unsigned long long>(log.counts().dropped + log.counts().rows));
    return ToInt(ExitCode::kRunFailed);
  }
  if (const std::string why = hil::plant::NonFiniteErrorReason(m);
      status == ExitCode::kOk && !why.empty()) {
    std::fprintf(stderr, "hil-plant: %s\n", why.c_str());
    return ToInt(ExitCode::kRunFailed);
  }
  return ToInt(status);
}
