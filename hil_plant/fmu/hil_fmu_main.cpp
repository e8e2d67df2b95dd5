// hil-fmu: an FMI 2.0 co-simulation FMU on its own, before it goes on the bench.
//
//   hil-fmu info FMU                      the model description: interface, variables
//   hil-fmu run FMU [--start-time S] [--stop-time S] [--step-size S]
//                   [--start NAME=VALUE]... [--input CSV] [--outputs A,B] [--out CSV]
//
// `run` steps the FMU at fixed communication points (the default experiment's
// times and step size unless given) and writes time plus the chosen variables
// (default: every output) as CSV to --out (default: stdout), row by row.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "common/host/process_main.hpp"
#include "hil_plant/fmu/fmu_instance.hpp"
#include "hil_plant/fmu/fmu_run.hpp"

namespace {

using hil::host::ExitCode;

struct Args {
  std::string command;
  std::string fmu;
  double start_s = std::nan("");
  double stop_s = std::nan("");
  double step_s = std::nan("");
  std::vector<std::string> starts;
  std::string input;
  std::string outputs;
  std::string out;
  bool verbose = false;
};

void Define(CLI::App& app, Args& a) {
  app.add_option("command", a.command, "info | run")
      ->required()
      ->check(CLI::IsMember({"info", "run"}));
  app.add_option("fmu", a.fmu, "the FMU file (FMI 2.0, co-simulation)")->required();
  app.add_option("--start-time", a.start_s, "start time [s] (default: the FMU's, else 0)");
  app.add_option("--stop-time", a.stop_s, "stop time [s] (default: the FMU's, else 1)");
  app.add_option("--step-size", a.step_s,
                 "communication step [s] (default: the FMU's, else (stop - start) / 500)");
  app.add_option("--start", a.starts, "a start value NAME=VALUE (repeatable)");
  app.add_option("--input", a.input, "input table CSV: time, then one column per input");
  app.add_option("--outputs", a.outputs, "variables to write, comma-separated (default: outputs)");
  app.add_option("--out", a.out, "output CSV (default: stdout)");
  app.add_flag("--verbose", a.verbose, "print the FMU's log messages (warnings are always shown)");
}

constexpr const char* kExitCodes =
    "Exit codes: 0 the run reached the stop time (info: printed); 5 the FMU failed during the\n"
    "run (the rows before it are kept); 2 bad arguments, a bad input table or a bad FMU\n"
    "(missing, not a zip, wrong fmiVersion, no co-simulation, no linux64 binary, missing\n"
    "functions or variables): the message names the file and the cause.";

struct Loaded {
  std::unique_ptr<hil::fmu::FmuInstance> fmu;
  hil::fmu::RunSettings settings;
  std::unique_ptr<hil::fmu::InputTable> input;
};

hil::host::Result<std::vector<hil::fmu::StartValue>> ParseStarts(const Args& a) {
  using R = hil::host::Result<std::vector<hil::fmu::StartValue>>;
  std::vector<hil::fmu::StartValue> out;
  for (const std::string& s : a.starts) {
    const auto eq = s.find('=');
    char* end = nullptr;
    errno = 0;
    const double v = eq == std::string::npos ? 0 : std::strtod(s.c_str() + eq + 1, &end);
    if (eq == std::string::npos || eq == 0 || end == s.c_str() + eq + 1 || *end != '\0' ||
        errno == ERANGE || !std::isfinite(v)) {
      return R::Fail({"", "--start", "'" + s + "': expected NAME=VALUE with a finite number"});
    }
    out.push_back({s.substr(0, eq), v});
  }
  return R::Ok(out);
}

hil::host::Result<Loaded> Load(const Args& a) {
  using R = hil::host::Result<Loaded>;
  Loaded l;
  auto starts = ParseStarts(a);
  if (!starts) return R::Fail(starts.error);
  const bool verbose = a.verbose;
  auto fmu = hil::fmu::FmuInstance::Load(
      a.fmu, "hil-fmu", [verbose](fmi2Status st, const std::string& cat, const std::string& msg) {
        if (verbose || st != fmi2OK) std::fprintf(stderr, "hil-fmu: [%s] %s\n", cat.c_str(), msg.c_str());
      });
  if (!fmu) return R::Fail(fmu.error);
  l.fmu = std::move(*fmu.value);
  const auto& md = l.fmu->description();
  auto& s = l.settings;
  s.start_s = std::isnan(a.start_s) ? md.default_start_s.value_or(0.0) : a.start_s;
  s.stop_s = std::isnan(a.stop_s) ? md.default_stop_s.value_or(1.0) : a.stop_s;
  s.step_s = std::isnan(a.step_s) ? md.default_step_s.value_or((s.stop_s - s.start_s) / 500) : a.step_s;
  if (!std::isfinite(s.start_s) || !std::isfinite(s.stop_s) || !(s.stop_s > s.start_s)) {
    return R::Fail({"", "--stop-time", "the stop time must be finite and after the start time"});
  }
  if (!std::isfinite(s.step_s) || !(s.step_s > 0) || s.step_s > s.stop_s - s.start_s) {
    return R::Fail({"", "--step-size", "must be positive and at most stop - start"});
  }
  s.starts = std::move(*starts.value);
  for (const auto& sv : s.starts) {
    if (md.Find(sv.name) == nullptr) return R::Fail({a.fmu, sv.name, "no such variable (--start)"});
  }
  std::string names = a.outputs;
  for (std::size_t p; !names.empty(); names = p == std::string::npos ? "" : names.substr(p + 1)) {
    p = names.find(',');
    s.outputs.push_back(names.substr(0, p));
  }
  if (!a.input.empty()) {
    auto table = hil::fmu::ReadInputTable(a.input);
    if (!table) return R::Fail(table.error);
    l.input = std::make_unique<hil::fmu::InputTable>(std::move(*table.value));
  }
  return R::Ok(std::move(l));
}

std::string Num(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

void PrintInfo(const hil::fmu::ModelDescription& md) {
  std::printf("model %s (FMI %s), co-simulation '%s'%s\n", md.model_name.c_str(),
              md.fmi_version.c_str(), md.model_identifier.c_str(),
              md.can_handle_variable_step ? ", variable communication step" : "");
  std::printf("%-32s %6s %-20s %-8s %s\n", "variable", "vr", "causality", "type", "start");
  for (const auto& v : md.variables) {
    std::printf("%-32s %6u %-20s %-8s %s\n", v.name.c_str(), v.value_reference,
                hil::fmu::ToString(v.causality), hil::fmu::ToString(v.type),
                v.start ? Num(*v.start).c_str() : "-");
  }
}

ExitCode Run(const Args& a, Loaded& l) {
  if (a.command == "info") {
    PrintInfo(l.fmu->description());
    return ExitCode::kOk;
  }
  std::FILE* out = a.out.empty() ? stdout : std::fopen(a.out.c_str(), "w");
  if (out == nullptr) {
    hil::host::PrintError("hil-fmu", a.out + ": cannot write");
    return ExitCode::kIoError;
  }
  const hil::host::Status s = hil::fmu::RunStandalone(*l.fmu, l.settings, l.input.get(), out);
  if (out != stdout) std::fclose(out);
  if (!s) {
    hil::host::PrintError("hil-fmu", s.Message());
    // A binding error (unknown input column or output) is bad input; a
    // failure of the FMU while running is a failed run.
    return s.error().key.rfind("fmi2", 0) == 0 || s.error().key.rfind("setting", 0) == 0 ||
                   s.error().key.rfind("getting", 0) == 0
               ? ExitCode::kRunFailed
               : ExitCode::kBadInput;
  }
  return ExitCode::kOk;
}

}  // namespace

int main(int argc, char** argv) {
  static const hil::host::Program<Args> kProgram{"hil-fmu", "hil-fmu: an FMI 2.0 FMU on its own",
                                                 kExitCodes, Define};
  return hil::host::ProcessMain(kProgram, argc, argv, Load, Run);
}
