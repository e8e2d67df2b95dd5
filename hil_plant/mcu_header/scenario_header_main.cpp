// hil-scenario-header: writes the C++ header that compiles one scenario into
// the MCU images, which have no file system to read a TOML file from.
//
//   hil-scenario-header SCENARIO.toml OUT.hpp
//
// A composition point like hil-sim: the scenario is validated by the host's
// loader (LoadScenario), and the header holds exactly what every host driver
// derives from it: the controller side as config::LawConfigFor gives it (what
// the firmware knows) and the plant side as plant::PlantConfigFor gives it
// (the truth the compiled-in emulator integrates), with the [run] settings
// the images use. Nothing is re-parsed or defaulted here, so the images can
// never disagree with hil-sim about a scenario. Doubles are printed so that
// they read back bit for bit.
//
// OUT is written atomically (OUT.tmp, then renamed), and left untouched if
// its content would not change, so that the images are not rebuilt for
// nothing. Exit codes: 0 ok, 2 bad arguments or scenario (the loader's
// message; nothing written), 1 OUT could not be written.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

#include "common/config/law_config.hpp"
#include "common/host/exit_codes.hpp"
#include "common/host/output_files.hpp"
#include "common/host/process_main.hpp"
#include "hil_plant/run/run_plan.hpp"

namespace {

using hil::host::ExitCode;

// The shortest "%.Ng" (N = 15..17) that reads back as the same double, as a
// C++ floating literal ("75.0", not "75"). The loader admits finite numbers
// only, so there is no inf or NaN to spell.
std::string Num(double v) {
  char buf[40];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;  // "%g" keeps the sign of a zero
  }
  std::string s = buf;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

// A C++ string literal's contents: quotes, backslashes and control bytes
// escaped (three-digit octal, so that a following digit cannot join it).
std::string Escaped(const std::string& text) {
  std::string out;
  for (const char ch : text) {
    const auto byte = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (byte < 0x20 || byte == 0x7f) {
      char buf[5];
      std::snprintf(buf, sizeof buf, "\\%03o", byte);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out;
}

const char* ShapeName(hil::control::SaturationShape s) {
  switch (s) {
    case hil::control::SaturationShape::kTanh:
      return "kTanh";
    case hil::control::SaturationShape::kLinearTanh:
      return "kLinearTanh";
  }
  return "?";
}

const char* ShapeName(hil::model::RestoringShape s) {
  switch (s) {
    case hil::model::RestoringShape::kNone:
      return "kNone";
    case hil::model::RestoringShape::kLinear:
      return "kLinear";
    case hil::model::RestoringShape::kSine:
      return "kSine";
    case hil::model::RestoringShape::kSaturating:
      return "kSaturating";
  }
  return "?";
}

const char* ShapeName(hil::model::ReferenceShape s) {
  switch (s) {
    case hil::model::ReferenceShape::kSinusoid:
      return "kSinusoid";
    case hil::model::ReferenceShape::kMinimumJerk:
      return "kMinimumJerk";
  }
  return "?";
}

std::string Saturation(const hil::control::Saturation<double>& s) {
  return std::string("control::Saturation<double>{control::SaturationShape::") +
         ShapeName(s.shape) + ", " + Num(s.bound) + ", " + Num(s.knee) + "}";
}

std::string Restoring(const hil::model::RestoringForce<double>& g) {
  return std::string("model::RestoringForce<double>{model::RestoringShape::") + ShapeName(g.shape) +
         ", " + Num(g.x_scale_rad) + "}";
}

std::string Vec4(const hil::control::Vec4<double>& v) {
  return Num(v(0)) + ", " + Num(v(1)) + ", " + Num(v(2)) + ", " + Num(v(3));
}

// The text of the header, line by line.
class Header {
 public:
  void Line(const std::string& line = "") { text_ += line + "\n"; }
  // "  c.NAME = VALUE;"
  void Set(const std::string& name, const std::string& value) {
    Line("  c." + name + " = " + value + ";");
  }
  void Set(const std::string& name, double value) { Set(name, Num(value)); }
  [[nodiscard]] const std::string& text() const { return text_; }

 private:
  std::string text_;
};

// Only the selected law is written; the others keep the value-initialised
// defaults they have in the loader's ControllerSide too.
void WriteLaw(const hil::control::ControlLawConfig& law, Header& h) {
  using hil::control::ControllerKind;
  switch (law.kind) {
    case ControllerKind::kSpsd: {
      const auto& s = law.spsd;
      h.Set("kind", "control::ControllerKind::kSpsd");
      h.Set("spsd.k1", s.k1);
      h.Set("spsd.k2", s.k2);
      h.Set("spsd.sigma1", Saturation(s.sigma1));
      h.Set("spsd.sigma2", Saturation(s.sigma2));
      for (std::size_t j = 0; j < s.sigma_a.size(); ++j) {
        h.Set("spsd.sigma_a[" + std::to_string(j) + "]", Saturation(s.sigma_a[j]));
      }
      h.Line("  c.spsd.k_a << " + Vec4(s.k_a) + ";");
      h.Set("spsd.epsilon", s.epsilon);
      h.Set("spsd.beta", s.beta);
      h.Set("spsd.g", Restoring(s.g));
      h.Line("  c.spsd.phi0 << " + Vec4(s.phi0) + ";");
      break;
    }
    case ControllerKind::kZ00: {
      const auto& z = law.z00;
      h.Set("kind", "control::ControllerKind::kZ00");
      h.Set("z00.k1", z.k1);
      h.Set("z00.k2", z.k2);
      h.Set("z00.k_a", z.k_a);
      h.Set("z00.epsilon", z.epsilon);
      h.Set("z00.beta", z.beta);
      h.Set("z00.phi_max", z.phi_max);
      h.Set("z00.phi0", z.phi0);
      break;
    }
    case ControllerKind::kPd: {
      const auto& p = law.pd;
      h.Set("kind", "control::ControllerKind::kPd");
      h.Set("pd.k1", p.k1);
      h.Set("pd.k2", p.k2);
      h.Set("pd.sigma1", Saturation(p.sigma1));
      h.Set("pd.sigma2", Saturation(p.sigma2));
      h.Line("  c.pd.theta_nominal << " + Vec4(p.theta_nominal) + ";");
      h.Set("pd.beta", p.beta);
      h.Set("pd.g", Restoring(p.g));
      break;
    }
  }
  // Every field, whichever the shape: the unused ones are the loader's defaults.
  const auto& r = law.reference;
  h.Set("reference.shape", std::string("model::ReferenceShape::") + ShapeName(r.shape));
  h.Set("reference.offset_rad", r.offset_rad);
  h.Set("reference.amplitude_rad", r.amplitude_rad);
  h.Set("reference.angular_frequency_rad_s", r.angular_frequency_rad_s);
  h.Set("reference.phase_rad", r.phase_rad);
  h.Set("reference.start_rad", r.start_rad);
  h.Set("reference.goal_rad", r.goal_rad);
  h.Set("reference.t_start_s", r.t_start_s);
  h.Set("reference.duration_s", r.duration_s);
  if (law.compensation != hil::control::LatencyCompensation::kOff) {  // off: the default
    h.Set("compensation", std::string("control::LatencyCompensation::") +
                              (law.compensation == hil::control::LatencyCompensation::kFixed
                                   ? "kFixed"
                                   : "kMeasured"));
    h.Set("compensation_latency_s", law.compensation_latency_s);
  }
}

void WritePlant(const hil::plant::PlantEmulatorConfig& plant, Header& h) {
  const auto& p = plant.params;
  h.Set("params.inertia_kg_m2", p.inertia_kg_m2);
  h.Set("params.viscous_Nm_s_rad", p.viscous_Nm_s_rad);
  h.Set("params.coulomb_Nm", p.coulomb_Nm);
  h.Set("params.beta_s_rad", p.beta_s_rad);
  h.Set("params.alpha_Nm", p.alpha_Nm);
  h.Set("params.g", Restoring(p.g));
  h.Set("params.torque_limit_Nm", p.torque_limit_Nm);
  h.Set("initial", "model::PlantState{" + Num(plant.initial.position_rad) + ", " +
                       Num(plant.initial.velocity_rad_s) + "}");
  const hil::model::FaultSchedule& s = plant.schedule;
  h.Set("schedule", "model::FaultSchedule{}");
  h.Line("  c.schedule.set_delta_min(" + Num(s.delta_min()) + ");");
  h.Line("  c.schedule.set_min_dwell_s(" + Num(s.min_dwell_s()) + ");");
  h.Line("  c.schedule.set_max_jump(" + Num(s.max_jump()) + ");");
  // At most kMaxSegments: the loader validated the schedule.
  for (std::size_t i = 0; i < s.size(); ++i) {
    h.Line("  (void)c.schedule.Add(" + Num(s.segment(i).start_s) + ", " + Num(s.segment(i).delta) +
           ");");
  }
}

std::string HeaderText(const hil::config::Scenario& s, const std::string& source) {
  const hil::config::RunSettings& run = s.controller.run;
  // The period is the header's parameter; what is printed does not depend on it.
  const double period_s = run.period_s();
  Header h;
  h.Line("// Generated by hil-scenario-header from " + Escaped(source) + ". Do not edit.");
  h.Line("// The scenario as the host's loader validated it: MakeLawConfig is");
  h.Line("// config::LawConfigFor of its controller side, MakePlantConfig is");
  h.Line("// plant::PlantConfigFor of it, each double printed to read back bit for bit.");
  h.Line("#pragma once");
  h.Line();
  h.Line("#include \"common/control/control_law.hpp\"");
  h.Line("#include \"hil_plant/emulator/plant_emulator.hpp\"");
  h.Line();
  h.Line("namespace hil::sil_scenario {");
  h.Line();
  h.Line("inline constexpr char kName[] = \"" + Escaped(s.controller.name) + "\";");
  h.Line("inline constexpr double kDurationS = " + Num(run.duration_s) + ";");
  h.Line("inline constexpr double kControlRateHz = " + Num(run.control_rate_hz) + ";");
  h.Line("inline constexpr int kNodeId = " + std::to_string(run.node_id) + ";  // CAN node (0..15)");
  h.Line("inline constexpr double kCommandLatencyS = " + Num(run.command_latency_s) + ";");
  h.Line("inline constexpr double kMaxSubstepS = " + Num(run.max_substep_s) + ";");
  h.Line("inline constexpr double kTorqueLimitNm = " + Num(s.plant.params.torque_limit_Nm) + ";");
  h.Line();
  h.Line("// What the firmware knows: no plant parameters.");
  h.Line("inline control::ControlLawConfig MakeLawConfig(double period_s) {");
  h.Line("  control::ControlLawConfig c;");
  WriteLaw(hil::config::LawConfigFor(s.controller, period_s), h);
  h.Line("  c.period_s = period_s;");
  h.Line("  return c;");
  h.Line("}");
  h.Line();
  h.Line("// The truth, for the plant emulator compiled into the image.");
  h.Line("inline plant::PlantEmulatorConfig MakePlantConfig(double period_s) {");
  h.Line("  plant::PlantEmulatorConfig c;");
  WritePlant(hil::plant::PlantConfigFor(s, period_s), h);
  h.Line("  c.period_s = period_s;");
  h.Line("  c.max_substep_s = kMaxSubstepS;");
  h.Line("  return c;");
  h.Line("}");
  h.Line();
  h.Line("}  // namespace hil::sil_scenario");
  std::string text = h.text();
  text.pop_back();  // WriteTextFile adds the final newline
  return text;
}

// True if `path` holds exactly `content`.
bool Holds(const std::string& path, const std::string& content) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  const std::string current{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return current == content;
}

}  // namespace

// The command line: flags -> load -> run -> exit code (common/host/process_main.hpp).
namespace {

struct Args {
  std::string scenario_path, out_path;
};

void DefineFlags(CLI::App& app, Args& a) {
  app.add_option("scenario", a.scenario_path, "scenario file (TOML)")->required();
  app.add_option("out", a.out_path, "the header to write (C++)")->required();
}

hil::config::Loaded<hil::config::Scenario> Load(const Args& a) {
  return hil::config::LoadScenario(a.scenario_path);
}

// OUT is rewritten only when its text changes.
ExitCode Run(const Args& a, const hil::config::Scenario& s) {
  const std::string text = HeaderText(s, a.scenario_path);
  if (Holds(a.out_path, text + "\n")) return ExitCode::kOk;
  if (const hil::host::Status written = hil::host::WriteTextFile(a.out_path, text); !written) {
    hil::host::PrintError("hil-scenario-header", written.Message());
    return ExitCode::kIoError;
  }
  return ExitCode::kOk;
}

constexpr hil::host::Program<Args> kProgram{
    "hil-scenario-header", "hil-scenario-header: a scenario as the C++ header the MCU images compile",
    "Exit codes: 0 ok, 1 OUT could not be written, 2 bad arguments or scenario (nothing written).",
    DefineFlags, nullptr, "usage: hil-scenario-header SCENARIO.toml OUT.hpp"};

}  // namespace

int main(int argc, char** argv) { return hil::host::ProcessMain(kProgram, argc, argv, Load, Run); }
