// The closed loop's acceptance, run in-process with hil-sim's engine (RunClosedLoop:
// ControlLaw + PlantEmulator through the CAN codec's quantization), on the
// paper's scenario files:
//  - Example 1 (10 kHz): never saturates, small error through the Δ drop at
//    30 s and the recovery at 70 s, |u| larger while Δ = 0.7;
//  - Example 2 (1 kHz): SP-SD never saturates, Z00 does, SP-SD ≥ 5× better;
//  - the sampled-data findings of docs/paper_notes.md;
//  - figures near the independent reference table, trajectories near
//    tests/data/reference/*.csv.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/closed_loop/closed_loop_support.hpp"

namespace hil::testing {
namespace {

// "Near the independent figures": within 15 % (relative).
constexpr double kFigureTolerance = 0.15;

void ExpectNearFigure(double measured, double reference, const char* what) {
  EXPECT_NEAR(measured, reference, kFigureTolerance * std::fabs(reference))
      << what << ": measured " << measured << ", docs/paper_notes.md " << reference;
}

double MaxAbsErrorIn(const plant::RunLog& log, double t0, double t1) {
  double m = 0.0;
  for (const auto& r : log.rows()) {
    if (r.t_s >= t0 && r.t_s < t1) m = std::fmax(m, std::fabs(r.x_rad - r.x_d_rad));
  }
  return m;
}

void Print(const char* name, const Figures& m) {
  std::printf(
      "  %-28s rms_after_5s %.4e  max_after_5s %.4e  peak|u| %.4g  peak|tau| %.4g  sat %.3f %%"
      "  mean|u| healthy %.4g faulty %.4g\n",
      name, m.rms_error_after_5s_rad, m.max_abs_error_after_5s_rad, m.peak_abs_u_Nm,
      m.peak_abs_tau_Nm, 100 * m.saturated_fraction, m.mean_abs_u_healthy_Nm,
      m.mean_abs_u_faulty_Nm);
}

class Example1 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    result_ = new RunResult(RunScenario(Load("example1")));
    Print("example1 10 kHz", result_->m);
  }
  static void TearDownTestSuite() {
    delete result_;
    result_ = nullptr;
  }
  static RunResult* result_;
};
RunResult* Example1::result_ = nullptr;

TEST_F(Example1, NeverSaturatesAtTenKilohertz) {
  const auto& m = result_->m;
  EXPECT_EQ(m.periods, 1000000U);
  EXPECT_LT(m.peak_abs_tau_Nm, 9.5);
  EXPECT_LT(m.peak_abs_u_Nm, 9.5);  // even the computed input stays below T
  EXPECT_EQ(m.saturated_fraction, 0.0);
}

TEST_F(Example1, TracksWithRmsErrorBelowOneMilliradianAfterFiveSeconds) {
  EXPECT_LT(result_->m.rms_error_after_5s_rad, 1e-3);
}

TEST_F(Example1, ErrorStaysSmallThroughFaultAtThirtyAndRecoveryAtSeventySeconds) {
  const auto& log = result_->log;
  const double before = MaxAbsErrorIn(log, 25.0, 30.0);
  const double drop = MaxAbsErrorIn(log, 30.0, 35.0);
  const double recovery = MaxAbsErrorIn(log, 70.0, 75.0);
  const double during = MaxAbsErrorIn(log, 35.0, 70.0);
  std::printf("  example1 max|xbar|: [25,30) %.3e  [30,35) %.3e  [35,70) %.3e  [70,75) %.3e\n",
              before, drop, during, recovery);
  // Measured: [25,30) 2.2e-5, [30,35) 1.2e-5, [35,70) 5.0e-6, [70,75) 1.5e-6 rad
  // (the run's max after 5 s, 9.3e-4, is in the adaptation transient before
  // 25 s). "Small": below 1e-4 rad in every window, and no transient from
  // either switch beyond 1.5x the error just before it.
  EXPECT_LT(before, 1e-4);
  EXPECT_LT(drop, 1e-4);
  EXPECT_LT(during, 1e-4);
  EXPECT_LT(recovery, 1e-4);
  EXPECT_LT(drop, 1.5 * before);
  EXPECT_LT(recovery, 1.5 * during);
}

TEST_F(Example1, ComputedInputGrowsWhileDeltaIsPointSeven) {
  // Fig. 2: u must rise so that Δ·u keeps delivering the torque needed.
  // Compared over whole periods of x_d (8 s) after the initial transient:
  // healthy [6, 30) ∪ [70, 94), faulty [30, 70). (RunMetrics'
  // mean_abs_u_healthy_Nm counts the first seconds too, whose transient
  // (|u| up to 8.6 N·m against ~1e-3 N·m in steady state) dominates it:
  // 6.8e-3 healthy vs 1.7e-3 faulty, so it cannot show this by itself.)
  double u_h = 0, u_f = 0, tau_h = 0, tau_f = 0;
  int n_h = 0, n_f = 0;
  for (const auto& r : result_->log.rows()) {
    const bool healthy = (r.t_s >= 6 && r.t_s < 30) || (r.t_s >= 70 && r.t_s < 94);
    const bool faulty = r.t_s >= 30 && r.t_s < 70;
    if (healthy) {
      EXPECT_EQ(r.delta, 1.0);
      u_h += std::fabs(r.u_Nm), tau_h += std::fabs(r.tau_Nm), ++n_h;
    } else if (faulty) {
      EXPECT_EQ(r.delta, 0.7);
      u_f += std::fabs(r.u_Nm), tau_f += std::fabs(r.tau_Nm), ++n_f;
    }
  }
  ASSERT_GT(n_h, 0);
  ASSERT_GT(n_f, 0);
  u_h /= n_h, u_f /= n_f, tau_h /= n_h, tau_f /= n_f;
  std::printf(
      "  example1 mean|u| healthy %.4e faulty %.4e (ratio %.3f, 1/0.7 = 1.429);"
      " mean|tau| %.4e / %.4e\n",
      u_h, u_f, u_f / u_h, tau_h, tau_f);
  EXPECT_GT(u_f, 1.2 * u_h);
  EXPECT_LT(u_f, 1.7 * u_h);
  // The torque delivered is about the same in both phases.
  EXPECT_NEAR(tau_f, tau_h, 0.1 * tau_h);
}

TEST_F(Example1, FiguresMatchIndependentReferenceTable) {
  const auto& m = result_->m;
  ExpectNearFigure(m.peak_abs_u_Nm, 8.57, "peak |u|");
  ExpectNearFigure(m.peak_abs_tau_Nm, 8.57, "peak |tau|");
  ExpectNearFigure(m.rms_error_after_5s_rad, 1.1e-4, "RMS xbar after 5 s");
  ExpectNearFigure(m.max_abs_error_after_5s_rad, 9.3e-4, "max |xbar| after 5 s");
}

class Example2 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    spsd_ = new RunResult(RunScenario(Load("example2_spsd")));
    z00_ = new RunResult(RunScenario(Load("example2_z00")));
    Print("example2_spsd 1 kHz", spsd_->m);
    Print("example2_z00 1 kHz", z00_->m);
  }
  static void TearDownTestSuite() {
    delete spsd_;
    delete z00_;
  }
  static RunResult* spsd_;
  static RunResult* z00_;
};
RunResult* Example2::spsd_ = nullptr;
RunResult* Example2::z00_ = nullptr;

TEST_F(Example2, SpsdNeverSaturates) {
  EXPECT_LT(spsd_->m.peak_abs_tau_Nm, 12.0);
  EXPECT_EQ(spsd_->m.saturated_fraction, 0.0);
}

TEST_F(Example2, Z00Saturates) {
  EXPECT_GT(z00_->m.saturated_fraction, 0.0);
  EXPECT_DOUBLE_EQ(z00_->m.peak_abs_tau_Nm, 12.0);
  // Fig. 4: "in the first seconds".
  bool early = false;
  for (const auto& r : z00_->log.rows()) early |= (r.t_s < 5.0 && std::fabs(r.tau_Nm) >= 12.0);
  EXPECT_TRUE(early);
}

TEST_F(Example2, SpsdErrorIsAtLeastFiveTimesSmallerThanZ00) {
  const double ratio = z00_->m.rms_error_after_5s_rad / spsd_->m.rms_error_after_5s_rad;
  std::printf("  example2 RMS ratio z00 / spsd = %.1f\n", ratio);
  EXPECT_GE(ratio, 5.0);
}

TEST_F(Example2, FiguresMatchIndependentReferenceTable) {
  ExpectNearFigure(spsd_->m.peak_abs_u_Nm, 9.80, "SP-SD peak |u|");
  ExpectNearFigure(spsd_->m.peak_abs_tau_Nm, 9.80, "SP-SD peak |tau|");
  ExpectNearFigure(spsd_->m.rms_error_after_5s_rad, 5.6e-3, "SP-SD RMS after 5 s");
  ExpectNearFigure(spsd_->m.max_abs_error_after_5s_rad, 2.1e-2, "SP-SD max after 5 s");
  ExpectNearFigure(z00_->m.peak_abs_u_Nm, 27.5, "Z00 peak |u|");
  ExpectNearFigure(z00_->m.peak_abs_tau_Nm, 12.0, "Z00 peak |tau|");
  ExpectNearFigure(z00_->m.saturated_fraction, 0.005, "Z00 saturated share");
  ExpectNearFigure(z00_->m.rms_error_after_5s_rad, 0.109, "Z00 RMS after 5 s");
  ExpectNearFigure(z00_->m.max_abs_error_after_5s_rad, 0.223, "Z00 max after 5 s");
}

// The sampled-data table of docs/paper_notes.md ("Sampling and latency").
struct SampledCase {
  const char* scenario;
  double rate_hz, latency_s;
  double rms_lo, rms_hi;  // accepted RMS x̄ after 5 s [rad]
  double sat_lo, sat_hi;  // accepted saturated share
};

class SampledData : public ::testing::TestWithParam<SampledCase> {};

TEST_P(SampledData, FiguresLandNearIndependentSampledIntegration) {
  const SampledCase& c = GetParam();
  const RunResult r = RunScenario(Load(c.scenario), c.rate_hz, c.latency_s, false);
  char name[96];
  std::snprintf(name, sizeof name, "%s %.0f Hz %.2f ms", c.scenario, c.rate_hz, c.latency_s * 1e3);
  Print(name, r.m);
  EXPECT_GE(r.m.rms_error_after_5s_rad, c.rms_lo) << name;
  EXPECT_LE(r.m.rms_error_after_5s_rad, c.rms_hi) << name;
  EXPECT_GE(r.m.saturated_fraction, c.sat_lo) << name;
  EXPECT_LE(r.m.saturated_fraction, c.sat_hi) << name;
}

// Table values ±15 % (ranges in the table widened by 15 % at each end).
constexpr double kLo = 1 - kFigureTolerance, kHi = 1 + kFigureTolerance;
INSTANTIATE_TEST_SUITE_P(
    PaperNotesTable, SampledData,
    ::testing::Values(
        SampledCase{"example1", 10000, 1e-4, 1.13e-4 * kLo, 1.13e-4 * kHi, 0, 0},
        SampledCase{"example1", 2000, 0, 1.13e-4 * kLo, 1.13e-4 * kHi, 0, 0},
        SampledCase{"example1", 2000, 0.5e-3, 2.9e-2 * kLo, 2.9e-2 * kHi, 0, 0},
        SampledCase{"example1", 1000, 0, 5.4e-3 * kLo, 5.4e-3 * kHi, 0, 0},
        SampledCase{"example1", 1000, 0.2e-3, 2.6e-2 * kLo, 2.6e-2 * kHi, 0, 0},
        SampledCase{"example1", 1000, 0.4e-3, 4.7e-2 * kLo, 4.7e-2 * kHi, 0, 0},
        SampledCase{"example2_spsd", 1000, 0.6e-3, 5.7e-3 * kLo, 5.7e-3 * kHi, 0, 0},
        SampledCase{"example2_spsd", 1000, 0.8e-3, 0.42 * kLo, 0.45 * kHi, 0.36 * kLo, 0.37 * kHi},
        SampledCase{"example2_spsd", 1000, 1e-3, 0.42 * kLo, 0.45 * kHi, 0.36 * kLo, 0.37 * kHi},
        SampledCase{"example2_spsd", 1250, 0.8e-3, 5.7e-3 * kLo, 5.7e-3 * kHi, 0, 0},
        SampledCase{"example2_z00", 1000, 1e-3, 0.109 * kLo, 0.109 * kHi, 0.005 * kLo,
                    0.005 * kHi}));

TEST(SamplingFindings, Example1AtOneKilohertzIsAtLeastTenTimesWorseThanAtTen) {
  const config::Scenario s = Load("example1");
  const RunResult fast = RunScenario(s, 10000, 0, false);
  const RunResult slow = RunScenario(s, 1000, 0, false);
  const double ratio = slow.m.rms_error_after_5s_rad / fast.m.rms_error_after_5s_rad;
  std::printf("  example1 RMS 1 kHz / 10 kHz = %.1f (docs/paper_notes.md: 47)\n", ratio);
  EXPECT_GE(ratio, 10.0);
  EXPECT_LT(slow.m.peak_abs_tau_Nm, 9.5);  // worse tracking, still no saturation
}

TEST(SamplingFindings, Example2SpsdAtOneKilohertzWithPointEightMsLatencySaturates) {
  const RunResult r = RunScenario(Load("example2_spsd"), 1000, 0.8e-3, false);
  EXPECT_GT(r.m.saturated_fraction, 0.0);
  EXPECT_DOUBLE_EQ(r.m.peak_abs_tau_Nm, 12.0);
}

TEST(FloatController, Example2SpsdInFloatMatchesDouble) {
  const config::Scenario s = Load("example2_spsd");
  const RunResult d = RunScenario<double>(s, 0, -1, false);
  const RunResult f = RunScenario<float>(s, 0, -1, false);
  Print("example2_spsd float", f.m);
  EXPECT_NEAR(f.m.rms_error_after_5s_rad, d.m.rms_error_after_5s_rad,
              0.05 * d.m.rms_error_after_5s_rad);
  EXPECT_LT(f.m.peak_abs_tau_Nm, 12.0);
}

// hil-sim itself (the binary the issue names) writes the figures the
// in-process engine computes.
double JsonNumber(const std::string& json, const std::string& key) {
  const auto pos = json.find("\"" + key + "\":");
  if (pos == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + pos + key.size() + 3, nullptr);
}

TEST(HilSim, WritesSameMetricsAsInProcessEngine) {
  const std::string out = (std::filesystem::temp_directory_path() /
                           ("hil_closed_loop_test_" + std::to_string(::getpid())))
                              .string();
  const std::string cmd = std::string("'") + HIL_SIM_PATH + "' '" + ScenarioPath("example2_z00") +
                          "' --out '" + out + "' --quiet > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(out + "/metrics.json");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string json = ss.str();
  EXPECT_TRUE(std::filesystem::exists(out + "/log.csv"));
  std::error_code ec;
  std::filesystem::remove_all(out, ec);
  const RunResult r = RunScenario(Load("example2_z00"), 0, -1, false);
  EXPECT_NEAR(JsonNumber(json, "rms_error_after_5s_rad"), r.m.rms_error_after_5s_rad,
              1e-8 * r.m.rms_error_after_5s_rad);
  EXPECT_NEAR(JsonNumber(json, "peak_abs_u_Nm"), r.m.peak_abs_u_Nm, 1e-5);
  EXPECT_NEAR(JsonNumber(json, "saturated_fraction"), r.m.saturated_fraction, 1e-9);
}

// ---- Whole trajectories against tests/data/reference/*.csv -----------------

struct TrajectoryDiff {
  double max_x = 0, max_xerr = 0, max_xd = 0, rms_u = 0, rms_tau = 0, max_u = 0;
  double rms_xerr = 0;
  int n = 0;
};

// Samples the run's log at the reference's times (every 10 ms; the log
// holds every 1 ms, so the reference times are log rows) over t ≥ t_from.
TrajectoryDiff Compare(const plant::RunLog& log, const std::vector<ReferenceRow>& ref,
                       double log_period_s, double t_from) {
  TrajectoryDiff d;
  double su = 0, st = 0, se = 0;
  for (const auto& r : ref) {
    if (r.t < t_from) continue;
    const auto i = static_cast<std::size_t>(std::llround(r.t / log_period_s));
    if (i >= log.rows().size()) break;
    const auto& row = log.rows()[i];
    EXPECT_NEAR(row.t_s, r.t, 1e-9);
    const double xerr = row.x_rad - row.x_d_rad;
    d.max_x = std::fmax(d.max_x, std::fabs(row.x_rad - r.x));
    d.max_xd = std::fmax(d.max_xd, std::fabs(row.x_d_rad - r.x_d));
    d.max_xerr = std::fmax(d.max_xerr, std::fabs(xerr - r.x_err));
    d.max_u = std::fmax(d.max_u, std::fabs(row.u_Nm - r.u));
    su += (row.u_Nm - r.u) * (row.u_Nm - r.u);
    st += (row.tau_Nm - r.tau) * (row.tau_Nm - r.tau);
    se += (xerr - r.x_err) * (xerr - r.x_err);
    ++d.n;
  }
  if (d.n) {
    d.rms_u = std::sqrt(su / d.n);
    d.rms_tau = std::sqrt(st / d.n);
    d.rms_xerr = std::sqrt(se / d.n);
  }
  return d;
}

struct TrajectoryCase {
  const char* scenario;
  // Tolerances over t ≥ 1 s (the first second is the large initial
  // transient, where the 1 kHz ZOH and the ODE solver differ most).
  double max_x, max_xerr, rms_u, rms_tau;
};

class Trajectory : public ::testing::TestWithParam<TrajectoryCase> {};

TEST_P(Trajectory, StaysNearContinuousTimeReference) {
  const TrajectoryCase& c = GetParam();
  const auto ref = ReadReference(c.scenario);
  ASSERT_FALSE(ref.empty());
  const config::Scenario s = Load(c.scenario);
  const RunResult r = RunScenario(s);
  const double log_period =
      static_cast<double>(plant::LogStride(plant::OptionsFrom(s.controller.run))) /
      s.controller.run.control_rate_hz;
  ASSERT_NEAR(ref.back().t, s.controller.run.duration_s, 0.011);
  const TrajectoryDiff d = Compare(r.log, ref, log_period, 1.0);
  std::printf(
      "  %s vs reference (t >= 1 s, %d samples): max|x-x_ref| %.3e  max|xbar-xbar_ref| %.3e"
      "  rms(xbar diff) %.3e  max|x_d diff| %.1e  rms(u diff) %.3e  max|u diff| %.3e"
      "  rms(tau diff) %.3e\n",
      c.scenario, d.n, d.max_x, d.max_xerr, d.rms_xerr, d.max_xd, d.rms_u, d.max_u, d.rms_tau);
  EXPECT_GT(d.n, static_cast<int>(ref.size()) - 110);
  EXPECT_LT(d.max_xd, 1e-8);  // the same reference trajectory
  EXPECT_LT(d.max_x, c.max_x);
  EXPECT_LT(d.max_xerr, c.max_xerr);
  EXPECT_LT(d.rms_u, c.rms_u);
  EXPECT_LT(d.rms_tau, c.rms_tau);
}

INSTANTIATE_TEST_SUITE_P(PaperReference, Trajectory,
                         // Measured (t >= 1 s): max|x - x_ref|, max|xbar - xbar_ref|,
                         // RMS(u - u_ref), RMS(tau - tau_ref):
                         //   example1       1.1e-6, 1.1e-6, 1.1e-4, 1.0e-4   (10 kHz)
                         //   example2_spsd  1.7e-3, 1.7e-3, 3.4e-3, 2.4e-3   (1 kHz ZOH)
                         //   example2_z00   7.3e-4, 7.3e-4, 1.9e-3, 1.4e-3   (1 kHz ZOH)
                         // Tolerances: about 3x the measured figures.
                         ::testing::Values(TrajectoryCase{"example1", 4e-6, 4e-6, 4e-4, 4e-4},
                                           TrajectoryCase{"example2_spsd", 5e-3, 5e-3, 1e-2, 8e-3},
                                           TrajectoryCase{"example2_z00", 2.5e-3, 2.5e-3, 6e-3,
                                                          5e-3}));

}  // namespace
}  // namespace hil::testing
