// Metrics that cannot mislead: a windowed figure whose window holds no
// period is absent (Figure) in MetricsSummary, null with a reason in
// metrics.json and "n/a" in the text, never 0.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "common/host/output_files.hpp"
#include "hil_plant/run/run_log.hpp"
#include "hil_plant/emulator/run_metrics.hpp"
#include "hil_plant/run/run_output.hpp"

namespace hil::plant {
namespace {

// Periods of 1 ms from t = 0 up to (not including) t_end, constant error.
RunMetrics Filled(double t_end_s, double error_rad, double delta) {
  RunMetrics m;
  for (double t = 0.0; t < t_end_s - 1e-9; t += 1e-3) m.Add(t, error_rad, 1.0, 1.0, delta, false);
  return m;
}

TEST(RunMetrics, NoPeriodAfterFiveSecondsMeansNoAfterFiveSecondFigures) {
  const MetricsSummary s = Filled(4.0, 0.1, 1.0).Summary();
  EXPECT_EQ(s.periods, 4000u);
  EXPECT_EQ(s.periods_after_5s, 0u);
  ASSERT_TRUE(s.rms_error_rad.has_value());
  EXPECT_NEAR(*s.rms_error_rad, 0.1, 1e-12);
  EXPECT_FALSE(s.rms_error_after_5s_rad.has_value());
  EXPECT_FALSE(s.max_abs_error_after_5s_rad.has_value());
  EXPECT_FALSE(s.mean_abs_u_healthy_Nm.has_value());
  EXPECT_FALSE(s.mean_abs_u_faulty_Nm.has_value());
}

TEST(RunMetrics, FiguresExistOnceTheirWindowHoldsAPeriod) {
  const MetricsSummary s = Filled(6.0, 0.2, 1.0).Summary();
  EXPECT_EQ(s.periods_after_5s, 1000u);
  EXPECT_EQ(s.periods_healthy, 1000u);
  ASSERT_TRUE(s.rms_error_after_5s_rad.has_value());
  EXPECT_NEAR(*s.rms_error_after_5s_rad, 0.2, 1e-12);
  EXPECT_NEAR(*s.max_abs_error_after_5s_rad, 0.2, 1e-12);
  EXPECT_NEAR(*s.mean_abs_u_healthy_Nm, 1.0, 1e-12);
  EXPECT_FALSE(s.mean_abs_u_faulty_Nm.has_value());  // Δ never below 1
}

TEST(RunMetrics, AZeroPeriodRunHasNoFigureAtAll) {
  const MetricsSummary s = RunMetrics{}.Summary();
  EXPECT_EQ(s.periods, 0u);
  EXPECT_FALSE(s.rms_error_rad.has_value());
  EXPECT_FALSE(s.peak_abs_tau_Nm.has_value());
  EXPECT_FALSE(s.saturated_fraction.has_value());
  EXPECT_EQ(MetricsText(s, 12.0), "no period run: no figures\n");
}

TEST(RunMetricsJson, AbsentFigureIsNullWithItsReason) {
  host::Json j;
  AddMetrics(j, Filled(3.0, 0.1, 1.0).Summary());
  EXPECT_TRUE(j["rms_error_after_5s_rad"].is_null());
  EXPECT_EQ(j["rms_error_after_5s_rad_reason"], "no period after 5 s");
  EXPECT_TRUE(j["max_abs_error_after_5s_rad"].is_null());
  EXPECT_EQ(j["periods_after_5s"], 0);
  EXPECT_TRUE(j["rms_error_rad"].is_number());
  EXPECT_FALSE(j.contains("rms_error_rad_reason"));
}

TEST(RunMetricsJson, PresentFigureIsANumberWithoutReason) {
  host::Json j;
  AddMetrics(j, Filled(6.0, 0.2, 0.5).Summary());
  EXPECT_NEAR(j["rms_error_after_5s_rad"].get<double>(), 0.2, 1e-12);
  EXPECT_FALSE(j.contains("rms_error_after_5s_rad_reason"));
  EXPECT_NEAR(j["mean_abs_u_faulty_Nm"].get<double>(), 1.0, 1e-12);
  EXPECT_TRUE(j["mean_abs_u_healthy_Nm"].is_null());
}

TEST(RunMetricsText, ShortRunSaysNotApplicableNeverZero) {
  const std::string text = MetricsText(Filled(3.0, 0.1, 1.0).Summary(), 12.0);
  EXPECT_NE(text.find("after 5 s n/a (run shorter than 5 s)"), std::string::npos) << text;
  EXPECT_EQ(text.find("0.000e+00"), std::string::npos) << text;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// hil-sim's own output for Example 2 run 5 s (every period before 5 s).
TEST(HilSimOutput, FiveSecondRunPrintsAndWritesNoAfterFiveSecondFigure) {
  const std::string out = ::testing::TempDir() + "run_metrics_short";
  const std::string cmd = std::string(HIL_SIM_PATH) + " " HIL_SOURCE_DIR
                          "/scenarios/paper/example2_spsd.toml --duration 5 --out " + out +
                          " > " + out + ".txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << ReadFile(out + ".txt");
  const std::string text = ReadFile(out + ".txt");
  EXPECT_NE(text.find("after 5 s n/a (run shorter than 5 s)"), std::string::npos) << text;
  EXPECT_EQ(text.find("after 5 s 0.000e+00"), std::string::npos) << text;
  const host::Json j = host::Json::parse(ReadFile(out + "/metrics.json"));
  EXPECT_EQ(j["periods"], 5000);
  EXPECT_EQ(j["periods_after_5s"], 0);
  EXPECT_TRUE(j["rms_error_after_5s_rad"].is_null());
  EXPECT_EQ(j["rms_error_after_5s_rad_reason"], "no period after 5 s");
  EXPECT_TRUE(j["max_abs_error_after_5s_rad"].is_null());
  EXPECT_TRUE(j["peak_abs_tau_Nm"].is_number());
}

}  // namespace
}  // namespace hil::plant
