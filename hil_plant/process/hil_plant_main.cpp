// hil-plant: the plant emulator process on a SocketCAN interface. Integrates
// eq. (1) with the scenario's Δ(t) (and live FaultInject frames), saturates at
// T, and logs what the actuator did in hil-sim's format. The node itself is
// plant_node.hpp, the process (bus, waiting, clock, signals, run directory)
// plant_process.hpp; this file is its command line
// (common/host/process_main.hpp: flags -> load -> run -> exit code).
//
//   hil-plant SCENARIO.toml --out DIR [--iface vcan0] [--lockstep | --realtime]
//             [--rate HZ] [--duration S] [--latency S] [--rt] [--priority N]
//             [--start-timeout S] [--peer-timeout S] [--quiet]
//
// Exit codes: kExitCodes below (common/host/exit_codes.hpp; --help lists them).
#include "common/host/cli.hpp"
#include "common/host/process_main.hpp"
#include "hil_plant/process/plant_process.hpp"

namespace {

constexpr double kMaxRateHz = 1e6;     // [Hz]
constexpr double kMaxDurationS = 1e5;  // [s]
constexpr double kMaxLatencyS = 1.0;   // [s]

void DefineFlags(CLI::App& app, hil::plant::PlantProcessOptions& a) {
  using hil::host::FiniteIn;
  app.add_option("scenario", a.scenario, "scenario file (TOML)")->required();
  app.add_option("--out", a.out, "run directory (log.csv, metrics.json)")->required();
  hil::host::AddBusNodeFlags(app, a.bus);
  app.add_option("--rate", a.rate_hz, "control rate [Hz] instead of the scenario's")
      ->check(FiniteIn(0.0, kMaxRateHz, false));
  app.add_option("--duration", a.duration_s, "run length [s] instead of the scenario's")
      ->check(FiniteIn(0.0, kMaxDurationS, false));
  app.add_option("--latency", a.latency_s,
                 "command latency [s]: lockstep simulates it (as hil-sim); real time holds each "
                 "received Command this long before applying it (injected latency)")
      ->check(FiniteIn(0.0, kMaxLatencyS));
}

constexpr const char* kExitCodes =
    "Exit codes: 0 ok, 1 I/O error, 2 bad arguments/scenario, 3 bus error, 4 firmware timeout\n"
    "or protocol mismatch, 5 log.csv is incomplete (rows dropped), 130 SIGINT/SIGTERM (outputs\n"
    "complete).";

constexpr hil::host::Program<hil::plant::PlantProcessOptions> kProgram{
    "hil-plant", "hil-plant: the plant emulator on a SocketCAN interface", kExitCodes, DefineFlags};

}  // namespace

int main(int argc, char** argv) {
  return hil::host::ProcessMain(kProgram, argc, argv, hil::plant::LoadPlantScenario,
                                hil::plant::RunPlantProcess);
}
