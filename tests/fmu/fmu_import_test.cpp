// The FMI 2.0 importer against real FMUs built by the tree: the bench's own
// plant exported (hil_plant.fmu) and a pendulum written in C for the tests,
// packed well and badly (tests/fmu/CMakeLists.txt). Each bad FMU is refused
// with its file and cause; a failing FMU stops the plant with the FMU's
// message; hil-fmu run's stepping and input table.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "common/config/scenario.hpp"
#include "common/model/actuator_model.hpp"
#include "hil_plant/fmu/fmu_instance.hpp"
#include "hil_plant/fmu/fmu_plant.hpp"
#include "hil_plant/fmu/fmu_run.hpp"

namespace {

using hil::fmu::FmuInstance;
using hil::fmu::FmuPlant;

const std::string kDir = HIL_TEST_FMU_DIR;
const std::string kPendulum = kDir + "/pendulum.fmu";

std::string LoadError(const std::string& path) {
  auto fmu = FmuInstance::Load(path, "t", {});
  EXPECT_FALSE(fmu) << path << " loaded";
  return fmu ? "" : fmu.error.Message();
}

TEST(FmuImport, EachBadFmuIsRefusedWithItsFileAndCause) {
  const std::string text = kDir + "/not_a_zip.fmu";
  std::ofstream(text) << "this is not a zip archive\n";
  struct Case {
    std::string path;
    std::string cause;
  } cases[] = {
      {kDir + "/missing.fmu", "no such file"},
      {text, "not a zip archive"},
      {kDir + "/fmi1.fmu", "FMI 2.0 FMUs only"},
      {kDir + "/model_exchange.fmu", "no co-simulation interface"},
      {kDir + "/truncated_xml.fmu", "not well-formed XML"},
      {kDir + "/windows_only.fmu", "no binary for this platform (linux64)"},
      {kDir + "/no_do_step.fmu", "does not export fmi2DoStep"},
  };
  for (const Case& c : cases) {
    const std::string message = LoadError(c.path);
    EXPECT_NE(message.find(c.path), std::string::npos) << message;
    EXPECT_NE(message.find(c.cause), std::string::npos) << message;
  }
}

TEST(FmuImport, ExportedPlantStepsAsTheEmulatorsOwnIntegrator) {
  auto fmu = FmuInstance::Load(HIL_PLANT_FMU, "t", {});
  ASSERT_TRUE(fmu) << fmu.error.Message();
  FmuInstance& f = **fmu.value;
  const auto* u = f.description().Find("u_Nm");
  const auto* x = f.description().Find("x_rad");
  const auto* tau = f.description().Find("tau_Nm");
  ASSERT_TRUE(u && x && tau);
  ASSERT_TRUE(f.Initialize(0.0, 1.0, {{"u_Nm", 20.0}, {"delta", 0.5}}));
  auto scenario = hil::config::LoadScenario(HIL_SOURCE_DIR "/scenarios/paper/example2_spsd.toml");
  ASSERT_TRUE(scenario);
  const auto& p = scenario->plant.params;
  hil::model::PlantState s{0.0, 0.0};
  const double tau_Nm = hil::model::ActuatorOutput(0.5, 20.0, p.torque_limit_Nm);
  for (int k = 0; k < 50; ++k) {
    ASSERT_TRUE(f.DoStep(k * 1e-3, 1e-3));
    s = hil::model::IntegrateSegment(p, s, tau_Nm, 1e-3, scenario->controller.run.max_substep_s);
  }
  EXPECT_EQ(*f.Get(*x), s.position_rad);  // bit for bit
  EXPECT_EQ(*f.Get(*tau), tau_Nm);
}

TEST(FmuImport, ExportedPlantRefusesAParameterOutsideItsRange) {
  auto fmu = FmuInstance::Load(HIL_PLANT_FMU, "t", {});
  ASSERT_TRUE(fmu);
  const hil::host::Status s = (*fmu.value)->Initialize(0.0, 1.0, {{"inertia_kg_m2", -1.0}});
  ASSERT_FALSE(s);
  EXPECT_NE(s.Message().find("fmi2Error"), std::string::npos) << s.Message();
  EXPECT_NE(s.Message().find("inertia_kg_m2: outside its range"), std::string::npos) << s.Message();
}

hil::config::FmuPlantSpec PendulumSpec() {
  hil::config::FmuPlantSpec spec;
  spec.path = kPendulum;
  spec.torque_input = "tau_Nm";
  return spec;
}

TEST(FmuPlant, VariableMapErrorsNameTheKeyTheVariableAndTheCausality) {
  auto spec = PendulumSpec();
  spec.torque_input = "nope";
  auto p = FmuPlant::Open(spec, 1.0);
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error.key, "plant.fmu.torque_input");
  EXPECT_NE(p.error.reason.find("nope: no such variable"), std::string::npos);
  spec = PendulumSpec();
  spec.position_output = "tau_Nm";
  p = FmuPlant::Open(spec, 1.0);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error.reason.find("causality input, wanted output or local"), std::string::npos)
      << p.error.Message();
  spec = PendulumSpec();
  spec.parameters = {{"x_rad", 1.0}};
  p = FmuPlant::Open(spec, 1.0);
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error.key, "plant.fmu.parameters.x_rad");
}

// Steps the plant until it fails or `t_end_s`; the time it failed at (or -1).
double RunUntilFailure(FmuPlant& p, double t_end_s) {
  hil::model::PlantState s = p.InitialState();
  for (double t = 0; t < t_end_s; t += 1e-2) {
    if (!p.Integrate(s, 0.1, t, 1e-2)) return t;
  }
  return -1;
}

TEST(FmuPlant, ADoStepErrorStopsThePlantWithTheFmusMessage) {
  auto spec = PendulumSpec();
  spec.parameters = {{"fail_at_s", 0.05}, {"x0_rad", 0.3}};
  auto p = FmuPlant::Open(spec, 1.0);
  ASSERT_TRUE(p) << p.error.Message();
  EXPECT_EQ((*p.value)->InitialState().position_rad, 0.3);
  EXPECT_NEAR(RunUntilFailure(**p.value, 1.0), 0.05, 1e-9);
  const std::string m = (*p.value)->error().Message();
  EXPECT_NE(m.find("fmi2DoStep at t = 0.05"), std::string::npos) << m;
  EXPECT_NE(m.find("fmi2Error"), std::string::npos) << m;
  EXPECT_NE(m.find("fail_at_s reached"), std::string::npos) << m;
}

TEST(FmuPlant, NonFiniteOutputsStopThePlant) {
  auto spec = PendulumSpec();
  spec.parameters = {{"nan_at_s", 0.02}};
  auto p = FmuPlant::Open(spec, 1.0);
  ASSERT_TRUE(p);
  EXPECT_GE(RunUntilFailure(**p.value, 1.0), 0.0);
  EXPECT_NE((*p.value)->error().reason.find("not finite"), std::string::npos);
}

TEST(FmuPlant, AWarningIsLoggedAndTheRunGoesOn) {
  auto spec = PendulumSpec();
  spec.parameters = {{"warn_at_s", 0.0}};
  std::vector<std::string> log;
  auto p = FmuPlant::Open(spec, 1.0, [&log](fmi2Status st, const std::string&, const std::string& m) {
    if (st == fmi2Warning) log.push_back(m);
  });
  ASSERT_TRUE(p);
  EXPECT_EQ(RunUntilFailure(**p.value, 0.1), -1);
  ASSERT_FALSE(log.empty());
  EXPECT_NE(log.front().find("warn_at_s reached"), std::string::npos);
}

TEST(FmuRun, StepsAtFixedPointsWithTheInputTable) {
  // No friction, no gravity: x'' = τ/m with τ = m from the table, so x = t²/2.
  const std::string csv = kDir + "/tau_input.csv";
  std::ofstream(csv) << "\"time\",\"tau_Nm\"\n0,0.0495\n10,0.0495\n";
  auto table = hil::fmu::ReadInputTable(csv);
  ASSERT_TRUE(table) << table.error.Message();
  auto fmu = FmuInstance::Load(kPendulum, "t", {});
  ASSERT_TRUE(fmu);
  hil::fmu::RunSettings rs;
  rs.stop_s = 1.0;
  rs.step_s = 0.01;
  rs.starts = {{"b_Nm_s_rad", 0.0}, {"mgl_Nm", 0.0}};
  rs.outputs = {"x_rad"};
  const std::string out_path = kDir + "/run.csv";
  std::FILE* out = std::fopen(out_path.c_str(), "w");
  ASSERT_TRUE(hil::fmu::RunStandalone(**fmu.value, rs, &*table, out));
  std::fclose(out);
  std::ifstream in(out_path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "time,x_rad");
  int rows = 0;
  double t = 0, x = 0;
  while (std::getline(in, line)) {
    ++rows;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf", &t, &x), 2) << line;
  }
  EXPECT_EQ(rows, 101);  // t = 0, 0.01, ..., 1
  EXPECT_EQ(t, 1.0);
  EXPECT_NEAR(x, 0.5, 1e-3);
}

TEST(FmuRun, BadInputTablesNameTheFileLineAndCause) {
  const auto refused = [](const std::string& text) {
    const std::string path = kDir + "/bad_input.csv";
    std::ofstream(path) << text;
    auto t = hil::fmu::ReadInputTable(path);
    EXPECT_FALSE(t) << text;
    return t ? "" : t.error.Message();
  };
  EXPECT_NE(refused("t,u\n0,1\n").find("first column must be 'time'"), std::string::npos);
  EXPECT_NE(refused("time,u\n0,1\n0,2\n").find("bad_input.csv:3: time: not after"),
            std::string::npos);
  EXPECT_NE(refused("time,u\n0,x\n").find("bad_input.csv:2: u: 'x': not a finite number"),
            std::string::npos);
  EXPECT_NE(refused("time,u\n0\n").find("1 cells, the header has 2"), std::string::npos);
  EXPECT_NE(refused("time,u\n").find("no data rows"), std::string::npos);
}

}  // namespace
