// hil-firmware: the Linux build of the firmware. Runs the control task on a
// SocketCAN interface against hil-plant, in lockstep (the plant owns time) or
// real time (clock_nanosleep on CLOCK_MONOTONIC, TIMER_ABSTIME). The process
// itself is firmware_process.hpp; this file is its command line.
//
//   hil-firmware SCENARIO.toml [--iface vcan0] [--lockstep | --realtime] [--rt]
//                [--priority N] [--scalar double|float|fixed] [--rate HZ] [--out DIR]
//                [--start-timeout S] [--peer-timeout S] [--phase-us US]
//                [--trigger state|timer] [--no-overrun-safe-state] [--quiet]
//
// Real time is event-triggered by default (--trigger state: each fresh State
// is answered at once); --trigger timer keeps the firmware's own period timer.
//
// Exit codes (common/host/exit_codes.hpp): 0 ok, 1 I/O error writing
// outputs, 2 bad arguments/scenario, 3 bus error, 4 peer timeout or protocol
// mismatch, 5 the record is incomplete or (real time) more than
// --max-safe-share of the periods were in the safe state, 130 SIGINT/SIGTERM
// (outputs complete).
#include <cstdio>
#include <map>
#include <string>

#include "common/config/scenario.hpp"
#include "common/host/cli.hpp"
#include "common/host/exit_codes.hpp"
#include "common/host/scalar_kind.hpp"
#include "firmware/platform/linux/firmware_process.hpp"

namespace {

using hil::host::ExitCode;
using hil::host::ToInt;

constexpr double kMaxRateHz = 1e6;    // [Hz]
constexpr double kMaxPhaseUs = 1e6;   // [µs]

void DefineFlags(CLI::App& app, hil::firmware::FirmwareOptions& o, double& phase_us) {
  using hil::host::FiniteIn;
  app.add_option("scenario", o.scenario, "scenario file (TOML; only its controller side is read)")
      ->required();
  hil::host::AddBusNodeFlags(app, o.bus);
  hil::host::AddScalarFlag(app, o.scalar);
  app.add_option("--rate", o.rate_hz, "control rate [Hz] instead of the scenario's")
      ->check(FiniteIn(0.0, kMaxRateHz, false));
  app.add_option("--out", o.out, "directory for firmware.csv/json and timing.csv");
  app.add_option("--phase-us", phase_us,
                 "real time: first wake this long after the start frame [us]")
      ->check(FiniteIn(0.0, kMaxPhaseUs))
      ->capture_default_str();
  app.add_option("--trigger", o.trigger,
                 "real time: what starts a period: state (each fresh State, at once) or timer "
                 "(the firmware's own clock_nanosleep grid)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, hil::firmware::Trigger>{{"state", hil::firmware::Trigger::kState},
                                                        {"timer", hil::firmware::Trigger::kTimer}}));
  app.add_option("--max-safe-share", o.max_safe_share,
                 "real time: exit 5 when more than this share of periods were in the safe state")
      ->check(FiniteIn(0.0, 1.0))
      ->capture_default_str();
  app.add_flag_callback(
      "--no-overrun-safe-state", [&o] { o.overrun_safe_state = false; },
      "real time: do not enter the safe state after consecutive overruns");
}

}  // namespace

int main(int argc, char** argv) {
  hil::firmware::FirmwareOptions o;
  double phase_us = o.phase_s * 1e6;
  CLI::App app{"hil-firmware: the control task on a SocketCAN interface"};
  DefineFlags(app, o, phase_us);
  if (const int rc = hil::host::ParseCommandLine(app, argc, argv); rc >= 0) return rc;
  o.phase_s = phase_us * 1e-6;
  auto loaded = hil::config::LoadControllerSide(o.scenario);
  if (!loaded) {
    std::fprintf(stderr, "hil-firmware: %s\n", loaded.error.Message().c_str());
    return ToInt(ExitCode::kBadInput);
  }
  const hil::config::ControllerSide& c = *loaded.value;
  if (o.rate_hz > 0) {  // checked exactly as the scenario key it overrides
    hil::config::RunSettings run = c.run;
    hil::config::RunOrigin origin;
    run.control_rate_hz = o.rate_hz;
    origin.rate = hil::config::RunOrigin::Flag("--rate", origin.rate);
    if (run.log_rate_hz > run.control_rate_hz) run.log_rate_hz = run.control_rate_hz;
    if (auto e = hil::config::CheckRun(run, o.scenario, origin)) {
      std::fprintf(stderr, "hil-firmware: %s\n", e->Message().c_str());
      return ToInt(ExitCode::kBadInput);
    }
  }
  return ToInt(hil::host::WithScalar(o.scalar, [&](auto tag) {
    using S = typename decltype(tag)::type;
    hil::firmware::FirmwareProcess<S> process(o, c);
    return process.Run();
  }));
}
