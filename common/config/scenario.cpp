// TOML scenario loader, on the TOML layer (toml_reader.hpp): the format's
// tables and values, validated as they are read.
#include "common/config/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "common/config/toml_reader.hpp"

namespace hil::config {

namespace {

control::Saturation<double> ParseSaturation(Table& t, bool allow_zero) {
  control::Saturation<double> s;
  const std::string shape = t.String("shape", {"tanh", "linear_tanh"}, "tanh");
  s.shape = shape == "tanh" ? control::SaturationShape::kTanh
                            : control::SaturationShape::kLinearTanh;
  s.bound = allow_zero ? t.NonNegative("bound") : t.Positive("bound");
  if (s.shape == control::SaturationShape::kLinearTanh) {
    s.knee = t.Number("knee", 0.5);
    if (!(s.knee > 0.0 && s.knee < 1.0)) t.Fail("knee", "must be in (0, 1)");
  } else if (t.Has("knee")) {
    t.Fail("knee", "only meaningful for shape = \"linear_tanh\"");
  }
  t.RejectUnknown();
  return s;
}

control::Saturation<double> ReadSaturation(Table& parent, const std::string& key) {
  Table t = parent.Sub(key, true);
  return ParseSaturation(t, false);
}

model::RestoringForce<double> ReadRestoring(Table& t) {
  model::RestoringForce<double> g;
  const std::string shape = t.String("restoring", {"none", "linear", "sin", "saturating"}, "none");
  if (shape == "none") g.shape = model::RestoringShape::kNone;
  if (shape == "linear") g.shape = model::RestoringShape::kLinear;
  if (shape == "sin") g.shape = model::RestoringShape::kSine;
  if (shape == "saturating") {
    g.shape = model::RestoringShape::kSaturating;
    g.x_scale_rad = t.Positive("restoring_scale_rad");
  } else if (t.Has("restoring_scale_rad")) {
    t.Fail("restoring_scale_rad", "only meaningful for restoring = \"saturating\"");
  }
  return g;
}

control::Vec4<double> ToVec4(const std::vector<double>& v) {
  control::Vec4<double> out;
  for (int j = 0; j < 4; ++j) out(j) = v[static_cast<std::size_t>(j)];
  return out;
}

// Longest latency the compensation may predict over [s]: 10 ms, ten periods
// at 1 kHz; beyond it a kinematic prediction is no longer a small correction.
constexpr double kMaxCompensationS = 0.01;

void ReadController(Table& root, ControllerSide& c) {
  Table t = root.Sub("controller", true);
  const std::string kind = t.String("kind", {"spsd", "z00", "pd"});
  c.kind = kind == "spsd" ? control::ControllerKind::kSpsd
           : kind == "z00" ? control::ControllerKind::kZ00
                           : control::ControllerKind::kPd;
  // β and the shape of g are known to the controller (they enter X).
  const double beta = t.NonNegative("beta_s_rad");
  const model::RestoringForce<double> g = ReadRestoring(t);

  if (c.kind == control::ControllerKind::kSpsd) {
    Table s = t.Sub("spsd", true);
    c.spsd.k1 = s.Positive("k1");
    c.spsd.k2 = s.Positive("k2");
    c.spsd.epsilon = s.Positive("epsilon");
    c.spsd.sigma1 = ReadSaturation(s, "sigma1");
    c.spsd.sigma2 = ReadSaturation(s, "sigma2");
    const toml::array* sa = s.Array("sigma_a");
    if (!sa) {
      s.Fail("sigma_a", "missing (required): array of 4 saturation tables");
    } else if (sa->size() != 4) {
      s.Fail("sigma_a", "must have 4 entries (one per estimate)");
    } else {
      for (std::size_t j = 0; j < 4; ++j) {
        // A bound of 0 switches estimate j off (Example 1: no restoring term).
        const std::string key = "sigma_a[" + std::to_string(j) + "]";
        const toml::table* e = sa->get(j)->as_table();
        if (!e) s.Fail(key, "must be a table {shape, bound}");
        Table entry = s.Entry(key, e);
        c.spsd.sigma_a[j] = ParseSaturation(entry, true);
      }
    }
    c.spsd.k_a = ToVec4(s.Numbers("k_a", 4));
    for (int j = 0; j < 4; ++j) {
      if (c.spsd.k_a(j) < 0.0) s.Fail("k_a", "entries must be >= 0");
    }
    c.spsd.phi0 = s.Has("phi0") ? ToVec4(s.Numbers("phi0", 4)) : control::Vec4<double>::Zero();
    c.spsd.beta = beta;
    c.spsd.g = g;
    s.RejectUnknown();
  } else if (c.kind == control::ControllerKind::kZ00) {
    Table z = t.Sub("z00", true);
    c.z00.k1 = z.Positive("k1");
    c.z00.k2 = z.Positive("k2");
    c.z00.k_a = z.Positive("k_a");
    c.z00.epsilon = z.Positive("epsilon");
    c.z00.phi_max = z.Positive("phi_max");
    c.z00.phi0 = z.Number("phi0", 0.0);
    if (c.z00.phi0 < 0.0 || c.z00.phi0 > c.z00.phi_max) z.Fail("phi0", "must be in [0, phi_max]");
    c.z00.beta = beta;
    z.RejectUnknown();
  } else {
    Table p = t.Sub("pd", true);
    c.pd.k1 = p.Positive("k1");
    c.pd.k2 = p.Positive("k2");
    c.pd.sigma1 = ReadSaturation(p, "sigma1");
    c.pd.sigma2 = ReadSaturation(p, "sigma2");
    c.pd.theta_nominal = p.Has("theta_nominal") ? ToVec4(p.Numbers("theta_nominal", 4))
                                                : control::Vec4<double>::Zero();
    c.pd.beta = beta;
    c.pd.g = g;
    p.RejectUnknown();
  }
  // Latency compensation (beyond the paper; control/latency_predictor.hpp).
  const std::string comp = t.String("latency_compensation", {"off", "fixed", "measured"}, "off");
  c.compensation = comp == "off"     ? control::LatencyCompensation::kOff
                   : comp == "fixed" ? control::LatencyCompensation::kFixed
                                     : control::LatencyCompensation::kMeasured;
  if (c.compensation == control::LatencyCompensation::kFixed) {
    c.compensation_latency_s = t.Positive("latency_compensation_s");
  } else {
    c.compensation_latency_s = t.NonNegative("latency_compensation_s", 0.0);
    if (c.compensation == control::LatencyCompensation::kOff && t.Has("latency_compensation_s") &&
        c.compensation_latency_s > 0.0) {
      t.Fail("latency_compensation_s", "set, but latency_compensation = \"off\"");
    }
  }
  if (c.compensation_latency_s > kMaxCompensationS) {
    t.Fail("latency_compensation_s", "must be <= " + Table::Str(kMaxCompensationS) + " s");
  }
  // Only the selected controller's table may be present: a stray table is
  // more likely a mistake than an intent.
  for (const char* other : {"spsd", "z00", "pd"}) {
    if (std::string(other) != kind && t.Has(other)) {
      t.Fail(other, std::string("table present but controller.kind = \"") + kind + "\"");
    }
  }
  t.RejectUnknown();
}

void ReadReference(Table& root, ControllerSide& c) {
  Table t = root.Sub("reference", true);
  const std::string shape = t.String("shape", {"sinusoid", "minimum_jerk"});
  auto& r = c.reference;
  if (shape == "sinusoid") {
    r.shape = model::ReferenceShape::kSinusoid;
    r.offset_rad = t.Number("offset_rad", 0.0);
    r.amplitude_rad = t.NonNegative("amplitude_rad");
    const bool hz = t.Has("frequency_hz");
    const bool rad = t.Has("angular_frequency_rad_s");
    if (hz == rad) {
      t.Fail("frequency_hz", "give exactly one of frequency_hz, angular_frequency_rad_s");
    }
    r.angular_frequency_rad_s =
        hz ? 2.0 * M_PI * t.NonNegative("frequency_hz") : t.NonNegative("angular_frequency_rad_s");
    r.phase_rad = t.Number("phase_rad", 0.0);
  } else {
    r.shape = model::ReferenceShape::kMinimumJerk;
    r.start_rad = t.Number("start_rad");
    r.goal_rad = t.Number("goal_rad");
    r.t_start_s = t.NonNegative("t_start_s", 0.0);
    r.duration_s = t.Positive("duration_s");
  }
  t.RejectUnknown();
}

void ReadRun(Table& root, RunSettings& run) {
  Table t = root.Sub("run", true);
  run.duration_s = t.Positive("duration_s");
  run.control_rate_hz = t.Positive("control_rate_hz");
  run.command_latency_s = t.NonNegative("command_latency_s", 0.0);
  run.max_substep_s = t.Positive("max_substep_s", 2.5e-4);
  run.log_rate_hz = t.Positive("log_rate_hz", std::min(1000.0, run.control_rate_hz));
  const double node = t.Number("node_id", 0.0);
  if (node != std::floor(node) || node < 0 || node > 15) {
    t.Fail("node_id", "must be an integer in 0..15");
  } else {
    run.node_id = static_cast<int>(node);
  }
  t.RejectUnknown();
  if (run.control_rate_hz > 0.0) {  // else already reported
    if (auto e = CheckRun(run, t.file())) t.Record(*e);
  }
}

// Physically meaningful ranges of the plant (a bench actuator, SI units):
// beyond them the emulator's numbers mean nothing (or turn to NaN).
constexpr double kMinInertiaKgM2 = 1e-7, kMaxInertiaKgM2 = 1e3;
constexpr double kMaxFrictionNm = 1e4;  // [N·m] (f_v in N·m·s/rad, f_c, α)
constexpr double kMaxBetaSRad = 1e6;    // [s/rad]
constexpr double kMaxTorqueNm = 1e5;    // [N·m]
constexpr double kMaxPositionRad = 1e6, kMaxVelocityRadS = 1e6;

void ReadPlant(Table& root, PlantSide& p) {
  Table t = root.Sub("plant", true);
  p.params.inertia_kg_m2 = t.InRange("inertia_kg_m2", kMinInertiaKgM2, kMaxInertiaKgM2);
  p.params.viscous_Nm_s_rad = t.Positive("viscous_Nm_s_rad");
  if (p.params.viscous_Nm_s_rad > kMaxFrictionNm) {
    t.Fail("viscous_Nm_s_rad", "must be <= " + Table::Str(kMaxFrictionNm));
  }
  p.params.coulomb_Nm = t.InRange("coulomb_Nm", 0.0, kMaxFrictionNm);
  p.params.beta_s_rad = t.InRange("beta_s_rad", 0.0, kMaxBetaSRad);
  p.params.alpha_Nm = t.InRange("alpha_Nm", 0.0, kMaxFrictionNm, 0.0);
  p.params.g = ReadRestoring(t);
  p.params.torque_limit_Nm = t.Positive("torque_limit_Nm");
  if (p.params.torque_limit_Nm > kMaxTorqueNm) {
    t.Fail("torque_limit_Nm", "must be <= " + Table::Str(kMaxTorqueNm));
  }
  p.initial.position_rad = t.InRange("initial_position_rad", -kMaxPositionRad, kMaxPositionRad, 0.0);
  p.initial.velocity_rad_s =
      t.InRange("initial_velocity_rad_s", -kMaxVelocityRadS, kMaxVelocityRadS, 0.0);
  t.RejectUnknown();
}

void ReadFault(Table& root, PlantSide& p) {
  Table t = root.Sub("fault", false);
  if (!t.present()) {
    p.schedule = model::FaultSchedule::Healthy();
    return;
  }
  // [fault.bus] and [fault.sensor]: ReadLinkFaults. Without them the Δ schedule is required.
  const bool link_faults = t.Node("bus") != nullptr;
  const bool sensor_faults = t.Node("sensor") != nullptr;
  if ((link_faults || sensor_faults) && !t.Has("schedule")) {
    p.schedule = model::FaultSchedule::Healthy();
    t.RejectUnknown();
    return;
  }
  model::FaultSchedule s;
  const toml::array* a = t.Array("schedule");
  if (!a || a->empty()) {
    t.Fail("schedule", "missing: array of {t_s, delta} tables");
    return;
  }
  double min_value = 1.0;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string key = "schedule[" + std::to_string(i) + "]";
    const toml::table* e = a->get(i)->as_table();
    if (!e) t.Fail(key, "must be a table {t_s, delta}");
    Table seg = t.Entry(key, e);
    const double ts = seg.NonNegative("t_s");
    const double d = seg.Number("delta");
    seg.RejectUnknown();
    min_value = std::min(min_value, d);
    if (!s.Add(ts, d)) {
      t.Fail("schedule", "more than 32 segments");
      return;
    }
  }
  s.set_delta_min(t.Number("delta_min", min_value));
  s.set_min_dwell_s(t.NonNegative("min_dwell_s", 0.0));
  s.set_max_jump(t.Positive("max_jump", 1.0));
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
    model::BusFaultConfig& c = p.bus_faults;
    const double seed = b.NonNegative("seed", 1.0);
    if (seed != std::floor(seed) || seed > 9007199254740992.0) {
      b.Fail("seed", "must be a whole number in [0, 2^53]");
    }
    c.seed = static_cast<uint64_t>(seed);
    const auto share = [&b](const char* k) {
      const double v = b.NonNegative(k, 0.0);
      if (v > 1.0) b.Fail(k, "must be a share in [0, 1] (got " + Table::Str(v) + ")");
      return v;
    };
    c.loss_share = share("loss_share");
    c.burst_share = share("burst_share");
    const double burst = b.Positive("burst_periods", 1.0);
    if (burst != std::floor(burst) || burst > 1e6) {
      b.Fail("burst_periods", "must be a whole number of periods in [1, 1e6]");
    }
    c.burst_periods = static_cast<uint32_t>(std::min(burst, 1e6));
    c.outage_start_s = b.NonNegative("outage_start_s", 0.0);
    c.outage_s = b.NonNegative("outage_s", 0.0);
    c.duplicate_share = share("duplicate_share");
    c.corrupt_share = share("corrupt_share");
    c.reorder_share = share("reorder_share");
    c.delay_s = b.NonNegative("delay_s", 0.0);
    c.jitter_s = b.NonNegative("jitter_s", 0.0);
    if (c.delay_s + c.jitter_s > 1.0) b.Fail("delay_s", "delay_s + jitter_s must be <= 1 s");
    b.RejectUnknown();
  }
  Table s = fault.Sub("sensor", false);
  if (s.present()) {
    model::SensorFaultConfig& c = p.sensor;
    c.stuck_from_s = s.NonNegative("stuck_from_s", 0.0);
    c.stuck_s = s.NonNegative("stuck_s", 0.0);
    c.spike_at_s = s.Has("spike_at_s") ? s.NonNegative("spike_at_s") : -1.0;
    c.spike_rad = s.Number("spike_rad", 0.0);
    if (std::fabs(c.spike_rad) > 100.0) s.Fail("spike_rad", "must be within +-100 rad");
    c.nan_from_s = s.NonNegative("nan_from_s", 0.0);
    c.nan_s = s.NonNegative("nan_s", 0.0);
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
  const double n = t.Positive("timeout_periods", 3.0);
  if (n != std::floor(n) || n > 1000.0) {
    t.Fail("timeout_periods", "must be a whole number of periods in [1, 1000]");
  }
  c.timeout_periods = static_cast<uint32_t>(std::min(n, 1000.0));
  const std::string r = t.String("reaction", {"torque_off", "damping"}, "torque_off");
  c.reaction = r == "damping" ? model::SupervisionReaction::kDamping
                              : model::SupervisionReaction::kTorqueOff;
  c.damping_Nm_s_rad = t.NonNegative("damping_Nm_s_rad", c.damping_Nm_s_rad);
  c.max_torque_Nm = t.NonNegative("max_torque_Nm", c.max_torque_Nm);
  if (c.max_torque_Nm > p.params.torque_limit_Nm) {
    t.Fail("max_torque_Nm", "must not exceed [plant] torque_limit_Nm");
  }
  c.command_limit_Nm = t.Positive("command_limit_Nm", c.command_limit_Nm);
  t.RejectUnknown();
}

// [e2e]: read by both ends.
void ReadE2e(Table& root, E2eSettings& e) {
  Table t = root.Sub("e2e", false);
  if (!t.present()) return;
  const double g = t.Positive("max_counter_gap", 2.0);
  if (g != std::floor(g) || g < 1.0 || g > 3.0) {
    t.Fail("max_counter_gap", "must be 1, 2 or 3 (the largest accepted counter step)");
  }
  e.max_counter_gap = static_cast<int>(std::min(std::max(g, 1.0), 3.0));
  t.RejectUnknown();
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
