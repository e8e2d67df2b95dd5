// hil-plant: the plant emulator process on a SocketCAN interface. Integrates
// eq. (1) with the scenario's Δ(t) (and live FaultInject frames), saturates at
// T, and logs what the actuator did in hil-sim's format.
//
//   hil-plant SCENARIO.toml --out DIR [--iface vcan0] [--lockstep | --realtime]
//             [--rate HZ] [--duration S] [--latency S] [--rt] [--priority N]
//             [--start-timeout S] [--peer-timeout S] [--quiet]
//
// Exit codes: 0 ok, 2 bad arguments/scenario, 3 bus error, 4 firmware timeout,
// 1 I/O error, 130 interrupted.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/config/scenario.hpp"
#include "common/host/bus_node_cli.hpp"
#include "common/host/rt_setup.hpp"
#include "common/host/socketcan_bus.hpp"
#include "hil_plant/can/plant_node.hpp"
#include "hil_plant/core/run_output.hpp"

namespace {

volatile int g_stop = 0;
void OnSignal(int) { g_stop = 1; }

struct Args {
  std::string scenario, out;
  hil::host::BusNodeFlags bus;
  double rate = 0, duration = 0, latency = -1;
};

bool Parse(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string f = argv[i];
    const bool has = i + 1 < argc;
    const hil::host::FlagResult shared = hil::host::ParseBusNodeFlag(argc, argv, i, a.bus);
    if (shared == hil::host::FlagResult::kBad) {
      std::fprintf(stderr, "hil-plant: %s: missing or invalid value\n", f.c_str());
      return false;
    }
    if (shared == hil::host::FlagResult::kTaken) continue;
    if (f == "--out" && has) {
      a.out = argv[++i];
    } else if (f == "--rate" && has) {
      if (!hil::host::ParseNumber(argv[++i], a.rate)) return false;
    } else if (f == "--duration" && has) {
      if (!hil::host::ParseNumber(argv[++i], a.duration)) return false;
    } else if (f == "--latency" && has) {
      if (!hil::host::ParseNumber(argv[++i], a.latency, /*allow_zero=*/true)) return false;
    } else if (!f.empty() && f[0] != '-' && a.scenario.empty()) {
      a.scenario = f;
    } else {
      std::fprintf(stderr, "hil-plant: unknown or incomplete argument '%s'\n", f.c_str());
      return false;
    }
  }
  return !a.scenario.empty() && !a.out.empty();
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (!Parse(argc, argv, a)) {
    std::fprintf(stderr,
                 "usage: hil-plant SCENARIO.toml --out DIR [--iface vcan0] [--lockstep|--realtime]\n"
                 "                 [--rate HZ] [--duration S] [--latency S] [--rt] [--priority N]\n"
                 "                 [--start-timeout S] [--peer-timeout S] [--quiet]\n");
    return 2;
  }
  auto loaded = hil::config::LoadScenario(a.scenario);
  if (!loaded) {
    std::fprintf(stderr, "hil-plant: %s\n", loaded.error.Message().c_str());
    return 2;
  }
  const hil::config::Scenario& s = *loaded.value;
  hil::plant::PlantNodeOptions o;
  o.lockstep = a.bus.lockstep;
  o.sim = hil::plant::OptionsFrom(s.controller.run);
  if (a.rate > 0) o.sim.control_rate_hz = a.rate;
  if (a.duration > 0) o.sim.duration_s = a.duration;
  if (o.sim.log_rate_hz > o.sim.control_rate_hz) o.sim.log_rate_hz = o.sim.control_rate_hz;
  // Lockstep may simulate a command latency (as hil-sim does); in real time
  // the latency is physical, measured, and nothing is added.
  o.sim.command_latency_s = a.bus.lockstep ? (a.latency >= 0 ? a.latency : o.sim.command_latency_s)
                                       : 0.0;
  o.start_timeout_s = a.bus.start_timeout_s;
  o.peer_timeout_s = a.bus.peer_timeout_s;
  o.node_id = s.controller.run.node_id;
  o.quiet = a.bus.quiet;

  hil::host::SocketCanBus bus;
  hil::host::SocketCanOptions bo;
  bo.interface = a.bus.iface.c_str();
  bo.receive_buffer_bytes = 1 << 20;  // receive everything: unknown ids are counted
  const hil::host::SocketCanError err = bus.Open(bo);
  if (!err.ok()) {
    std::fprintf(stderr, "hil-plant: %s\n", err.what());
    return 3;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  if (a.bus.rt) {
    const hil::host::RtReport rt = hil::host::SetUpRealTime(a.bus.priority, 256 * 1024);
    if (!a.bus.quiet && !rt.notes.empty()) std::fprintf(stderr, "hil-plant: rt: %s\n", rt.notes.c_str());
  }
  if (!a.bus.quiet) {
    std::fprintf(stderr, "hil-plant: %s on %s, %s, %.0f Hz, %.1f s; waiting for hil-firmware\n",
                 s.controller.name.c_str(), a.bus.iface.c_str(), a.bus.lockstep ? "lockstep" : "real time",
                 o.sim.control_rate_hz, o.sim.duration_s);
  }

  hil::plant::RunMetrics metrics;
  hil::plant::RunLog log;
  hil::plant::PlantNodeStats st;
  const hil::plant::PlantRunStatus status =
      hil::plant::RunPlantNode(s, o, bus, metrics, log, st, &g_stop);
  if (status != hil::plant::PlantRunStatus::kOk) {
    std::fprintf(stderr, "\nhil-plant: stopped after %llu periods: %s\n",
                 static_cast<unsigned long long>(st.periods), hil::plant::ToString(status));
  }

  const hil::plant::MetricsSummary m = metrics.Summary();
  const hil::bus::BusStats bs = bus.Stats();
  const hil::host::Json bus_json{
      {"states_sent", st.states_sent},
      {"states_resent", st.states_resent},
      {"commands_applied", st.commands_applied},
      {"commands_stale", st.commands_stale},
      {"commands_rejected", st.command_e2e.Rejected()},
      {"commands_bad_crc", st.command_e2e.Of(hil::protocol::E2eResult::kBadCrc)},
      {"commands_bad_length", st.command_e2e.Of(hil::protocol::E2eResult::kBadLength)},
      {"commands_wrong_sequence", st.command_e2e.Of(hil::protocol::E2eResult::kWrongSequence)},
      {"commands_repeated", st.command_e2e.Of(hil::protocol::E2eResult::kRepeated)},
      {"fault_frames_applied", st.fault_frames_applied},
      {"fault_frames_rejected", st.fault_e2e.Rejected()},
      {"unknown_ids", st.unknown_ids},
      {"frames_other", st.frames_other},
      {"send_failures", st.send_failures},
      {"plant_overruns", st.plant_overruns},
      {"rx", bs.rx},
      {"tx", bs.tx},
      {"tx_dropped_enobufs", bs.tx_dropped_enobufs},
      {"rx_error_frames", bs.rx_error_frames},
      {"rx_overruns", bs.rx_overruns}};
  hil::host::Json timing;
  if (!a.bus.lockstep) {
    timing["command_latency_samples"] = st.latency_samples;
    timing["command_latency_p50_us"] = st.latency_p50_s * 1e6;
    timing["command_latency_p99_us"] = st.latency_p99_s * 1e6;
    timing["command_latency_p999_us"] = st.latency_p999_s * 1e6;
    timing["command_latency_max_us"] = st.latency_max_s * 1e6;
  }
  timing["bus"] = bus_json;
  hil::plant::RunDescription run{a.bus.lockstep ? "lockstep" : "realtime", "", o.sim.control_rate_hz,
                                 o.sim.command_latency_s, o.sim.duration_s};
  std::string werr;
  if (!hil::plant::WriteRunDirectory(a.out, s, run, m, log, &timing, &werr)) {
    std::fprintf(stderr, "hil-plant: %s\n", werr.c_str());
    return 1;
  }
  if (!a.bus.quiet) {
    std::fputs(hil::plant::MetricsText(m, s.plant.params.torque_limit_Nm).c_str(), stdout);
    if (!a.bus.lockstep) {
      std::printf("command latency p50 %.0f us, p99 %.0f us, p99.9 %.0f us, max %.0f us (%llu)\n",
                  st.latency_p50_s * 1e6, st.latency_p99_s * 1e6, st.latency_p999_s * 1e6,
                  st.latency_max_s * 1e6, static_cast<unsigned long long>(st.latency_samples));
    }
  }
  switch (status) {
    case hil::plant::PlantRunStatus::kOk: return 0;
    case hil::plant::PlantRunStatus::kInterrupted: return 130;
    default: return 4;
  }
}
