// TOML scenario loader, on the TOML layer (toml_reader.hpp): the format's
// tables and values, validated as they are read.
#include "common/config/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "common/config/field_reader.hpp"
#include "common/config/key_reference.hpp"
#include "common/config/toml_reader.hpp"
#include "common/protocol/messages.hpp"

namespace hil::config {

namespace {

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

// Whether |x| [rad] lies within what the State frame carries (else the error).
bool WithinState(Table& t, const char* key, const std::string& what, double x_rad) {
  if (std::fabs(x_rad) <= kMaxReferenceRad) return true;
  t.Fail(key, what + " = " + NumberText(x_rad) +
                  " rad must lie within the position the State frame carries (+-" +
                  NumberText(kMaxReferenceRad) + " rad)");
  return false;
}

// shape = "table": table_file (relative to the scenario's folder) read and
// checked now; its rows shared by every copy of the controller side.
void ReadReferenceTable(Table& t, ControllerSide& c) {
  constexpr double kDefaultMaxStepS = 0.1;
  const double max_step_s =
      t.Has("table_max_step_s") ? t.InRange("table_max_step_s", 1e-6, 10.0) : kDefaultMaxStepS;
  const std::string name = t.Text("table_file");
  if (name.empty()) {
    if (t.ok()) t.Fail("table_file", "must name a CSV file");
    return;
  }
  const std::filesystem::path p(name);
  const std::string path =
      p.is_absolute() ? name : (std::filesystem::path(t.file()).parent_path() / p).string();
  auto data = std::make_shared<ReferenceTableData>();
  if (auto why = ReadReferenceCsv(path, max_step_s, kMaxReferenceRad, data.get())) {
    t.Fail("table_file", *why);
    return;
  }
  std::error_code ec;  // the record names the CSV absolutely (a run directory is elsewhere)
  const std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  if (!ec) data->file = absolute.lexically_normal().string();
  c.reference.table = data->View();
  c.reference_table = std::move(data);
}

// The rules between [reference]'s fields, and its range against the State's.
void CheckReference(Table& t, ControllerSide& c) {
  model::ReferenceTrajectory<double>& r = c.reference;
  using model::ReferenceShape;
  const bool table = r.shape == ReferenceShape::kTable;
  for (const char* key : {"table_file", "table_max_step_s"}) {
    if (!table && t.Has(key)) t.Fail(key, "only meaningful for shape = \"table\"");
  }
  switch (r.shape) {
    case ReferenceShape::kSinusoid: {
      const bool hz = t.Has("frequency_hz");
      if (hz == t.Has("angular_frequency_rad_s")) {
        t.Fail("frequency_hz", "give exactly one of frequency_hz, angular_frequency_rad_s");
      }
      if (hz) r.angular_frequency_rad_s = 2.0 * M_PI * t.NonNegative("frequency_hz");
      (void)WithinState(t, "amplitude_rad", "amplitude_rad + |offset_rad|",
                        r.amplitude_rad + std::fabs(r.offset_rad));
      return;
    }
    case ReferenceShape::kChirp:
      (void)WithinState(t, "amplitude_rad", "amplitude_rad + |offset_rad|",
                        r.amplitude_rad + std::fabs(r.offset_rad));
      return;
    case ReferenceShape::kMinimumJerk:
    case ReferenceShape::kTrapezoid:
      if (WithinState(t, "start_rad", "start_rad", r.start_rad)) {
        (void)WithinState(t, "goal_rad", "goal_rad", r.goal_rad);
      }
      return;
    case ReferenceShape::kStep:
      if (WithinState(t, "start_rad", "start_rad", r.start_rad)) {
        (void)WithinState(t, "step_rad", "start_rad + step_rad", r.start_rad + r.step_rad);
      }
      return;
    case ReferenceShape::kRamp:
      if (!(r.t_end_s > r.t_start_s)) {
        t.Fail("t_end_s", "must be > t_start_s (" + NumberText(r.t_start_s) + " s)");
      } else if (WithinState(t, "start_rad", "start_rad", r.start_rad)) {
        (void)WithinState(t, "rate_rad_s", "start_rad + rate_rad_s * (t_end_s - t_start_s)",
                          r.start_rad + r.rate_rad_s * (r.t_end_s - r.t_start_s));
      }
      return;
    case ReferenceShape::kTable:
      ReadReferenceTable(t, c);
      return;
  }
}

void ReadReference(Table& root, ControllerSide& c) {
  Table t = root.Sub("reference", true);
  ReadFields(t, c.reference);
  CheckReference(t, c);
  t.RejectUnknown();
}

// The chirp's highest frequency against the firmware's sampling (after [run]).
void CheckChirpSampling(Table& root, const ControllerSide& c) {
  if (c.reference.shape != model::ReferenceShape::kChirp) return;
  const double f_max = std::max(c.reference.f0_hz, c.reference.f1_hz);
  if (c.run.control_rate_hz > 0.0 && !(f_max < c.run.control_rate_hz / 2.0)) {
    root.Fail("reference.f1_hz", "the chirp's highest frequency " + NumberText(f_max) +
                                     " Hz must be below half the control rate (" +
                                     NumberText(c.run.control_rate_hz / 2.0) + " Hz)");
  }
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

// [plant.fmu]: the FMU's file (relative to the scenario), its variable map and
// parameters. Whether the variables exist is checked when the FMU is opened.
void ReadFmu(Table& plant, FmuPlantSpec& fmu) {
  Table t = plant.Sub("fmu", false);
  if (!t.present()) return;
  const std::string path = t.Text("path");
  if (!path.empty()) {
    namespace fs = std::filesystem;
    const fs::path p = fs::path(path).is_absolute()
                           ? fs::path(path)
                           : fs::absolute(fs::path(t.file()).parent_path() / path);
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) t.Fail("path", "'" + p.string() + "': no such FMU file");
    fmu.path = p.lexically_normal().string();
  }
  for (auto [key, out] : {std::pair{"torque_input", &fmu.torque_input},
                          std::pair{"position_output", &fmu.position_output},
                          std::pair{"velocity_output", &fmu.velocity_output}}) {
    if (t.Has(key)) *out = t.Text(key);
    if (out->empty()) t.Fail(key, "an FMU variable name (not empty)");
  }
  if (t.Has("plant_parameters")) {
    const toml::node* n = t.Node("plant_parameters");
    if (const auto b = n->value_exact<bool>()) {
      fmu.plant_parameters = *b;
    } else {
      t.Fail("plant_parameters", "must be true or false");
    }
  }
  Table params = t.Sub("parameters", false);
  for (const std::string& name : params.Keys()) {
    fmu.parameters.emplace_back(name, params.Number(name));
  }
  params.RejectUnknown();
  t.RejectUnknown();
}

void ReadPlant(Table& root, PlantSide& p) {
  Table t = root.Sub("plant", true);
  PlantTable plant;
  ReadFields(t, plant);
  ReadFmu(t, p.fmu);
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
  rows.push_back({"reference.table_file", "", "string (path)", "required",
                  "CSV of rows t_s,x_d_rad, relative to the scenario's folder (only when table)"});
  rows.push_back({"reference.table_max_step_s", "s", "in [1e-06, 10]", "0.1",
                  "largest step between rows; a coarser table is refused (only when table)"});
  rows.push_back({"run", "", "table", "required", "rates, length and latency of the run"});
  AppendKeys(&rows, "run", RunSettings{});
  rows.push_back({"e2e", "", "table", "optional", "the receive state machine (both ends)"});
  AppendKeys(&rows, "e2e", E2eSettings{});
  rows.push_back({"plant", "", "table", "required", "the plant's truth (the emulator only)"});
  AppendKeys(&rows, "plant", PlantTable{});
  rows.push_back({"plant.fmu", "", "table", "optional",
                  "an FMI 2.0 co-simulation FMU integrates the plant in place of eq. (1)"});
  rows.push_back({"plant.fmu.path", "", "string", "required",
                  "the .fmu file, relative to the scenario"});
  rows.push_back({"plant.fmu.torque_input", "", "string", "u_Nm",
                  "the input variable that receives τ [N·m]"});
  rows.push_back({"plant.fmu.position_output", "", "string", "x_rad",
                  "the output variable read as x [rad]"});
  rows.push_back({"plant.fmu.velocity_output", "", "string", "v_rad_s",
                  "the output variable read as ẋ [rad/s]"});
  rows.push_back({"plant.fmu.plant_parameters", "", "boolean", "false",
                  "set every [plant] key, x0_rad, v0_rad_s and max_substep_s as the FMU "
                  "parameter of that name (an FMU exported by this bench)"});
  rows.push_back({"plant.fmu.parameters", "", "table", "optional",
                  "NAME = number: start values set before initialization"});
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
  CheckChirpSampling(root, c);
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
  return ReadFile<ControllerSide>(path, "scenario file", ControllerSideFiller(path));
}

Loaded<Scenario> LoadScenario(const std::string& path) {
  return ReadFile<Scenario>(path, "scenario file", ScenarioFiller(path));
}

Loaded<ControllerSide> LoadControllerSideText(const std::string& text, const std::string& name) {
  return ReadText<ControllerSide>(text, name, ControllerSideFiller(name));
}

Loaded<Scenario> LoadScenarioText(const std::string& text, const std::string& name) {
  return ReadText<Scenario>(text, name, ScenarioFiller(name));
}

}  // namespace hil::config
