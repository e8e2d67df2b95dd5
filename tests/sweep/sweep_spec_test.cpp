// Sweep specifications: every bad spec gets its file, key and reason; the
// expansion is a pure function of (spec, run index); the axes write what
// docs/sweep.md says into scenarios that pass the scenario loader.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "hil_plant/sweep/sweep_spec.hpp"

namespace {

using hil::plant::sweep::AxisValue;
using hil::plant::sweep::Expander;
using hil::plant::sweep::LoadSpecText;
using hil::plant::sweep::Spec;

const std::string kSpsd = HIL_SOURCE_DIR "/scenarios/paper/example2_spsd.toml";
const std::string kZ00 = HIL_SOURCE_DIR "/scenarios/paper/example2_z00.toml";
const std::string kEx1 = HIL_SOURCE_DIR "/scenarios/paper/example1.toml";
const std::string kSpecFile = "/tmp/test-spec.toml";  // only named in errors (bases are absolute)

std::string Bases() {
  return "base = { spsd = \"" + kSpsd + "\", z00 = \"" + kZ00 + "\" }\n";
}

// The error of a spec that must not load.
hil::config::ConfigError ErrorOf(const std::string& text) {
  auto s = LoadSpecText(text, kSpecFile);
  EXPECT_FALSE(s) << "loaded: " << text;
  return s.error;
}

// A spec that must load (an empty Spec, and a failure, otherwise).
Spec SpecOf(const std::string& text) {
  auto s = LoadSpecText(text, kSpecFile);
  if (!s) ADD_FAILURE() << s.error.Message();
  return s ? *s.value : Spec{};
}

// Run `index` of a spec that must load and expand (nullopt, and a failure, otherwise).
std::optional<hil::plant::sweep::RunPlan> PlanOf(const std::string& text, uint64_t index) {
  auto s = LoadSpecText(text, kSpecFile);
  if (!s) {
    ADD_FAILURE() << s.error.Message();
    return std::nullopt;
  }
  auto ex = Expander::Make(*s.value);
  if (!ex) {
    ADD_FAILURE() << ex.error.Message();
    return std::nullopt;
  }
  auto plan = (*ex.value)->Plan(index);
  if (!plan) ADD_FAILURE() << plan.error.Message();
  return plan.value;
}

void ExpectError(const std::string& text, const std::string& key, const std::string& reason) {
  const auto e = ErrorOf(text);
  EXPECT_EQ(e.file, kSpecFile);
  EXPECT_EQ(e.key, key) << e.Message();
  EXPECT_NE(e.reason.find(reason), std::string::npos) << e.Message();
}

TEST(SweepSpec, BadSpecsNameFileKeyAndReason) {
  const std::string axis = "[[axis]]\nname = \"delta_min\"\nvalues = [0.5]\n";
  ExpectError(Bases() + "colour = 3\n" + axis, "colour", "unknown key");
  ExpectError(axis, "base", "missing");
  ExpectError("base = \"/nonexistent/x.toml\"\n" + axis, "base", "cannot use");
  ExpectError(Bases() + "[[axis]]\nname = \"wind_speed\"\nvalues = [1]\n", "axis[0].name",
              "unknown axis \"wind_speed\"");
  ExpectError(Bases() + "[[axis]]\nname = \"delta_min\"\nvalues = []\n", "axis[0].values",
              "empty");
  ExpectError(Bases() + "[[axis]]\nname = \"beta_ratio\"\ndistribution = \"cauchy\"\nsamples = 3\n",
              "axis[0].distribution", "\"uniform\"");
  ExpectError(Bases() + "[[axis]]\nname = \"beta_ratio\"\ndistribution = \"normal\"\nmean = 1\n"
                        "sd = -1\nsamples = 3\n",
              "axis[0].sd", "> 0");
  ExpectError(Bases() + "[[axis]]\nname = \"beta_ratio\"\ndistribution = \"uniform\"\nmin = 1\n"
                        "max = 2\n",
              "axis[0].samples", "missing");
  ExpectError(Bases() + "[[axis]]\nname = \"g_scale\"\nfrom = 0\nto = 2\ncount = 3\n"
                        "scale = \"log\"\n",
              "axis[0].from", "log grid");
  ExpectError(Bases() + "[[axis]]\nname = \"g_scale\"\nfrom = 1\nto = 2\ncount = 2.5\n",
              "axis[0].count", "whole number");
  ExpectError(Bases() + "[[axis]]\nname = \"g_scale\"\nvalues = [1]\nfrom = 1\n", "axis[0].name",
              "exactly one of");
  ExpectError(Bases() + axis + axis, "axis[1].name", "given twice");
  ExpectError(Bases() + "controllers = [\"spsd\", \"pd\"]\n" + axis, "base.pd", "missing");
  ExpectError("base = \"" + kSpsd + "\"\ncontrollers = [\"z00\"]\n" + axis, "controllers",
              "one scenario");
  ExpectError("base = { z00 = \"" + kSpsd + "\" }\n" + axis, "base.z00", "controller.kind");
  ExpectError(Bases() + "metrics = [\"speed\"]\n" + axis, "metrics[0]", "unknown metric");
  ExpectError(Bases() + "duration_s = -1\n" + axis, "duration_s", "> 0");
  // A TOML syntax error: the file and the line.
  const auto e = ErrorOf("base = [\n");
  EXPECT_EQ(e.file, kSpecFile);
  EXPECT_NE(e.reason.find("line"), std::string::npos) << e.Message();
}

TEST(SweepSpec, AnAxisMissingWhatTheBaseNeedsIsABaseError) {
  // Example 1 has no restoring term (alpha = 0): g_scale has nothing to scale.
  auto s = LoadSpecText("base = \"" + kEx1 + "\"\n[[axis]]\nname = \"g_scale\"\nvalues = [2]\n",
                        kSpecFile);
  ASSERT_TRUE(s) << s.error.Message();
  auto ex = Expander::Make(*s.value);
  ASSERT_FALSE(ex);
  EXPECT_EQ(ex.error.key, "base.spsd");
  EXPECT_NE(ex.error.reason.find("alpha_Nm"), std::string::npos) << ex.error.Message();
}

TEST(SweepSpec, RunsAreTheProductOfTheAxesTimesTheControllers) {
  const Spec spec = SpecOf(Bases() +
                           "[[axis]]\nname = \"delta_min\"\nvalues = [0.3, 0.6, 0.9]\n"
                           "[[axis]]\nname = \"inertia_ratio\"\nfrom = 0.5\nto = 2\ncount = 3\n"
                           "scale = \"log\"\n");
  ASSERT_EQ(spec.axes.size(), 2u);
  EXPECT_EQ(spec.runs(), 18u);
  EXPECT_EQ(spec.controllers, (std::vector<std::string>{"spsd", "z00"}));
  // Last axis fastest: point 1 = (0.3, 1.0), point 3 = (0.6, 0.5).
  EXPECT_EQ(AxisValue(spec, 0, 1), 0.3);
  EXPECT_NEAR(AxisValue(spec, 1, 1), 1.0, 1e-15);
  EXPECT_EQ(AxisValue(spec, 0, 3), 0.6);
  EXPECT_EQ(AxisValue(spec, 1, 3), 0.5);
  EXPECT_EQ(AxisValue(spec, 1, 5), 2.0);  // grid ends exactly as written
}

TEST(SweepSpec, GridsLandOnTheRoundValuesTheyHold) {
  const Spec spec = SpecOf(Bases() +
                           "[[axis]]\nname = \"delta_min\"\nfrom = 0.05\nto = 1\ncount = 20\n"
                           "[[axis]]\nname = \"inertia_ratio\"\nfrom = 0.25\nto = 4\ncount = 25\n"
                           "scale = \"log\"\n");
  ASSERT_EQ(spec.axes.size(), 2u);
  const auto& d = spec.axes[0].values;
  const auto& m = spec.axes[1].values;
  ASSERT_EQ(d.size(), 20u);
  ASSERT_EQ(m.size(), 25u);
  EXPECT_EQ(d[9], 0.5);  // the paper's Δ minimum, exactly
  EXPECT_EQ(d[19], 1.0);
  EXPECT_EQ(m[6], 0.5);
  EXPECT_EQ(m[12], 1.0);  // the paper's inertia, exactly
  EXPECT_EQ(m[18], 2.0);
  for (std::size_t j = 1; j < m.size(); ++j) EXPECT_NEAR(m[j] / m[j - 1], std::pow(2.0, 1.0 / 6), 1e-12);
}

TEST(SweepSpec, DrawsDependOnSeedAxisAndPointOnly) {
  const std::string text = Bases() +
                           "seed = 99\n[[axis]]\nname = \"beta_ratio\"\ndistribution = \"normal\"\n"
                           "mean = 1\nsd = 0.1\nmin = 0.8\nmax = 1.2\nsamples = 400\n"
                           "[[axis]]\nname = \"g_scale\"\ndistribution = \"uniform\"\nmin = 0.5\n"
                           "max = 1.5\nsamples = 2\n";
  auto s = LoadSpecText(text, kSpecFile);
  ASSERT_TRUE(s) << s.error.Message();
  const Spec& spec = *s.value;
  ASSERT_EQ(spec.points, 800u);
  // The same value whatever order the points are visited in.
  std::vector<double> forward, backward(spec.points);
  for (uint64_t p = 0; p < spec.points; ++p) forward.push_back(AxisValue(spec, 0, p));
  for (uint64_t p = spec.points; p-- > 0;) backward[p] = AxisValue(spec, 0, p);
  EXPECT_EQ(forward, backward);
  double sum = 0, sum_sq = 0;
  for (double v : forward) {
    EXPECT_GE(v, 0.8);
    EXPECT_LE(v, 1.2);
    sum += v;
    sum_sq += v * v;
  }
  const double mean = sum / 800, sd = std::sqrt(sum_sq / 800 - mean * mean);
  EXPECT_NEAR(mean, 1.0, 0.02);
  EXPECT_NEAR(sd, 0.1, 0.02);  // truncated at 2 sd: a little below 0.1
  for (uint64_t p = 0; p < 20; ++p) {
    const double g = AxisValue(spec, 1, p);
    EXPECT_GE(g, 0.5);
    EXPECT_LT(g, 1.5);
  }
  // Another seed, other draws.
  auto other = LoadSpecText(text.substr(0, text.find("seed")) + "seed = 100" +
                                text.substr(text.find("seed") + 9),
                            kSpecFile);
  ASSERT_TRUE(other) << other.error.Message();
  EXPECT_NE(AxisValue(*other.value, 0, 0), AxisValue(spec, 0, 0));
}

TEST(SweepSpec, AxesWriteTheirValuesIntoValidatedScenarios) {
  const std::string text = Bases() +
                            "duration_s = 2.5\n"
                            "[[axis]]\nname = \"delta_min\"\nvalues = [0.2]\n"
                            "[[axis]]\nname = \"delta_dwell_s\"\nvalues = [5]\n"
                            "[[axis]]\nname = \"inertia_ratio\"\nvalues = [1.7]\n"
                            "[[axis]]\nname = \"beta_ratio\"\nvalues = [0.6]\n"
                            "[[axis]]\nname = \"g_scale\"\nvalues = [1.25]\n"
                            "[[axis]]\nname = \"control_rate_hz\"\nvalues = [500]\n"
                            "[[axis]]\nname = \"command_latency_s\"\nvalues = [0.0004]\n"
                            "[[axis]]\nname = \"loss_share\"\nvalues = [0.05]\n";
  auto plan = PlanOf(text, 1);  // point 0, Z00
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->controller, 1u);
  const hil::config::Scenario& sc = plan->scenario;
  EXPECT_EQ(sc.controller.kind, hil::control::ControllerKind::kZ00);
  EXPECT_EQ(sc.controller.run.duration_s, 2.5);
  // Schedule 1 / 0.5 / 0.8 / 1 at 0, 10, 30, 40 s: the dips scaled to a
  // lowest 0.2 (0.8 -> 1 - 0.2·0.8/0.5 = 0.68), the lowest lasting 5 s.
  const auto& sch = sc.plant.schedule;
  EXPECT_EQ(sch.delta_min(), 0.2);
  EXPECT_EQ(sch.ValueAt(12.0), 0.2);
  EXPECT_NEAR(sch.ValueAt(16.0), 0.68, 1e-12);
  EXPECT_EQ(sch.ValueAt(26.0), 1.0);  // 40 s - 15 s shift
  EXPECT_EQ(sch.ValueAt(24.0), sch.ValueAt(16.0));
  EXPECT_DOUBLE_EQ(sc.plant.params.inertia_kg_m2, 0.0495 * 1.7);
  EXPECT_DOUBLE_EQ(sc.plant.params.beta_s_rad, 1.0 * 0.6);
  EXPECT_DOUBLE_EQ(sc.plant.params.alpha_Nm, 1.61865 * 1.25);
  EXPECT_EQ(sc.controller.run.control_rate_hz, 500.0);
  EXPECT_LE(sc.controller.run.log_rate_hz, 500.0);
  EXPECT_EQ(sc.controller.run.command_latency_s, 0.0004);
  EXPECT_EQ(sc.plant.bus_faults.loss_share, 0.05);
  EXPECT_EQ(sc.plant.bus_faults.seed, plan->seed);  // the point's seed drives the stage
  // The controller side keeps what it knew.
  EXPECT_EQ(sc.controller.z00.beta, 1.0);
  // Both controllers of a point share its values and seed.
  auto spsd = PlanOf(text, 0);
  ASSERT_TRUE(spsd);
  EXPECT_EQ(spsd->seed, plan->seed);
  EXPECT_EQ(spsd->axis_values, plan->axis_values);
}

TEST(SweepSpec, ARunTheScenarioRulesRejectIsAnErrorNamingRunAndKey) {
  auto s = LoadSpecText(Bases() + "[[axis]]\nname = \"loss_share\"\nvalues = [0.1, 1.5]\n",
                        kSpecFile);
  ASSERT_TRUE(s) << s.error.Message();
  auto ex = Expander::Make(*s.value);
  ASSERT_TRUE(ex) << ex.error.Message();
  EXPECT_TRUE((*ex.value)->Plan(0));
  auto bad = (*ex.value)->Plan(2);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error.key, "fault.bus.loss_share");
  EXPECT_NE(bad.error.file.find("sweep run 2"), std::string::npos) << bad.error.Message();
  EXPECT_NE(bad.error.file.find("loss_share = 1.5"), std::string::npos) << bad.error.Message();
}

TEST(SweepSpec, FrictionRatiosAndTheShapeOfG) {
  const std::string text = Bases() +
                           "[[axis]]\nname = \"viscous_ratio\"\nvalues = [2]\n"
                           "[[axis]]\nname = \"coulomb_ratio\"\nvalues = [0.5]\n"
                           "[[axis]]\nname = \"g_shape\"\nvalues = [\"sin\", \"linear\"]\n";
  auto plan = PlanOf(text, 2);  // point 1: g_shape = "linear", SP-SD
  ASSERT_TRUE(plan);
  auto s = LoadSpecText(text, kSpecFile);
  ASSERT_TRUE(s);
  const auto& p = plan->scenario.plant.params;
  EXPECT_DOUBLE_EQ(p.viscous_Nm_s_rad, 0.093 * 2);
  EXPECT_DOUBLE_EQ(p.coulomb_Nm, 0.01 * 0.5);
  EXPECT_EQ(p.g.shape, hil::model::RestoringShape::kLinear);
  // The controller still believes sin.
  EXPECT_EQ(hil::plant::sweep::AxisCell(*s.value, 2, 1), "linear");
  EXPECT_EQ(hil::plant::sweep::AxisCell(*s.value, 2, 0), "sin");
  // g_shape takes strings only, other axes numbers only.
  ExpectError(Bases() + "[[axis]]\nname = \"g_shape\"\nvalues = [1]\n", "axis[0].values[0]",
              "restoring shape");
  ExpectError(Bases() + "[[axis]]\nname = \"beta_ratio\"\nvalues = [\"x\"]\n",
              "axis[0].values[0]", "finite number");
  ExpectError(Bases() + "[[axis]]\nname = \"g_shape\"\nfrom = 0\nto = 1\ncount = 2\n",
              "axis[0].name", "values");
}

}  // namespace
