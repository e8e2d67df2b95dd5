// hil-plant as a process: the plant node (plant_node.hpp) on a SocketCAN
// interface, in the stages of a run, each its own function:
//   LoadPlantScenario()  the scenario, the flags' overrides checked as the
//                        keys they override
//   RunPlantProcess():
//     OpenBus()          the interface, the stop signal, real-time setup (--rt)
//     StartLog()         --out cleared of an older run's files, log.csv opened
//     Drive()            wait for hil-firmware, then the loop (lockstep: on
//                        the bus; real time: on the period clock)
//     WriteRecords()     log.csv finished, metrics.json with the bus timing
//     Verdict()          the exit code
// hil_plant_main.cpp only parses the flags. HOST-ONLY.
#pragma once

#include <string>

#include "common/config/scenario.hpp"
#include "common/host/cli.hpp"
#include "common/host/exit_codes.hpp"

namespace hil::plant {

// hil-plant's command line.
struct PlantProcessOptions {
  std::string scenario, out;
  host::BusNodeFlags bus;
  double rate_hz = 0;     // --rate [Hz]; 0: the scenario's
  double duration_s = 0;  // --duration [s]; 0: the scenario's
  double latency_s = -1;  // --latency [s]: lockstep simulates it, real time holds each Command
                          // this long; < 0: the scenario's (lockstep), none (real time)
};

/// The scenario of `o`, with --rate/--duration/--latency checked as the
/// scenario keys they override.
[[nodiscard]] config::Loaded<config::Scenario> LoadPlantScenario(const PlantProcessOptions& o);

/// One run of the plant on the bus, to its exit code (hil_plant_main.cpp's
/// list): the run directory is complete whenever the run started.
[[nodiscard]] host::ExitCode RunPlantProcess(const PlantProcessOptions& o,
                                             const config::Scenario& s);

}  // namespace hil::plant
