// Sweep specifications (TOML, docs/sweep.md): a base scenario per controller,
// axes (value lists, linear or log grids, seeded distributions) and the runs
// they expand to. Each run's scenario is the base file's TOML with the axis
// values written into it, loaded by config::LoadScenarioText: it passes
// exactly the validation a scenario file passes.
//
// Run order: run r = point p × controllers + controller c (controllers
// fastest), point p = the mixed-radix digits of the axes, the last axis
// fastest. A distribution axis's value at point p is a pure function of
// (seed, axis index, p) (a counter-based hash, never a generator's position),
// so a run's values do not depend on which worker or array task runs it.
// Host-only.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/config/scenario.hpp"

namespace hil::plant::sweep {

// The axes a sweep may vary (docs/sweep.md, "Axes", says what each writes).
enum class AxisKind {
  kDeltaMin,         // delta_min: the schedule's lowest Δ; its dips scaled to it
  kDeltaDwell,       // delta_dwell_s: how long the lowest Δ lasts [s]
  kInertiaRatio,     // inertia_ratio: true m / the base scenario's m
  kBetaRatio,        // beta_ratio: true β / the controller's known β
  kGScale,           // g_scale: true α / the base scenario's α (amplitude of g)
  kControlRate,      // control_rate_hz [Hz]
  kCommandLatency,   // command_latency_s [s]
  kLossShare,        // loss_share: [fault.bus] frame-loss share each way
  kViscousRatio,     // viscous_ratio: true f_v / the base scenario's f_v
  kCoulombRatio,     // coulomb_ratio: true f_c / the base scenario's f_c
  kGShape,           // g_shape: the plant's restoring shape (strings: "sin", "linear", ...)
};

struct Axis {
  std::string name;  // as the spec spells it (and the table's column)
  AxisKind kind = AxisKind::kDeltaMin;
  enum class Source { kValues, kGrid, kUniform, kNormal } source = Source::kValues;
  std::vector<double> values;  // kValues, and kGrid once expanded
  std::vector<std::string> labels;  // g_shape: its values (AxisValue gives the index)
  double a = 0, b = 0;         // uniform: [min, max); normal: mean, sd
  double lo = -1e300, hi = 1e300;  // normal: optional truncation [min, max] (redrawn)
  std::size_t count = 0;       // points along this axis
};

struct Spec {
  std::string file;                      // the spec file as given
  std::vector<std::string> controllers;  // "spsd", "z00", "pd" (column values)
  std::vector<std::string> base_files;   // per controller, resolved against the spec's folder
  std::optional<double> duration_s;      // [run].duration_s of every run, if set
  uint64_t seed = 1;
  std::vector<Axis> axes;
  std::vector<std::string> metrics;      // the metric columns to keep (default: all)
  uint64_t points = 1;                   // product of the axes' counts
  [[nodiscard]] uint64_t runs() const { return points * controllers.size(); }
};

// One run of the sweep, ready to go.
struct RunPlan {
  uint64_t index = 0;      // run index (row order)
  uint64_t point = 0;      // its point (shared by every controller)
  uint64_t seed = 0;       // the point's seed (also [fault.bus].seed when the scenario has one)
  std::size_t controller = 0;
  std::vector<double> axis_values;  // in spec axis order
  config::Scenario scenario;
};

/// Parses and checks a spec file; the bases are loaded (and validated) once.
/// An error names the file, the key and the reason (exit 2).
[[nodiscard]] config::Loaded<Spec> LoadSpec(const std::string& path);
[[nodiscard]] config::Loaded<Spec> LoadSpecText(const std::string& text, const std::string& file);

/// Builds the runs of a spec: their scenarios from the bases' TOML.
class Expander {
 public:
  /// Reads the bases' TOML; error if one cannot be read or lacks what an axis needs.
  [[nodiscard]] static config::Loaded<std::shared_ptr<const Expander>> Make(const Spec& spec);
  /// Run `index` (< spec.runs()): its values and its validated scenario,
  /// or the loader's error (file = base file and the run, key, reason).
  [[nodiscard]] config::Loaded<RunPlan> Plan(uint64_t index) const;
  [[nodiscard]] const Spec& spec() const { return spec_; }
  ~Expander();

 private:
  struct Bases;
  Expander(Spec spec, std::unique_ptr<Bases> bases);
  Spec spec_;
  std::unique_ptr<Bases> bases_;
};

/// The point's seed: splitmix64 of (spec seed, point), < 2^53.
[[nodiscard]] uint64_t PointSeed(uint64_t seed, uint64_t point);
/// The value of axis `axis_index` at `point` (grid digit or seeded draw).
[[nodiscard]] double AxisValue(const Spec& spec, std::size_t axis_index, uint64_t point);
/// The table cell of axis `axis_index` at `point`: the number (%.10g) or the label.
[[nodiscard]] std::string AxisCell(const Spec& spec, std::size_t axis_index, uint64_t point);
/// Every axis name a spec may use.
[[nodiscard]] std::vector<std::string> AxisNames();

}  // namespace hil::plant::sweep
