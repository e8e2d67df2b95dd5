// Calibration of the sampling heuristic (design_check.hpp): every point of
// kSamplingCalibration is re-run with hil-sim's engine (Example 2 SP-SD,
// 60 s) and both its recorded outcome and the heuristic's verdict are
// checked: the run degrades (saturates, or RMS after 5 s > 3 × 5.6e-3 rad)
// ⇔ the checker warns, or the point is one DesignText lists as wrong. The
// issue's grid {500, 1000, 2000} Hz × {0, 0.4, 0.8} ms is a subset.
#include <gtest/gtest.h>

#include <cstdio>

#include "common/design/design_check.hpp"
#include "hil_plant/run/design_report.hpp"
#include "tests/closed_loop/closed_loop_support.hpp"

namespace hil::control {
namespace {

bool Degraded(const hil::testing::Figures& m) {
  return m.saturated_fraction > 0.0 || m.rms_error_after_5s_rad > 3 * 5.6e-3;
}

TEST(SamplingCalibration, RecordedOutcomesMatchTheSimulationAndTheVerdict) {
  const config::Scenario s = hil::testing::Load("example2_spsd");
  const DesignReport nominal = CheckDesign(plant::DesignInputsFor(s, 1000.0, 0.0));
  EXPECT_NEAR(nominal.loop_pole_rad_s, kSamplingCalibrationPoleRadS, 0.05);
  int misses = 0;
  for (const auto& c : kSamplingCalibration) {
    const auto run = hil::testing::RunScenario(s, c.rate_hz, c.latency_s, false);
    const bool degraded = Degraded(run.m);
    const DesignReport d = CheckDesign(plant::DesignInputsFor(s, c.rate_hz, c.latency_s));
    std::printf("%6.0f Hz %5.2f ms: rms after 5 s %.3e rad, saturated %5.2f %%, lag %.3f rad: "
                "%s, %s\n",
                c.rate_hz, c.latency_s * 1e3, run.m.rms_error_after_5s_rad,
                100 * run.m.saturated_fraction, d.phase_lag_rad,
                degraded ? "degraded" : "fine", d.sampling_ok ? "ok" : "warn");
    EXPECT_EQ(degraded, c.degraded) << c.rate_hz << " Hz, " << c.latency_s << " s: table is stale";
    if (degraded == d.sampling_ok) ++misses;
  }
  // DesignText reports "wrong at 0 of them"; a miss must be listed there.
  EXPECT_EQ(misses, 0);
  const std::string text = plant::DesignText(nominal);
  EXPECT_NE(text.find("is a heuristic"), std::string::npos);
  EXPECT_NE(text.find("wrong at 0 of them"), std::string::npos) << text;
}

TEST(SamplingCalibration, TheIssueGridIsCovered) {
  for (double rate : {500.0, 1000.0, 2000.0}) {
    for (double lat : {0.0, 0.4e-3, 0.8e-3}) {
      bool found = false;
      for (const auto& c : kSamplingCalibration) {
        found = found || (c.rate_hz == rate && std::fabs(c.latency_s - lat) < 1e-12);
      }
      EXPECT_TRUE(found) << rate << " Hz, " << lat << " s";
    }
  }
}

}  // namespace
}  // namespace hil::control
