// hil-sim's acceptance of latency compensation (in-process, hil-sim's
// engine): Example 2 SP-SD at 1 kHz keeps its RMS x̄ after 5 s within 2× the
// zero-latency figure up to 0.9 ms of latency with the compensation matched
// to the latency, in double and float; without it the sampled-data edge holds
// (0.6 ms holds, 0.7 ms saturates), and turning compensation off is exactly
// the scenario as loaded (the law unchanged to the bit).
#include <gtest/gtest.h>

#include "tests/closed_loop/closed_loop_support.hpp"

namespace hil::testing {
namespace {

config::Scenario Compensated(double latency_s) {
  config::Scenario s = Load("example2_spsd");
  s.controller.compensation = control::LatencyCompensation::kFixed;
  s.controller.compensation_latency_s = latency_s;
  return s;
}

TEST(LatencyCompensation, Example2AtOneKilohertzHoldsToPointNineMsWithinTwiceZeroLatency) {
  const double zero = RunScenario(Load("example2_spsd"), 1000, 0.0, false).m.rms_error_after_5s_rad;
  for (double latency_s : {0.6e-3, 0.8e-3, 0.9e-3}) {
    const RunResult r = RunScenario(Compensated(latency_s), 1000, latency_s, false);
    EXPECT_LE(r.m.rms_error_after_5s_rad, 2 * zero) << latency_s;
    EXPECT_EQ(r.m.saturated_fraction, 0.0) << latency_s;
  }
  const RunResult f = RunScenario<float>(Compensated(0.9e-3), 1000, 0.9e-3, false);
  EXPECT_LE(f.m.rms_error_after_5s_rad, 2 * zero);
}

TEST(LatencyCompensation, WithoutItTheEdgeIsUnchangedAndOffIsTheLoadedScenario) {
  const config::Scenario loaded = Load("example2_spsd");
  config::Scenario off = Compensated(0.7e-3);
  off.controller.compensation = control::LatencyCompensation::kOff;
  for (double latency_s : {0.6e-3, 0.7e-3}) {
    const RunResult a = RunScenario(loaded, 1000, latency_s, false);
    const RunResult b = RunScenario(off, 1000, latency_s, false);
    EXPECT_EQ(a.m.rms_error_after_5s_rad, b.m.rms_error_after_5s_rad);  // bit-identical
    EXPECT_EQ(a.m.peak_abs_u_Nm, b.m.peak_abs_u_Nm);
    if (latency_s < 0.65e-3) {
      EXPECT_EQ(a.m.saturated_fraction, 0.0);
    } else {
      EXPECT_GT(a.m.saturated_fraction, 0.1);  // 35.7 %: past the edge
    }
  }
}

}  // namespace
}  // namespace hil::testing
