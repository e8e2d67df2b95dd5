// TOML scenario loader. Errors are values throughout: toml++ is used
// header-only with its exceptions off, so a syntax error comes back as a
// value, and the table readers record the first error instead of throwing
// (the target compiles with -fno-exceptions, which proves it).
#define TOML_HEADER_ONLY 1
#define TOML_EXCEPTIONS 0
#include "common/config/scenario.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <toml++/toml.h>
#include <utility>
#include <vector>

#include "common/config/field_reader.hpp"
#include "common/config/key_reference.hpp"
#include "common/protocol/messages.hpp"

namespace hil::config {

std::string ConfigError::Message() const {
  std::ostringstream o;
  o << file << ": ";
  if (!key.empty()) o << key << ": ";
  o << reason;
  return o.str();
}

namespace {

// The first error of one load; every table reader of the file shares it.
// Only the first failure is kept (what follows it is often its consequence),
// and the readers go on with harmless defaults (0, an allowed string, an
// absent table) so that parsing runs to its end without ever dereferencing
// what it did not find; the loader then discards the half-filled value.
class FirstError {
 public:
  explicit FirstError(std::string file) : file_(std::move(file)) {}

  void Record(const std::string& key, const std::string& reason) {
    if (!error_) error_ = ConfigError{file_, key, reason};
  }
  void Record(const ConfigError& e) {
    if (!error_) error_ = e;
  }
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] const std::optional<ConfigError>& error() const { return error_; }

 private:
  std::string file_;
  std::optional<ConfigError> error_;
};

// Reads one TOML table, remembering which keys were consumed so that unknown
// (misspelt) keys are reported instead of silently ignored. A null table
// reads as empty: an absent optional table, or one whose lookup failed.
class Table {
 public:
  Table(FirstError* errors, std::string prefix, const toml::table* t)
      : errors_(errors), prefix_(std::move(prefix)), t_(t) {}

  bool present() const { return t_ != nullptr; }

  std::string Key(const std::string& k) const { return prefix_.empty() ? k : prefix_ + "." + k; }

  const std::string& file() const { return errors_->file(); }
  void Record(const ConfigError& e) const { errors_->Record(e); }

  // A number in [lo, hi] (a physically meaningful range; lo > 0 excludes 0).
  double InRange(const std::string& k, double lo, double hi) {
    const double v = Number(k);
    if (!(v >= lo && v <= hi)) {
      Fail(k, "must be in [" + Str(lo) + ", " + Str(hi) + "] (got " + Str(v) + ")");
    }
    return v;
  }
  double InRange(const std::string& k, double lo, double hi, double fallback) {
    return Has(k) ? InRange(k, lo, hi) : (used_.insert(k), fallback);
  }

  // Records the error (if it is the first); the caller carries on with a default.
  void Fail(const std::string& k, const std::string& reason) const {
    errors_->Record(Key(k), reason);
  }

  // A table of the same file below this one (an array entry).
  Table Entry(const std::string& k, const toml::table* t) const {
    return Table(errors_, Key(k), t);
  }

  bool Has(const std::string& k) const { return t_ && t_->contains(k); }

  const toml::node* Node(const std::string& k) {
    used_.insert(k);
    return t_ ? t_->get(k) : nullptr;
  }

  double Number(const std::string& k) {
    const toml::node* n = Node(k);
    if (!n) {
      Fail(k, "missing (required)");
      return 0.0;
    }
    return AsNumber(k, *n);
  }

  double Number(const std::string& k, double fallback) {
    return Has(k) ? Number(k) : (used_.insert(k), fallback);
  }

  double Positive(const std::string& k) {
    const double v = Number(k);
    if (!(v > 0.0)) Fail(k, "must be > 0 (got " + Str(v) + ")");
    return v;
  }
  double Positive(const std::string& k, double fallback) {
    return Has(k) ? Positive(k) : (used_.insert(k), fallback);
  }
  double NonNegative(const std::string& k) {
    const double v = Number(k);
    if (!(v >= 0.0)) Fail(k, "must be >= 0 (got " + Str(v) + ")");
    return v;
  }
  double NonNegative(const std::string& k, double fallback) {
    return Has(k) ? NonNegative(k) : (used_.insert(k), fallback);
  }

  // One of `allowed`; on error the fallback, else the first allowed value.
  std::string String(const std::string& k, const std::vector<std::string>& allowed,
                     const std::string& fallback = "") {
    const std::string harmless = fallback.empty() ? allowed.front() : fallback;
    const toml::node* n = Node(k);
    if (!n) {
      if (fallback.empty()) Fail(k, "missing (required)");
      return harmless;
    }
    const auto s = n->value<std::string>();
    if (!s) {
      Fail(k, "must be a string");
      return harmless;
    }
    for (const auto& a : allowed) {
      if (*s == a) return *s;
    }
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    Fail(k, "unknown value \"" + *s + "\" (expected one of: " + list + ")");
    return harmless;
  }

  // Exactly `size` numbers (zeros on error).
  std::vector<double> Numbers(const std::string& k, std::size_t size) {
    std::vector<double> out(size, 0.0);
    const toml::node* n = Node(k);
    if (!n) {
      Fail(k, "missing (required)");
      return out;
    }
    const toml::array* a = n->as_array();
    if (!a) {
      Fail(k, "must be an array of " + std::to_string(size) + " numbers");
      return out;
    }
    if (a->size() != size) {
      Fail(k, "must have " + std::to_string(size) + " entries (got " + std::to_string(a->size()) +
                  ")");
      return out;
    }
    for (std::size_t i = 0; i < size; ++i) {
      out[i] = AsNumber(k + "[" + std::to_string(i) + "]", *a->get(i));
    }
    return out;
  }

  // On error (or if absent) a null table, which reads as empty.
  Table Sub(const std::string& k, bool required) {
    const toml::node* n = Node(k);
    if (!n) {
      if (required) Fail(k, "missing table (required)");
      return Table(errors_, Key(k), nullptr);
    }
    const toml::table* t = n->as_table();
    if (!t) Fail(k, "must be a table");
    return Table(errors_, Key(k), t);
  }

  // Null if absent or on error.
  const toml::array* Array(const std::string& k) {
    const toml::node* n = Node(k);
    if (!n) return nullptr;
    const toml::array* a = n->as_array();
    if (!a) Fail(k, "must be an array");
    return a;
  }

  // Call when done with a table: any key not consumed is an error.
  void RejectUnknown() const {
    if (!t_) return;
    for (const auto& [key, node] : *t_) {
      const std::string k(key.str());
      if (!used_.count(k)) {
        Fail(k, "unknown key");
        return;
      }
    }
  }

  static std::string Str(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  }

 private:
  // A finite number (0 on error).
  double AsNumber(const std::string& k, const toml::node& n) const {
    if (auto d = n.value_exact<double>()) {
      if (std::isfinite(*d)) return *d;
      Fail(k, "must be finite");
      return 0.0;
    }
    if (auto i = n.value_exact<int64_t>()) return static_cast<double>(*i);
    Fail(k, "must be a number");
    return 0.0;
  }

  FirstError* errors_;
  std::string prefix_;
  const toml::table* t_;
  std::set<std::string> used_;
};

// Longest latency the compensation may predict over [s]: 10 ms, ten periods
// at 1 kHz; beyond it a kinematic prediction is no longer a small correction.
constexpr double kMaxCompensationS = 0.01;

// The position the State frame carries [rad] (±134.217727): a reference
// beyond it can never be tracked over the bus.
constexpr double kMaxReferenceRad =
    static_cast<double>(protocol::kPositionRawMax) / protocol::kPositionScale;

// [controller]: the keys of the table itself and the selected law's table.
struct ControllerTable {
  control::ControllerKind kind = control::ControllerKind::kSpsd;
  double beta_s_rad = 0.0;
  model::RestoringForce<double> g{};
  control::SpsdConfig<double> spsd{};
  control::Z00Config<double> z00{};
  control::PdConfig<double> pd{};
  control::LatencyCompensation compensation = control::LatencyCompensation::kOff;
  double compensation_latency_s = 0.0;

  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    using fields::Optional;
    using fields::Range;
    using fields::Required;
    v(Required("kind", "", Range::Any(), "the law: spsd, z00 or pd"), s.kind...);
    v(Required("beta_s_rad", "s/rad", Range::NonNegative(), "β of tanh(β ẋ), known to the law"),
      s.beta_s_rad...);
    v(Optional("g", "", Range::Any(), "shape of g(x), known to the law").Inline(), s.g...);
    v(Required("spsd", "", Range::Any(), "SP-SD gains")
          .When(fields::KeyOf(control::ControllerKind::kSpsd)),
      s.spsd...);
    v(Required("z00", "", Range::Any(), "Z00 gains")
          .When(fields::KeyOf(control::ControllerKind::kZ00)),
      s.z00...);
    v(Required("pd", "", Range::Any(), "PD gains")
          .When(fields::KeyOf(control::ControllerKind::kPd)),
      s.pd...);
    v(Optional("compensation", "", Range::Any(), "latency compensation: off, fixed or measured")
          .Key("latency_compensation"),
      s.compensation...);
    v(Optional("compensation_latency_s", "s", Range::Closed(0.0, kMaxCompensationS),
               "L: the latency compensated (fixed: required, > 0)")
          .Key("latency_compensation_s"),
      s.compensation_latency_s...);
  }
};

// The rules between [controller]'s fields.
void CheckController(Table& t, const ControllerTable& c) {
  using control::LatencyCompensation;
  if (c.compensation == LatencyCompensation::kFixed && !(c.compensation_latency_s > 0.0)) {
    t.Fail("latency_compensation_s",
           t.Has("latency_compensation_s")
               ? "must be > 0 with latency_compensation = \"fixed\""
               : "missing (required with latency_compensation = \"fixed\")");
  }
  if (c.compensation == LatencyCompensation::kOff && c.compensation_latency_s > 0.0) {
    t.Fail("latency_compensation_s", "set, but latency_compensation = \"off\"");
  }
  // σ_1 and σ_2 bound their terms (> 0); a σ_aj bound of 0 switches estimate j off.
  const auto positive_bounds = [&t](const char* law, const control::Saturation<double>& s1,
                                    const control::Saturation<double>& s2) {
    if (!(s1.bound > 0.0)) t.Fail(std::string(law) + ".sigma1.bound", "must be > 0");
    if (!(s2.bound > 0.0)) t.Fail(std::string(law) + ".sigma2.bound", "must be > 0");
  };
  if (c.kind == control::ControllerKind::kSpsd)
    positive_bounds("spsd", c.spsd.sigma1, c.spsd.sigma2);
  if (c.kind == control::ControllerKind::kPd) positive_bounds("pd", c.pd.sigma1, c.pd.sigma2);
  if (c.kind == control::ControllerKind::kZ00 && (c.z00.phi0 < 0.0 || c.z00.phi0 > c.z00.phi_max)) {
    t.Fail("z00.phi0", "must be in [0, phi_max]");
  }
}

void ReadController(Table& root, ControllerSide& c) {
  Table t = root.Sub("controller", true);
  // Only the selected controller's table may be present: a stray table is
  // more likely a mistake than an intent.
  const toml::node* kind_node = t.present() ? t.Node("kind") : nullptr;
  const std::string kind = kind_node ? kind_node->value_or(std::string()) : std::string();
  const auto& laws = fields::EnumTable<control::ControllerKind>::kNames;
  const bool known = std::any_of(std::begin(laws), std::end(laws),
                                 [&kind](const auto& law) { return kind == law.key; });
  for (const auto& law : laws) {
    if (known && kind != law.key && t.Has(law.key)) {
      t.Fail(law.key, "table present but controller.kind = \"" + kind + "\"");
    }
  }
  ControllerTable ct;
  ReadFields(t, ct);
  CheckController(t, ct);
  t.RejectUnknown();
  c.kind = ct.kind;
  if (c.kind == control::ControllerKind::kSpsd) {
    c.spsd = ct.spsd;
    c.spsd.beta = ct.beta_s_rad;
    c.spsd.g = ct.g;
  } else if (c.kind == control::ControllerKind::kZ00) {
    c.z00 = ct.z00;
    c.z00.beta = ct.beta_s_rad;
  } else {
    c.pd = ct.pd;
    c.pd.beta = ct.beta_s_rad;
    c.pd.g = ct.g;
  }
  c.compensation = ct.compensation;
  c.compensation_latency_s = ct.compensation_latency_s;
}

// The rules between [reference]'s fields, and its range against the State's.
void CheckReference(Table& t, model::ReferenceTrajectory<double>& r) {
  const std::string limit = " must lie within the position the State frame carries (+-" +
                            NumberText(kMaxReferenceRad) + " rad)";
  if (r.shape == model::ReferenceShape::kSinusoid) {
    const bool hz = t.Has("frequency_hz");
    if (hz == t.Has("angular_frequency_rad_s")) {
      t.Fail("frequency_hz", "give exactly one of frequency_hz, angular_frequency_rad_s");
    }
    if (hz) r.angular_frequency_rad_s = 2.0 * M_PI * t.NonNegative("frequency_hz");
    const double reach = r.amplitude_rad + std::fabs(r.offset_rad);
    if (!(reach <= kMaxReferenceRad)) {
      t.Fail("amplitude_rad",
             "amplitude_rad + |offset_rad| = " + NumberText(reach) + " rad" + limit);
    }
    return;
  }
  if (!(std::fabs(r.start_rad) <= kMaxReferenceRad)) {
    t.Fail("start_rad", NumberText(r.start_rad) + " rad" + limit);
  }
  if (!(std::fabs(r.goal_rad) <= kMaxReferenceRad)) {
    t.Fail("goal_rad", NumberText(r.goal_rad) + " rad" + limit);
  }
}

void ReadReference(Table& root, ControllerSide& c) {
  Table t = root.Sub("reference", true);
  model::ReferenceTrajectory<double> r;
  ReadFields(t, r);
  CheckReference(t, r);
  t.RejectUnknown();
  c.reference = r;
}

void ReadRun(Table& root, RunSettings& run) {
  Table t = root.Sub("run", true);
  ReadFields(t, run);
  if (!t.Has("log_rate_hz")) run.log_rate_hz = std::min(1000.0, run.control_rate_hz);
  t.RejectUnknown();
  if (run.control_rate_hz > 0.0) {  // else already reported
    if (auto e = CheckRun(run, t.file())) t.Record(*e);
  }
}

// [plant]: the plant's parameters and its initial state.
struct PlantTable {
  model::PlantParams params{};
  model::PlantState initial{};

  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    using fields::Optional;
    using fields::Range;
    v(fields::Required("params", "", Range::Any(), "the plant of eq. (1)").Inline(), s.params...);
    v(Optional("initial_position_rad", "rad", Range::Closed(-1e6, 1e6), "x(0)"),
      s.initial.position_rad...);
    v(Optional("initial_velocity_rad_s", "rad/s", Range::Closed(-1e6, 1e6), "ẋ(0)"),
      s.initial.velocity_rad_s...);
  }
};

void ReadPlant(Table& root, PlantSide& p) {
  Table t = root.Sub("plant", true);
  PlantTable plant;
  ReadFields(t, plant);
  t.RejectUnknown();
  p.params = plant.params;
  p.initial = plant.initial;
}

// One segment of [fault] schedule: Δ = delta from t_s on.
struct SegmentTable {
  double t_s = 0.0;
  double delta = 0.0;
  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    v(fields::Required("t_s", "s", fields::Range::NonNegative(), "start of the segment"), s.t_s...);
    v(fields::Required("delta", "", fields::Range::Any(), "Δ from t_s on, in [delta_min, 1]"),
      s.delta...);
  }
};

// [fault]'s settings of the Δ schedule (Assumption 3).
struct ScheduleTable {
  double delta_min = 1.0;
  double min_dwell_s = 0.0;
  double max_jump = 1.0;
  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    using fields::Optional;
    using fields::Range;
    v(Optional("delta_min", "", Range::AboveUpTo(0.0, 1.0), "δ_m: the lowest Δ allowed")
          .DefaultText("the smallest delta of the schedule"),
      s.delta_min...);
    v(Optional("min_dwell_s", "s", Range::NonNegative(), "τ_d: minimum dwell between switches"),
      s.min_dwell_s...);
    v(Optional("max_jump", "", Range::Positive(), "c: largest jump between segments"),
      s.max_jump...);
  }
};

void ReadFault(Table& root, PlantSide& p) {
  Table t = root.Sub("fault", false);
  p.schedule = model::FaultSchedule::Healthy();
  if (!t.present()) return;
  // [fault.bus] and [fault.sensor]: ReadLinkFaults. Without them the Δ schedule is required.
  const bool link_faults = t.Node("bus") != nullptr;
  const bool sensor_faults = t.Node("sensor") != nullptr;
  if ((link_faults || sensor_faults) && !t.Has("schedule")) {
    t.RejectUnknown();
    return;
  }
  model::FaultSchedule s;
  const toml::array* a = t.Array("schedule");
  if (!a || a->empty()) {
    t.Fail("schedule", "missing: array of {t_s, delta} tables");
    return;
  }
  ScheduleTable settings;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string key = "schedule[" + std::to_string(i) + "]";
    const toml::table* e = a->get(i)->as_table();
    if (!e) t.Fail(key, "must be a table {t_s, delta}");
    Table entry = t.Entry(key, e);
    SegmentTable seg;
    ReadFields(entry, seg);
    entry.RejectUnknown();
    settings.delta_min = std::min(settings.delta_min, seg.delta);
    if (!s.Add(seg.t_s, seg.delta)) {
      t.Fail("schedule", "more than 32 segments");
      return;
    }
  }
  ReadFields(t, settings);
  s.set_delta_min(settings.delta_min);
  s.set_min_dwell_s(settings.min_dwell_s);
  s.set_max_jump(settings.max_jump);
  std::size_t bad = 0;
  const model::ScheduleError e = s.Validate(&bad);
  if (e == model::ScheduleError::kDeltaMinOutOfRange) {
    t.Fail("delta_min", ToString(e));
  } else if (e != model::ScheduleError::kOk) {
    t.Fail("schedule[" + std::to_string(bad) + "]", ToString(e));
  }
  t.RejectUnknown();
  p.schedule = s;
}

// [fault.bus] and [fault.sensor] (ReadFault lets them through unread).
void ReadLinkFaults(Table& root, PlantSide& p) {
  Table fault = root.Sub("fault", false);
  Table b = fault.Sub("bus", false);
  if (b.present()) {
    ReadFields(b, p.bus_faults);
    if (p.bus_faults.delay_s + p.bus_faults.jitter_s > 1.0) {
      b.Fail("delay_s", "delay_s + jitter_s must be <= 1 s");
    }
    b.RejectUnknown();
  }
  Table s = fault.Sub("sensor", false);
  if (s.present()) {
    ReadFields(s, p.sensor);
    s.RejectUnknown();
  }
}

// [supervision]: the plant's (the drive's) command timeout and its reaction.
void ReadSupervision(Table& root, PlantSide& p) {
  Table t = root.Sub("supervision", false);
  model::SupervisionConfig& c = p.supervision;
  c.command_limit_Nm = 10.0 * p.params.torque_limit_Nm;  // default: 10 T
  c.max_torque_Nm = 0.25 * p.params.torque_limit_Nm;     // default: T / 4
  if (!t.present()) return;
  ReadFields(t, c);
  if (c.max_torque_Nm > p.params.torque_limit_Nm) {
    t.Fail("max_torque_Nm", "must not exceed [plant] torque_limit_Nm");
  }
  t.RejectUnknown();
}

// [e2e]: read by both ends.
void ReadE2e(Table& root, E2eSettings& e) {
  Table t = root.Sub("e2e", false);
  if (!t.present()) return;
  ReadFields(t, e);
  t.RejectUnknown();
}

}  // namespace

std::vector<KeyRow> ScenarioKeys() {
  std::vector<KeyRow> rows = {
      {"scenario", "", "table", "optional", "the scenario's name and description"},
      {"scenario.name", "", "string", "the file's stem", "the scenario's name"},
      {"scenario.description", "", "string", "optional", "free text"},
      {"controller", "", "table", "required", "the control law (what the firmware knows)"}};
  AppendKeys(&rows, "controller", ControllerTable{});
  rows.push_back({"reference", "", "table", "required", "x_d(t), known to the firmware"});
  AppendKeys(&rows, "reference", model::ReferenceTrajectory<double>{});
  rows.push_back({"reference.frequency_hz", "Hz", ">= 0", "optional",
                  "ω / 2π (exactly one of this and angular_frequency_rad_s) (only when sinusoid)"});
  rows.push_back({"run", "", "table", "required", "rates, length and latency of the run"});
  AppendKeys(&rows, "run", RunSettings{});
  rows.push_back({"e2e", "", "table", "optional", "the receive state machine (both ends)"});
  AppendKeys(&rows, "e2e", E2eSettings{});
  rows.push_back({"plant", "", "table", "required", "the plant's truth (the emulator only)"});
  AppendKeys(&rows, "plant", PlantTable{});
  rows.push_back({"fault", "", "table", "optional", "the Δ schedule and the link faults"});
  rows.push_back({"fault.schedule", "", "array of tables",
                  "required unless [fault.bus] or "
                  "[fault.sensor] only",
                  "Δ(t), piecewise constant (at most 32 segments)"});
  AppendKeys(&rows, "fault.schedule[]", SegmentTable{});
  AppendKeys(&rows, "fault", ScheduleTable{});
  rows.push_back({"fault.bus", "", "table", "optional", "seeded faults of the link"});
  AppendKeys(&rows, "fault.bus", model::BusFaultConfig{});
  rows.push_back({"fault.sensor", "", "table", "optional", "faults of the position sensor"});
  AppendKeys(&rows, "fault.sensor", model::SensorFaultConfig{});
  rows.push_back({"supervision", "", "table", "optional", "the drive's command timeout"});
  AppendKeys(&rows, "supervision", model::SupervisionConfig{});
  return rows;
}

std::string KeyReferenceDocument() {
  return "# Scenario keys\n\n"
         "Generated from the config structs' field lists (common/model/fields.hpp) by\n"
         "tests/config/field_list_test.cpp (`HIL_UPDATE_DOCS=1` rewrites it); the loader\n"
         "reads exactly these keys and refuses any other. A key marked \"only when X\" is\n"
         "read only when its table's selector (shape, restoring, kind) is X. Rules between\n"
         "keys are in common/config/scenario.cpp (e.g. the reference within the State's\n"
         "position range, +-" +
         NumberText(kMaxReferenceRad) + " rad).\n\n" + KeyTable(ScenarioKeys());
}

namespace {

// The text of the scenario file at `path`, or why there is none to parse.
// An empty file or a directory would otherwise parse as an empty table and be
// reported as a missing [controller], which sends the user looking in the
// wrong place.
std::optional<std::string> ReadScenarioText(const std::string& path, ConfigError* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (status.type() == fs::file_type::not_found) {
    *error = {path, "", "no such file"};
    return std::nullopt;
  }
  if (ec) {
    *error = {path, "", "cannot be read: " + ec.message()};
    return std::nullopt;
  }
  if (fs::is_directory(status)) {
    *error = {path, "", "is a directory, not a scenario file"};
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = {path, "", std::string("cannot be read: ") + std::strerror(errno)};
    return std::nullopt;
  }
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) {
    *error = {path, "", std::string("cannot be read: ") + std::strerror(errno)};
    return std::nullopt;
  }
  return text;  // an empty one is LoadText's to refuse
}

// Where `text` breaks the character rules of TOML 1.0 (UTF-8; no control
// character but tab, LF and CR; non-ASCII only inside comments and strings,
// bare keys and values being ASCII), as "line L, column C: what", or "" when
// it keeps them. Checked before toml++ sees the text: Debian's toml++ 3.3.0
// reaches __builtin_unreachable (undefined behaviour) on some of these bytes
// and asserts on a NUL byte (tests/data/toml_unreachable.toml): its
// is_non_ascii_horizontal_whitespace() has no case for U+00A1..U+0499 and
// U+FB06..U+FEFE, and the parser asks it about every non-ASCII character
// outside a comment or a string (tests/fuzz found `a = [1, π]`), so such
// characters must never get to it. A BOM at the very start is allowed.
//
// The comment and string tracking follows TOML's lexical rules closely
// enough for that: a quote opens a string only where a key or a value may
// begin (at the line's start or after = [ , { or, before the line's =, .;
// blanks aside: inside a
// bare value toml++ reads a quote as part of it, and tests/fuzz found
// `x = 0tttt::'<U+FEF8>` reaching the unreachable branch that way); "..." and
// '...' end at the line's end (toml++ stops there with an error, reading no
// further), \ escapes the next character in basic strings, and a multi-line
// string closes on a run of 3 to 5 quotes.
std::string BadCharacter(const std::string& text) {
  enum class In { kCode, kComment, kBasic, kLiteral, kMultiBasic, kMultiLiteral };
  In in = In::kCode;
  std::size_t line = 1, column = 1;
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  auto at = [&](const std::string& what) {
    return "line " + std::to_string(line) + ", column " + std::to_string(column) + ": " + what;
  };
  auto run_of = [&](std::size_t i, unsigned char q) {
    std::size_t k = 0;
    while (i + k < n && p[i + k] == q) ++k;
    return k;
  };
  // At quote q inside a string of q: a one-line string ends here; a
  // multi-line one on a run of 3 to 5 quotes. The bytes it consumes.
  auto close_at = [&](std::size_t i, unsigned char q) -> std::size_t {
    if (in == In::kBasic || in == In::kLiteral) {
      in = In::kCode;
      return 1;
    }
    const std::size_t run = run_of(i, q);
    if (run < 3) return 1;
    in = In::kCode;
    return std::min<std::size_t>(run, 5);
  };
  unsigned char last = 0;  // the last non-blank character of code on this line (0: none)
  bool seen_equals = false;  // on this line: after it, '.' is inside a bare value
  auto opens_string = [&]() {
    return last == 0 || last == '=' || last == '[' || last == ',' || last == '{' ||
           (last == '.' && !seen_equals);
  };
  // After a line-ending backslash in a multi-line basic string toml++ skips
  // whitespace and asks is_horizontal_whitespace() about the next character:
  // that one must be ASCII too (tests/fuzz found it).
  bool trimming = false;
  std::size_t i = 0;
  if (n >= 3 && p[0] == 0xEF && p[1] == 0xBB && p[2] == 0xBF) i = 3;  // BOM
  while (i < n) {
    const unsigned char c = p[i];
    if (trimming && c != ' ' && c != '\t' && c != '\r' && c != '\n') {
      if (c >= 0x80) {
        return at("non-ASCII character right after a line-ending backslash (not readable here)");
      }
      trimming = false;
    }
    if (c < 0x80) {
      if (c == 0) return at("NUL byte (not allowed in TOML)");
      if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02X", c);
        return at(std::string("control character ") + hex + " (not allowed in TOML)");
      }
      if (c == '\r' && (i + 1 >= n || p[i + 1] != '\n')) return at("CR not followed by LF");
      std::size_t len = 1;  // bytes this step consumes (all on one line)
      if (c == '\n') {
        if (in == In::kComment || in == In::kBasic || in == In::kLiteral) in = In::kCode;
        last = 0;
        seen_equals = false;
        ++line;
        column = 1;
        ++i;
        continue;
      }
      switch (in) {
        case In::kCode:
          if (c == '#') {
            in = In::kComment;
          } else if ((c == '"' || c == '\'') && opens_string()) {
            const bool multi = run_of(i, c) >= 3;
            in = c == '"' ? (multi ? In::kMultiBasic : In::kBasic)
                          : (multi ? In::kMultiLiteral : In::kLiteral);
            len = multi ? 3 : 1;
          }
          if (c == '=') seen_equals = true;
          if (c != ' ' && c != '\t') last = c;  // a string's close sets it to its quote
          break;
        case In::kComment:
          break;
        case In::kBasic:
        case In::kMultiBasic:
          if (c == '\\' && i + 1 < n && p[i + 1] >= 0x80) {
            // No escape is non-ASCII, and toml++ asks whether it is whitespace.
            return at("non-ASCII character after a backslash (no such escape)");
          }
          if (c == '\\' && in == In::kMultiBasic) {
            std::size_t j = i + 1;
            while (j < n && (p[j] == ' ' || p[j] == '\t' || p[j] == '\r')) ++j;
            if (j < n && p[j] == '\n') trimming = true;  // a line-ending backslash
          }
          if (trimming) {
            // the backslash alone: the blanks and newlines after it follow
          } else if (c == '\\' && i + 1 < n && p[i + 1] != '\n' && p[i + 1] < 0x80) {
            len = 2;  // an escaped character (a non-ASCII one is checked as itself)
          } else if (c == '"') {
            len = close_at(i, c);
            if (in == In::kCode) last = c;
          }
          break;
        case In::kLiteral:
        case In::kMultiLiteral:
          if (c == '\'') {
            len = close_at(i, c);
            if (in == In::kCode) last = c;
          }
          break;
      }
      i += len;
      column += len;
      continue;
    }
    // A multi-byte sequence: its length from the lead byte, then the
    // continuation bytes, then no overlong form, surrogate or code point
    // beyond U+10FFFF.
    const std::size_t len = (c & 0xE0) == 0xC0 ? 2 : (c & 0xF0) == 0xE0 ? 3 : (c & 0xF8) == 0xF0 ? 4 : 0;
    if (len == 0 || i + len > n) return at("invalid UTF-8");
    uint32_t cp = c & (len == 2 ? 0x1F : len == 3 ? 0x0F : 0x07);
    for (std::size_t j = 1; j < len; ++j) {
      if ((p[i + j] & 0xC0) != 0x80) return at("invalid UTF-8");
      cp = (cp << 6) | (p[i + j] & 0x3F);
    }
    const uint32_t min_cp = len == 2 ? 0x80 : len == 3 ? 0x800 : 0x10000;
    if (cp < min_cp || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
      return at("invalid UTF-8");
    }
    if (in == In::kCode) {
      return at("non-ASCII character outside a comment or a string (keys and values are ASCII)");
    }
    if (in != In::kComment && ((cp >= 0xA1 && cp <= 0x499) || (cp >= 0xFB06 && cp <= 0xFEFE))) {
      // toml++ 3.3.0 cannot classify these, and several paths of its parser ask.
      return at("character the TOML parser cannot read in a string (U+00A1..U+0499, "
                "U+FB06..U+FEFE: only in comments)");
    }
    i += len;
    ++column;
  }
  return "";
}

// Parses and validates `text` as the scenario file `path` (the name every
// error carries).
template <typename T, typename Fill>
Loaded<T> LoadText(const std::string& text, const std::string& path, Fill fill) {
  Loaded<T> out;
  if (text.empty()) {
    out.error = {path, "", "the file is empty"};
    return out;
  }
  if (const std::string bad = BadCharacter(text); !bad.empty()) {
    out.error = {path, "", bad};
    return out;
  }
  toml::parse_result parsed = toml::parse(text, path);
  if (!parsed) {
    const auto& err = parsed.error();
    std::ostringstream reason;
    reason << "TOML syntax error at line " << err.source().begin.line << ", column "
           << err.source().begin.column << ": " << err.description();
    out.error = {path, "", reason.str()};
    return out;
  }
  if (parsed.table().empty()) {
    out.error = {path, "", "the file is empty (only comments or white space)"};
    return out;
  }
  FirstError errors(path);
  T value{};
  Table root(&errors, "", &parsed.table());
  fill(root, value);
  if (errors.error()) {
    out.error = *errors.error();
  } else {
    out.value = std::move(value);
  }
  return out;
}

template <typename T, typename Fill>
Loaded<T> Load(const std::string& path, Fill fill) {
  Loaded<T> out;
  const std::optional<std::string> text = ReadScenarioText(path, &out.error);
  if (!text) return out;
  return LoadText<T>(*text, path, fill);
}

std::string ScenarioName(Table& root, const std::string& path) {
  Table s = root.Sub("scenario", false);
  std::string name = std::filesystem::path(path).stem().string();
  if (s.present()) {
    if (const toml::node* n = s.Node("name")) {
      if (auto v = n->value<std::string>()) name = *v;
      else s.Fail("name", "must be a string");
    }
    s.Node("description");
    s.RejectUnknown();
  }
  return name;
}

void FillControllerSide(Table& root, ControllerSide& c, const std::string& path) {
  c.name = ScenarioName(root, path);
  ReadController(root, c);
  ReadReference(root, c);
  ReadRun(root, c.run);
  ReadE2e(root, c.e2e);
}

}  // namespace

std::optional<ConfigError> CheckRun(const RunSettings& run, const std::string& file,
                                    const RunOrigin& origin) {
  auto fail = [&](const std::string& key, const std::string& reason) {
    return std::optional<ConfigError>(ConfigError{file, key, reason});
  };
  if (!(run.control_rate_hz > 0.0) || !std::isfinite(run.control_rate_hz)) {
    return fail(origin.rate, "must be a finite number > 0 (got " + Table::Str(run.control_rate_hz) + ")");
  }
  const double period_s = 1.0 / run.control_rate_hz;
  if (period_s < control::kMinPeriodS || period_s > control::kMaxPeriodS) {
    return fail(origin.rate, "must give a period between 1 us and 50 ms (got " +
                                 Table::Str(run.control_rate_hz) + " Hz)");
  }
  if (!(run.duration_s > 0.0) || !std::isfinite(run.duration_s)) {
    return fail(origin.duration, "must be a finite number > 0 (got " + Table::Str(run.duration_s) + ")");
  }
  const double periods = run.duration_s * run.control_rate_hz;
  if (periods < kMinRunPeriods - 1e-9) {
    return fail(origin.duration, "must cover at least " + Table::Str(kMinRunPeriods) +
                                     " control periods (got " + Table::Str(periods) + ")");
  }
  if (periods > kMaxRunPeriods) {
    return fail(origin.duration, "must cover at most " + Table::Str(kMaxRunPeriods) +
                                     " control periods, what the record holds (got " +
                                     Table::Str(periods) + ")");
  }
  if (!(run.command_latency_s >= 0.0 && run.command_latency_s <= kMaxCommandLatencyS)) {
    return fail(origin.latency, "must be in [0, " + Table::Str(kMaxCommandLatencyS) + "] s (got " +
                                    Table::Str(run.command_latency_s) + ")");
  }
  if (!(run.max_substep_s >= period_s / kMaxSubstepsPerPeriod && run.max_substep_s <= kMaxSubstepS)) {
    return fail(origin.max_substep, "must be in [period / " + Table::Str(kMaxSubstepsPerPeriod) +
                                        " = " + Table::Str(period_s / kMaxSubstepsPerPeriod) +
                                        ", " + Table::Str(kMaxSubstepS) + "] s (got " +
                                        Table::Str(run.max_substep_s) + ")");
  }
  if (!(run.log_rate_hz > 0.0) || run.log_rate_hz > run.control_rate_hz) {
    return fail(origin.log_rate, "must be > 0 and not exceed the control rate " +
                                     Table::Str(run.control_rate_hz) + " Hz (got " +
                                     Table::Str(run.log_rate_hz) + ")");
  }
  return std::nullopt;
}

std::optional<ConfigError> CheckIntegration(const model::PlantParams& p, const RunSettings& run,
                                            const std::string& file, const RunOrigin& origin) {
  if (!(p.inertia_kg_m2 > 0.0) || !(run.control_rate_hz > 0.0)) return std::nullopt;  // reported
  const double g_slope = p.g.shape == model::RestoringShape::kNone         ? 0.0
                         : p.g.shape == model::RestoringShape::kSaturating ? 1.0 / p.g.x_scale_rad
                                                                           : 1.0;
  const double rate_1_s = (p.viscous_Nm_s_rad + p.coulomb_Nm * p.beta_s_rad) / p.inertia_kg_m2 +
                          std::sqrt(p.alpha_Nm * g_slope / p.inertia_kg_m2);
  const double h_s = std::min(run.max_substep_s, 1.0 / run.control_rate_hz);
  if (!(h_s * rate_1_s <= kMaxRk4StepStiffness)) {
    return ConfigError{file, origin.max_substep,
                       "the RK4 step " + Table::Str(h_s) + " s times the plant's fastest rate " +
                           Table::Str(rate_1_s) + " 1/s (from plant.inertia_kg_m2, friction, " +
                           "alpha) is " + Table::Str(h_s * rate_1_s) + " > " +
                           Table::Str(kMaxRk4StepStiffness) +
                           ": the integration diverges; lower max_substep_s or check the plant"};
  }
  return std::nullopt;
}

std::optional<ConfigError> CheckOverrides(const Scenario& s, const RunSettings& run,
                                          const RunOrigin& origin) {
  if (auto e = CheckRun(run, s.file, origin)) return e;
  return CheckIntegration(s.plant.params, run, s.file, origin);
}

namespace {

auto ControllerSideFiller(const std::string& path) {
  return [path](Table& root, ControllerSide& c) {
    FillControllerSide(root, c, path);
    // [plant] and [fault] belong to the emulator: mark them consumed unread.
    root.Node("plant");
    root.Node("fault");
    root.Node("supervision");
    root.RejectUnknown();
  };
}

auto ScenarioFiller(const std::string& path) {
  return [path](Table& root, Scenario& s) {
    s.file = path;
    FillControllerSide(root, s.controller, path);
    ReadPlant(root, s.plant);
    ReadFault(root, s.plant);
    ReadLinkFaults(root, s.plant);
    ReadSupervision(root, s.plant);
    root.RejectUnknown();
    if (auto e = CheckIntegration(s.plant.params, s.controller.run, path)) root.Record(*e);
  };
}

}  // namespace

Loaded<ControllerSide> LoadControllerSide(const std::string& path) {
  return Load<ControllerSide>(path, ControllerSideFiller(path));
}

Loaded<Scenario> LoadScenario(const std::string& path) {
  return Load<Scenario>(path, ScenarioFiller(path));
}

Loaded<ControllerSide> LoadControllerSideText(const std::string& text, const std::string& name) {
  return LoadText<ControllerSide>(text, name, ControllerSideFiller(name));
}

Loaded<Scenario> LoadScenarioText(const std::string& text, const std::string& name) {
  return LoadText<Scenario>(text, name, ScenarioFiller(name));
}

}  // namespace hil::config
