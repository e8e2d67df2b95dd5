// Command lines of the host programs, on CLI11: one definition per flag,
// generated --help, range checks on every number, and one exit convention
// (a bad argument is exit 2 with CLI11's message naming the flag).
//
// The flags both bus processes (hil-firmware, hil-plant) share are defined
// once here, so that both spell and validate them the same way.
#pragma once

#include <cmath>
#include <map>
#include <string>

#include <CLI/CLI.hpp>

#include "common/host/exit_codes.hpp"
#include "common/host/scalar_kind.hpp"

namespace hil::host {

/// Accepts a finite number in [lo, hi] (or (lo, hi] when lo is excluded):
/// NaN and inf never pass (CLI11's Range lets NaN through).
inline CLI::Validator FiniteIn(double lo, double hi, bool lo_included = true) {
  const std::string desc = std::string(lo_included ? "[" : "(") + CLI::detail::to_string(lo) +
                           " - " + CLI::detail::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, lo_included, desc](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0') return "not a number: " + text;
        if (!std::isfinite(v)) return "not a finite number: " + text;
        if (v < lo || v > hi || (!lo_included && v == lo)) {
          return "out of range " + desc + ": " + text;
        }
        return std::string{};
      },
      desc);
}

/// Parses argv into `app`. Returns -1 to go on, or the exit code to return
/// now: 0 after --help, 2 (kBadInput) after a bad argument, the message
/// printed by CLI11 with the program's name.
[[nodiscard]] inline int ParseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : ToInt(ExitCode::kBadInput);
  }
  return -1;
}

/// --scalar double|float|fixed: the controller's scalar type.
inline void AddScalarFlag(CLI::App& app, ScalarKind& kind) {
  std::map<std::string, ScalarKind> names;
  for (int i = 0; i < 3; ++i) names[kScalarKindNames[i]] = static_cast<ScalarKind>(i);
  app.add_option("--scalar", kind, "controller scalar type: double, float or fixed (Q16)")
      ->transform(CLI::CheckedTransformer(names).description(""));
}

/// Flags of a process on the CAN bus (hil-firmware, hil-plant).
struct BusNodeFlags {
  std::string iface = "vcan0";
  bool lockstep = true;
  bool rt = false;                // mlockall + SCHED_FIFO + prefaulted stack
  int priority = 80;              // SCHED_FIFO priority with --rt
  double start_timeout_s = 30.0;  // waiting for the peer before the run [s]
  double peer_timeout_s = 10.0;   // peer silent this long during the run [s]
  bool quiet = false;
};

/// Longest timeout a flag accepts [s] (a day: beyond that it is a typo).
inline constexpr double kMaxTimeoutS = 86400.0;

inline void AddBusNodeFlags(CLI::App& app, BusNodeFlags& f) {
  app.add_option("--iface", f.iface, "CAN interface (vcan0, can0, ...)")->capture_default_str();
  auto* lockstep = app.add_flag_callback(
      "--lockstep", [&f] { f.lockstep = true; },
      "the plant owns time: one period per answered State (default)");
  auto* realtime = app.add_flag_callback(
      "--realtime", [&f] { f.lockstep = false; }, "both processes on their own clocks");
  lockstep->excludes(realtime);
  app.add_flag("--rt", f.rt, "mlockall, SCHED_FIFO, prefaulted stack");
  app.add_option("--priority", f.priority, "SCHED_FIFO priority with --rt")
      ->check(CLI::Range(1, 99))
      ->capture_default_str();
  app.add_option("--start-timeout", f.start_timeout_s, "wait for the peer this long [s]")
      ->check(FiniteIn(0.0, kMaxTimeoutS, false))
      ->capture_default_str();
  app.add_option("--peer-timeout", f.peer_timeout_s, "give up when the peer is silent this long [s]")
      ->check(FiniteIn(0.0, kMaxTimeoutS, false))
      ->capture_default_str();
  app.add_flag("--quiet", f.quiet, "no progress or summary on stderr");
}

}  // namespace hil::host
