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
#include "firmware/platform/linux/bus_node_cli.hpp"
#include "firmware/platform/linux/rt_setup.hpp"
#include "firmware/platform/linux/socketcan_bus.hpp"
#include "hil_plant/can/plant_node.hpp"
#include "hil_plant/core/run_output.hpp"

namespace {

volatile int g_stop = 0;
void OnSignal(int) { g_stop = 1; }

struct Args {
  std::string scenario, out;
  hil::platform::BusNodeFlags bus;
  double rate = 0, duration = 0, latency = -1;
};

bool Parse(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string f = argv[i];
    const bool has = i + 1 < argc;
    const hil::platform::FlagResult shared = hil::platform::ParseBusNodeFlag(argc, argv, i, a.bus);
    if (shared == hil::platform::FlagResult::kBad) {
      std::fprintf(stderr, "hil-plant: %s: missing or invalid value\n", f.c_str());
      return false;
    }
    if (shared == hil::platform::FlagResult::kTaken) continue;
    if (f == "--out" && has) {
      a.out = argv[++i];
    } else if (f == "--rate" && has) {
      if (!hil::platform::ParseNumber(argv[++i], a.rate)) return false;
    } else if (f == "--duration" && has) {
      if (!hil::platform::ParseNumber(argv[++i], a.duration)) return false;
    } else if (f == "--latency" && has) {
      if (!hil::platform::ParseNumber(argv[++i], a.latency, /*allow_zero=*/true)) return false;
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

  hil::platform::SocketCanBus bus;
  hil::platform::SocketCanOptions bo;
  bo.interface = a.bus.iface.c_str();
  bo.receive_buffer_bytes = 1 << 20;  // receive everything: unknown ids are counted
  const hil::platform::SocketCanError err = bus.Open(bo);
  if (!err.ok()) {
    std::fprintf(stderr, "hil-plant: %s\n", err.what());
    return 3;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  if (a.bus.rt) {
    const hil::platform::RtReport rt = hil::platform::SetUpRealTime(a.bus.priority, 256 * 1024);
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
  const hil::app::BusStats bs = bus.Stats();
  hil::plant::JsonObject bus_json;
  bus_json.Integer("states_sent", static_cast<int64_t>(st.states_sent))
      .Integer("states_resent", static_cast<int64_t>(st.states_resent))
      .Integer("commands_applied", static_cast<int64_t>(st.commands_applied))
      .Integer("commands_stale", static_cast<int64_t>(st.commands_stale))
      .Integer("commands_rejected", st.command_e2e.Rejected())
      .Integer("commands_bad_crc", st.command_e2e.Of(hil::protocol::E2eResult::kBadCrc))
      .Integer("commands_bad_length", st.command_e2e.Of(hil::protocol::E2eResult::kBadLength))
      .Integer("commands_wrong_sequence",
               st.command_e2e.Of(hil::protocol::E2eResult::kWrongSequence))
      .Integer("commands_repeated", st.command_e2e.Of(hil::protocol::E2eResult::kRepeated))
      .Integer("fault_frames_applied", static_cast<int64_t>(st.fault_frames_applied))
      .Integer("fault_frames_rejected", st.fault_e2e.Rejected())
      .Integer("unknown_ids", static_cast<int64_t>(st.unknown_ids))
      .Integer("frames_other", static_cast<int64_t>(st.frames_other))
      .Integer("send_failures", static_cast<int64_t>(st.send_failures))
      .Integer("plant_overruns", static_cast<int64_t>(st.plant_overruns))
      .Integer("rx", static_cast<int64_t>(bs.rx))
      .Integer("tx", static_cast<int64_t>(bs.tx))
      .Integer("tx_dropped_enobufs", static_cast<int64_t>(bs.tx_dropped_enobufs))
      .Integer("rx_error_frames", static_cast<int64_t>(bs.rx_error_frames))
      .Integer("rx_overruns", static_cast<int64_t>(bs.rx_overruns));
  hil::plant::JsonObject timing;
  if (!a.bus.lockstep) {
    timing.Integer("command_latency_samples", static_cast<int64_t>(st.latency_samples))
        .Number("command_latency_p50_us", st.latency_p50_s * 1e6)
        .Number("command_latency_p99_us", st.latency_p99_s * 1e6)
        .Number("command_latency_p999_us", st.latency_p999_s * 1e6)
        .Number("command_latency_max_us", st.latency_max_s * 1e6);
  }
  timing.Object("bus", bus_json);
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
