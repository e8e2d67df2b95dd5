// hil-firmware: the Linux build of the firmware. Runs the control task on a
// SocketCAN interface against hil-plant, in lockstep (the plant owns time) or
// real time (clock_nanosleep on CLOCK_MONOTONIC, TIMER_ABSTIME). The process
// itself is firmware_process.hpp; this file is its command line
// (common/host/process_main.hpp: flags -> load -> run -> exit code).
//
//   hil-firmware SCENARIO.toml [--iface vcan0] [--lockstep | --realtime] [--rt]
//                [--priority N] [--scalar double|float|fixed] [--rate HZ] [--out DIR]
//                [--start-timeout S] [--peer-timeout S] [--phase-us US]
//                [--trigger state|timer] [--extra-latency S] [--no-overrun-safe-state]
//                [--quiet]
//
// Real time is event-triggered by default (--trigger state: each fresh State
// is answered at once); --trigger timer keeps the firmware's own period timer.
//
// Exit codes: kExitCodes below (common/host/exit_codes.hpp; --help lists them).
#include <map>
#include <string>

#include "common/config/scenario.hpp"
#include "common/host/cli.hpp"
#include "common/host/process_main.hpp"
#include "common/host/scalar_kind.hpp"
#include "firmware/platform/linux/firmware_process.hpp"

namespace {

using hil::host::ExitCode;

constexpr double kMaxRateHz = 1e6;         // [Hz]
constexpr double kMaxPhaseUs = 1e6;        // [µs]
constexpr double kMaxExtraLatencyS = 1.0;  // [s]

struct Args {
  hil::firmware::FirmwareOptions o;
  double phase_us = hil::firmware::FirmwareOptions{}.phase_s * 1e6;  // --phase-us [µs]
};

void DefineFlags(CLI::App& app, Args& a) {
  using hil::host::FiniteIn;
  hil::firmware::FirmwareOptions& o = a.o;
  app.add_option("scenario", o.scenario, "scenario file (TOML; only its controller side is read)")
      ->required();
  hil::host::AddBusNodeFlags(app, o.bus);
  hil::host::AddScalarFlag(app, o.scalar);
  app.add_option("--rate", o.rate_hz, "control rate [Hz] instead of the scenario's")
      ->check(FiniteIn(0.0, kMaxRateHz, false));
  app.add_option("--out", o.out, "directory for firmware.csv/json and timing.csv");
  app.add_option("--phase-us", a.phase_us,
                 "real time: first wake this long after the start frame [us]")
      ->check(FiniteIn(0.0, kMaxPhaseUs))
      ->capture_default_str();
  app.add_option("--trigger", o.trigger,
                 "real time: what starts a period: state (each fresh State, at once) or timer "
                 "(the firmware's own clock_nanosleep grid)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, hil::firmware::Trigger>{
          {"state", hil::firmware::Trigger::kState}, {"timer", hil::firmware::Trigger::kTimer}}));
  app.add_option("--max-safe-share", o.max_safe_share,
                 "real time: exit 5 when more than this share of periods were in the safe state")
      ->check(FiniteIn(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--extra-latency", o.extra_latency_s,
                 "real time: a command delay after the bus the loop cannot measure (a drive's "
                 "dead time, hil-plant --latency) [s]: latency compensation adds it to its L; "
                 "no effect with compensation off")
      ->check(FiniteIn(0.0, kMaxExtraLatencyS));
  app.add_flag_callback(
      "--no-overrun-safe-state", [&o] { o.overrun_safe_state = false; },
      "real time: do not enter the safe state after consecutive overruns");
}

// The scenario's controller side; --rate is checked exactly as the scenario
// key it overrides.
hil::config::Loaded<hil::config::ControllerSide> Load(const Args& a) {
  auto loaded = hil::config::LoadControllerSide(a.o.scenario);
  if (!loaded || a.o.rate_hz <= 0) return loaded;
  hil::config::RunSettings run = loaded->run;
  hil::config::RunOrigin origin;
  run.control_rate_hz = a.o.rate_hz;
  origin.rate = hil::config::RunOrigin::Flag("--rate", origin.rate);
  if (run.log_rate_hz > run.control_rate_hz) run.log_rate_hz = run.control_rate_hz;
  if (auto e = hil::config::CheckRun(run, a.o.scenario, origin)) {
    return hil::config::Loaded<hil::config::ControllerSide>::Fail(*e);
  }
  return loaded;
}

ExitCode Run(const Args& a, const hil::config::ControllerSide& c) {
  hil::firmware::FirmwareOptions o = a.o;
  o.phase_s = a.phase_us * 1e-6;
  return hil::host::WithScalar(o.scalar, [&](auto tag) {
    using S = typename decltype(tag)::type;
    hil::firmware::FirmwareProcess<S> process(o, c);
    return process.Run();
  });
}

constexpr const char* kExitCodes =
    "Exit codes: 0 ok, 1 I/O error writing outputs, 2 bad arguments/scenario, 3 bus error,\n"
    "4 peer timeout or protocol mismatch, 5 firmware.csv is incomplete or (real time) more than\n"
    "--max-safe-share of the periods were in the safe state, 130 SIGINT/SIGTERM (outputs\n"
    "complete).";

constexpr hil::host::Program<Args> kProgram{
    "hil-firmware", "hil-firmware: the control task on a SocketCAN interface", kExitCodes,
    DefineFlags};

}  // namespace

int main(int argc, char** argv) { return hil::host::ProcessMain(kProgram, argc, argv, Load, Run); }
