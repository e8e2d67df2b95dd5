// HIL test files (TOML, docs/hil_test.md): the scenario a case starts from,
// its overrides, timed actions, the modes it may run in and its checks, each
// with a window and a bound. Read through the one TOML layer
// (common/config/toml_reader.hpp); every value is validated at load, and the
// case's scenario is resolved (overrides and actions written into the
// scenario's TOML, then config::LoadScenarioText: exactly the validation a
// scenario file passes) before anything runs. An error names the file, the
// key and the reason. Host-only.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/config/scenario.hpp"

namespace hil::plant::test {

// The modes a case may name (sim: hil-sim, one process; lockstep: hil-plant +
// hil-firmware over vcan0, the plant owning time; realtime: both on the wall
// clock).
enum class Mode { kSim, kLockstep, kRealtime };
[[nodiscard]] const char* ToString(Mode m);
[[nodiscard]] std::optional<Mode> ModeFromString(const std::string& s);
[[nodiscard]] std::vector<std::string> ModeNames();

enum class CheckKind {
  kSettlingTime,       // s from t0 until |x̄| stays within band_rad up to t1
  kOvershoot,          // largest excursion past the step's end, share of the step
  kSteadyStateError,   // |mean x̄| over the window [rad]
  kRmsError,           // RMS x̄ over the window [rad]
  kMaxAbsError,        // max |x̄| over the window [rad]
  kNeverSaturated,     // periods with |τ| at T in the window (must be 0; no bound)
  kSaturatedShare,     // share of the window's periods with |τ| at T
  kMaxAbsTauOverT,     // max |τ| / T over the window
  kUGrows,             // mean |u| over the window / mean |u| over `baseline`
  kRmsErrorRatio,      // RMS x̄ / RMS x̄ of the `against` scenario's run (sim)
  kSafeStateWithin,    // periods from t0 to the first period in the safe state
  kRecoveredWithin,    // s from t0 until |x̄| ≤ band_rad, out of the safe state, to t1
  kLatencyP99,         // Command latency p99 [s] (real time)
  kOverrunShare,       // share of the firmware's periods that overran (real time)
  kFramesRejected,     // frames the plant rejected (bus counters)
  kBitIdentical,       // log.csv byte for byte equal to hil-sim's (no bound)
  kBusRecordComplete,  // candump.log holds every frame sent (no bound)
};
[[nodiscard]] const char* ToString(CheckKind k);
[[nodiscard]] std::vector<std::string> CheckKindNames();
/// Whether `k` can be evaluated in mode `m` (docs/hil_test.md's table).
[[nodiscard]] bool Evaluable(CheckKind k, Mode m);
/// Whether `k` is judged without a bound (the check itself says what holds).
[[nodiscard]] bool Boundless(CheckKind k);

struct Check {
  std::string name;   // unique in the file (default: the kind)
  std::string claim;  // what requirement or claim it checks (free text)
  CheckKind kind = CheckKind::kRmsError;
  std::vector<Mode> modes;                      // where it is judged (default: the case's modes)
  double t0_s = 0, t1_s = 0;                    // the window [s]
  std::optional<double> min, max;               // the bound: value >= min, value <= max
  double band_rad = 0;                          // settling_time, recovered_within
  double baseline_t0_s = 0, baseline_t1_s = 0;  // u_grows
  std::string against;       // rms_error_ratio: the other scenario (resolved path)
  std::string against_text;  // that scenario with the case's conditions, as TOML
};

struct Case {
  std::string file;  // the test file as given
  std::string name;  // [name] or the file's stem
  std::string description;
  std::string scenario_file;  // resolved against the test file's folder
  std::vector<Mode> modes;
  std::string scenario_text;             // the resolved scenario (overrides + actions) as TOML
  config::Scenario scenario;             // scenario_text, loaded and validated
  std::vector<std::string> live_faults;  // tools/run-hil --fault-at values (a bus mode only)
  std::vector<Check> checks;
  [[nodiscard]] bool Runs(Mode m) const;
  /// The case with only the checks judged in mode `m`.
  [[nodiscard]] Case For(Mode m) const;
};

// Overrides from the command line (hil-test --set KEY=VALUE), applied to
// every case after its file's own (a deliberately worse law, e.g.
// controller.spsd.k_a=[0,0,0,0]).
struct ExtraOverride {
  std::string key;    // dotted scenario key
  std::string value;  // a TOML value ("[0, 0, 0, 0]", "0.5", "\"z00\"")
};

/// Reads, validates and resolves one test file.
[[nodiscard]] config::Loaded<Case> LoadCase(const std::string& path,
                                            const std::vector<ExtraOverride>& extra = {});
[[nodiscard]] config::Loaded<Case> LoadCaseText(const std::string& text, const std::string& file,
                                                const std::vector<ExtraOverride>& extra = {});

/// "KEY=VALUE" split and VALUE parsed as TOML; the error names the flag.
[[nodiscard]] config::Loaded<ExtraOverride> ParseExtraOverride(const std::string& arg);

}  // namespace hil::plant::test
