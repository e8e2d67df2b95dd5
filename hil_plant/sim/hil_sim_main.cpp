// hil-sim: the closed loop in one process — the firmware's control task and
// the plant's lockstep stepper over the in-memory bus (closed_loop.hpp). The
// offline reference for the CAN bench. `hil-sim --help` lists the flags.
//
//   hil-sim SCENARIO.toml --out DIR [--rate HZ] [--latency S] [--duration S]
//           [--log-rate HZ] [--scalar double|float|fixed] [--quiet]
//   hil-sim SCENARIO.toml --check [--json] [--rate HZ] [--latency S]
//   hil-sim SCENARIO.toml --sweep --rates HZ,HZ,... --latencies S,S,... --out DIR
//
// Exit codes: kExitCodes below (common/host/exit_codes.hpp; --help lists them).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "common/config/scenario.hpp"
#include "common/host/csv_stream.hpp"
#include "common/host/cli.hpp"
#include "common/host/exit_codes.hpp"
#include "common/host/output_files.hpp"
#include "common/host/process_main.hpp"
#include "common/host/progress.hpp"
#include "common/host/scalar_kind.hpp"
#include "hil_plant/fmu/fmu_plant.hpp"
#include "hil_plant/run/design_report.hpp"
#include "hil_plant/run/run_output.hpp"
#include "hil_plant/run/run_plan.hpp"
#include "hil_plant/sim/scalar_dispatch.hpp"

namespace {

using hil::host::ExitCode;

// Bounds of the command-line numbers (the scenario loader applies its own).
constexpr double kMaxRateHz = 1e6;        // [Hz]
constexpr double kMaxLatencyS = 1.0;      // [s]
constexpr double kMaxDurationS = 1e5;     // [s]

struct Args {
  std::string scenario, out;
  hil::host::ScalarKind scalar = hil::host::ScalarKind::kDouble;
  double rate = 0, latency = -1, duration = 0, log_rate = 0;
  bool check = false, json = false, sweep = false, quiet = false;
  std::string compensate;  // "", "off", "matched" or L [s]
  std::vector<double> rates, latencies;
};

void DefineFlags(CLI::App& app, Args& a) {
  using hil::host::FiniteIn;
  app.add_option("scenario", a.scenario, "scenario file (TOML)")->required();
  app.add_option("--out", a.out, "run directory to write (log.csv, metrics.json)");
  app.add_option("--rate", a.rate, "control rate [Hz] instead of the scenario's")
      ->check(FiniteIn(0.0, kMaxRateHz, false));
  app.add_option("--latency", a.latency, "command latency [s] instead of the scenario's")
      ->check(FiniteIn(0.0, kMaxLatencyS));
  app.add_option("--duration", a.duration, "simulated duration [s] instead of the scenario's")
      ->check(FiniteIn(0.0, kMaxDurationS, false));
  app.add_option("--log-rate", a.log_rate, "log.csv rows per simulated second [Hz]")
      ->check(FiniteIn(0.0, kMaxRateHz, false));
  hil::host::AddScalarFlag(app, a.scalar);
  app.add_flag("--check", a.check, "print the design check and exit");
  app.add_flag("--json", a.json, "with --check: print the design check as JSON");
  app.add_flag("--sweep", a.sweep, "run every rate x latency of --rates/--latencies");
  app.add_option("--rates", a.rates, "sweep: control rates [Hz]")
      ->delimiter(',')
      ->check(FiniteIn(0.0, kMaxRateHz, false));
  app.add_option("--latencies", a.latencies, "sweep: command latencies [s]")
      ->delimiter(',')
      ->check(FiniteIn(0.0, kMaxLatencyS));
  app.add_flag("--quiet", a.quiet, "no design report or progress");
  app.add_option("--compensate", a.compensate,
                 "latency compensation instead of the scenario's [controller] setting: off, "
                 "matched (L = the simulated latency, per sweep cell) or L [s]")
      ->check([](const std::string& v) -> std::string {
        if (v == "off" || v == "matched") return "";
        char* end = nullptr;
        const double l = std::strtod(v.c_str(), &end);
        if (end == v.c_str() || *end != '\0' || !(l >= 0.0 && l <= 0.01)) {
          return "--compensate: off, matched, or a latency in [0, 0.01] s";
        }
        return "";
      });
}

// Cross-flag rules CLI11 cannot express; "" when the arguments are usable.
std::string CheckFlags(const Args& a) {
  if (!a.check && a.out.empty()) return "--out DIR is required";
  if (a.json && !a.check) return "--json goes with --check";
  if (a.sweep && (a.rates.empty() || a.latencies.empty())) {
    return "--sweep needs --rates and --latencies";
  }
  if (!a.sweep && (!a.rates.empty() || !a.latencies.empty())) {
    return "--rates/--latencies are for --sweep";
  }
  return "";
}

hil::config::RunSettings RunFor(const hil::config::Scenario& s, const Args& a,
                                hil::config::RunOrigin* origin) {
  return hil::plant::ApplyOverrides(s.controller.run, {a.rate, a.duration, a.latency, a.log_rate},
                                    origin);
}

// Every run the command line asks for passes the scenario's rules; the
// first that does not is the error (none when all do).
std::optional<hil::config::ConfigError> CheckRuns(const hil::config::Scenario& s, const Args& a) {
  hil::config::RunOrigin origin;
  const hil::config::RunSettings run = RunFor(s, a, &origin);
  if (auto e = hil::config::CheckOverrides(s, run, origin)) return e;
  if (!a.sweep) return std::nullopt;
  for (double rate : a.rates) {
    for (double lat : a.latencies) {
      hil::config::RunSettings r = run;
      hil::config::RunOrigin o = origin;
      r.control_rate_hz = rate;
      r.command_latency_s = lat;
      if (r.log_rate_hz > rate) r.log_rate_hz = rate;
      o.rate = hil::config::RunOrigin::Flag("--rates", "run.control_rate_hz");
      o.latency = hil::config::RunOrigin::Flag("--latencies", "run.command_latency_s");
      if (auto e = hil::config::CheckOverrides(s, r, o)) return e;
    }
  }
  return std::nullopt;
}

hil::plant::SimOptions OptionsFor(const hil::config::Scenario& s, const Args& a) {
  hil::config::RunOrigin origin;
  return hil::plant::OptionsFrom(RunFor(s, a, &origin));
}

// The scenario with --compensate applied for a run at `latency_s` (the
// scenario itself when the flag is absent).
hil::config::Scenario WithCompensation(const hil::config::Scenario& s, const Args& a,
                                       double latency_s) {
  hil::config::Scenario c = s;
  if (a.compensate.empty()) return c;
  const double l = a.compensate == "off"       ? 0.0
                   : a.compensate == "matched" ? latency_s
                                               : std::strtod(a.compensate.c_str(), nullptr);
  c.controller.compensation =
      l > 0.0 ? hil::control::LatencyCompensation::kFixed : hil::control::LatencyCompensation::kOff;
  c.controller.compensation_latency_s = l;
  return c;
}

// The FMU plant's log: warnings and errors on stderr.
void FmuLog(fmi2Status status, const std::string& category, const std::string& message) {
  if (status != fmi2OK) std::fprintf(stderr, "hil-sim: plant FMU [%s] %s\n", category.c_str(), message.c_str());
}

// The scenario's [plant.fmu], opened for one run (null: eq. (1)); an error is
// the scenario's (exit 2, printed here).
std::optional<std::unique_ptr<hil::fmu::FmuPlant>> OpenPlant(const hil::config::Scenario& s,
                                                             double duration_s) {
  auto fmu = hil::fmu::OpenScenarioPlant(s, duration_s, FmuLog);
  if (!fmu) {
    hil::host::PrintError("hil-sim", fmu.error.Message());
    return std::nullopt;
  }
  return std::move(*fmu.value);
}

// Why a run that did not complete stopped.
void ReportCut(const hil::fmu::FmuPlant* fmu, const std::string& out) {
  if (fmu != nullptr && !fmu->error().reason.empty()) {
    std::fprintf(stderr, "hil-sim: the plant FMU failed: %s: run cut (%s/log.csv holds its rows up "
                 "to the cut; no metrics.json)\n", fmu->error().Message().c_str(), out.c_str());
    return;
  }
  std::fprintf(stderr,
               "hil-sim: the control task did not answer a State: run cut (%s/log.csv holds "
               "its rows up to the cut; no metrics.json)\n",
               out.c_str());
}

ExitCode RunSweep(const hil::config::Scenario& scenario, const Args& a) {
  const hil::config::Scenario& s = scenario;  // --compensate applied per cell
  std::string rows = "rate_hz,latency_s,rms_error_after_5s_rad,peak_abs_tau_Nm,saturated_fraction\n";
  std::printf("%10s %12s %14s %12s %10s %s\n", "rate_hz", "latency_ms", "rms_after_5s",
              "peak_tau", "sat_%", "design");
  for (double rate : a.rates) {
    for (double lat : a.latencies) {
      hil::plant::SimOptions opt = OptionsFor(s, a);
      opt.control_rate_hz = rate;
      opt.command_latency_s = lat;
      if (opt.log_rate_hz > rate) opt.log_rate_hz = rate;
      auto fmu = OpenPlant(s, opt.duration_s);
      if (!fmu) return ExitCode::kBadInput;
      opt.dynamics = fmu->get();
      hil::plant::RunMetrics metrics;
      if (!hil::plant::RunWithScalar(a.scalar, WithCompensation(s, a, lat), opt, metrics, nullptr,
                                     {})) {
        std::fprintf(stderr, "hil-sim: the loop failed at %g Hz, %g s%s%s\n", rate, lat,
                     *fmu ? ": " : "", *fmu ? (*fmu)->error().Message().c_str() : "");
        return ExitCode::kRunFailed;
      }
      const hil::plant::MetricsSummary m = metrics.Summary();
      const auto d =
          hil::control::CheckDesign(hil::plant::DesignInputsFor(WithCompensation(s, a, lat), rate, lat));
      // A run shorter than 5 s has no RMS after 5 s: an empty cell, "n/a".
      const double peak = m.peak_abs_tau_Nm.value_or(NAN);
      const double sat = m.saturated_fraction.value_or(NAN);
      char rms_cell[32] = "", rms_text[32] = "n/a";
      if (m.rms_error_after_5s_rad) {
        std::snprintf(rms_cell, sizeof rms_cell, "%.6e", *m.rms_error_after_5s_rad);
        std::snprintf(rms_text, sizeof rms_text, "%.3e", *m.rms_error_after_5s_rad);
      }
      char line[256];
      std::snprintf(line, sizeof line, "%.10g,%.10g,%s,%.6g,%.6g\n", rate, lat, rms_cell, peak,
                    sat);
      rows += line;
      std::printf("%10.0f %12.3f %14s %12.4g %10.2f %s\n", rate, lat * 1e3, rms_text, peak,
                  100 * sat,
                  (d.compensation_latency_s > 0 ? d.compensation_enough : d.sampling_ok) ? "ok"
                                                                                         : "warn");
    }
  }
  const hil::host::Json j{{"scenario", s.controller.name}, {"T_Nm", s.plant.params.torque_limit_Nm}};
  hil::host::Status w = hil::host::MakeDirectory(a.out);
  if (w) w = hil::host::WriteTextFile(a.out + "/sweep.csv", rows.substr(0, rows.size() - 1));
  if (w) w = hil::host::WriteJsonFile(a.out + "/metrics.json", j);
  if (!w) {
    hil::host::PrintError("hil-sim", w.Message());
    return ExitCode::kIoError;
  }
  std::printf("hil-sim: wrote %s/sweep.csv (plot: tools/plot --sweep %s)\n", a.out.c_str(),
              a.out.c_str());
  return ExitCode::kOk;
}

constexpr std::size_t kLogQueueRows = std::size_t{1} << 15;  // ~4 MiB of rows

ExitCode RunOne(const hil::config::Scenario& s, const Args& a, hil::plant::SimOptions opt) {
  auto fmu = OpenPlant(s, opt.duration_s);
  if (!fmu) return ExitCode::kBadInput;
  opt.dynamics = fmu->get();
  hil::plant::RunMetrics metrics;
  // log.csv streams as the run goes (as log.csv.part, renamed at the end):
  // constant memory whatever the duration, and a killed run keeps its rows
  // but the last ~50 ms. Rows are formatted by a writer thread (another
  // core), and the engine waits when it is kLogQueueRows rows ahead.
  hil::plant::LogStream log(kLogQueueRows, false, hil::plant::LogStream::WhenFull::kWait);
  hil::host::Status w = hil::host::MakeDirectory(a.out);
  if (w) w = hil::host::ClearOutputs(a.out, hil::plant::RunDirectoryFiles());
  if (w) w = log.Start(a.out + "/log.csv");
  if (!w) {
    hil::host::PrintError("hil-sim", w.Message());
    return ExitCode::kIoError;
  }
  hil::host::ProgressLine progress("hil-sim", a.quiet);
  const auto t0 = std::chrono::steady_clock::now();
  const bool completed = hil::plant::RunWithScalar(
      a.scalar, s, opt, metrics, &log, [&](uint64_t k, uint64_t n) { progress.Show(k, n); });
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!completed) {
    ReportCut(fmu->get(), a.out);
    return ExitCode::kRunFailed;
  }
  if (w = log.Finish(); !w) {
    hil::host::PrintError("hil-sim", w.Message());
    return ExitCode::kIoError;
  }
  const hil::plant::MetricsSummary m = metrics.Summary();
  const hil::plant::RunDescription run{"sim", hil::host::ToString(a.scalar), opt.control_rate_hz,
                                       opt.command_latency_s, opt.duration_s};
  if (w = hil::plant::WriteRunDirectory(a.out, s, run, m, log.counts(), nullptr); !w) {
    hil::host::PrintError("hil-sim", w.Message());
    return ExitCode::kIoError;
  }
  std::printf("hil-sim: %s (%s, %s) at %.0f Hz, latency %.3g ms, %.1f s simulated in %.2f s\n",
              s.controller.name.c_str(), hil::control::ToString(s.controller.kind),
              hil::host::ToString(a.scalar), opt.control_rate_hz, opt.command_latency_s * 1e3,
              opt.duration_s, wall_s);
  std::fputs(hil::plant::MetricsText(m, s.plant.params.torque_limit_Nm).c_str(), stdout);
  std::printf("hil-sim: wrote %s/log.csv, %s/metrics.json\n", a.out.c_str(), a.out.c_str());
  if (const std::string why = hil::plant::NonFiniteErrorReason(m); !why.empty()) {
    std::fprintf(stderr, "hil-sim: %s\n", why.c_str());
    return ExitCode::kRunFailed;
  }
  return ExitCode::kOk;
}

// The scenario, and every run the flags ask for checked as the scenario keys
// they override.
hil::config::Loaded<hil::config::Scenario> Load(const Args& a) {
  auto loaded = hil::config::LoadScenario(a.scenario);
  if (!loaded) return loaded;
  if (auto e = CheckRuns(*loaded, a)) return hil::config::Loaded<hil::config::Scenario>::Fail(*e);
  return loaded;
}

// The design check, then (unless --check) one run or the sweep.
ExitCode Run(const Args& a, const hil::config::Scenario& as_loaded) {
  const hil::plant::SimOptions opt = OptionsFor(as_loaded, a);
  const hil::config::Scenario s = WithCompensation(as_loaded, a, opt.command_latency_s);

  const auto d = hil::control::CheckDesign(
      hil::plant::DesignInputsFor(s, opt.control_rate_hz, opt.command_latency_s));
  if (a.check && a.json) {
    hil::host::Json j = hil::plant::DesignJson(d);
    j["scenario"] = s.controller.name;
    j["scenario_file"] = s.file;
    if (s.plant.fmu.enabled()) {
      j["plant_fmu"] = {{"path", s.plant.fmu.path},
                        {"checked", false},
                        {"note", "the design check reads [plant]'s nominal parameters, not the FMU"}};
    }
    std::printf("%s\n", j.dump(2).c_str());
    return ExitCode::kOk;
  }
  if (!a.quiet || a.check) std::fputs(hil::plant::DesignText(d).c_str(), stdout);
  if ((!a.quiet || a.check) && s.plant.fmu.enabled()) {
    std::printf("plant: the FMU %s integrates the plant; the checks above read [plant]'s nominal\n"
                "  parameters, not the FMU's dynamics (its friction, restoring force and inertia\n"
                "  are not checked against Assumptions 1-4)\n",
                s.plant.fmu.path.c_str());
  }
  if (a.check) return ExitCode::kOk;
  if (a.sweep) return RunSweep(s, a);
  return RunOne(s, a, opt);
}

constexpr const char* kExitCodes =
    "Exit codes: 0 ok, 1 I/O error, 2 bad arguments or scenario (nothing written), 5 the loop\n"
    "did not complete.";

constexpr hil::host::Program<Args> kProgram{
    "hil-sim", "hil-sim: the closed loop (firmware control task + plant) in one process",
    kExitCodes, DefineFlags, CheckFlags};

}  // namespace

int main(int argc, char** argv) { return hil::host::ProcessMain(kProgram, argc, argv, Load, Run); }
